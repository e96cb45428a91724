// irsim live: the real-time trainer without a window: the 1 kHz loop on its thread, driven by the
// instrument tracker over UDP (--haptic-port) or by a script played at real-time pace (--script),
// with this thread reading the published frames as the render thread would, printing a status
// line a second and the loop's and the bridge's counts at the end. For loopback tests with
// `irsim haptic-emulator`, and for checking a device before a session.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/command.h"
#include "haptic/bridge.h"
#include "input/bindings.h"
#include "realtime/clock.h"
#include "run/live_session.h"

namespace app {
namespace {

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

void PrintStatus(std::ostream& os, const rt::LiveFrame& f) {
  Print(os, "t %6.2f s: sim %6.2f s, steps %lld, late wakes %lld, dropped %lld, step max %.3f ms", f.wall_s, f.out.time,
        (long long)f.stats.steps, (long long)f.stats.late_wakes, (long long)f.stats.dropped, 1e-6 * f.stats.max_step_ns);
  for (int k = 0; k < sim::kMaxInstruments; ++k)
    if (f.out.instrument[k].present)
      Print(os, "; slot %d %.1f mm %.0f deg %+.3f N", k, 1e3 * f.out.instrument[k].depth, f.out.instrument[k].roll / sim::kDeg,
            f.feedback.axial_N[k]);
  if (f.held || f.paused || f.failed) Print(os, " [%s: %s]", f.failed ? "failed" : f.held ? "held" : "paused", f.message);
  Print(os, "\n");
}

int Live(Args& args, Io& io) {
  if (args.Flag("--bindings")) {
    if (!args.Finish()) return args.Usage();
    io.out << input::BindingsText();
    return 0;
  }
  const std::string anatomy = args.Option("--anatomy", "pci_standard");
  const double port = args.Number("--haptic-port", -1);
  const std::string host = args.Option("--host", "0.0.0.0");
  const std::string script_path = args.Option("--script", "");
  const std::string inserts = args.Option("--insert", "");
  const std::string profile_path = args.Option("--profile", "");
  const std::string settings_path = args.Option("--settings", "");
  const double seconds = args.Number("--seconds", 10);
  const double rate = args.Number("--rate", 1000);
  const bool headless = args.Flag("--headless");
  if (!args.failed() && (port >= 0) == !script_path.empty())
    args.Fail("give one of --haptic-port P (an instrument tracker) or --script FILE");
  if (!args.failed() && port >= 0 && !(port <= 65535 && port == std::floor(port)))
    args.Fail("--haptic-port must be a UDP port 0..65535");
  if (!args.failed() && !(seconds > 0 && seconds <= 86400)) args.Fail("--seconds must be in (0, 86400]");
  if (!args.failed() && !(rate >= 100 && rate <= 2000)) args.Fail("--rate must be in [100, 2000] Hz");
  if (!args.failed() && !headless) args.Fail("only --headless runs here; the window is 'irsim ui'");
  if (!args.failed() && port < 0 && (!inserts.empty() || !profile_path.empty()))
    args.Fail("--insert and --profile go with --haptic-port (a script inserts its own instruments)");
  if (!args.Finish()) return args.Usage();

  rt::LiveDesc desc;
  desc.anatomy = anatomy;
  desc.rate_hz = rate;
  desc.settings_path = settings_path;
  if (port >= 0) {
    desc.source = rt::LiveDesc::Source::Haptic;
    desc.haptic_port = static_cast<int>(port);
    desc.host = host;
    desc.insert = SplitComma(inserts);
    desc.profile_path = profile_path;
  } else {
    desc.source = rt::LiveDesc::Source::Script;
    desc.script_path = script_path;
  }
  auto built = rt::LiveSession::Build(desc);
  if (!built) return Print(io.err, "irsim live: %s\n", built.error().message.c_str()), 1;
  rt::LiveSession& session = *built.value();
  sim::World& world = session.world();
  haptic::HapticBridge* bridge = session.bridge();
  if (bridge) {
    Print(io.out, "listening for an instrument tracker on UDP %s:%u (protocol v%d)\n", host.c_str(), bridge->port(),
          haptic::kVersion);
    io.out.flush();
  }
  rt::SimLoop& loop = session.loop();
  loop.Start();
  // this thread reads the frames as the render thread does, at 60 Hz
  const int64_t t0 = rt::NowNs(), end = t0 + static_cast<int64_t>(seconds * 1e9);
  int64_t next_status = t0 + 1000000000;
  for (int64_t now = rt::NowNs(); now < end; now = rt::NowNs()) {
    rt::SleepUntil(std::min(end, now + 16666667), 0);
    loop.Update();
    if (rt::NowNs() >= next_status) {
      next_status += 1000000000;
      PrintStatus(io.out, loop.frame());
      io.out.flush();
    }
  }
  loop.Stop();
  loop.Update();
  const rt::LiveFrame& f = loop.frame();
  const rt::LoopStats& s = loop.stats();
  Print(io.out,
        "loop: %.0f Hz for %.2f s: steps %lld (sim %.3f s), wakes %lld, late wakes %lld, caught up %lld, dropped %lld, "
        "paused/held periods %lld, bad steps %lld, max lateness %.3f ms, max step %.3f ms, SCHED_FIFO %s\n",
        rate, f.wall_s, (long long)s.steps, world.time(), (long long)s.wakes, (long long)s.late_wakes,
        (long long)s.caught_up, (long long)s.dropped, (long long)s.paused_wakes, (long long)s.bad_steps,
        1e-6 * s.max_late_ns, 1e-6 * s.max_step_ns, s.fifo ? "yes" : "no (not permitted)");
  if (bridge) Print(io.out, "%s\n", bridge->Summary().c_str());
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    const sim::InstrumentState& is = world.instrument(k);
    if (!is.present) continue;
    const auto& segs = world.anatomy().tree().segments;
    Print(io.out, "slot %d %s: depth %.3f mm, roll %.2f deg, tip in %s\n", k, is.device ? is.device->id.c_str() : "?",
          1e3 * is.depth, is.roll / sim::kDeg,
          is.tip_segment >= 0 && is.tip_segment < static_cast<int>(segs.size()) ? segs[is.tip_segment].name.c_str() : "-");
  }
  if (f.failed) return Print(io.err, "irsim live: %s\n", f.message), 1;
  return 0;
}

}  // namespace

extern const Command kLiveCommand = {
    "live", "run the real-time loop headless with an instrument tracker or a script",
    "usage: irsim live --headless [--anatomy NAME[:PRESET]] (--haptic-port P [--host IP] [--insert ID[,ID...]]\n"
    "                  [--profile FILE] | --script FILE) [--settings FILE] [--seconds S] [--rate HZ]\n"
    "       irsim live --bindings\n\n"
    "Steps the World on its own thread at --rate (default 1000 Hz) in real time for --seconds (default\n"
    "10), paced by the monotonic clock. With --haptic-port it listens for an instrument tracker\n"
    "(app/haptic/PROTOCOL.md; port 0 picks a free one), holds the run until the device says hello and\n"
    "whenever it falls silent, and sends force commands at the loop's rate; --insert puts catalog\n"
    "devices in slots 0, 1, 2 at the sheath (or --profile FILE takes them from a profile's insert\n"
    "lines, as the emulator plays it). With --script it plays a script at real-time pace. --settings\n"
    "reads the calibration (sim/instrument_io.h). Prints a status line a second and the loop's and\n"
    "the bridge's counts at the end. --bindings prints the keyboard and gamepad bindings.\n",
    Live};

}  // namespace app
