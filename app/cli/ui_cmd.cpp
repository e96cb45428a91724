// irsim ui: the trainer's window. irsim ui-snapshot: the same screen rendered offscreen (OSMesa)
// to a PNG, for headless runs and tests.
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>

#include "cli/command.h"
#include "platform/backend.h"
#include "realtime/clock.h"
#include "run/live_session.h"
#include "render/projection.h"
#include "cli/store_cli.h"
#include "ui/atlas_screen.h"
#include "ui/live_screen.h"
#include "ui/screens/driver.h"
#include "ui/screens/screens.h"
#include "ui/screens/snapshot.h"
#include "ui/screens/views.h"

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
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateWindowBackend(1500, 900, "IR Trainer", &error);
  if (!backend) {
    Print(io.err, "irsim ui: %s (run 'irsim live --headless' without a display)\n", error.c_str());
    return 1;
  }
  // the anatomy, the World and the rest are built on a worker while the window shows a progress
  // bar (1.3-1.5 s from start to the first frame for the shipped anatomies, no frozen window)
  auto pending = std::async(std::launch::async, [desc] { return rt::LiveSession::Build(desc); });
  const int64_t t0 = rt::NowNs();
  while (pending.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready) {
    if (!backend->NewFrame()) return 0;
    const ImGuiViewport* vp = ImGui::GetMainViewport();
    ImGui::SetNextWindowPos(ImVec2(vp->Size.x * 0.5f, vp->Size.y * 0.5f), 0, ImVec2(0.5f, 0.5f));
    ImGui::Begin("loading", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
    const double t = 1e-9 * static_cast<double>(rt::NowNs() - t0);
    ImGui::Text("Opening %s: the vessel tree, its lumen, the device catalog, the World ...", desc.anatomy.c_str());
    ImGui::ProgressBar(static_cast<float>(1 - std::exp(-t / 0.6)), ImVec2(520, 0), "");
    ImGui::End();
    backend->Present();
  }
  auto built = pending.get();
  if (!built) return Print(io.err, "irsim ui: %s\n", built.error().message.c_str()), 1;
  rt::LiveSession& session = *built.value();
  LiveScreen screen(session);
  std::unique_ptr<AtlasScreen> atlas;  // reachable from the screen's header, and back
  rt::SimLoop& loop = session.loop();
  loop.Start();
  while (backend->NewFrame()) {
    if (screen.TakeAtlasRequest()) {
      atlas = std::make_unique<AtlasScreen>();
      atlas->Select(desc.anatomy);
    }
    if (atlas) {
      atlas->Draw();
      ImGui::SetNextWindowPos(ImVec2(ImGui::GetMainViewport()->Size.x - 200, 4));
      ImGui::Begin("back", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
      if (ImGui::Button("Back to the procedure")) atlas.reset();
      ImGui::End();
    } else {
      screen.Frame();
    }
    backend->Present();
  }
  loop.Stop();
  return 0;
}

// --ct, else the anatomy file's own ct entry, checked (header and frame) before a window opens
sim::Status ResolveCt(rt::LiveDesc& d) {
  if (d.ct.empty()) {
    auto named = LoadAnatomyCt(d.anatomy);
    if (!named) return named.error();
    d.ct = named.value();
  }
  return d.ct.empty() ? sim::Status(sim::Ok{}) : CheckCtSetup(d.ct);
}

rt::LiveDesc ParseLive(Args& args) {
  rt::LiveDesc d;
  d.anatomy = args.Option("--anatomy", "pci_standard");
  const std::string script = args.Option("--script", "");
  const std::string inserts = args.Option("--insert", "");
  d.settings_path = args.Option("--settings", "");
  CtOptions(args, &d.ct);
  const double port = args.Number("--haptic-port", -1);
  if (!args.failed() && !script.empty() && (port >= 0 || !inserts.empty()))
    args.Fail("--script plays a script; --insert and --haptic-port are for a hand or a device");
  if (!args.failed() && port >= 0 && !(port <= 65535 && port == std::floor(port)))
    args.Fail("--haptic-port must be a UDP port 0..65535");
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
  return d;
}

// the application: first run or login, the homes, briefing, exercise, debrief
int AppWindow(const AppOptions& o, Io& io) {
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateWindowBackend(1500, 900, "IR Trainer", &error);
  if (!backend) {
    Print(io.err, "irsim ui: %s (run 'irsim headless' without a display)\n", error.c_str());
    return 1;
  }
  AppState app(o);
  Router go;
  OpenFirstScreen(app, go);
  while (AppFrame(*backend, app, go, false)) {
  }
  // the window closed: an open exercise ends as aborted with its record (its destructor)
  app.exercise.reset();
  app.practice.reset();
  return 0;
}

int Window(Args& args, Io& io) {
  const bool practice = args.Flag("--practice");
  const std::string db = args.Option("--db");
  const bool live_options = args.HasOption("--anatomy") || args.HasOption("--script") || args.HasOption("--insert") ||
                            args.HasOption("--haptic-port") || args.HasOption("--settings") || args.HasOption("--ct");
  if (practice || live_options) {
    if (!args.failed() && !db.empty()) args.Fail("--db goes with the application, not with --practice");
    rt::LiveDesc d = ParseLive(args);
    if (!args.Finish()) return args.Usage();
    if (auto st = ResolveCt(d); !st) return Print(io.err, "irsim ui: %s\n", st.error().message.c_str()), 1;
    return LiveWindow(d, io);
  }
  const int64_t tracker_port = args.Integer("--tracker-port", AppOptions::kDefaultTrackerPort, 0, 65535);
  if (!args.Finish()) return args.Usage();
  AppOptions o;
  o.db_path = db;
  o.tracker_port = static_cast<int>(tracker_port);
  return AppWindow(o, io);
}

// an application screen with real data, offscreen (ui/screens/snapshot.h)
int AppSnapshot(Screen screen, const std::string& db, const std::string& as, const std::string& exercise, int64_t attempt,
                const std::string& trainee, double at_s, int width, int height, const std::string& out, Io& io,
                const std::string& jigsaw = "", int hints = 0) {
  SnapshotRequest r;
  r.hints = hints;
  r.trainee = trainee;
  r.jigsaw = jigsaw;
  r.screen = screen;
  r.db = db;
  r.as = as;
  r.exercise = exercise;
  r.attempt = attempt;
  r.at_s = at_s;
  r.width = width;
  r.height = height;
  r.out = out;
  if (!as.empty() && !ReadSecretLine(&r.password))
    return Print(io.err, "irsim ui-snapshot: expected the password of '%s' on standard input\n", as.c_str()), 1;
  std::string summary;
  if (auto st = SnapshotScreen(r, &summary); !st) return Print(io.err, "irsim ui-snapshot: %s\n", st.error().message.c_str()), 1;
  Print(io.out, "%s\n", summary.c_str());
  return 0;
}

// the procedure screen at a point of a scripted run (or of the anatomy at rest), offscreen
int ProcedureSnapshot(const rt::LiveDesc& desc, double at, int width, int height, const std::string& out, Io& io) {
  rt::LiveDesc d = desc;
  d.fifo = false;
  auto built = rt::LiveSession::Build(d);
  if (!built) return Print(io.err, "irsim ui-snapshot: %s\n", built.error().message.c_str()), 1;
  rt::LiveSession& session = *built.value();
  ImGuiContextScope imgui;
  std::string error;
  auto backend = CreateOffscreenBackend(width, height, &error);
  if (!backend) return Print(io.err, "irsim ui-snapshot: %s\n", error.c_str()), 1;
  LiveScreen screen(session);
  screen.set_wait_for_patient(true);
  session.loop().StepNow(static_cast<int64_t>(std::llround(at * d.rate_hz)));
  for (int i = 0; i < 3; ++i) {  // layout settles on the frame after a window appears
    backend->NewFrame();
    screen.Frame();
    backend->Present();
  }
  const std::vector<uint8_t> rgba = backend->ReadPixels();
  if (!WritePngRgba(out, width, height, rgba)) return Print(io.err, "irsim ui-snapshot: cannot write %s\n", out.c_str()), 1;
  const rt::LiveFrame& f = screen.frame();
  Print(io.out, "wrote %s (%dx%d): procedure on %s at %.3f s, %d instruments, %lld monitor exposures%s%s\n", out.c_str(),
        width, height, d.anatomy.c_str(), f.out.time,
        int(f.out.instrument[0].present) + int(f.out.instrument[1].present) + int(f.out.instrument[2].present),
        (long long)screen.exposures(), screen.monitor_status().empty() ? "" : "; ", screen.monitor_status().c_str());
  if (f.failed) return Print(io.err, "irsim ui-snapshot: %s\n", f.message), 1;
  return 0;
}

int Snapshot(Args& args, Io& io) {
  const std::string out = args.Option("--out", "");
  const std::string screen_name = args.Option("--screen", "atlas");
  const double at = args.Number("--at", 0);
  if (screen_name == "procedure") {
    rt::LiveDesc d = ParseLive(args);
    const double w = args.Number("--width", 1500), h = args.Number("--height", 900);
    if (!args.failed() && out.empty()) args.Fail("--out FILE.png is required");
    if (!args.failed() && !(w >= 320 && h >= 240 && w <= 4096 && h <= 4096))
      args.Fail("--width/--height must be within 320x240 .. 4096x4096");
    if (!args.failed() && !(at >= 0 && at <= 3600)) args.Fail("--at must be in [0, 3600] s");
    if (!args.failed() && d.source == rt::LiveDesc::Source::Haptic) args.Fail("--haptic-port has no place in a snapshot");
    if (!args.Finish()) return args.Usage();
    if (auto st = ResolveCt(d); !st) return Print(io.err, "irsim ui-snapshot: %s\n", st.error().message.c_str()), 1;
    return ProcedureSnapshot(d, at, static_cast<int>(w), static_cast<int>(h), out, io);
  }
  Screen which = Screen::Atlas;
  const bool app_screen = screen_name != "atlas" || args.HasOption("--db") || args.HasOption("--as");
  if (app_screen) {
    if (!ParseScreen(screen_name, &which) || which == Screen::StaffHome)
      args.Fail("--screen must be first-run, login, home, briefing, exercise, debrief, player, practice, atlas, jigsaw, "
                "cohorts, trainee, dashboard, export, users, audit, change-password or procedure, not '" + screen_name + "'");
    const std::string db = args.Option("--db", assess::DefaultDbPath());
    const std::string as = args.Option("--as");
    const std::string exercise = args.Option("--exercise", "pci-diagnostic-left");
    const double attempt = args.Number("--attempt", 0);
    const std::string trainee = args.Option("--trainee");
    if (!args.failed() && which == Screen::Trainee && trainee.empty()) args.Fail("--screen trainee needs --trainee NAME");
    if (!args.failed() && which != Screen::Trainee && !trainee.empty()) args.Fail("--trainee goes with --screen trainee");
    const std::string jigsaw = args.Option("--jigsaw");
    const int64_t hints = args.Integer("--hints", 0, 0, 32);
    if (!args.failed() && hints > 0 && which != Screen::Exercise) args.Fail("--hints goes with --screen exercise");
    const double w = args.Number("--width", 1500), h = args.Number("--height", 900);
    if (!args.failed() && out.empty()) args.Fail("--out FILE.png is required");
    if (!args.failed() && !jigsaw.empty() && which != Screen::Jigsaw) args.Fail("--jigsaw goes with --screen jigsaw");
    if (!args.failed() && !(w >= 320 && h >= 240 && w <= 4096 && h <= 4096))
      args.Fail("--width/--height must be within 320x240 .. 4096x4096");
    if (!args.failed() && !(attempt >= 0 && attempt == std::floor(attempt))) args.Fail("--attempt must be an attempt number");
    if (!args.failed() && at != 0 && which != Screen::Player)
      args.Fail("--at goes with --screen player (a replay time) or procedure (a script's state)");
    if (!args.failed() && !(at >= 0 && at <= 3600)) args.Fail("--at must be in [0, 3600] s");
    if (!args.Finish()) return args.Usage();
    return AppSnapshot(which, db, as, exercise, static_cast<int64_t>(attempt), trainee, at, static_cast<int>(w),
                       static_cast<int>(h), out, io, jigsaw, static_cast<int>(hints));
  }
  if (!args.failed() && at != 0) args.Fail("--at goes with --screen procedure");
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
              "usage: irsim ui [--db FILE] [--tracker-port P]\n"
              "       irsim ui --practice [--anatomy NAME[:PRESET]] [--script FILE | --insert ID[,ID...] | --haptic-port P] [--settings FILE]\n"
              "                       [--ct FILE.nii.gz [--ct-frame T] [--ct-iodine keep|remove] [--ct-iodine-hu HU]]\n\n"
              "Opens the trainer's window: the first-run screen when the database (default\n"
              "$XDG_DATA_HOME/irsim/trainees.db, or --db) does not exist yet, else the login; then the home of\n"
              "the user's role, the briefings, the exercises and their debriefs (docs/screens.md).\n"
              "--practice (or any of the options after it) opens free practice directly: a procedure on the anatomy (default pci_standard;\n"
              "the atlas is a button in the header): the fluoroscopy and reference monitors, the instruments\n"
              "and the catalog, the C-arm, the injector, the pedals, the readouts. The keyboard, mouse and\n"
              "gamepad drive the selected instrument (H shows the bindings); --insert puts catalog devices in\n"
              "slots 1, 2, 3 first; --script plays a script live (an expert's run at real-time pace);\n"
              "--haptic-port P lets an instrument tracker drive (app/haptic/PROTOCOL.md). --settings reads the\n"
              "calibration and the speeds (sim/instrument_io.h).\n" IRSIM_CT_OPTIONS_HELP, Window};
extern const Command kUiSnapshotCommand = {"ui-snapshot", "render the trainer's screen offscreen to a PNG",
              "usage: irsim ui-snapshot --out FILE.png --screen first-run|login|home|briefing|exercise|debrief|player|practice|atlas\n"
              "                         |jigsaw|cohorts|trainee|dashboard|export|users|audit|change-password\n"
              "                         [--db FILE] [--as NAME] [--exercise ID] [--attempt N] [--at S] [--trainee NAME]\n"
              "                         [--jigsaw REGION:MODE[:LEVEL]] [--hints N] [--width W] [--height H]\n"
              "       irsim ui-snapshot --out FILE.png [--screen atlas|procedure] [--anatomy NAME[:PRESET]]\n"
              "                         [--script FILE --at S | --insert ID[,ID...]] [--width W] [--height H]\n"
              "                         [--ct FILE.nii.gz [--ct-frame T] [--ct-iodine keep|remove] [--ct-iodine-hu HU]]\n\n"
              "The application's screens with the database's real data (home, debrief, player and the staff's\n"
              "screens need --as NAME, the password on standard input; debrief and player show attempt N, default\n"
              "the newest, the player at S seconds of its replay; cohorts, trainee (--trainee NAME), dashboard,\n"
              "export, users and audit are the staff's, refused with the store's message to a role that may not\n"
              "open them; change-password is a one-time password's; briefing and exercise\n"
              "show --exercise ID, default pci-diagnostic-left (exercise: --hints N asks for its first N hints);\n"
              "jigsaw with --jigsaw starts that game, seed 1, e.g.\n"
              "coronary:assemble:1). The second form:\n"
              "Renders a screen of the trainer with OSMesa (no display needed) and writes it as a PNG: the\n"
              "anatomy atlas (default), or the procedure screen at S seconds of a scripted run (stepped as\n"
              "fast as it goes, then drawn as the live screen draws it).\n" IRSIM_CT_OPTIONS_HELP,
              Snapshot};

}  // namespace app
