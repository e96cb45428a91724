// irsim headless --out DIR: what `./run.sh` does without a display. Runs what the product can do
// without a window and writes pictures and a report under DIR: for every shipped anatomy, its wall
// mesh (STL), its explicit tree (JSON), angiogram-like projections of the whole tree and of the
// coronary or cerebral region, and the mesh checks.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli/command.h"
#include "cli/content.h"
#include "render/projection.h"
#include "sim/anatomy.h"
#include "sim/script_player.h"
#include "sim/world.h"

namespace app {
namespace {

namespace fs = std::filesystem;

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

int Run(Args& args) {
  const std::string out = args.Option("--out", "out");
  const double resolution_mm = args.Number("--resolution", 0.4);
  const std::string only = args.Option("--anatomy", "");
  if (!args.failed() && !(resolution_mm >= 0.1 && resolution_mm <= 5)) args.Fail("--resolution must be in [0.1, 5] mm");
  if (!args.Finish()) return args.Usage();
  std::error_code ec;
  fs::create_directories(out + "/anatomy", ec);
  if (ec) {
    std::fprintf(stderr, "irsim headless: cannot create %s/anatomy: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  std::printf("IR Trainer headless run (no display): writing under %s/\n", out.c_str());
  std::string md = "# IR Trainer headless report\n\nAnatomies meshed at " + std::to_string(resolution_mm).substr(0, 4) +
                   " mm. Pictures are projection angiograms (iodine-filled lumen, AP unless named).\n\n"
                   "| anatomy | segments | triangles | closed | oriented | Euler | volume mL | mesh s | pictures |\n"
                   "|---|---|---|---|---|---|---|---|---|\n";
  int failures = 0;
  for (const std::string& name : AnatomyNames()) {
    if (!only.empty() && name != only) continue;
    auto tree = LoadAnatomyByName(name);
    if (!tree) {
      std::printf("  %s: does not load: %s\n", name.c_str(), tree.error().message.c_str());
      ++failures;
      continue;
    }
    auto anatomy = sim::Anatomy::Build(tree.value());
    if (!anatomy) {
      std::printf("  %s: %s\n", name.c_str(), anatomy.error().message.c_str());
      ++failures;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const sim::TriMesh mesh = anatomy.value()->WallMesh(resolution_mm * sim::kMm);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const sim::MeshReport r = sim::InspectMesh(mesh);
    const std::string base = out + "/anatomy/" + name;
    if (auto s = sim::WriteStl(mesh, base + ".stl"); !s) std::printf("  %s\n", s.error().message.c_str());
    if (auto s = sim::SaveAnatomyFile(tree.value(), base + ".json"); !s) std::printf("  %s\n", s.error().message.c_str());
    // pictures: the whole tree, and the region the procedures happen in
    sim::Aabb all = anatomy.value()->lumen().Bounds(), region;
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
    std::printf("  %-18s %3zu segments, mesh %d triangles in %.1f s (closed %s, oriented %s, Euler %d), %s\n",
                name.c_str(), tree->segments.size(), r.triangles, secs, r.closed() ? "yes" : "NO",
                r.oriented() ? "yes" : "NO", r.euler, pics.c_str());
    if (!r.closed() || !r.oriented()) ++failures;
    char row[512];
    std::snprintf(row, sizeof row, "| %s | %zu | %d | %s | %s | %d | %.1f | %.1f | %s |\n", name.c_str(),
                  tree->segments.size(), r.triangles, r.closed() ? "yes" : "no", r.oriented() ? "yes" : "no", r.euler,
                  r.volume * 1e6, secs, pics.c_str());
    md += row;
  }
  // a device run: the J-wire script through the World, pictured as fluoroscopy shows it
  const std::string script_path = ContentDir() + "/scripts/physics/jwire_to_root.txt";
  if (only.empty() || only == "pci_standard") {
    md += "\n## Device simulation\n\n";
    auto tree = LoadAnatomyByName("pci_standard");
    auto catalog = sim::LoadDeviceCatalog(ContentDir() + "/devices");
    auto script = sim::LoadScript(script_path);
    std::string problem;
    if (!tree) problem = tree.error().message;
    else if (!catalog) problem = catalog.error().message;
    else if (!script) problem = script.error().message;
    if (problem.empty()) {
      auto anatomy = sim::Anatomy::Build(tree.value());
      auto player = sim::ScriptPlayer::Create(script.value(), &catalog.value());
      auto world = anatomy ? sim::World::Create(sim::WorldDesc{}, anatomy.value(), &catalog.value())
                           : sim::Result<std::unique_ptr<sim::World>>(anatomy.error());
      if (!player) problem = player.error().message;
      else if (!world) problem = world.error().message;
      else {
        sim::StepInput in;
        sim::StepOutput so;
        int events = 0;
        const auto t0 = std::chrono::steady_clock::now();
        int64_t steps = 0;
        for (; steps < 120000 && !player->done(); ++steps) {
          if (auto st = player->Advance(*world.value(), in); !st) {
            problem = st.error().message;
            break;
          }
          world.value()->Step(in, so);
          events += so.event_count;
        }
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::vector<sim::Vec3> nodes;
        for (int i = 0; i < world.value()->node_count(); ++i) nodes.push_back(world.value()->node(i));
        const sim::TriMesh mesh = anatomy.value()->WallMesh(resolution_mm * sim::kMm);
        const sim::Aabb box = anatomy.value()->lumen().Bounds();
        const sim::Vec3 pad{2e-3, 2e-3, 2e-3};
        const double pixel = 0.5e-3;
        const Projection p = ProjectThickness(mesh, View::AP, box.lo - pad, box.hi + pad, pixel);
        std::vector<uint8_t> img = Angiogram(p, 60.0);  // diluted contrast: the wire stands out
        DrawDevice(img, p.width, p.height, View::AP, box.lo - pad, box.hi + pad, pixel, nodes, 2.0);
        const std::string png = out + "/simulation_jwire_to_root.png";
        WritePngGrey(png, p.width, p.height, img);
        const sim::InstrumentState& w = so.instrument[0];
        const std::string seg = w.tip_segment >= 0 ? tree->segments[w.tip_segment].name : "?";
        char line[512];
        std::snprintf(line, sizeof line,
                      "J-wire script (%s): %.1f s simulated in %.1f s (%.0f us per step), wire %.0f mm in, tip in '%s', "
                      "sheath force %.2f N, %d events; picture %s\n",
                      script_path.c_str(), steps * 1e-3, secs, secs / std::max<int64_t>(steps, 1) * 1e6, w.depth * 1e3,
                      seg.c_str(), so.sheath_force, events, png.c_str());
        std::printf("  %s", line);
        md += line;
      }
    }
    if (!problem.empty()) {
      std::printf("  device run: %s\n", problem.c_str());
      md += "device run failed: " + problem + "\n";
      ++failures;
    }
  }
  md += "\nExercises, scoring and the trainee database are not in this build yet.\n";
  std::ofstream(out + "/report.md") << md;
  std::printf("report: %s/report.md\n", out.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace

IRSIM_COMMAND("headless", "run without a display: pictures and a report under --out",
              "usage: irsim headless [--out DIR] [--resolution MM] [--anatomy NAME]\n\n"
              "Writes, for every shipped anatomy (or only NAME), its wall mesh (STL), its centreline tree (JSON)\n"
              "and projection angiograms (PNG) under DIR/anatomy (default out/), and DIR/report.md.\n",
              Run);

}  // namespace app
