// irsim ui: the trainer's window. irsim ui-snapshot: the same screen rendered offscreen (OSMesa)
// to a PNG, for headless runs and tests.
#include <imgui.h>

#include <cmath>
#include <cstdio>

#include "cli/command.h"
#include "platform/backend.h"
#include "realtime/live_session.h"
#include "render/projection.h"
#include "ui/atlas_screen.h"
#include "ui/live_screen.h"

namespace app {
namespace {

struct ImGuiContextScope {
  ImGuiContextScope() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
  }
  ~ImGuiContextScope() { ImGui::DestroyContext(); }
};

// a live run in the window: the loop on its thread, this thread drawing its frames at the display's
// rate and feeding the keyboard, mouse and gamepad to it
int LiveWindow(const rt::LiveDesc& desc, Io& io) {
  auto built = rt::LiveSession::Build(desc);
  if (!built) return Print(io.err, "irsim ui: %s\n", built.error().message.c_str()), 1;
  rt::LiveSession& session = *built.value();
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateWindowBackend(1500, 900, "IR Trainer - live", &error);
  if (!backend) {
    Print(io.err, "irsim ui: %s (run 'irsim live --headless' without a display)\n", error.c_str());
    return 1;
  }
  LiveScreen screen(session);
  rt::SimLoop& loop = session.loop();
  loop.Start();
  while (backend->NewFrame()) {
    screen.Frame();
    backend->Present();
  }
  loop.Stop();
  return 0;
}

int Window(Args& args, Io& io) {
  const std::string anatomy = args.Option("--anatomy", "pci_standard");
  const std::string script = args.Option("--script", "");
  const std::string inserts = args.Option("--insert", "");
  const std::string settings = args.Option("--settings", "");
  const double port = args.Number("--haptic-port", -1);
  if (!args.failed() && !script.empty() && (port >= 0 || !inserts.empty()))
    args.Fail("--script plays a script; --insert and --haptic-port are for a hand or a device");
  if (!args.failed() && port >= 0 && !(port <= 65535 && port == std::floor(port)))
    args.Fail("--haptic-port must be a UDP port 0..65535");
  if (!args.Finish()) return args.Usage();
  if (!script.empty() || !inserts.empty() || port >= 0) {
    rt::LiveDesc d;
    d.anatomy = anatomy;
    d.settings_path = settings;
    d.source = !script.empty() ? rt::LiveDesc::Source::Script
               : port >= 0     ? rt::LiveDesc::Source::Haptic
                               : rt::LiveDesc::Source::Hands;
    d.script_path = script;
    d.haptic_port = static_cast<int>(port);
    for (size_t a = 0, b; a < inserts.size(); a = b + 1) {
      b = inserts.find(',', a);
      if (b == std::string::npos) b = inserts.size();
      if (b > a) d.insert.push_back(inserts.substr(a, b - a));
    }
    return LiveWindow(d, io);
  }
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateWindowBackend(1500, 900, "IR Trainer", &error);
  if (!backend) {
    Print(io.err, "irsim ui: %s (run 'irsim headless' without a display)\n", error.c_str());
    return 1;
  }
  AtlasScreen screen;
  screen.Select(anatomy);
  while (backend->NewFrame()) {
    screen.Draw();
    backend->Present();
  }
  return 0;
}

int Snapshot(Args& args, Io& io) {
  const std::string out = args.Option("--out", "");
  const std::string anatomy = args.Option("--anatomy", "pci_standard");
  const double w = args.Number("--width", 1500), h = args.Number("--height", 900);
  if (!args.failed() && out.empty()) args.Fail("--out FILE.png is required");
  if (!args.failed() && !(w >= 320 && h >= 240 && w <= 4096 && h <= 4096))
    args.Fail("--width/--height must be within 320x240 .. 4096x4096");
  if (!args.Finish()) return args.Usage();
  const int width = static_cast<int>(w), height = static_cast<int>(h);
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateOffscreenBackend(width, height, &error);
  if (!backend) {
    Print(io.err, "irsim ui-snapshot: %s\n", error.c_str());
    return 1;
  }
  AtlasScreen screen;
  if (!screen.Select(anatomy)) {
    Print(io.err, "irsim ui-snapshot: %s\n", screen.status().c_str());
    return 1;
  }
  // a few frames so layout settles (ImGui sizes windows on the frame after they appear)
  for (int i = 0; i < 3; ++i) {
    backend->NewFrame();
    screen.Draw();
    backend->Present();
  }
  const std::vector<uint8_t> rgba = backend->ReadPixels();
  if (!WritePngRgba(out, width, height, rgba)) {
    Print(io.err, "irsim ui-snapshot: cannot write %s\n", out.c_str());
    return 1;
  }
  Print(io.out, "wrote %s (%dx%d): %s\n", out.c_str(), width, height, screen.status().c_str());
  return 0;
}

}  // namespace

extern const Command kUiCommand = {"ui", "open the trainer's window (needs a display)",
              "usage: irsim ui [--anatomy NAME[:PRESET]]\n"
              "       irsim ui [--anatomy NAME[:PRESET]] (--script FILE | --insert ID[,ID...] | --haptic-port P) [--settings FILE]\n\n"
              "Opens the trainer's window on the anatomy atlas; with --script it plays a script live (an\n"
              "expert's run at real-time pace), with --insert it puts catalog devices in the slots and the\n"
              "keyboard, mouse and gamepad drive them (H shows the bindings), with --haptic-port an instrument\n"
              "tracker does (app/haptic/PROTOCOL.md). --settings reads the calibration and speeds.\n", Window};
extern const Command kUiSnapshotCommand = {"ui-snapshot", "render the trainer's screen offscreen to a PNG",
              "usage: irsim ui-snapshot --out FILE.png [--anatomy NAME[:PRESET]] [--width W] [--height H]\n\n"
              "Renders the trainer's screen with OSMesa (no display needed) and writes it as a PNG.\n",
              Snapshot};

}  // namespace app
