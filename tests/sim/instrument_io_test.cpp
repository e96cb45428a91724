// The device interface (sim/instrument_io.h): the pure mapping to StepInput, the force feedback
// per instrument, the calibration filters and the settings file's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "sim/device.h"
#include "sim/instrument_io.h"
#include "sim/procedure.h"
#include "sim/world.h"
#include "scenarios.h"

using namespace sim;

namespace {

void Set(InstrumentState& s, const DeviceDesc* d, Real depth, Real roll) {
  s.present = true;
  s.device = d;
  s.depth = depth;
  s.roll = roll;
}

struct Instruments {
  DeviceDesc guide, wire;
  InstrumentState now[kMaxInstruments];
  Instruments() {
    guide.outer_diameter_mm = 2.0;
    guide.inner_diameter_mm = 1.8;  // a guide catheter has a lumen, the wire none (contrast goes down a lumen)
    wire.outer_diameter_mm = 0.36;
    Set(now[0], &guide, 0.10, 0.5);
    Set(now[1], &wire, 0.15, -1.0);
  }
};

}  // namespace

TEST(InstrumentIo, PositionAxesBecomeTheRateThatReachesTheTargetInOneStepWithinTheLimits) {
  Instruments s;
  MappingDesc d;  // dt 1 ms, 0.2 m/s, 8 pi rad/s
  DeviceInput dev;
  dev.instrument[1] = {.active = true, .axial_mode = AxisMode::Position, .axial = 0.15 + 20e-6,
                       .roll_mode = AxisMode::Position, .roll = -1.0 + 1e-3};
  MapperState st;
  StepInput in;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_NEAR(in.instrument[1].push_velocity, 0.02, 1e-9);  // 20 um in 1 ms
  EXPECT_NEAR(in.instrument[1].roll_rate, 1.0, 1e-9);
  EXPECT_EQ(in.instrument[0].push_velocity, 0);  // inactive: nothing moves

  // a target 10 cm away: clipped to the World's limit; a roll 1 rad away likewise
  dev.instrument[1].axial = 0.25;
  dev.instrument[1].roll = 10;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_DOUBLE_EQ(in.instrument[1].push_velocity, d.max_push_speed);
  EXPECT_DOUBLE_EQ(in.instrument[1].roll_rate, d.max_roll_rate);

  // a depth below the sheath is the sheath; at depth 0 no pull; a non-finite report moves nothing
  s.now[1].depth = 0;
  dev.instrument[1].axial = -0.05;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[1].push_velocity, 0);
  dev.instrument[1].axial = NAN;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[1].push_velocity, 0);
  EXPECT_EQ(in.instrument[1].roll_rate, 0);

  // an absent slot gets nothing even when the device drives it
  dev.instrument[2] = {.active = true, .axial = 0.01, .roll = 1};
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[2].push_velocity, 0);
  EXPECT_EQ(in.instrument[2].roll_rate, 0);
}

TEST(InstrumentIo, PedalsActOnTheirEdgesAndInjectGoesThroughTheWidestInstrumentInTheBody) {
  Instruments s;
  MappingDesc d;
  d.inject_mL = 6;
  d.inject_rate_mL_s = 3;
  d.pulse_rate = 7.5;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  dev.panel.held = kFluoroPedal | kInjectButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::On);
  EXPECT_EQ(in.procedure.pulse_rate, 7.5);
  ASSERT_TRUE(in.procedure.inject);
  EXPECT_EQ(in.procedure.inject_slot, 0);  // the guide (2 mm) rather than the wire
  EXPECT_EQ(in.procedure.inject_mL, 6);
  EXPECT_EQ(in.procedure.inject_rate_mL_s, 3);
  // held: no new command
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::Keep);
  EXPECT_FALSE(in.procedure.inject);
  // released: fluoro off; cine down then up
  dev.panel.held = kCinePedal;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::Off);
  EXPECT_TRUE(in.procedure.cine);
  EXPECT_EQ(in.procedure.cine_s, 0);
  dev.panel.held = 0;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_TRUE(in.procedure.stop_cine);
  // inject with nothing in the body: refused and counted
  s.now[0].depth = 0;
  s.now[1].depth = 0;
  dev.panel.held = kInjectButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.inject);
  EXPECT_EQ(st.inject_refused, 1);
  // inflate without the World's balloon state: counted, nothing commanded
  dev.panel.held = kInflateButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(st.unsupported, 1);
}

TEST(InstrumentIo, CarmPresetsMoveTheCarmOnceAndSelectionSticks) {
  Instruments s;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  dev.panel.carm_preset = 4;  // RAO 30 CAU 20
  dev.panel.select = 1;
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  ASSERT_TRUE(in.procedure.carm);
  EXPECT_EQ(in.procedure.lao_deg, -30);
  EXPECT_EQ(in.procedure.cra_deg, -20);
  EXPECT_EQ(st.selected, 1);
  dev.panel.select = -1;
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.carm);
  EXPECT_EQ(st.selected, 1);
  dev.panel.carm_preset = kCarmPresetCount;  // out of the table: ignored
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.carm);
  EXPECT_STREQ(kCarmPresets[3].name, "LAO 45 CRA 20");
}

TEST(InstrumentIo, TheMovingHandFeelsTheSheathForceAndKeepsFeelingItWhenHeldStill) {
  StepInput in;
  StepOutput out;
  out.instrument[0].present = out.instrument[1].present = true;
  out.sheath_force = 0.4;
  out.sheath_torque = 2e-4;
  in.instrument[1].push_velocity = 0.01;
  in.instrument[0].push_velocity = 0.002;
  in.instrument[0].roll_rate = -1.0;
  MapperState st;
  ForceFeedback fb;
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0.4);
  EXPECT_EQ(fb.axial_N[0], 0);
  EXPECT_NEAR(fb.torque_Nmm[0], 0.2, 1e-12);  // N*m -> N*mm
  EXPECT_EQ(fb.torque_Nmm[1], 0);
  in = StepInput{};  // nobody moves: the last movers keep the feedback
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0.4);
  EXPECT_NEAR(fb.torque_Nmm[0], 0.2, 1e-12);
  out.instrument[1].present = false;  // removed: nobody feels it
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0);
  EXPECT_EQ(fb.axial_N[0], 0);
}

TEST(InstrumentIo, DeadZonesHoldSmallMotionsAndFollowLargeOnes) {
  AxisFilter f;
  EXPECT_EQ(f.Apply(100, 3), 100);
  EXPECT_EQ(f.Apply(103, 3), 100);  // inside the band
  EXPECT_EQ(f.Apply(97, 3), 100);
  EXPECT_EQ(f.Apply(110, 3), 107);  // follows at the band's edge
  EXPECT_EQ(f.Apply(104, 3), 107);
  EXPECT_EQ(f.Apply(90, 3), 93);
  EXPECT_EQ(StickDeadZone(0.1, 0.15), 0);
  EXPECT_EQ(StickDeadZone(-0.15, 0.15), 0);
  EXPECT_NEAR(StickDeadZone(0.575, 0.15), 0.5, 1e-12);  // continuous at the edge, 1 at full
  EXPECT_EQ(StickDeadZone(-1.0, 0.15), -1.0);
  EXPECT_EQ(StickDeadZone(3.0, 0.15), 1.0);
  EXPECT_EQ(StickDeadZone(NAN, 0.15), 0);
}

TEST(InstrumentIo, SettingsReadEveryPartInItsUnits) {
  auto s = ParseInputSettings(R"({"version": 1,
      "tracker": {"instruments": [{}, {"axial_mm_per_count": 0.005, "roll_deg_per_count": 0.25,
                                       "axial_direction": -1, "axial_dead_zone_counts": 4}]},
      "gamepad": {"dead_zone": 0.2, "push_mm_s": 30, "roll_deg_s": 90, "roll_direction": -1},
      "keyboard": {"push_mm_s": 10, "slow_factor": 0.1, "wheel_mm_per_notch": 0.5},
      "injector": {"volume_mL": 6, "rate_mL_s": 3}, "fluoro_pps": 7.5, "cine_fps": 30})",
                              "settings.json");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_DOUBLE_EQ(s->tracker.axial[0].per_count, 0.01e-3);  // default kept
  EXPECT_DOUBLE_EQ(s->tracker.axial[1].per_count, 0.005e-3);
  EXPECT_DOUBLE_EQ(s->tracker.roll[1].per_count, 0.25 * kDeg);
  EXPECT_EQ(s->tracker.axial[1].direction, -1);
  EXPECT_EQ(s->tracker.axial[1].dead_zone, 4);
  EXPECT_DOUBLE_EQ(s->gamepad.dead_zone, 0.2);
  EXPECT_DOUBLE_EQ(s->gamepad.push_speed, 0.03);
  EXPECT_DOUBLE_EQ(s->gamepad.roll_rate, 90 * kDeg);
  EXPECT_EQ(s->gamepad.roll_direction, -1);
  EXPECT_DOUBLE_EQ(s->keyboard.push_speed, 0.01);
  EXPECT_DOUBLE_EQ(s->keyboard.slow_factor, 0.1);
  EXPECT_DOUBLE_EQ(s->keyboard.wheel_step, 0.5e-3);
  EXPECT_EQ(s->inject_mL, 6);
  EXPECT_EQ(s->pulse_rate, 7.5);
  EXPECT_EQ(s->cine_fps, 30);
  const MappingDesc d = MakeMappingDesc(*s, 1e-3, 0.2, 8 * kPi);
  EXPECT_EQ(d.inject_rate_mL_s, 3);
  EXPECT_EQ(d.cine_fps, 30);
}

TEST(InstrumentIo, SettingsRefusalsNameTheFileThePathAndTheReason) {
  const auto error = [](const std::string& text) {
    auto s = ParseInputSettings(text, "s.json");
    return s ? std::string("(accepted)") : s.error().message;
  };
  EXPECT_EQ(error(R"({"tracker": {"instruments": [{"axial_direction": 0}]}})"),
            "s.json: $.tracker.instruments[0].axial_direction: direction must be 1 or -1, not 0");
  EXPECT_EQ(error(R"({"tracker": {"instruments": [{"axial_mm_per_count": -1}]}})"),
            "s.json: $.tracker.instruments[0].axial_mm_per_count: mm per count -1 mm is out of range (0, 10] mm");
  EXPECT_NE(error(R"({"tracker": {"instruments": [{}, {}, {}, {}]}})").find("s.json: $.tracker.instruments"),
            std::string::npos);
  EXPECT_EQ(error(R"({"gamepad": {"deadzone": 0.1}})").rfind("s.json: $.gamepad.deadzone: unknown field 'deadzone'", 0), 0u);
  EXPECT_EQ(error(R"({"fluoro_pps": 10})"), "s.json: $.fluoro_pps: 10 is not offered (offered: 3.75, 7.5, 15, 30)");
  EXPECT_EQ(error(R"({"version": 2})").rfind("s.json: $.version: ", 0), 0u);
  EXPECT_EQ(error(R"({"gamepad": {"dead_zone": 0.95}})").rfind("s.json: $.gamepad.dead_zone: ", 0), 0u);
  EXPECT_EQ(error("[1]").rfind("s.json: $: ", 0), 0u);
  EXPECT_EQ(error("{").rfind("s.json", 0), 0u);
  auto missing = LoadInputSettings("/nonexistent/irsim-settings.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/irsim-settings.json"), std::string::npos);
  EXPECT_EQ(missing.error().code, ErrorCode::NotFound);
}

namespace {

// a guide (selected), a balloon and a self-expanding stent, and the World's balloon state
struct Therapy {
  DeviceDesc guide, balloon, se;
  InstrumentState now[kMaxInstruments];
  std::unique_ptr<TherapyState> t = std::make_unique<TherapyState>();
  MappingDesc d;  // 2 atm/s, deflate over 3 s, unsheathe at 3 mm/s
  DeviceInput dev;
  MapperState st;
  StepInput in;
  Therapy() {
    guide.outer_diameter_mm = 2.0;
    balloon.outer_diameter_mm = 0.9;
    balloon.balloon_diameter_mm = 2.5;
    balloon.balloon_length_mm = 12;
    balloon.nominal_atm = 8;
    balloon.rated_burst_atm = 14;
    se.outer_diameter_mm = 1.6;
    se.stent_type = StentType::SelfExpanding;
    se.stent_length_mm = 40;
    Set(now[0], &guide, 0.7, 0);
    Set(now[2], &balloon, 0.76, 0);
    dev.panel.select = 0;
  }
  const ProcedureCommand& Map(uint32_t held, Real target = 0) {
    dev.panel.held = held;
    dev.panel.inflate_atm = target;
    MapDeviceInput(d, dev, now, *t, st, in);
    return in.procedure;
  }
  void Pressure(Real atm, Real rate) {
    BalloonState& b = t->balloon[2];
    b.active = true;
    b.pressure_atm = atm;
    b.rate_atm_s = rate;
  }
};

}  // namespace

TEST(InstrumentIo, InflateHeldRampsTowardThePanelTargetAndTheReleaseHoldsThePressure) {
  Therapy s;
  // the selected guide has no balloon: the press acts on the balloon in slot 3, 10 atm at 2 atm/s
  const ProcedureCommand& p = s.Map(kInflateButton, 10);
  EXPECT_TRUE(p.inflate);
  EXPECT_EQ(p.therapy_slot, 2);
  EXPECT_EQ(p.inflate_atm, 10);
  EXPECT_DOUBLE_EQ(p.inflate_s, 5);
  // held: the World ramps it, nothing more is commanded
  s.Pressure(3, 2);
  EXPECT_FALSE(s.Map(kInflateButton, 10).inflate);
  // released at 3 atm: the pressure holds there (at once)
  const ProcedureCommand& r = s.Map(0, 10);
  EXPECT_TRUE(r.inflate);
  EXPECT_EQ(r.inflate_atm, 3);
  EXPECT_EQ(r.inflate_s, 0);
  s.Pressure(3, 0);
  EXPECT_FALSE(s.Map(0, 10).inflate);
  // pressed again: on from 3 atm; the target raised while held: re-aimed from where it is
  EXPECT_DOUBLE_EQ(s.Map(kInflateButton, 10).inflate_s, 3.5);
  s.Pressure(5, 2);
  const ProcedureCommand& up = s.Map(kInflateButton, 12);
  EXPECT_EQ(up.inflate_atm, 12);
  EXPECT_DOUBLE_EQ(up.inflate_s, 3.5);
  // the target turned down below the pressure while held: it holds where it is
  s.Pressure(6, 2);
  const ProcedureCommand& down = s.Map(kInflateButton, 4);
  EXPECT_EQ(down.inflate_atm, 6);
  EXPECT_EQ(down.inflate_s, 0);
  // no panel target: the chart's nominal pressure
  s.Map(0);
  s.Pressure(0, 0);
  s.t->balloon[2].active = false;
  EXPECT_EQ(s.Map(kInflateButton).inflate_atm, 8);
  EXPECT_EQ(s.st.therapy_refused, 0);
}

TEST(InstrumentIo, DeflateWinsOverAHeldInflateAndRefusalsAreCountedWithTheirReason) {
  Therapy s;
  s.Map(kInflateButton, 10);
  s.Pressure(4, 2);
  // N while B is held: deflate over 3 s; B does nothing until it is released and pressed again
  const ProcedureCommand& p = s.Map(kInflateButton | kDeflateButton, 10);
  EXPECT_TRUE(p.deflate);
  EXPECT_FALSE(p.inflate);
  EXPECT_EQ(p.therapy_slot, 2);
  EXPECT_EQ(p.deflate_s, 3);
  s.t->balloon[2].deflating = true;
  EXPECT_FALSE(s.Map(kInflateButton, 10).inflate);
  EXPECT_FALSE(s.Map(0, 10).inflate) << "no hold on a release after a deflate";
  // deflate with nothing inflated; inflate at or above the target; a burst balloon; no balloon in
  s.t->balloon[2] = BalloonState{};
  EXPECT_FALSE(s.Map(kDeflateButton).deflate);
  EXPECT_EQ(s.st.therapy_refused, 1);
  EXPECT_STREQ(s.st.therapy_note, "no balloon is inflated");
  s.Map(0);
  s.Pressure(9, 0);
  EXPECT_FALSE(s.Map(kInflateButton, 8).inflate);
  EXPECT_STREQ(s.st.therapy_note, "the balloon is at or above the target pressure (deflate first)");
  s.Map(0);
  s.t->balloon[2] = BalloonState{};
  s.t->balloon[2].burst = true;
  EXPECT_FALSE(s.Map(kInflateButton, 8).inflate);
  EXPECT_STREQ(s.st.therapy_note, "the balloon has burst");
  s.Map(0);
  s.now[2].depth = 0;  // at the sheath: not in the body
  EXPECT_FALSE(s.Map(kInflateButton, 8).inflate);
  EXPECT_STREQ(s.st.therapy_note, "no balloon in the body");
  EXPECT_EQ(s.st.therapy_refused, 4);
}

TEST(InstrumentIo, UnsheatheHeldPullsTheSheathOneStepAtATimeAndStopsOnRelease) {
  Therapy s;
  Set(s.now[1], &s.se, 0.6, 0);
  for (int i = 0; i < 3; ++i) {
    const ProcedureCommand& p = s.Map(kUnsheatheButton);
    ASSERT_TRUE(p.unsheathe);
    EXPECT_EQ(p.therapy_slot, 1);
    EXPECT_DOUBLE_EQ(p.unsheathe_speed, 3e-3);
    EXPECT_DOUBLE_EQ(p.unsheathe_m, 3e-6);  // one 1 ms step at 3 mm/s
  }
  EXPECT_FALSE(s.Map(0).unsheathe);
  // the stent is out: nothing left to unsheathe
  s.t->released[1] = true;
  EXPECT_FALSE(s.Map(kUnsheatheButton).unsheathe);
  EXPECT_STREQ(s.st.therapy_note, "no self-expanding stent or flow diverter to unsheathe");
  // inflate and unsheathe together: one therapy command a step, the balloon's
  s.t->released[1] = false;
  s.Map(0);
  const ProcedureCommand& both = s.Map(kInflateButton | kUnsheatheButton, 6);
  EXPECT_TRUE(both.inflate);
  EXPECT_FALSE(both.unsheathe);
  EXPECT_TRUE(s.Map(kInflateButton | kUnsheatheButton, 6).unsheathe);
}

TEST(InstrumentIo, TherapySettingsReadAndRefused) {
  auto s = ParseInputSettings(R"({"therapy": {"inflate_atm_s": 1, "deflate_s": 5, "unsheathe_mm_s": 2}})", "t.json");
  ASSERT_TRUE(s) << s.error().message;
  const MappingDesc d = MakeMappingDesc(*s, 1e-3, 0.2, 8 * kPi);
  EXPECT_EQ(d.inflate_rate_atm_s, 1);
  EXPECT_EQ(d.deflate_s, 5);
  EXPECT_DOUBLE_EQ(d.unsheathe_speed, 2e-3);
  const auto error = [](const std::string& text) {
    auto r = ParseInputSettings(text, "t.json");
    return r ? std::string("(accepted)") : r.error().message;
  };
  EXPECT_EQ(error(R"({"therapy": {"inflate_atm_s": 0}})"),
            "t.json: $.therapy.inflate_atm_s: inflation rate 0 atm/s is out of range (0, 10] atm/s");
  EXPECT_EQ(error(R"({"therapy": {"deflate_s": 31}})"), "t.json: $.therapy.deflate_s: deflation time 31 s is out of range [0, 30] s");
  EXPECT_EQ(error(R"({"therapy": {"unsheathe_mm_s": 60}})"),
            "t.json: $.therapy.unsheathe_mm_s: unsheathing speed 60 mm/s is out of range (0, 50] mm/s");
  EXPECT_EQ(error(R"({"therapy": {"inflate_rate": 2}})").rfind("t.json: $.therapy.inflate_rate: unknown field 'inflate_rate'", 0), 0u);
}

namespace {
// a straight 80 mm vessel of radius r_mm along +z ("vessel")
std::unique_ptr<World> TubeWorld(double r_mm) {
  VesselTreeDesc t;
  t.name = "tube";
  SegmentDesc v;
  v.name = "vessel";
  v.region = "coronary";
  for (int i = 0; i <= 80; ++i) v.points.push_back({{0, 0, double(i)}, r_mm});
  t.segments = {v};
  auto a = Anatomy::Build(t);
  EXPECT_TRUE(a);
  if (!a) return nullptr;
  auto w = World::Create(WorldDesc{}, a.value(), &simtest::ShippedCatalog());
  EXPECT_TRUE(w);
  return w ? std::move(w.value()) : nullptr;
}
}  // namespace

// Through the World: B held inflates the balloon in the World at 2 atm/s and the release holds
// it there; a press the World would refuse (a carotid stent in a 2 mm vessel) is dropped with
// its reason and the step still runs (the hand's push goes on).
TEST(InstrumentIo, TheWorldOverloadInflatesInTheWorldAndDropsWhatTheWorldRefuses) {
  auto w = TubeWorld(1.5);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->Insert(0, "balloon-25x12"));
  ASSERT_TRUE(w->Insert(1, "wire-014-workhorse"));
  ASSERT_TRUE(w->PlaceTo(0, "vessel", 40e-3));
  ASSERT_TRUE(w->PlaceTo(1, "vessel", 70e-3));
  MappingDesc d;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  StepOutput out;
  dev.panel.inflate_atm = 6;
  dev.panel.held = kInflateButton;
  for (int i = 0; i < 500; ++i) {
    MapDeviceInput(d, dev, *w, st, in);
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok) << i;
  }
  const BalloonState& b = w->procedure().therapy().balloon[0];
  EXPECT_TRUE(b.active);
  EXPECT_NEAR(b.pressure_atm, 1.0, 0.01) << "2 atm/s for 0.5 s";
  dev.panel.held = 0;
  for (int i = 0; i < 200; ++i) {
    MapDeviceInput(d, dev, *w, st, in);
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  }
  EXPECT_NEAR(b.pressure_atm, 1.0, 0.01) << "held where the release left it";
  EXPECT_EQ(b.rate_atm_s, 0);
  EXPECT_EQ(st.therapy_refused, 0) << st.therapy_note;

  auto se = TubeWorld(1.0);
  ASSERT_TRUE(se);
  ASSERT_TRUE(se->Insert(0, "stent-se-carotid-8x40"));
  ASSERT_TRUE(se->Insert(1, "wire-014-workhorse"));
  ASSERT_TRUE(se->PlaceTo(1, "vessel", 70e-3));
  ASSERT_TRUE(se->PlaceTo(0, "vessel", 50e-3));
  MapperState st2;
  dev = DeviceInput{};
  dev.panel.held = kUnsheatheButton;
  dev.instrument[0] = {.active = true, .axial = -0.01};
  const double depth = se->instrument(0).depth;
  for (int i = 0; i < 10; ++i) {
    MapDeviceInput(d, dev, *se, st2, in);
    EXPECT_FALSE(in.procedure.unsheathe);
    ASSERT_EQ(se->Step(in, out), StepStatus::Ok);
  }
  EXPECT_STREQ(st2.therapy_note, "the stent is too large for the vessel there");
  EXPECT_EQ(st2.therapy_refused, 1) << "counted once for the press, not each step";
  EXPECT_LT(se->instrument(0).depth, depth) << "the pull went on";
  EXPECT_EQ(se->procedure().therapy().unsheathed[0], 0);
}

// Through the World: U held pulls a self-expanding stent's sheath back at 3 mm/s of simulated
// time and it stops the step the button comes up.
TEST(InstrumentIo, UnsheatheHeldPullsTheSheathInTheWorldAndStopsOnRelease) {
  auto w = TubeWorld(3.5);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->Insert(0, "stent-se-carotid-8x40"));
  ASSERT_TRUE(w->Insert(1, "wire-014-workhorse"));
  ASSERT_TRUE(w->PlaceTo(1, "vessel", 75e-3));
  ASSERT_TRUE(w->PlaceTo(0, "vessel", 65e-3));
  MappingDesc d;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  StepOutput out;
  dev.panel.held = kUnsheatheButton;
  for (int i = 0; i < 1000; ++i) {
    MapDeviceInput(d, dev, *w, st, in);
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok) << i;
  }
  EXPECT_EQ(st.therapy_refused, 0) << st.therapy_note;
  const Real& pulled = w->procedure().therapy().unsheathed[0];
  EXPECT_NEAR(pulled, 3e-3, 1e-9) << "1 s at 3 mm/s";
  dev.panel.held = 0;
  for (int i = 0; i < 100; ++i) {
    MapDeviceInput(d, dev, *w, st, in);
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  }
  EXPECT_NEAR(pulled, 3e-3, 1e-9) << "stopped on release";
  EXPECT_FALSE(w->procedure().therapy().released[0]);
}
