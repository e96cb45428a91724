// irsim headless --out DIR: what `./run.sh` does without a display. Runs what the product can do
// without a window and writes pictures and a report under DIR: for every shipped anatomy, its wall
// mesh (STL), its explicit tree (JSON), angiogram-like projections of the whole tree and of the
// coronary or cerebral region, and the mesh checks.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "assess/demo.h"
#include "assess/report.h"
#include "assess/store.h"
#include "cli/command.h"
#include "cli/exercise_run.h"
#include "content/content.h"
#include "platform/backend.h"
#include "render/frame.h"
#include "render/gl_api.h"
#include "render/projection.h"
#include "run/run_builder.h"
#include "sim/script.h"
#include "session/shipped.h"
#include "ui/screens/snapshot.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// The trainee-database chain a newcomer should see from one command: a demo database over the
// shipped curricula and exercises, its learning curves around the real runs of the expert
// scripts (the benchmarks), every account with the password 'demo-password', and each cohort's
// CSV and PDF report. Returns the report's lines, or a problem.
std::string DemoDatabase(const std::string& out, Io& io, int& failures) {
  const std::string db = out + "/demo_trainees.db";
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db + ext);
  assess::OpenOptions oo;
  oo.create = true;
  auto store = assess::Store::Open(db, oo);
  const int64_t now_ms = 1782864000000;  // 2026-07-01: the demo's academic year, not the clock
  std::string problem;
  std::string md = "\n## Trainee database (demo)\n\n";
  if (!store) problem = store.error().message;
  else if (auto admin = store->SetupAdmin("admin", "demo-password", now_ms); !admin) problem = admin.error().message;
  else {
    assess::DemoOptions o;
    o.trainees = 24;
    o.attempts = 40;
    o.seed = 1;
    o.password = "demo-password";
    int runs = 0;
    if (auto content = ShippedDemo(DemoRuns::Experts, [&](const std::string& l) { Print(io.out, "  %s\n", l.c_str()); })) {
      o.curricula = std::move(content->curricula);
      o.exercises = std::move(content->exercises);
      runs = content->runs;
    } else {
      problem = content.error().message;
    }
    if (problem.empty())
      if (auto st = assess::FillDemo(*store, *admin, o); !st) problem = st.error().message;
    auto cohorts = store->ListCohorts(*admin);
    if (problem.empty() && !cohorts) problem = cohorts.error().message;
    if (problem.empty()) {
      md += db + ": the shipped curricula and exercises, " + std::to_string(o.exercises.size()) +
            " exercises with the benchmarks of " + std::to_string(runs) +
            " real expert runs; learning curves around those runs (24 trainees x 40 attempts, seed 1). "
            "Every account has the password 'demo-password': the admin 'admin', the director 'director', the "
            "instructors (dr.rossi teaches PCI 2026 A) and the trainees "
            "(`echo demo-password | irsim attempts list --as dr.rossi --db " + db + "`). Cohort reports:\n\n";
      fs::create_directories(out + "/reports");
      for (const assess::CohortInfo& c : *cohorts) {
        auto data = store->ReadCohort(*admin, c.name, 0, 0, "headless demo report");
        if (!data) {
          problem = data.error().message;
          break;
        }
        std::string stem = c.name;
        for (char& ch : stem) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        const std::string csv = out + "/reports/" + stem + ".csv", pdf = out + "/reports/" + stem + ".pdf";
        if (auto st = assess::WriteCohortCsv(*data, csv); !st) problem = st.error().message;
        else if (auto sp = assess::WriteCohortPdf(*data, pdf); !sp) problem = sp.error().message;
        if (!problem.empty()) break;
        md += "- " + c.name + ": " + std::to_string(c.trainees) + " trainees, " + std::to_string(c.attempts) +
              " attempts: " + pdf + ", " + csv + "\n";
      }
    }
  }
  if (!problem.empty()) {
    ++failures;
    md += "demo database failed: " + problem + "\n";
  }
  return md;
}

struct Picture {
  std::string file;
  int width, height;
};

Picture Render(const sim::TriMesh& mesh, View view, sim::Aabb box, double pixel, const std::string& path,
               const std::vector<float>* weight = nullptr) {
  const sim::Vec3 pad{2e-3, 2e-3, 2e-3};
  const Projection p = ProjectThickness(mesh, view, box.lo - pad, box.hi + pad, pixel, weight);
  if (!WritePngGrey(path, p.width, p.height, Angiogram(p))) return {"", 0, 0};
  return {path, p.width, p.height};
}

// every shipped anatomy (or `only`): wall mesh (STL), tree (JSON), projections, the mesh checks;
// appends its rows to the report and counts what failed
void MeshAnatomies(const std::vector<std::string>& names, const std::string& only, const std::string& out,
                   double resolution_mm, Io& io, std::string& md, int& failures) {
  for (const std::string& name : names) {
    if (!only.empty() && name != only) continue;
    auto loaded = LoadAnatomy(name);
    if (!loaded) {
      Print(io.out, "  %s: does not load: %s\n", name.c_str(), loaded.error().message.c_str());
      ++failures;
      continue;
    }
    const sim::VesselTreeDesc* tree = &loaded->tree;
    const sim::Anatomy& anatomy = *loaded->anatomy;
    const auto t0 = std::chrono::steady_clock::now();
    const sim::TriMesh mesh = anatomy.WallMesh(resolution_mm * sim::kMm);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const sim::MeshReport r = sim::InspectMesh(mesh);
    const std::string base = out + "/anatomy/" + name;
    if (auto s = sim::WriteStl(mesh, base + ".stl"); !s) Print(io.out, "  %s\n", s.error().message.c_str());
    if (auto s = sim::SaveAnatomyFile(*tree, base + ".json"); !s) Print(io.out, "  %s\n", s.error().message.c_str());
    // pictures: the whole tree, and the region the procedures happen in
    sim::Aabb all = anatomy.lumen().Bounds(), region;
    std::vector<std::string> regions;
    std::string focus;
    for (size_t i = 0; i < tree->segments.size(); ++i) {
      const auto& s = tree->segments[i];
      regions.push_back(s.region);
      if (s.region != "coronary" && s.region != "neuro") continue;
      focus = s.region;
      for (const auto& c : s.points) region.Add(c.p_mm * sim::kMm);
    }
    // the procedure region as a selective injection shows it: its vessels full, the rest faint
    const std::vector<float> weight = RegionWeights(mesh, regions, focus, 0.08f);
    std::string pics;
    Picture full = Render(mesh, View::AP, all, 0.5e-3, base + "_ap.png");
    pics += fs::path(full.file).filename().string();
    if (!region.Empty()) {
      Picture ap = Render(mesh, View::AP, region, 0.1e-3, base + "_region_ap.png", &weight);
      Picture lat = Render(mesh, View::Lateral, region, 0.1e-3, base + "_region_lateral.png", &weight);
      pics += ", " + fs::path(ap.file).filename().string() + ", " + fs::path(lat.file).filename().string();
    }
    Print(io.out, "  %-18s %3zu segments, mesh %d triangles in %.1f s (closed %s, oriented %s, Euler %d), %s\n",
                name.c_str(), tree->segments.size(), r.triangles, secs, r.closed() ? "yes" : "NO",
                r.oriented() ? "yes" : "NO", r.euler, pics.c_str());
    if (!r.closed() || !r.oriented()) ++failures;
    char row[512];
    std::snprintf(row, sizeof row, "| %s | %zu | %d | %s | %s | %d | %.1f | %.1f | %s |\n", name.c_str(),
                  tree->segments.size(), r.triangles, r.closed() ? "yes" : "no", r.oriented() ? "yes" : "no", r.euler,
                  r.volume * 1e6, secs, pics.c_str());
    md += row;
  }
}

// a device run: the J-wire script through the World, pictured as fluoroscopy shows it
void DeviceRun(const std::string& out, double resolution_mm, Io& io, std::string& md, int& failures) {
  md += "\n## Device simulation\n\n";
  RunDesc desc;
  desc.anatomy = "pci_standard";
  desc.script_path = ContentDir() + "/scripts/physics/jwire_to_root.txt";
  std::string problem;
  auto built = ScriptedRun::Build(desc);
  if (!built) problem = built.error().message;
  else {
    ScriptedRun& run = *built.value();
    sim::StepOutput so;
    int events = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const int64_t max_steps = std::llround(120.0 / desc.world.dt);  // the script lasts about 60 s
    while (run.steps() < max_steps && !run.player().done()) {
      if (auto st = run.Step(so); !st) {
        problem = st.error().message;
        break;
      }
      events += so.event_count;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int64_t steps = run.steps();
    std::vector<sim::Vec3> nodes;
    for (int i = 0; i < run.world().node_count(); ++i) nodes.push_back(run.world().node(i));
    const sim::TriMesh mesh = run.anatomy()->WallMesh(resolution_mm * sim::kMm);
    const sim::Aabb box = run.anatomy()->lumen().Bounds();
    const sim::Vec3 pad{2e-3, 2e-3, 2e-3};
    const double pixel = 0.5e-3;
    const Projection p = ProjectThickness(mesh, View::AP, box.lo - pad, box.hi + pad, pixel);
    std::vector<uint8_t> img = Angiogram(p, 60.0);  // diluted contrast: the wire stands out
    DrawDevice(img, p.width, p.height, View::AP, box.lo - pad, box.hi + pad, pixel, nodes, 2.0);
    const std::string png = out + "/simulation_jwire_to_root.png";
    if (!WritePngGrey(png, p.width, p.height, img)) problem = png + ": cannot write the picture";
    const sim::InstrumentState& w = so.instrument[0];
    const std::string seg = w.tip_segment >= 0 ? run.tree().segments[w.tip_segment].name : "?";
    char line[512];
    std::snprintf(line, sizeof line,
                  "J-wire script (%s): %.1f s simulated in %.1f s (%.0f us per step), wire %.0f mm in, tip in '%s', "
                  "sheath force %.2f N, %d events; picture %s\n",
                  desc.script_path.c_str(), steps * desc.world.dt, secs, secs / std::max<int64_t>(steps, 1) * 1e6,
                  w.depth * 1e3, seg.c_str(), so.sheath_force, events, png.c_str());
    Print(io.out, "  %s", line);
    md += line;
  }
  if (!problem.empty()) {
    Print(io.out, "  device run: %s\n", problem.c_str());
    md += "device run failed: " + problem + "\n";
    ++failures;
  }
}

// the imaging chain's pictures: a fluoroscopy frame of a left coronary injection, a DSA frame of
// a carotid injection, and the 3D view of each, drawn offscreen from the scripted states
void ImagingRun(const std::string& out, Io& io, std::string& md, int& failures) {
  md += "\n## Imaging\n\nFrames drawn offscreen (OSMesa) from scripted states by the X-ray renderer (I = I0 exp(-sum mu t), "
        "quantum noise for the dose per pulse, log, window/level, edge enhancement; DSA subtracts a mask without contrast) "
        "and the 3D view. Each: `irsim render --anatomy A --script S --at T --view V --out F`.\n\n"
        "| picture | state | view | ms to draw |\n|---|---|---|---|\n";
  auto fail = [&](const std::string& what) {
    Print(io.out, "  imaging: %s\n", what.c_str());
    md += "imaging failed: " + what + "\n";
    ++failures;
  };
  auto ctx = MakeOffscreenContext();
  if (!ctx) return fail(ctx.error().message);
  std::error_code ec;
  fs::create_directories(out + "/imaging", ec);
  struct Shot {
    const char* anatomy;
    const char* script;
    double at;
    const char* what;
    ViewKind kind;
    const char* file;
    std::optional<sim::CarmPose> carm;
  };
  // the carotid run is framed on the neck and head: AP, a 30 cm field, the table 40 mm caudal
  // (the isocentre 40 mm cranial of the neuro tree's centre, the ICA terminus in the field)
  sim::CarmPose neuro;
  neuro.field = 0.30;
  neuro.table = {0, 0, 0.04};
  const Shot shots[] = {
      {"pci_standard", "left_coronary_injection.txt", 53.5, "1.1 s into the 8 mL left main shot, LAO 30 CRA 20",
       ViewKind::Fluoro, "pci_fluoro_lao30_cra20.png", std::nullopt},
      {"pci_standard", "left_coronary_injection.txt", 53.5, "the same state", ViewKind::ThreeD, "pci_3d.png",
       std::nullopt},
      {"neuro_type1_arch", "carotid_injection_dsa.txt", 46.3, "1.3 s into the 7 mL left common carotid shot, AP",
       ViewKind::Dsa, "neuro_dsa_ap.png", neuro},
      {"neuro_type1_arch", "carotid_injection_dsa.txt", 46.3, "the same state", ViewKind::ThreeD, "neuro_3d.png",
       std::nullopt},
  };
  std::unique_ptr<ScriptedRun> run;
  std::unique_ptr<FrameRenderer> renderer;
  for (const Shot& shot : shots) {
    const std::string script = ContentDir() + "/scripts/procedure/" + shot.script;
    if (!run || run->desc().script_path != script) {
      RunDesc d;
      d.anatomy = shot.anatomy;
      d.script_path = script;
      auto built = ScriptedRun::Build(d);
      if (!built) return fail(built.error().message);
      run = std::move(built.value());
      sim::StepOutput so;
      while (run->world().time() < shot.at - 1e-9)
        if (auto st = run->Step(so); !st) return fail(st.error().message);
      auto fr = FrameRenderer::Create(*run->anatomy(), 1);
      if (!fr) return fail(fr.error().message);
      renderer = std::move(fr.value());
    }
    FrameRequest req;
    req.kind = shot.kind;
    req.width = req.height = 1024;
    req.carm = shot.carm;
    const auto t0 = std::chrono::steady_clock::now();
    auto pic = renderer->Render(run->world(), req);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!pic) return fail(pic.error().message);
    const std::string path = out + "/imaging/" + shot.file;
    if (!WritePicture(path, *pic)) return fail(path + ": cannot write the picture");
    const char* view = shot.kind == ViewKind::Fluoro ? "fluoro" : shot.kind == ViewKind::Dsa ? "dsa" : "3d";
    Print(io.out, "  imaging: %s (%s, %s at %.1f s: %s), %.0f ms\n", path.c_str(), view, shot.anatomy, shot.at,
          shot.what, ms);
    char row[512];
    std::snprintf(row, sizeof row, "| imaging/%s | %s, %s at %.1f s: %s | %s | %.0f |\n", shot.file, shot.anatomy,
                  shot.script, shot.at, shot.what, view, ms);
    md += row;
  }
  md += "\nGL renderer: " + gl::RendererName() + "\n";
}

// what the users and audit screens show on the demo: three other trainees locked (five wrong
// passwords), reset (a one-time password) and deactivated, by the wall clock the screens use
void AdminDemo(assess::Store& store, const assess::Actor& admin, const std::vector<assess::UserInfo>& users,
               const std::string& skip) {
  std::vector<std::string> others;
  for (const assess::UserInfo& u : users)
    if (u.role == assess::Role::Trainee && u.name != skip && others.size() < 3) others.push_back(u.name);
  if (others.size() < 3) return;
  (void)store.SetPassword(admin, others[0], "demo-password");
  for (int i = 0; i < assess::kMaxFailedLogins; ++i) (void)store.Login(others[0], "a wrong guess", WallMs());
  (void)store.SetPassword(admin, others[1], "demo-one-time", /*must_change=*/true);
  (void)store.SetActive(admin, others[2], false);
}

// every screen of the application drawn offscreen with the demo database's data: the shipped
// curricula registered beside the demo's, a demo trainee given a password, their attempts
void ScreensRun(const std::string& out, Io& io, std::string& md, int& failures) {
  md += "\n## Screens\n\nThe application's screens drawn offscreen (OSMesa) with the demo database's data "
        "(`irsim ui-snapshot --screen NAME --db " + out + "/demo_trainees.db --as NAME --out F.png`; docs/screens.md):\n\n"
        "| screen | picture | what |\n|---|---|---|\n";
  const std::string db = out + "/demo_trainees.db";
  std::string trainee;
  double player_at = 0;
  {
    auto store = assess::Store::Open(db);
    if (!store) {
      ++failures;
      md += "screens: " + store.error().message + "\n";
      return;
    }
    auto admin = store->Login("admin", "demo-password", 1782864000000);
    auto users = admin ? store->ListUsers(*admin) : sim::Result<std::vector<assess::UserInfo>>(admin.error());
    if (!users) {
      ++failures;
      md += "screens: " + users.error().message + "\n";
      return;
    }
    (void)RegisterShipped(*store, *admin);
    for (const assess::UserInfo& u : *users)
      if (u.role == assess::Role::Trainee && trainee.empty()) trainee = u.name;
    // the trainee, the first cohort's instructor and the director (the staff screens)
    for (const std::string& u : {trainee, std::string("dr.rossi"), std::string("director")})
      if (auto st = store->SetPassword(*admin, u, "demo-password"); !st) {
        ++failures;
        md += "screens: " + st.error().message + "\n";
        return;
      }
    // one real attempt with its replay record for the player (the demo's attempts have none):
    // pci-diagnostic-left by its contrast-limit novice script, stored as `irsim run --as` stores it
    auto ex = FindExercise("pci-diagnostic-left");
    auto run = ex ? RunExercise(ex->exercise, CurriculaDir() + "/exercises/pci-diagnostic-left.novice-contrast-limit.txt")
                  : sim::Result<ExerciseRunResult>(ex.error());
    assess::BulkAttempt b{trainee, "pci-diagnostic-left", ex ? ex->exercise.version : 1, 1782950400000, {},
                          assess::AttemptDriver::Script};
    if (run) {
      b.result = StoreResult(*run);
      b.result.end_ms = b.start_ms + static_cast<int64_t>(run->summary.end_time * 1000);
      if (!run->summary.critical.empty()) player_at = run->summary.critical.front().t;
    }
    if (auto st = run ? store->BulkAddAttempts(*admin, {b}) : sim::Status(run.error()); !st) {
      ++failures;
      md += "screens: the player's attempt: " + st.error().message + "\n";
    }
    AdminDemo(*store, *admin, *users, trainee);
  }
  std::error_code ec;
  fs::create_directories(out + "/screens", ec);
  const std::string fresh = out + "/screens/first-run.db";
  struct Shot {
    Screen screen;
    const char* as;
    const char* what;
  };
  const Shot shots[] = {
      {Screen::FirstRun, "", "a database that does not exist yet: the first admin"},
      {Screen::Login, "", "the login"},
      {Screen::Home, "trainee", "the trainee's curriculum map, recent attempts, feedback"},
      {Screen::Briefing, "trainee", "pci-diagnostic-left's briefing"},
      {Screen::Exercise, "trainee", "the exercise screen"},
      {Screen::Debrief, "trainee", "the trainee's newest attempt"},
      {Screen::Player, "trainee", "the replay player of that attempt at its critical error"},
      {Screen::StaffHome, "admin", "the admin's home"},
      {Screen::Users, "admin", "users and cohorts: roles, cohorts, states (locked, one-time password, deactivated)"},
      {Screen::Audit, "admin", "the audit log: logins, views, exports, account changes"},
      {Screen::Practice, "", "free practice on pci_standard"},
      {Screen::Atlas, "", "the anatomy atlas"},
      {Screen::Cohorts, "dr.rossi", "the cohort an instructor teaches, one row per trainee with the flags"},
      {Screen::Trainee, "director", "a trainee's learning curves per exercise"},
      {Screen::Dashboard, "director", "the program dashboard: every cohort, the cohorts' learning curves"},
      {Screen::Export, "director", "the export dialog (a cohort's PDF or CSV report)"},
  };
  for (const Shot& shot : shots) {
    SnapshotRequest q;
    q.screen = shot.screen == Screen::StaffHome ? Screen::Home : shot.screen;
    q.db = shot.screen == Screen::FirstRun ? fresh : db;
    q.as = std::string(shot.as) == "trainee" ? trainee : shot.as;
    if (shot.screen == Screen::Trainee) q.trainee = trainee;
    if (!q.as.empty()) q.password = "demo-password";
    if (shot.screen == Screen::Player) q.at_s = player_at;
    const std::string name = ScreenName(shot.screen);
    q.out = out + "/screens/" + name + ".png";
    std::string summary;
    const auto t0 = std::chrono::steady_clock::now();
    auto st = SnapshotScreen(q, &summary);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!st) {
      ++failures;
      Print(io.out, "  screen %s: %s\n", name.c_str(), st.error().message.c_str());
      md += "| " + name + " | - | failed: " + st.error().message + " |\n";
      continue;
    }
    Print(io.out, "  screen %s: %s (%.1f s)\n", name.c_str(), q.out.c_str(), secs);
    md += "| " + name + " | screens/" + name + ".png | " + shot.what + (q.as.empty() ? "" : " (as " + q.as + ")") + " |\n";
  }
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(fresh + ext, ec);
}

int Run(Args& args, Io& io) {
  const std::string out = args.Option("--out", "out");
  const double resolution_mm = args.Number("--resolution", 0.4);
  const std::string only = args.Option("--anatomy", "");
  if (!args.failed() && !(resolution_mm >= 0.1 && resolution_mm <= 5)) args.Fail("--resolution must be in [0.1, 5] mm");
  if (!args.Finish()) return args.Usage();
  // an unknown --anatomy fails as simulate's does (exit 1, the names it knows), before any output
  const std::vector<std::string> names = AnatomyNames();
  if (!only.empty() && std::find(names.begin(), names.end(), only) == names.end()) {
    auto missing = LoadAnatomyByName(only);
    Print(io.err, "irsim headless: %s\n",
          missing ? ("--anatomy takes a shipped anatomy's name, not " + sim::QuoteToken(only)).c_str()
                  : missing.error().message.c_str());
    return 1;
  }
  std::error_code ec;
  fs::create_directories(out + "/anatomy", ec);
  if (ec) {
    Print(io.err, "irsim headless: cannot create %s/anatomy: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  Print(io.out, "IR Trainer headless run (no display): writing under %s/\n", out.c_str());
  std::string md = "# IR Trainer headless report\n\nAnatomies meshed at " + std::to_string(resolution_mm).substr(0, 4) +
                   " mm. Pictures are projection angiograms (iodine-filled lumen, AP unless named).\n\n"
                   "| anatomy | segments | triangles | closed | oriented | Euler | volume mL | mesh s | pictures |\n"
                   "|---|---|---|---|---|---|---|---|---|\n";
  int failures = 0;
  MeshAnatomies(names, only, out, resolution_mm, io, md, failures);
  if (only.empty() || only == "pci_standard") DeviceRun(out, resolution_mm, io, md, failures);
  if (only.empty()) ImagingRun(out, io, md, failures);
  Print(io.out, "  trainee database: a demo under %s/demo_trainees.db (every account's password: demo-password) and its cohort reports under %s/reports/\n",
        out.c_str(), out.c_str());
  md += DemoDatabase(out, io, failures);
  if (only.empty()) ScreensRun(out, io, md, failures);
  md += "\n## Exercises\n\nThe shipped exercises (`irsim exercises list`) are scored by `irsim run --exercise ID "
        "--script FILE`, each with an expert and novice scripts in curricula/exercises/ (docs/exercises.md). The demo "
        "above runs only the expert scripts to keep this run quick; `irsim demo-db` stores the novices' real runs too. "
        "Progression and how attempts count: docs/progression.md.\n";
  const std::string report = out + "/report.md";
  std::ofstream rf(report, std::ios::binary);
  rf << md;
  rf.close();
  if (!rf) {
    Print(io.err, "irsim headless: %s: cannot write the report\n", report.c_str());
    return 1;
  }
  Print(io.out, "report: %s\n", report.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace

extern const Command kHeadlessCommand = {"headless", "run without a display: pictures and a report under --out",
              "usage: irsim headless [--out DIR] [--resolution MM] [--anatomy NAME]\n\n"
              "Writes, for every shipped anatomy (or only NAME), its wall mesh (STL), its centreline tree (JSON)\n"
              "and projection angiograms (PNG) under DIR/anatomy (default out/), and DIR/report.md; without\n"
              "--anatomy also the imaging frames under DIR/imaging (fluoroscopy of a left coronary injection,\n"
              "DSA of a carotid injection, the 3D view of each).\n"
              "Exit: 0 done, 1 an unknown --anatomy, an anatomy that does not load or mesh closed, the\n"
              "device run or the imaging failing or a file that cannot be written, 2 bad arguments.\n",
              Run};

}  // namespace app
