// The real-time loop on this machine (issue 14): a 0.014" wire inside a 6 F JL4 guide in
// pci_standard (world_bench's scene, 200 nodes), the wire going back and forth at 10 mm/s and
// turning at 2 rad/s, contrast injected through the guide every 5 s (10 mL at 2 mL/s: contrast in
// the tree throughout), stepped at 1 kHz in real time on the loop's thread.
//   BM_LoopJitter: the loop alone (a driver playing world_bench's hands): how late each wake-up
//     is against its absolute deadline and how far each period is from 1 ms (median, p99, max).
//   BM_BridgeLatency: the same scene driven by the emulator over loopback UDP at 1 kHz (sensor
//     packets, the bridge, the step, the force packet back): sensor-to-force latency as the
//     emulator measures it (send of a sensor packet to the arrival of the first force command
//     that used it), with the loop's jitter.
// Arg: 1 runs the loop's and the emulator's threads SCHED_FIFO (granted to root), 0 the normal
// scheduler. The load average (1 min) is reported: the machine is shared. Run length per case:
// $IRSIM_LOOP_BENCH_S seconds (default 5). Targets: period jitter p99 <= 0.3 ms, latency p99 <= 2 ms.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "haptic/bridge.h"
#include "haptic/emulator.h"
#include "haptic/haptic_driver.h"
#include "haptic/motion_profile.h"
#include "realtime/clock.h"
#include "realtime/sim_loop.h"
#include "scenarios.h"
#include "sim/script.h"
#include "sim/world.h"

namespace {

double RunSeconds() {
  const char* s = std::getenv("IRSIM_LOOP_BENCH_S");
  const double v = s ? std::atof(s) : 5.0;
  return v > 0.2 ? v : 5.0;
}

// $IRSIM_LOOP_SPIN_US: the loop's spin before each deadline (default LoopDesc's)
int64_t SpinNs() {
  const char* s = std::getenv("IRSIM_LOOP_SPIN_US");
  return s ? static_cast<int64_t>(std::atof(s) * 1000) : app::rt::LoopDesc{}.spin_ns;
}

double Load1() {
  double l[1] = {0};
  return getloadavg(l, 1) == 1 ? l[0] : -1;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

std::unique_ptr<sim::World> Scene(benchmark::State& state) {
  static auto anatomy = simtest::ShippedAnatomy("pci_standard");
  auto created = sim::World::Create(sim::WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  if (!created) {
    state.SkipWithError(created.error().message.c_str());
    return nullptr;
  }
  const std::string placed = simtest::PlaceWireInGuideToLad(*created.value(), 200);
  if (!placed.empty()) {
    state.SkipWithError(placed.c_str());
    return nullptr;
  }
  return std::move(created.value());
}

// world_bench's hands and an injection every 5 s through the guide
class BenchHands : public app::rt::StepDriver {
 public:
  int64_t k = 0;
  app::rt::DriverStatus Prepare(sim::World&, int64_t, sim::StepInput& in) override {
    simtest::WireInGuideHands(k, in);
    if (k % 5000 == 0) {
      in.procedure.inject = true;
      in.procedure.inject_slot = 0;
      in.procedure.inject_mL = 10;
      in.procedure.inject_rate_mL_s = 2;
    }
    ++k;
    return {};
  }
  void Feedback(const sim::StepInput&, const sim::StepOutput&, int64_t) override {}
  app::rt::DriverStatus Idle(sim::World&, int64_t) override { return {}; }
  void Stop(int64_t) override {}
};

// lateness of each wake-up (ms) and period error |wake_i - wake_{i-1} - 1 ms| (ms)
void Jitter(const app::rt::SimLoop& loop, benchmark::State& state) {
  const auto& wake = loop.trace_wake_ns();
  const auto& due = loop.trace_due_ns();
  std::vector<double> late, period;
  for (size_t i = 0; i < wake.size(); ++i) {
    late.push_back(1e-6 * static_cast<double>(wake[i] - due[i]));
    if (i > 0) period.push_back(1e-6 * std::fabs(static_cast<double>(wake[i] - wake[i - 1]) - 1e6));
  }
  state.counters["late_med_ms"] = Quantile(late, 0.5);
  state.counters["late_p99_ms"] = Quantile(late, 0.99);
  state.counters["period_err_med_ms"] = Quantile(period, 0.5);
  state.counters["period_err_p99_ms"] = Quantile(period, 0.99);
  state.counters["period_err_max_ms"] = period.empty() ? 0 : *std::max_element(period.begin(), period.end());
  const app::rt::LoopStats& s = loop.stats();
  state.counters["steps"] = static_cast<double>(s.steps);
  state.counters["late_wakes"] = static_cast<double>(s.late_wakes);
  state.counters["dropped"] = static_cast<double>(s.dropped);
  state.counters["max_step_ms"] = 1e-6 * static_cast<double>(s.max_step_ns);
  state.counters["fifo"] = s.fifo;
}

void BM_LoopJitter(benchmark::State& state) {
  auto world = Scene(state);
  if (!world) return;
  const double seconds = RunSeconds();
  for (auto _ : state) {
    BenchHands hands;
    app::rt::LoopDesc d;
    d.try_fifo = state.range(0) != 0;
    d.snapshot_every = 16;  // the render thread's World state at 60 Hz, as the live screen asks
    d.spin_ns = SpinNs();
    state.counters["spin_us"] = 1e-3 * static_cast<double>(d.spin_ns);
    d.trace = static_cast<size_t>(seconds * 1000) + 100;
    const double load0 = Load1();
    app::rt::SimLoop loop(*world, hands, d);
    loop.Start();
    app::rt::SleepUntil(app::rt::NowNs() + static_cast<int64_t>(seconds * 1e9), 0);
    loop.Stop();
    Jitter(loop, state);
    state.counters["nodes"] = world->node_count();
    state.counters["contrast_mL"] = world->procedure().contrast().state().total_mL;
    state.counters["load1_before"] = load0;
    state.counters["load1_after"] = Load1();
  }
}
BENCHMARK(BM_LoopJitter)->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kMillisecond);

std::string BackAndForthProfile(double seconds) {
  // the guide held; the wire 5 mm in and out at 10 mm/s, turning 2 rad/s, inject every 5 s
  std::string s = "0 insert guide guide-6f-jl4\n0 insert wire wire-014-workhorse\n";
  const int cycles = static_cast<int>(seconds);
  for (int i = 0; i < cycles; ++i) {
    s += std::to_string(i) + " push wire 5 mm at 10 mm/s\n" + std::to_string(i) + ".5 pull wire 5 mm at 10 mm/s\n";
    s += std::to_string(i) + " roll wire 114.59 deg at 114.59 deg/s\n";
    if (i % 5 == 0) s += std::to_string(i) + ".1 inject guide 10 mL at 2 mL/s\n";
  }
  return s;
}

void BM_BridgeLatency(benchmark::State& state) {
  auto world = Scene(state);
  if (!world) return;
  const double seconds = RunSeconds();
  auto script = sim::ParseScript(BackAndForthProfile(seconds), "loop_bench profile");
  if (!script) return state.SkipWithError(script.error().message.c_str());
  auto profile = app::haptic::MotionProfile::Create(script.value());
  if (!profile) return state.SkipWithError(profile.error().message.c_str());
  for (auto _ : state) {
    app::haptic::HapticBridge bridge(app::haptic::BridgeDesc{});
    std::string error;
    if (!bridge.Open(&error)) return state.SkipWithError(error.c_str());
    sim::MappingDesc md;
    md.inject_mL = 10;
    md.inject_rate_mL_s = 2;
    app::haptic::HapticDriver driver(bridge, md, sim::TrackerCalibration{});
    app::rt::LoopDesc d;
    d.try_fifo = state.range(0) != 0;
    d.snapshot_every = 16;  // the render thread's World state at 60 Hz, as the live screen asks
    d.spin_ns = SpinNs();
    state.counters["spin_us"] = 1e-3 * static_cast<double>(d.spin_ns);
    d.trace = static_cast<size_t>(seconds * 1000) + 2000;
    const double load0 = Load1();
    app::rt::SimLoop loop(*world, driver, d);
    loop.Start();
    app::haptic::EmulatorDesc ed;
    ed.port = bridge.port();
    ed.seconds = seconds;
    ed.print_every = 0;
    ed.fifo = d.try_fifo;
    app::haptic::HapticEmulator emu(profile.value(), ed);
    if (!emu.Connect(&error)) return state.SkipWithError(error.c_str());
    std::thread device([&] { emu.Run(nullptr); });
    device.join();
    loop.Stop();
    double med = 0, p99 = 0;
    emu.Latency(med, p99);
    std::vector<double> lat;
    for (int64_t v : emu.stats().latency_ns) lat.push_back(1e-6 * static_cast<double>(v));
    state.counters["latency_med_ms"] = med;
    state.counters["latency_p99_ms"] = p99;
    state.counters["latency_max_ms"] = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end());
    state.counters["sensor_packets"] = static_cast<double>(emu.stats().sensors_sent);
    state.counters["force_packets"] = static_cast<double>(emu.stats().forces);
    state.counters["bridge_dropped"] = static_cast<double>(bridge.counters().dropped());
    state.counters["seq_gaps"] = static_cast<double>(bridge.counters().seq_gaps);
    Jitter(loop, state);
    state.counters["nodes"] = world->node_count();
    state.counters["contrast_mL"] = world->procedure().contrast().state().total_mL;
    state.counters["load1_before"] = load0;
    state.counters["load1_after"] = Load1();
  }
}
BENCHMARK(BM_BridgeLatency)->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
