// irsim anatomy list | show NAME | export NAME --stl|--obj|--json FILE | import --wall ... --out FILE
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/command.h"
#include "content/content.h"
#include "sim/anatomy.h"
#include "sim/anatomy_import.h"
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
  if (!tree.wall.file.empty()) {
    auto where = sim::ResolveAnatomyRelative(tree.wall, tree.wall.file);
    Print(io.out, "\nwall: %s (frame %s, unit %s%s): %s\n", tree.wall.file.c_str(), tree.wall.frame.c_str(), tree.wall.units.c_str(),
          tree.wall.repair ? ", repaired" : "", where ? where.value().c_str() : where.error().message.c_str());
  }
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

// today's form: a wall checked against the trainer's own centreline tree
int ImportCheck(Args& args, Io& io) {
  const std::string centreline = args.Option("--centreline");
  const std::string mesh_path = args.Positional("mesh file (.stl, .obj or .vtp)");
  if (!args.failed() && centreline.empty()) args.Fail("give --centreline FILE.json (or --wall FILE --centerlines ... --out FILE.json)");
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

// [SECTION] import of a patient's files ----------------------------------------------------------

struct PatientImport {
  std::string wall_path, out, name, names, access, frame = "lps", units, region = "neuro";
  std::vector<std::string> centerlines;
  bool repair = false;
};

// the new form's options; false (with args failed) on a usage error
bool ParsePatientImport(Args& args, PatientImport& p) {
  p.wall_path = args.Option("--wall");
  for (const char* opt : {"--centerlines", "--centrelines"})
    while (args.HasOption(opt) && !args.failed()) p.centerlines.push_back(args.Option(opt));
  p.frame = args.Option("--frame", "lps");
  p.units = args.Option("--units");
  p.name = args.Option("--name");
  p.names = args.Option("--names");
  p.access = args.Option("--access");
  p.region = args.Option("--region", "neuro");
  p.repair = args.Flag("--repair");
  p.out = args.Option("--out");
  // "--centerlines A B C": the files after the first are left as positionals once the options are taken
  while (!args.failed() && args.HasPositional()) p.centerlines.push_back(args.Positional("centreline file"));
  if (args.failed()) return false;
  if (p.centerlines.empty())
    args.Fail("give --centerlines FILE...|DIR: the centrelines of the wall (VMTK vmtkcenterlines, Slicer Extract Centerline)");
  else if (p.out.empty()) args.Fail("give --out NAME.json: the anatomy file to write");
  else if (!p.units.empty() && p.units != "mm" && p.units != "cm" && p.units != "m")
    args.Fail("--units must be mm, cm or m, not " + sim::QuoteToken(p.units));
  else if (p.region != "neuro" && p.region != "coronary")
    args.Fail("--region must be neuro or coronary, not " + sim::QuoteToken(p.region));
  return args.Finish();
}

struct PatientFiles {
  sim::TriMesh wall;
  std::vector<sim::ImportedCurve> curves;
  sim::FrameTransform frame;
  sim::UnitsReport units;
  sim::WallReport wall_report;
  int wall_triangles_read = 0;
};

// stage 1: the files read, brought to the trainer's frame in metres and checked for plausibility
sim::Status ReadPatientFiles(const PatientImport& p, PatientFiles& f) {
  auto frame = sim::LoadFrameTransform(p.frame);
  if (!frame) return frame.error();
  f.frame = frame.value();
  auto wall = sim::ReadMesh(p.wall_path);
  if (!wall) return wall.error();
  f.wall = std::move(wall.value());
  f.wall_triangles_read = static_cast<int>(f.wall.triangles.size());
  sim::ImportUnits units;
  if (!p.units.empty()) units = {p.units, p.units == "mm" ? 1e-3 : p.units == "cm" ? 1e-2 : 1.0};
  for (const std::string& c : p.centerlines) {
    auto curves = sim::ReadCenterlines(c, units);
    if (!curves) return curves.error();
    for (auto& k : curves.value()) f.curves.push_back(std::move(k));
  }
  auto rep = sim::BringToTrainerFrame(f.curves, &f.wall, units, f.frame);
  if (!rep) return rep.error();
  f.units = rep.value();
  if (auto s = sim::CheckImportPlausible(f.curves, &f.wall, f.frame, f.units); !s) return s;
  // the wall: faces turned out, open ends capped, defects repaired with --repair
  auto prepared = sim::PrepareWall(std::move(f.wall), sim::WallOptions{.cap_open_ends = true, .repair = p.repair}, &f.wall_report);
  if (!prepared) {
    const std::string hint = p.repair ? "" : " (--repair drops bad triangles and loose pieces and turns stray faces)";
    return sim::MakeError(prepared.error().code, p.wall_path + ": " + prepared.error().message + hint);
  }
  f.wall = std::move(prepared.value());
  return sim::Ok{};
}

std::string Stem(const std::string& path) {
  std::string s = std::filesystem::path(path).filename().string();
  const size_t dot = s.rfind(".json");
  return dot != std::string::npos && dot + 5 == s.size() ? s.substr(0, dot) : s;
}

// stage 2: the tree from the curves, checked, compiled both ways (on the wall, and as the file's
// analytic lumen every other command builds)
sim::Result<sim::VesselTreeDesc> BuildPatientTree(const PatientImport& p, const PatientFiles& f, sim::CurveTreeReport& report) {
  sim::CurveTreeOptions opt;
  opt.wall = &f.wall;
  opt.access = p.access;
  opt.name = p.name.empty() ? Stem(p.out) : p.name;
  opt.branch_region = p.region;
  if (!p.names.empty()) {
    auto names = sim::LoadCurveNames(p.names);
    if (!names) return names.error();
    opt.names = names.value();
  }
  auto tree = sim::BuildTreeFromCurves(f.curves, opt, &report);
  if (!tree) return tree.error();
  if (auto s = sim::CheckCranialDirection(tree.value(), f.frame); !s) return s.error();
  std::string sources = std::filesystem::path(p.wall_path).filename().string() + " with";
  for (const std::string& c : p.centerlines) sources += " " + std::filesystem::path(c).filename().string();
  tree->description = "imported from " + sources + " (frame " + f.frame.name + ", unit " + f.units.unit + ")";
  if (tree->assumptions.empty())
    tree->assumptions = "wall forces are the trainer's defaults (no published perforation force); radii fitted to the imported wall";
  auto on_wall = sim::Anatomy::FromMesh(f.wall, tree.value());
  if (!on_wall) return sim::MakeError(on_wall.error().code, p.wall_path + ": " + on_wall.error().message);
  auto analytic = sim::Anatomy::Build(tree.value());
  if (!analytic) return analytic.error();
  return tree;
}

void PrintPatientImport(std::ostream& out, const PatientImport& p, const PatientFiles& f, const sim::CurveTreeReport& report,
                        const sim::VesselTreeDesc& tree) {
  size_t points = 0, with_radius = 0;
  double lo = 1e300, hi = 0;
  for (const auto& c : f.curves) {
    points += c.points.size();
    with_radius += c.radius.empty() ? 0 : 1;
    for (double r : c.radius) lo = std::min(lo, r), hi = std::max(hi, r);
  }
  const std::string wall_changes = f.wall_report.Summary();
  Print(out, "wall %s: %d triangles read, %zu used; %s\n", p.wall_path.c_str(), f.wall_triangles_read, f.wall.triangles.size(),
        wall_changes.empty() ? "closed, faces out: unchanged" : wall_changes.c_str());
  Print(out, "centrelines: %zu curves, %zu points", f.curves.size(), points);
  if (with_radius) Print(out, ", radius %.2f..%.2f mm from the files (%zu curves)", lo * 1e3, hi * 1e3, with_radius);
  if (with_radius < f.curves.size()) Print(out, ", %zu curves without radii: measured from the wall", f.curves.size() - with_radius);
  Print(out, "\nunit: %s, %s\n", f.units.unit.c_str(), f.units.how.c_str());
  Print(out, "frame: %s", f.frame.name.c_str());
  if (f.units.curves_reframed) Print(out, " (%d curves declared the other of LPS/RAS: converted first)", f.units.curves_reframed);
  if (f.units.mirrored) Print(out, " (the transform mirrors: the wall's faces were turned)");
  Print(out, "\ntree: %s\n", report.Summary().c_str());
  Print(out, "wrote %s: '%s', %zu segments, on the wall %s (frame %s, unit %s; the path is relative to the anatomy file, keep them "
        "together); use it with --anatomy %s\n", p.out.c_str(), tree.name.c_str(), tree.segments.size(), tree.wall.file.c_str(),
        tree.wall.frame.c_str(), tree.wall.units.c_str(), p.out.c_str());
}

// a path as the anatomy file at `out` refers to it: relative to its folder
std::string RelativeToFile(const std::string& path, const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::absolute(fs::path(out), ec).parent_path();
  const fs::path rel = fs::relative(fs::absolute(path, ec), dir, ec);
  return ec || rel.empty() ? fs::absolute(path, ec).string() : rel.generic_string();
}

// the wall as the anatomy file references it, so every command that takes the file (run, render,
// ui, simulate, jigsaw) meets this wall: read again, in the unit and frame the import used
sim::WallRef WallReference(const PatientImport& p, const PatientFiles& f) {
  sim::WallRef w;
  w.file = RelativeToFile(p.wall_path, p.out);
  // a wall of the shared data folder is referenced through it (the anatomy then moves with the
  // repository, and a machine without the data refuses it by name)
  std::error_code ec;
  const std::string shared = sim::FindSharedDataDir(std::filesystem::absolute(p.out, ec).parent_path().string());
  const std::string wall = std::filesystem::weakly_canonical(std::filesystem::absolute(p.wall_path, ec), ec).string();
  const std::string root = shared.empty() ? "" : std::filesystem::weakly_canonical(shared, ec).string() + "/";
  if (!root.empty() && wall.rfind(root, 0) == 0) w.file = "shared:" + wall.substr(root.size());
  w.frame = f.frame.name == "lps" || f.frame.name == "ras" ? f.frame.name : RelativeToFile(p.frame, p.out);
  w.units = f.units.unit;
  w.repair = p.repair;
  return w;
}

// the new form: a patient's wall and centrelines from the field's tools to an anatomy file
int ImportPatient(Args& args, Io& io) {
  PatientImport p;
  if (!ParsePatientImport(args, p)) return args.Usage();
  PatientFiles f;
  if (auto s = ReadPatientFiles(p, f); !s) {
    Print(io.err, "irsim anatomy import: %s\n", s.error().message.c_str());
    return 1;
  }
  sim::CurveTreeReport report;
  auto tree = BuildPatientTree(p, f, report);
  if (!tree) {
    Print(io.err, "irsim anatomy import: %s\n", tree.error().message.c_str());
    return 1;
  }
  tree->wall = WallReference(p, f);
  if (auto s = sim::SaveAnatomyFile(tree.value(), p.out); !s) {
    Print(io.err, "irsim anatomy import: %s\n", s.error().message.c_str());
    return 1;
  }
  PrintPatientImport(io.out, p, f, report, tree.value());
  return 0;
}

int Import(Args& args, Io& io) {
  if (args.HasOption("--wall")) return ImportPatient(args, io);
  return ImportCheck(args, io);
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
              "       irsim anatomy import --wall WALL.stl|.obj|.vtp --centerlines FILE...|DIR [--frame lps|ras|T.json]\n"
              "            [--units mm|cm|m] [--name NAME] [--names MAP.json] [--access SEGMENT] [--region neuro|coronary]\n"
              "            [--repair] --out NAME.json\n"
              "       irsim anatomy import MESH.stl|MESH.obj --centreline TREE.json\n\n"
              "NAME is a shipped anatomy (irsim anatomy list) or a path to an anatomy .json file; PRESET applies\n"
              "one of its lesion presets. --stl/--obj write the lumen wall mesh (mm), meshed at --resolution\n"
              "(grid spacing, default 0.4 mm); --json writes the explicit centreline tree.\n\n"
              "import --wall builds an anatomy file from a patient's lumen surface and its centrelines as VMTK or\n"
              "3D Slicer write them (.vtp, legacy .vtk, Slicer .mrk.json curves, the trainer's anatomy .json; a\n"
              "folder reads every such file): the frame (lps: +x left, +y posterior, +z cranial; ras; or an\n"
              "irsim-transform/1 matrix), the unit (given, declared, or inferred from the calibres), the wall\n"
              "turned out and capped (--repair fixes bad faces), the curves joined into a tree (--names renames,\n"
              "--access picks the puncture vessel); an implausible result is refused naming the option that\n"
              "fixes it (docs/import.md). The second form checks a mesh (mm) against a centreline tree.\n",
              Run};

}  // namespace app
