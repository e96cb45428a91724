#include "real_anatomy.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "shared_data.h"
#include "sim/json_reader.h"
#include "sim/mesh.h"

namespace simtest {

using sim::Vec3;

Vec3 SteveToTrainer(const Vec3& p) { return {p.y, -p.z, -p.x}; }

namespace {
const char* kSteve = "neuro_arch2cow_stEVE_bench";
}

std::vector<sim::ImportedCurve> ReadSteveCurves() {
  std::vector<sim::ImportedCurve> out;
  const std::string dir = RealDataPath(std::string(kSteve) + "/centrelines");
  if (dir.empty() || !std::filesystem::is_directory(dir)) return out;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const sim::NumberSpec any{"coordinate", "mm"};
  for (const std::string& f : files) {
    auto r = sim::JsonReader::Load(f);
    if (!r) continue;
    sim::JsonNode markups, m, points, measurements;
    if (!r->Root().Array("markups", markups, sim::Need::Required, 1)) continue;
    m = markups.At(0);
    if (!m.Array("controlPoints", points) || !m.Array("measurements", measurements, sim::Need::Optional)) continue;
    sim::ImportedCurve c;
    c.source = f;
    std::string stem = std::filesystem::path(f).filename().string();
    stem = stem.substr(0, stem.find('.'));
    c.name = stem.rfind("cl_", 0) == 0 ? stem.substr(3) : stem;
    for (size_t i = 0; i < points.size(); ++i) {
      sim::JsonNode pos;
      Vec3 p;
      if (!points.At(i).Array("position", pos, sim::Need::Required, 3, 3)) break;
      for (int k = 0; k < 3; ++k) pos.Number(k, any, p[k]);
      c.points.push_back(SteveToTrainer(p * sim::kMm));
    }
    for (size_t i = 0; measurements.present() && i < measurements.size(); ++i) {
      std::string name;
      sim::JsonNode values;
      measurements.At(i).String("name", name);
      if (name != "Radius" || !measurements.At(i).Array("controlPointValues", values)) continue;
      for (size_t k = 0; k < values.size(); ++k) {
        sim::Real v = 0;
        values.Number(k, any, v);
        c.radius.push_back(v * sim::kMm);
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

sim::TriMesh ReadSteveWall() {
  auto m = sim::ReadObj(RealDataPath(std::string(kSteve) + "/vessel_architecture_collision.obj"));
  if (!m) return {};
  sim::TriMesh mesh = std::move(m.value());
  for (Vec3& v : mesh.vertices) v = SteveToTrainer(v);
  return mesh;
}

RealImport ImportSteve(const std::string& access) {
  RealImport out;
  auto wall = sim::PrepareWall(ReadSteveWall(), sim::WallOptions{}, &out.wall_report);
  if (!wall) return out.error = "wall: " + wall.error().message, out;
  const std::vector<sim::ImportedCurve> curves = ReadSteveCurves();
  if (curves.empty()) return out.error = "no stEVE curves under " + SharedDataDir(), out;
  sim::CurveTreeOptions opt;
  opt.wall = &wall.value();
  opt.access = access;
  opt.name = "stEVE arch to Willis";
  auto tree = sim::BuildTreeFromCurves(curves, opt, &out.tree_report);
  if (!tree) return out.error = "tree: " + tree.error().message, out;
  out.tree = tree.value();
  auto a = sim::Anatomy::FromMesh(wall.value(), tree.value());
  if (!a) return out.error = "anatomy: " + a.error().message, out;
  out.anatomy = a.value();
  return out;
}

namespace {
// distance from p to a segment's centreline and the radius there (unit: mm)
void NearestOnSegment(const sim::SegmentDesc& s, const Vec3& p, double* d, double* r) {
  *d = 1e300;
  for (size_t i = 0; i + 1 < s.points.size(); ++i) {
    const Vec3 a = s.points[i].p_mm, ab = s.points[i + 1].p_mm - a;
    const double l2 = sim::Dot(ab, ab);
    const double w = l2 > 0 ? std::clamp(sim::Dot(p - a, ab) / l2, 0.0, 1.0) : 0;
    const double dd = sim::Distance(p, a + ab * w);
    if (dd < *d) *d = dd, *r = s.points[i].radius_mm * (1 - w) + s.points[i + 1].radius_mm * w;
  }
}
}  // namespace

std::string CheckImportedAnatomy(const sim::Anatomy& anatomy, double radius_tolerance) {
  std::string fail;
  int failures = 0;
  auto note = [&](const std::string& what) {
    if (++failures <= 5) fail += what + "\n";
  };
  const sim::VesselTreeDesc& t = anatomy.tree();
  for (const sim::SegmentDesc& s : t.segments) {
    for (size_t k = 0; k < s.points.size(); ++k) {
      const double d = -anatomy.lumen().Query(s.points[k].p_mm * sim::kMm, nullptr).distance / sim::kMm;
      if (d <= 0) note(s.name + " point " + std::to_string(k) + " is " + std::to_string(-d) + " mm outside the wall");
      else if (std::fabs(s.points[k].radius_mm - d) > radius_tolerance * d)
        note(s.name + " point " + std::to_string(k) + ": radius " + std::to_string(s.points[k].radius_mm) +
             " mm, wall distance " + std::to_string(d) + " mm");
    }
    for (const std::string* other : {&s.parent, &s.joins}) {
      if (other->empty()) continue;
      const int o = sim::FindSegment(t, *other);
      if (o < 0) {
        note(s.name + ": no segment '" + *other + "'");
        continue;
      }
      const Vec3 p = other == &s.parent ? s.points.front().p_mm : s.points.back().p_mm;
      double d, r;
      NearestOnSegment(t.segments[o], p, &d, &r);
      if (d > r) note(s.name + " is not connected to '" + *other + "': " + std::to_string(d) + " mm from its centreline, radius " + std::to_string(r) + " mm");
    }
  }
  if (failures > 5) fail += std::to_string(failures - 5) + " more\n";
  return fail;
}

}  // namespace simtest
