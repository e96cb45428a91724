// The real-time loop (app/realtime), the emulator driving the bridge on loopback (app/haptic), the
// keyboard/gamepad mapping (app/input) and the live commands' refusals. The loop runs on real
// threads against the monotonic clock; the loopback tests send real UDP packets.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "figures.h"
#include "cli_run.h"
#include "haptic/bridge.h"
#include "haptic/emulator.h"
#include "haptic/haptic_driver.h"
#include "haptic/motion_profile.h"
#include "input/bindings.h"
#include "input/hand_driver.h"
#include "realtime/clock.h"
#include "realtime/script_driver.h"
#include "realtime/sim_loop.h"
#include "realtime/triple_buffer.h"
#include "scenarios.h"
#include "sim/script.h"
#include "sim/world.h"

using namespace app;
using rt::NowNs;

namespace {

std::unique_ptr<sim::World> TestWorld(std::shared_ptr<const sim::Anatomy> anatomy) {
  auto w = sim::World::Create(sim::WorldDesc{}, std::move(anatomy), &simtest::ShippedCatalog());
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  return w ? std::move(w.value()) : nullptr;
}

std::shared_ptr<const sim::Anatomy> SmallTree() {
  static auto a = [] {
    auto r = sim::Anatomy::Build(simtest::MakeTestTree());
    EXPECT_TRUE(r) << (r ? "" : r.error().message);
    return r.value();
  }();
  return a;
}

// a driver that pushes slot 0 at a constant speed and, on the given steps, takes `stall_ns` to
// read its input (a slow device, a scheduler hiccup)
class SteadyHand : public rt::StepDriver {
 public:
  int64_t stall_at = -1, stall_ns = 0, steps = 0;
  double speed = 0.01;
  rt::DriverStatus Prepare(sim::World&, int64_t, sim::StepInput& in) override {
    if (steps++ == stall_at) rt::SleepUntil(NowNs() + stall_ns, 0);
    in.instrument[0].push_velocity = speed;
    return {};
  }
  void Feedback(const sim::StepInput&, const sim::StepOutput&, int64_t) override {}
  rt::DriverStatus Idle(sim::World&, int64_t) override { return {}; }
  void Stop(int64_t) override {}
};

sim::Script Parse(const std::string& text) {
  auto s = sim::ParseScript(text, "profile.txt");
  EXPECT_TRUE(s) << (s ? "" : s.error().message);
  return s.value();
}

}  // namespace

TEST(TripleBuffer, TheReaderAlwaysSeesAWholeValueAndTheNewestOne) {
  struct Big {
    int64_t v[64];
  };
  rt::TripleBuffer<Big> tb;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int64_t i = 1; i <= 200000; ++i) {
      std::fill(std::begin(tb.back().v), std::end(tb.back().v), i);
      tb.Publish();
    }
    done = true;
  });
  int64_t last = 0, torn = 0, back = 0, reads = 0;
  for (;;) {
    const bool finished = done.load();
    if (!tb.Update()) {
      if (finished) break;
      continue;
    }
    const Big& b = tb.front();
    ++reads;
    for (int64_t x : b.v) torn += x != b.v[0];
    back += b.v[0] < last;
    last = b.v[0];
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(back, 0);
  EXPECT_EQ(tb.front().v[0], 200000);  // the last value published is the one left
  EXPECT_GT(reads, 0);
}

TEST(SimLoop, StepsAtTheRateNeverAheadOfTheClockAndPausesAndResumes) {
  auto world = TestWorld(SmallTree());
  ASSERT_TRUE(world->Insert(0, "wire-035-j-hydro"));
  SteadyHand hand;
  hand.speed = 0.05;
  rt::LoopDesc d;
  rt::SimLoop loop(*world, hand, d);
  loop.Start();
  int64_t ahead = 0, frames = 0;
  const int64_t t0 = NowNs();
  // the render thread's view for 0.6 s, and on until it has had 21 frames (a loaded machine wakes
  // it less often; at most 30 s)
  while (NowNs() - t0 < 600000000 || (frames <= 20 && NowNs() - t0 < 30000000000)) {
    rt::SleepUntil(NowNs() + 16000000, 0);
    if (!loop.Update()) continue;
    ++frames;
    const rt::LiveFrame& f = loop.frame();
    ahead += f.out.time > f.wall_s + 1e-9;  // simulated time never ahead of real time
  }
  loop.Pause();
  rt::SleepUntil(NowNs() + 50000000, 0);
  loop.Update();
  const int64_t paused_step = loop.frame().step;
  EXPECT_TRUE(loop.frame().paused);
  rt::SleepUntil(NowNs() + 200000000, 0);
  loop.Update();
  EXPECT_EQ(loop.frame().step, paused_step) << "the World stepped while paused";
  loop.Resume();
  rt::SleepUntil(NowNs() + 200000000, 0);
  loop.Stop();
  loop.Update();
  const rt::LoopStats& s = loop.stats();
  const double wall = loop.frame().wall_s;
  EXPECT_EQ(ahead, 0);
  EXPECT_GT(frames, 20);
  EXPECT_GT(loop.frame().step, paused_step + 150);
  // every period either stepped or was paused: steps + paused periods + dropped = the periods elapsed
  EXPECT_NEAR(static_cast<double>(s.steps + s.paused_wakes + s.dropped), wall * 1000, 3);
  EXPECT_LE(world->time(), wall);
  EXPECT_GE(s.paused_wakes, 190);
  // the frame holds the rod
  EXPECT_GT(loop.frame().node_count, 1) << "depth " << world->instrument(0).depth << " bad steps " << s.bad_steps
                                        << " steps " << s.steps << " time " << world->time();
  EXPECT_EQ(loop.frame().node_count, world->node_count());
  EXPECT_NEAR(world->instrument(0).depth, 0.05 * world->time(), 1e-3);
}

TEST(SimLoop, AnOverrunCatchesUpABoundedNumberOfStepsAndDropsTheRest) {
  auto world = TestWorld(SmallTree());
  ASSERT_TRUE(world->Insert(0, "wire-035-j-hydro"));
  SteadyHand hand;
  hand.stall_at = 100;
  hand.stall_ns = 20000000;  // 20 periods
  rt::LoopDesc d;
  d.max_catch_up = 4;
  rt::SimLoop loop(*world, hand, d);
  loop.Start();
  rt::SleepUntil(NowNs() + 400000000, 0);
  loop.Stop();
  const rt::LoopStats& s = loop.stats();
  EXPECT_GE(s.late_wakes, 1);
  EXPECT_GE(s.dropped, 14) << "20 ms late: 4 caught up, about 15 dropped";
  EXPECT_LE(s.dropped, 60);
  EXPECT_GE(s.caught_up, 4);
  EXPECT_GE(s.max_late_ns, 19000000);
  EXPECT_LE(world->time(), 0.4);
}

// the window's stepped clock (ui-drive, frame_s 1/60 s): a key held 5 s is 5 s of the World, not
// 300 frames of 17 steps (5.1 s: a 740 mm route held at the keys' speed ran 14.6 mm on, issue 21)
TEST(SimLoop, TheSteppedClockCarriesTheFractionOfAStep) {
  auto world = TestWorld(SmallTree());
  SteadyHand hand;
  hand.speed = 0;
  rt::SimLoop loop(*world, hand, rt::LoopDesc{});
  for (int i = 0; i < 300; ++i) loop.StepFor(1.0 / 60);
  EXPECT_EQ(hand.steps, 5000);
  for (int i = 0; i < 7; ++i) loop.StepFor(0.25e-3);  // a quarter step a frame: one step in four frames
  EXPECT_EQ(hand.steps, 5002);
}

TEST(SimLoop, CommandsFromTheUiThreadReachTheWorld) {
  auto world = TestWorld(SmallTree());
  SteadyHand hand;
  rt::SimLoop loop(*world, hand, rt::LoopDesc{});
  loop.Start();
  rt::LoopCommand c = rt::SimLoop::Command(rt::LoopCommand::Insert);
  c.slot = 0;
  std::snprintf(c.device, sizeof c.device, "wire-035-j-hydro");
  ASSERT_TRUE(loop.Post(c));
  std::snprintf(c.device, sizeof c.device, "no-such-device");
  c.slot = 1;
  ASSERT_TRUE(loop.Post(c));
  rt::SleepUntil(NowNs() + 100000000, 0);
  loop.Stop();
  loop.Update();
  EXPECT_TRUE(world->instrument(0).present);
  EXPECT_GT(world->instrument(0).depth, 0.0005);
  EXPECT_NE(std::string(loop.frame().message).find("no-such-device"), std::string::npos) << loop.frame().message;
}

TEST(MotionProfile, PlaysTheScriptAsAHandWould) {
  auto p = haptic::MotionProfile::Create(Parse(
      "0 insert cath cath-5f-jl4\n0 insert wire wire-035-j-hydro\n0 push wire 20 mm at 10 mm/s\n"
      "0 push cath 10 mm at 10 mm/s\n+ roll wire 90 deg at 45 deg/s\n+ pull wire 5 mm at 5 mm/s\n+ fluoro on\n"
      "+ inject cath 4 mL at 4 mL/s\n+ fluoro off\n+ carm LAO 30\n+ withdraw wire at 10 mm/s\n"));
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->channels(), 2);
  EXPECT_EQ(p->device(1), "wire-035-j-hydro");
  double d[3], r[3];
  sim::PanelState panel;
  p->At(0.5, d, r, panel);
  EXPECT_NEAR(d[1], 0.005, 1e-12);
  EXPECT_NEAR(d[0], 0.005, 1e-12);
  p->At(2.0, d, r, panel);  // both pushes: wire 2 s, cath 1 s; then the roll 2 s from t = 1 (the cath push ended)
  EXPECT_NEAR(d[1], 0.020, 1e-12);
  EXPECT_NEAR(d[0], 0.010, 1e-12);
  EXPECT_NEAR(r[1], 45 * sim::kDeg, 1e-9);
  p->At(4.5, d, r, panel);  // the pull from 3 to 4 s, then fluoro on and the injection from 4 s
  EXPECT_NEAR(d[1], 0.015, 1e-12);
  EXPECT_NEAR(r[1], 90 * sim::kDeg, 1e-9);
  EXPECT_EQ(panel.held, uint32_t(sim::kFluoroPedal));
  p->At(4.01, d, r, panel);
  EXPECT_EQ(panel.held, uint32_t(sim::kFluoroPedal | sim::kInjectButton));
  p->At(5.5, d, r, panel);  // fluoro off, LAO 30 at 5 s, the withdrawal 1.5 s
  EXPECT_EQ(panel.held, 0u);
  EXPECT_EQ(panel.carm_preset, 1);
  EXPECT_NEAR(d[1], 0.010, 1e-9);
  EXPECT_NEAR(p->length(), 6.5, 1e-9);
  p->At(7, d, r, panel);
  EXPECT_EQ(d[1], 0);

  auto bad = haptic::MotionProfile::Create(Parse("0 insert w wire-035-j-hydro\n0 carm LAO 10\n"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message.rfind("profile.txt:2: carm angles are not one of the tracker's presets", 0), 0u);
}

// The loopback test: the emulator plays a 10 s profile at 1 kHz into the bridge, the loop
// steps pci_standard at 1 kHz; no packet is lost or dropped, the World follows the hand (depth and
// roll), forces come back at the simulation's rate and within the declared maximum.
TEST(HapticLoopback, TheEmulatorDrivesTheBridgeAt1kHzFor10sWithNoLossAndTheSimFollowsTheProfile) {
  auto world = TestWorld(simtest::ShippedAnatomy("pci_standard"));
  const std::string text =
      "0 insert cath cath-5f-jl4\n0 insert wire wire-035-j-hydro\n"
      "0.2 push wire 60 mm at 30 mm/s\n0.2 roll wire 180 deg at 90 deg/s\n"
      "+ push cath 50 mm at 25 mm/s\n+ roll cath -30 deg at 30 deg/s\n+ pull wire 20 mm at 20 mm/s\n"
      "+ push wire 30 mm at 20 mm/s\n+ roll wire -90 deg at 90 deg/s\n";
  auto profile = haptic::MotionProfile::Create(Parse(text));
  ASSERT_TRUE(profile) << profile.error().message;
  ASSERT_LT(profile->length(), 9.6);
  for (int k = 0; k < profile->channels(); ++k) ASSERT_TRUE(world->Insert(k, profile->device(k)));
  haptic::BridgeDesc bd;
  haptic::HapticBridge bridge(bd);
  std::string error;
  ASSERT_TRUE(bridge.Open(&error)) << error;
  haptic::HapticDriver driver(bridge, sim::MappingDesc{}, bd.calibration);
  rt::SimLoop loop(*world, driver, rt::LoopDesc{});
  loop.Start();
  haptic::EmulatorDesc ed;
  ed.port = bridge.port();
  ed.seconds = 10;
  ed.print_every = 0;
  ed.max_axial_N = 0.05f;  // a weak motor: the clamp must hold
  ed.fifo = true;
  haptic::HapticEmulator emu(profile.value(), ed);
  ASSERT_TRUE(emu.Connect(&error)) << error;
  std::thread device([&] { emu.Run(nullptr); });
  // the render thread's view: the World follows the hand within a few steps of its speed
  double worst_depth = 0, worst_roll = 0;
  double hand_depth[2] = {}, hand_roll[2] = {};  // the last frame's
  int64_t frames = 0;
  const int64_t t0 = NowNs();
  while (NowNs() - t0 < 10100000000LL) {
    rt::SleepUntil(NowNs() + 16000000, 0);
    if (!loop.Update() || loop.frame().held) continue;
    const rt::LiveFrame& f = loop.frame();
    for (int k = 0; k < 2; ++k) {
      worst_depth = std::max(worst_depth, std::fabs(f.out.instrument[k].depth - f.hand_depth[k]));
      worst_roll = std::max(worst_roll, std::fabs(f.out.instrument[k].roll - f.hand_roll[k]));
      hand_depth[k] = f.hand_depth[k], hand_roll[k] = f.hand_roll[k];
    }
    ++frames;
  }
  device.join();
  loop.Stop();
  const haptic::BridgeCounters& c = bridge.counters();
  const haptic::EmulatorStats& es = emu.stats();
  EXPECT_GE(es.sensors_sent, 9990);
  EXPECT_EQ(es.send_errors, 0);
  EXPECT_EQ(c.sensor_ok, es.sensors_sent) << bridge.Summary();
  EXPECT_EQ(c.dropped(), 0) << bridge.Summary();
  EXPECT_EQ(c.seq_gaps, 0);
  EXPECT_GE(c.losses, 1) << "the emulator's Bye at the end";
  EXPECT_GT(frames, 300);
  EXPECT_LT(worst_depth, 0.2e-3) << "mm of lag at 20 mm/s";
  EXPECT_LT(worst_roll, 2 * sim::kDeg);
  // the end of the profile, as the World has it; a device the machine stalled past the silence
  // timeout (no packet lost: the emulator thread not scheduled) came back re-homed, by design, so
  // then the World ends where its hand's last target is
  double d[3], r[3];
  sim::PanelState panel;
  profile->At(profile->length(), d, r, panel);
  if (c.returns > 0) {
    std::printf("the device was silent past the timeout %lld time(s) and re-homed: the end is held to the hand's last target\n",
                (long long)c.returns);
    for (int k = 0; k < 2; ++k) d[k] = hand_depth[k], r[k] = hand_roll[k];
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(world->instrument(k).depth, d[k], 0.011e-3) << "slot " << k;
    EXPECT_NEAR(world->instrument(k).roll, r[k], 0.11 * sim::kDeg) << "slot " << k;
  }
  // force commands at the simulation's rate: one per step, 1 kHz over the run
  const rt::LoopStats& s = loop.stats();
  EXPECT_GE(es.forces, s.steps - 2);
  ASSERT_GT(es.received.size(), 1000u);
  const double span = 1e-9 * (es.received.back().t_ns - es.received.front().t_ns);
  EXPECT_NEAR((es.received.size() - 1) / span, 1000, 30);
  for (int k = 0; k < 2; ++k) EXPECT_LE(es.max_axial_N[k], 0.05 + 1e-6) << "the clamp at the declared maximum";
  double med = 0, p99 = 0;
  emu.Latency(med, p99);
  simtest::RecordFigures("loopback", "loopback: %lld sensor packets, %lld forces, latency median %.3f ms p99 %.3f ms, lag %.3f mm %.2f deg, "
              "late wakes %lld dropped %lld\n%s\n",
              (long long)es.sensors_sent, (long long)es.forces, med, p99, worst_depth * 1e3, worst_roll / sim::kDeg,
              (long long)s.late_wakes, (long long)s.dropped, bridge.Summary().c_str());
}

// The emulator falls silent: within 50 ms it gets zero forces in the Lost state, the run holds
// (simulated time stands still) with a message, and goes on when the emulator comes back.
TEST(HapticLoopback, ASilentDeviceGetsZeroForceWithin50msHoldsTheRunAndResumesIt) {
  auto world = TestWorld(simtest::ShippedAnatomy("pci_standard"));
  auto profile = haptic::MotionProfile::Create(Parse("0 insert cath cath-5f-jl4\n0 push cath 100 mm at 20 mm/s\n"));
  ASSERT_TRUE(profile);
  ASSERT_TRUE(world->Insert(0, "cath-5f-jl4"));
  haptic::HapticBridge bridge(haptic::BridgeDesc{});
  std::string error;
  ASSERT_TRUE(bridge.Open(&error)) << error;
  haptic::HapticDriver driver(bridge, sim::MappingDesc{}, sim::TrackerCalibration{});
  rt::SimLoop loop(*world, driver, rt::LoopDesc{});
  loop.Start();
  haptic::EmulatorDesc ed;
  ed.port = bridge.port();
  ed.seconds = 0.6;
  ed.silent_at = 0.4;
  ed.print_every = 0;
  ed.fifo = true;  // a device keeps its rate (a stall of 10 ms would be a loss too)
  haptic::HapticEmulator emu(profile.value(), ed);
  ASSERT_TRUE(emu.Connect(&error)) << error;
  std::atomic<bool> silent_seen{false};
  int64_t step_in_silence = -1;
  std::string message;
  const int64_t started = NowNs();
  std::thread device([&] { emu.Run(nullptr); });
  // the render thread sees the hold (after the silence began, 0.4 s in); 10 s without it is a hang
  const int64_t give_up = started + 10000000000;
  while (!silent_seen && NowNs() < give_up) {
    rt::SleepUntil(NowNs() + 5000000, 0);
    if (loop.Update() && loop.frame().held && loop.frame().step > 0 && NowNs() - started > 400000000) {
      silent_seen = true;
      step_in_silence = loop.frame().step;
      message = loop.frame().message;
    }
  }
  device.join();
  ASSERT_TRUE(silent_seen) << "the run was not seen held within 10 s of the device going silent";
  const haptic::EmulatorStats& es = emu.stats();
  ASSERT_GE(es.zero_after_silence_ns, 0) << "no zero force after the device went silent";
  EXPECT_LE(es.zero_after_silence_ns - es.last_sensor_ns, 50000000)
      << (es.zero_after_silence_ns - es.last_sensor_ns) / 1e6 << " ms";
  // after the zero, every command is zero
  for (const auto& r : es.received)
    if (r.t_ns > es.zero_after_silence_ns) {
      for (int k = 0; k < 3; ++k) ASSERT_EQ(r.force.axial_N[k], 0);
    }
  EXPECT_NE(message.find("silent"), std::string::npos) << message;
  EXPECT_NE(message.find("resumes when it sends again"), std::string::npos) << message;
  loop.Update();
  EXPECT_EQ(loop.frame().step, step_in_silence) << "the World stepped while the device was silent";
  const double depth_silent = world->instrument(0).depth;
  // it comes back (the same session, sequence numbers going on) and the run goes on from where it was
  emu.desc().silent_at = -1;
  emu.desc().seconds = 0.5;
  std::thread again([&] { emu.Run(nullptr); });
  again.join();
  loop.Stop();
  EXPECT_GE(bridge.counters().returns, 1) << bridge.Summary();
  EXPECT_GT(loop.stats().steps, step_in_silence + 300);
  EXPECT_GT(world->instrument(0).depth, depth_silent);
}

TEST(Hands, AKeyHeldForASecondAdvancesTheSelectedInstrumentBySpeedTimesTime) {
  auto world = TestWorld(SmallTree());
  ASSERT_TRUE(world->Insert(0, "wire-035-j-hydro"));
  sim::InputSettings settings;  // 20 mm/s, slow x 0.2, 1 mm a notch
  input::HandState h;
  input::HandMapState st;
  sim::MapperState mapper;
  const sim::MappingDesc md;
  sim::StepInput in;
  sim::StepOutput out;
  const auto run = [&](int steps) {
    for (int i = 0; i < steps; ++i) {
      sim::DeviceInput dev;
      input::MapHands(settings, h, md.dt, st, dev);
      sim::InstrumentState now[3] = {world->instrument(0), world->instrument(1), world->instrument(2)};
      sim::MapDeviceInput(md, dev, now, mapper, in);
      ASSERT_EQ(world->Step(in, out), sim::StepStatus::Ok);
    }
  };
  h.held[int(input::Action::Push)] = true;
  run(1000);
  EXPECT_NEAR(world->instrument(0).depth, 0.020, 1e-7);
  h.held[int(input::Action::Slow)] = true;  // slow motion: x 0.2
  run(1000);
  EXPECT_NEAR(world->instrument(0).depth, 0.024, 1e-7);
  h = {};
  h.wheel_notches = 5;  // 5 mm, paid out at 50 mm/s
  run(150);
  EXPECT_NEAR(world->instrument(0).depth, 0.029, 1e-7);
  h.held[int(input::Action::RollCw)] = true;  // 90 deg/s
  run(500);
  EXPECT_NEAR(world->instrument(0).roll, 45 * sim::kDeg, 1e-7);
  // the gamepad: the left stick half way past the dead zone (y up is negative) pushes at half speed
  h = {};
  h.wheel_notches = 5;
  h.pad = true;
  h.axes[input::kLeftY] = -0.575f;  // (0.575 - 0.15) / 0.85 = 0.5
  h.axes[input::kLeftTrigger] = h.axes[input::kRightTrigger] = -1;
  run(1000);
  EXPECT_NEAR(world->instrument(0).depth, 0.039, 1e-6);
  h.axes[input::kLeftY] = 0.1f;  // inside the dead zone: nothing
  run(100);
  EXPECT_NEAR(world->instrument(0).depth, 0.039, 1e-6);
  // buttons: the right trigger is the fluoroscopy pedal, F4 a C-arm preset, Tab selects the next slot
  h.axes[input::kRightTrigger] = 1;
  h.held[int(input::Action::Carm4)] = true;
  h.held[int(input::Action::SelectNext)] = true;
  sim::DeviceInput dev;
  input::MapHands(settings, h, md.dt, st, dev);
  EXPECT_EQ(dev.panel.held, uint32_t(sim::kFluoroPedal));
  EXPECT_EQ(dev.panel.carm_preset, 3);
  EXPECT_EQ(dev.panel.select, 1);
  EXPECT_TRUE(dev.instrument[1].active);
  EXPECT_FALSE(dev.instrument[0].active);
}

TEST(Hands, TheBindingsTableIsTheHelpAndTheReadme) {
  const std::string t = input::BindingsText();
  for (const input::Binding& b : input::kBindings) EXPECT_NE(t.find(b.what), std::string::npos) << b.what;
  EXPECT_EQ(sizeof input::kBindings / sizeof input::kBindings[0], size_t(input::kActionCount));
  const auto r = apptest::Irsim("live --bindings");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, t);
}

TEST(LiveCommands, RefuseBadArgumentsWithTheReason) {
  auto r = apptest::Irsim("live --headless");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("give one of --haptic-port P"), std::string::npos) << r.err;
  r = apptest::Irsim("live --headless --haptic-port 70000");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--haptic-port must be a UDP port"), std::string::npos) << r.err;
  r = apptest::Irsim("live --haptic-port 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--headless"), std::string::npos) << r.err;
  r = apptest::Irsim("live --headless --haptic-port 0 --seconds 0.2 --insert no-such-device");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no-such-device"), std::string::npos) << r.err;
  r = apptest::Irsim("live --headless --haptic-port 0 --seconds 0.2 --settings /nonexistent/s.json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/s.json"), std::string::npos) << r.err;
  r = apptest::Irsim("haptic-emulator --profile x.txt");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--port P"), std::string::npos) << r.err;
  r = apptest::Irsim("haptic-emulator --port 5000 --profile /nonexistent/p.txt");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/p.txt"), std::string::npos) << r.err;
}

TEST(LiveCommands, AScriptPlaysLiveInRealTime) {
  const std::string path = ::testing::TempDir() + "/live_script.txt";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("0 insert wire wire-035-j-hydro\n0 push wire 10 mm at 20 mm/s\n", f);
    std::fclose(f);
  }
  const int64_t t0 = NowNs();
  const auto r = apptest::Irsim("live --headless --anatomy pci_standard --script " + path + " --seconds 1");
  const double wall = 1e-9 * (NowNs() - t0);
  EXPECT_EQ(r.code, 0) << r.all();
  EXPECT_NE(r.out.find("slot 0 wire-035-j-hydro: depth 10.000 mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("loop: 1000 Hz"), std::string::npos) << r.out;
  EXPECT_GE(wall, 1.0);
}

// A flood on the bridge's port: at 20,000 bad packets a second (20 times the device's rate, within
// what 32 reads a step take) no packet of the device is lost and the loop keeps its rate; at as
// many as one thread can send, the loop still keeps its rate (the bounded polls), whatever the
// kernel drops from the overflowing socket.
TEST(HapticLoopback, AFloodDoesNotStarveTheLoop) {
  auto world = TestWorld(simtest::ShippedAnatomy("pci_standard"));
  auto profile = haptic::MotionProfile::Create(Parse("0 insert cath cath-5f-jl4\n0 push cath 30 mm at 20 mm/s\n"));
  ASSERT_TRUE(profile);
  ASSERT_TRUE(world->Insert(0, "cath-5f-jl4"));
  haptic::HapticBridge bridge(haptic::BridgeDesc{});
  std::string error;
  ASSERT_TRUE(bridge.Open(&error)) << error;
  haptic::HapticDriver driver(bridge, sim::MappingDesc{}, sim::TrackerCalibration{});
  rt::SimLoop loop(*world, driver, rt::LoopDesc{});
  loop.Start();
  const int64_t started = NowNs();
  for (const double rate : {20000.0, 0.0}) {  // 0: as fast as it goes
    haptic::EmulatorDesc ed;
    ed.port = bridge.port();
    ed.seconds = 1.0;
    ed.print_every = 0;
    ed.fifo = true;
    haptic::HapticEmulator emu(profile.value(), ed);
    ASSERT_TRUE(emu.Connect(&error)) << error;
    const haptic::BridgeCounters before = bridge.counters();
    const rt::LoopStats loop_before = loop.stats();
    std::atomic<bool> stop{false};
    int64_t flooded = 0;
    std::thread flood([&] {
      haptic::UdpSocket s;
      std::string e;
      if (!s.Open("127.0.0.1", 0, &e)) return;
      haptic::Address to;
      haptic::UdpSocket::Resolve("127.0.0.1", bridge.port(), to);
      uint8_t b[haptic::kMaxPacketBytes];
      const size_t n = haptic::Encode(haptic::Header{haptic::PacketType::Sensor, 0, 0}, haptic::Sensor{}, b);
      const int64_t t0 = NowNs();
      while (!stop) {
        if (rate > 0) rt::SleepUntil(t0 + static_cast<int64_t>(1e9 * static_cast<double>(flooded) / rate), 0);
        flooded += s.Send(b, n, to);
      }
    });
    const int64_t t0 = NowNs();
    emu.Run(nullptr);
    const double wall = 1e-9 * (NowNs() - t0);
    stop = true;
    flood.join();
    const haptic::BridgeCounters& c = bridge.counters();
    const int64_t steps = loop.stats().steps + loop.stats().paused_wakes - loop_before.steps - loop_before.paused_wakes;
    simtest::RecordFigures("flood", "flood at %s: %lld packets sent, %lld read as foreign, full polls %lld; device %lld sent, %lld accepted; "
                "%lld periods in %.2f s, dropped %lld\n",
                rate > 0 ? "20000/s" : "full speed", (long long)flooded, (long long)(c.foreign - before.foreign),
                (long long)(c.full_polls - before.full_polls), (long long)emu.stats().sensors_sent,
                (long long)(c.sensor_ok - before.sensor_ok), (long long)steps, wall,
                (long long)(loop.stats().dropped - loop_before.dropped));
    EXPECT_GT(flooded, rate > 0 ? 15000 : 30000);
    // the loop kept its rate through the flood, and never ran ahead of the clock (a loop held up
    // before this window, by another process on a loaded machine, catches up in it: bounded
    // extra steps a wake, so the window alone may count more than its wall time)
    EXPECT_GE(static_cast<double>(steps), wall * 1000 * 0.95) << "the loop kept its rate";
    EXPECT_LE(static_cast<double>(loop.stats().steps + loop.stats().paused_wakes), 1e-6 * (NowNs() - started) + 2)
        << "the loop ran ahead of the clock";
    if (rate > 0) {
      EXPECT_EQ(c.sensor_ok - before.sensor_ok, emu.stats().sensors_sent) << bridge.Summary();
      EXPECT_EQ(c.seq_gaps, before.seq_gaps);
    }
  }
  loop.Stop();
}

TEST(LiveCommands, UiSnapshotDrawsTheProcedureScreenAndRefusesWhatDoesNotBelong) {
  auto r = apptest::Irsim("ui-snapshot --screen bogus --out x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--screen must be first-run, login, home, briefing, exercise, debrief, player, practice, atlas, jigsaw, cohorts, "
                       "trainee, dashboard, export, users, audit, change-password or procedure, not 'bogus'"),
            std::string::npos) << r.err;
  r = apptest::Irsim("ui-snapshot --at 3 --out x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--at goes with --screen procedure"), std::string::npos) << r.err;
  r = apptest::Irsim("ui-snapshot --screen procedure --haptic-port 5000 --out x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--haptic-port has no place in a snapshot"), std::string::npos) << r.err;
  r = apptest::Irsim("ui-snapshot --screen procedure --anatomy no_such_anatomy --out x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no_such_anatomy"), std::string::npos) << r.err;
  const std::string out = ::testing::TempDir() + "/procedure.png";
  const int64_t t0 = NowNs();
  r = apptest::Irsim("ui-snapshot --screen procedure --anatomy pci_standard --insert cath-5f-jl4 --out " + out);
  const double took = 1e-9 * (NowNs() - t0);
  EXPECT_EQ(r.code, 0) << r.all();
  EXPECT_NE(r.out.find("procedure on pci_standard at 0.000 s, 1 instruments"), std::string::npos) << r.out;
  EXPECT_LT(took, 10.0) << "opening the screen (the issue asks 2 s in a window after the first opening)";
  simtest::RecordFigures("ui_snapshot_s", "ui-snapshot of the procedure screen on pci_standard: %.2f s from the command to the PNG\n", took);
}
