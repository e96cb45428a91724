// irsim haptic-emulator: an instrument tracker in software (app/haptic/emulator.h). It plays a
// motion profile (the timed-action script format) to the simulator's UDP port as a device would,
// at --rate sensor packets a second, and prints the force commands it receives.
#include <cmath>
#include <string>

#include "cli/command.h"
#include "haptic/emulator.h"
#include "haptic/motion_profile.h"
#include "sim/instrument_io.h"
#include "sim/script.h"

namespace app {
namespace {

int Emulator(Args& args, Io& io) {
  const double port = args.Number("--port", -1);
  const std::string host = args.Option("--host", "127.0.0.1");
  const std::string profile_path = args.Option("--profile", "");
  const std::string settings_path = args.Option("--settings", "");
  const double rate = args.Number("--rate", 1000);
  const double seconds = args.Number("--seconds", 0);
  const double silent_at = args.Number("--silent-at", -1);
  const double print_every = args.Number("--print-every", 0.1);
  const double max_force = args.Number("--max-force", 2);
  const double max_torque = args.Number("--max-torque", 20);
  if (!args.failed() && !(port >= 1 && port <= 65535 && port == std::floor(port)))
    args.Fail("--port P (the simulator's UDP port, 1..65535) is required");
  if (!args.failed() && profile_path.empty()) args.Fail("--profile FILE (a timed-action script) is required");
  if (!args.failed() && !(rate >= 10 && rate <= 1000)) args.Fail("--rate must be in [10, 1000] packets/s");
  if (!args.failed() && !(seconds >= 0 && seconds <= 86400)) args.Fail("--seconds must be in [0, 86400]");
  if (!args.failed() && !(print_every >= 0)) args.Fail("--print-every must be >= 0");
  if (!args.failed() && !(max_force >= 0 && max_force <= 20 && max_torque >= 0 && max_torque <= 200))
    args.Fail("--max-force must be in [0, 20] N and --max-torque in [0, 200] N*mm");
  if (!args.Finish()) return args.Usage();
  auto script = sim::LoadScript(profile_path);
  if (!script) return Print(io.err, "irsim haptic-emulator: %s\n", script.error().message.c_str()), 1;
  auto profile = haptic::MotionProfile::Create(script.value());
  if (!profile) return Print(io.err, "irsim haptic-emulator: %s\n", profile.error().message.c_str()), 1;
  haptic::EmulatorDesc d;
  if (!settings_path.empty()) {
    auto s = sim::LoadInputSettings(settings_path);
    if (!s) return Print(io.err, "irsim haptic-emulator: %s\n", s.error().message.c_str()), 1;
    d.calibration = s->tracker;
  }
  d.host = host;
  d.port = static_cast<uint16_t>(port);
  d.rate_hz = rate;
  d.seconds = seconds;
  d.silent_at = silent_at;
  d.print_every = print_every;
  d.max_axial_N = static_cast<float>(max_force);
  d.max_torque_Nmm = static_cast<float>(max_torque);
  haptic::HapticEmulator emu(profile.value(), d);
  std::string error;
  if (!emu.Connect(&error)) return Print(io.err, "irsim haptic-emulator: %s\n", error.c_str()), 1;
  Print(io.out, "connected to %s:%u; playing %s (%.2f s, %d channels) at %.0f packets/s\n", host.c_str(), d.port,
        profile_path.c_str(), profile->length(), profile->channels(), rate);
  emu.Run(&io.out);
  Print(io.out, "%s\n", emu.Summary().c_str());
  return 0;
}

}  // namespace

extern const Command kHapticEmulatorCommand = {
    "haptic-emulator", "play a motion profile as an instrument tracker would (UDP)",
    "usage: irsim haptic-emulator --port P --profile FILE [--host IP] [--rate HZ] [--seconds S]\n"
    "                             [--settings FILE] [--max-force N] [--max-torque NMM] [--silent-at S]\n"
    "                             [--print-every S]\n\n"
    "Plays FILE (the timed-action script format, sim/script.h) as a hand on an instrument tracker:\n"
    "says hello to the simulator at HOST:P (default 127.0.0.1), then sends encoder counts and pedals at\n"
    "--rate packets/s (default 1000) for --seconds (default: the profile's length + 0.5 s), printing\n"
    "every --print-every s (default 0.1; 0: never) the force commands it receives, and at the end the\n"
    "counts and the sensor-to-force latency. The counts use the tracker calibration of --settings\n"
    "(give the simulator the same file). --silent-at S stops sending at S s but keeps listening (the\n"
    "watchdog's test). Protocol: app/haptic/PROTOCOL.md.\n",
    Emulator};

}  // namespace app
