// irsim anatomy list | show NAME | export NAME --stl|--obj|--json FILE
#include <cstdio>
#include <string>

#include "cli/command.h"
#include "content/content.h"
#include "sim/anatomy.h"
#include "sim/script.h"

namespace app {
namespace {

const char* KindName(sim::LesionKind k) {
  switch (k) {
    case sim::LesionKind::Stenosis: return "stenosis";
    case sim::LesionKind::Occlusion: return "occlusion";
    case sim::LesionKind::Aneurysm: return "aneurysm";
  }
  return "";
}

void PrintLesion(std::ostream& out, const sim::LesionDesc& l) {
  Print(out, "    %-24s %-9s on %-26s at %3.0f%%", l.id.c_str(), KindName(l.kind), ("'" + l.segment + "'").c_str(),
              l.position * 100);
  if (l.kind == sim::LesionKind::Stenosis)
    Print(out, "  %.0f%% diameter, %.1f mm long, eccentricity %.2f", l.percent_diameter, l.length_mm, l.eccentricity);
  else if (l.kind == sim::LesionKind::Occlusion)
    Print(out, "  %.1f mm long", l.length_mm);
  else
    Print(out, "  dome %.1f mm, neck %.1f mm, direction %.0f deg", l.dome_mm, l.neck_mm, l.angle_deg);
  Print(out, "\n");
}

int List(Args& args, Io& io) {
  if (!args.Finish()) return args.Usage();
  const auto names = AnatomyNames();
  if (names.empty()) {
    Print(io.err, "irsim anatomy list: no anatomies in %s/anatomy\n", ContentDir().c_str());
    return 1;
  }
  for (const auto& n : names) {
    auto t = LoadAnatomyByName(n);
    if (!t) {
      Print(io.out, "%-20s (does not load: %s)\n", n.c_str(), t.error().message.c_str());
      continue;
    }
    std::string presets;
    for (const auto& p : t->presets) presets += (presets.empty() ? "" : ", ") + p.name;
    Print(io.out, "%-20s %3zu segments  %s\n", n.c_str(), t->segments.size(), t->description.c_str());
    if (!presets.empty()) Print(io.out, "%-20s presets: %s\n", "", presets.c_str());
  }
  return 0;
}

int Show(Args& args, Io& io) {
  const std::string name = args.Positional("anatomy name");
  if (!args.Finish()) return args.Usage();
  auto t = LoadAnatomyByName(name);
  if (!t) {
    Print(io.err, "irsim anatomy show: %s\n", t.error().message.c_str());
    return 1;
  }
  const sim::VesselTreeDesc& tree = t.value();
  Print(io.out, "%s: %s\n%zu segments (lengths and radii in mm; a branch's length is from its ostium, where it\n"
              "leaves its parent's wall: 'in parent' is the stretch of its centreline inside the parent)\n\n",
              tree.name.c_str(), tree.description.c_str(), tree.segments.size());
  Print(io.out, "  %-28s %-28s %8s %9s %7s %7s %7s  %s\n", "segment", "parent", "length", "in parent", "r prox",
              "r dist", "r mean", "region");
  for (size_t i = 0; i < tree.segments.size(); ++i) {
    const sim::SegmentDesc& s = tree.segments[i];
    std::string parent = s.parent.empty() ? "(access)" : s.parent;
    if (!s.joins.empty()) parent += " -> " + s.joins;
    const int si = static_cast<int>(i);
    Print(io.out, "  %-28s %-28s %8.1f %9.1f %7.2f %7.2f %7.2f  %s\n", s.name.c_str(), parent.c_str(),
                sim::SegmentLengthBeyondOstiumMm(tree, si), sim::OstiumArcMm(tree, si), s.points.front().radius_mm, s.points.back().radius_mm, sim::SegmentMeanRadiusMm(s), s.region.c_str());
  }
  Print(io.out, "\nlesions:%s\n", tree.lesions.empty() ? " none" : "");
  for (const auto& l : tree.lesions) PrintLesion(io.out, l);
  if (!tree.presets.empty()) Print(io.out, "\nlesion presets (use NAME:PRESET):\n");
  for (const auto& p : tree.presets) {
    Print(io.out, "  %s: %s\n", p.name.c_str(), p.description.c_str());
    for (const auto& l : p.lesions) PrintLesion(io.out, l);
  }
  if (!tree.assumptions.empty()) Print(io.out, "\nassumptions: %s\n", tree.assumptions.c_str());
  return 0;
}

int Export(Args& args, Io& io) {
  const std::string stl = args.Option("--stl"), obj = args.Option("--obj"), json = args.Option("--json");
  const double resolution_mm = args.Number("--resolution", 0.4);
  const std::string name = args.Positional("anatomy name");
  if (!args.failed() && stl.empty() && obj.empty() && json.empty()) args.Fail("give --stl FILE, --obj FILE or --json FILE");
  if (!args.failed() && !(resolution_mm >= 0.05 && resolution_mm <= 5)) args.Fail("--resolution must be in [0.05, 5] mm");
  if (!args.Finish()) return args.Usage();
  auto t = LoadAnatomyByName(name);
  if (!t) {
    Print(io.err, "irsim anatomy export: %s\n", t.error().message.c_str());
    return 1;
  }
  if (!json.empty()) {
    if (auto s = sim::SaveAnatomyFile(t.value(), json); !s) {
      Print(io.err, "irsim anatomy export: %s\n", s.error().message.c_str());
      return 1;
    }
    Print(io.out, "wrote %s (%zu segments, %zu lesions)\n", json.c_str(), t->segments.size(), t->lesions.size());
  }
  if (stl.empty() && obj.empty()) return 0;
  auto anatomy = sim::Anatomy::Build(t.value());
  if (!anatomy) {
    Print(io.err, "irsim anatomy export: %s\n", anatomy.error().message.c_str());
    return 1;
  }
  const sim::TriMesh mesh = anatomy.value()->WallMesh(resolution_mm * sim::kMm);
  const sim::MeshReport r = sim::InspectMesh(mesh);
  for (int k = 0; k < 2; ++k) {
    const std::string& path = k == 0 ? stl : obj;
    if (path.empty()) continue;
    const sim::Status s = k == 0 ? sim::WriteStl(mesh, path) : sim::WriteObj(mesh, path);
    if (!s) {
      Print(io.err, "irsim anatomy export: %s\n", s.error().message.c_str());
      return 1;
    }
    Print(io.out, "wrote %s: %d triangles, %d vertices, closed %s, oriented %s, euler %d, volume %.1f mL\n",
                path.c_str(), r.triangles, r.vertices, r.closed() ? "yes" : "no", r.oriented() ? "yes" : "no",
                r.euler, r.volume * 1e6);
  }
  return 0;
}

int Import(Args& args, Io& io) {
  const std::string centreline = args.Option("--centreline");
  const std::string mesh_path = args.Positional("mesh file (.stl or .obj)");
  if (!args.failed() && centreline.empty()) args.Fail("give --centreline FILE.json");
  if (!args.Finish()) return args.Usage();
  auto tree = sim::LoadAnatomyFile(centreline);
  if (!tree) {
    Print(io.err, "irsim anatomy import: %s\n", tree.error().message.c_str());
    return 1;
  }
  auto mesh = sim::ReadMesh(mesh_path);
  if (!mesh) {
    Print(io.err, "irsim anatomy import: %s\n", mesh.error().message.c_str());
    return 1;
  }
  const sim::MeshReport r = sim::InspectMesh(mesh.value());
  auto anatomy = sim::Anatomy::FromMesh(std::move(mesh.value()), tree.value());
  if (!anatomy) {
    Print(io.err, "irsim anatomy import: %s: %s\n", mesh_path.c_str(), anatomy.error().message.c_str());
    return 1;
  }
  Print(io.out, "%s with %s: %d triangles, closed and oriented, volume %.1f mL; %zu segments, every centreline "
              "point inside the lumen; the lumen query is ready\n",
              mesh_path.c_str(), centreline.c_str(), r.triangles, r.volume * 1e6, tree->segments.size());
  return 0;
}

int Run(Args& args, Io& io) {
  const std::string verb = args.Positional("verb (list, show, export or import)");
  if (args.failed()) return args.Usage();
  if (verb == "list") return List(args, io);
  if (verb == "show") return Show(args, io);
  if (verb == "export") return Export(args, io);
  if (verb == "import") return Import(args, io);
  args.Fail("unknown verb " + sim::QuoteToken(verb) + " (list, show, export, import)");
  return args.Usage();
}

}  // namespace

extern const Command kAnatomyCommand = {"anatomy", "list, show and export the vessel anatomies",
              "usage: irsim anatomy list\n"
              "       irsim anatomy show NAME[:PRESET]\n"
              "       irsim anatomy export NAME[:PRESET] (--stl FILE | --obj FILE | --json FILE) [--resolution MM]\n"
              "       irsim anatomy import MESH.stl|MESH.obj --centreline TREE.json\n\n"
              "NAME is a shipped anatomy (irsim anatomy list) or a path to an anatomy .json file; PRESET applies\n"
              "one of its lesion presets. --stl/--obj write the lumen wall mesh (mm), meshed at --resolution\n"
              "(grid spacing, default 0.4 mm); --json writes the explicit centreline tree. import checks a\n"
              "patient lumen mesh (mm) with its centreline tree: closed, outward faces, centreline inside.\n",
              Run};

}  // namespace app
