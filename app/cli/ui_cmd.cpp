// irsim ui: the trainer's window. irsim ui-snapshot: the same screen rendered offscreen (OSMesa)
// to a PNG, for headless runs and tests.
#include <imgui.h>

#include <cstdio>

#include "cli/command.h"
#include "platform/backend.h"
#include "render/projection.h"
#include "ui/atlas_screen.h"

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

int Window(Args& args, Io& io) {
  const std::string anatomy = args.Option("--anatomy", "pci_standard");
  if (!args.Finish()) return args.Usage();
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
              "usage: irsim ui [--anatomy NAME[:PRESET]]\n\nOpens the trainer's window on the anatomy atlas.\n", Window};
extern const Command kUiSnapshotCommand = {"ui-snapshot", "render the trainer's screen offscreen to a PNG",
              "usage: irsim ui-snapshot --out FILE.png [--anatomy NAME[:PRESET]] [--width W] [--height H]\n\n"
              "Renders the trainer's screen with OSMesa (no display needed) and writes it as a PNG.\n",
              Snapshot};

}  // namespace app
