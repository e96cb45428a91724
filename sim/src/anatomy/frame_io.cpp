// Frames of imported anatomy (issue 27): the map from a file's coordinates to the trainer's
// patient frame (+x patient left, +y posterior, +z cranial: DICOM's LPS). `lps` is the identity,
// `ras` (3D Slicer's world frame, and most NIfTI) negates x and y, and an irsim-transform/1 JSON
// file gives any other affine map, e.g. the axes of a modelling tool:
//
//   {"format": "irsim-transform/1", "units": "mm",
//    "matrix": [[0, 1, 0, 0], [0, 0, -1, 0], [-1, 0, 0, 0], [0, 0, 0, 1]]}
//
// The matrix maps file points (already scaled to metres by the import's units) to trainer points;
// its translation column is written in "units" and stored here in metres.
//
// Units and plausibility: files rarely say their unit, and a declared frame can be wrong (stEVE's
// curves declare LPS in a modelling tool's axes), so the result is checked against what any
// patient has: vessel radii of 0.2..25 mm in a body part of 10..2000 mm, neck arteries running
// along the cranial axis, left vessels on the patient's left. A refusal names the option that
// fixes it.
//
// [SECTION] frames
// [SECTION] units
// [SECTION] plausibility
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "sim/anatomy_import.h"
#include "sim/json_reader.h"
#include "sim/mesh.h"

namespace sim {

namespace {

constexpr const char* kTransformFormat = "irsim-transform/1";

// generous: a scanner frame's origin can sit a metre from the patient; a file's axes may carry a
// unit change (1000 for a file in m declared mm), never 1e6
constexpr NumberSpec kEntry{.what = "matrix entry", .min = -1e6, .max = 1e6};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double Det3(const double m[4][4]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool ReadMatrix(const JsonNode& root, FrameTransform& t) {
  JsonNode rows;
  if (!root.Array("matrix", rows)) return false;
  if (rows.size() != 4) return rows.Fail("must be 4 rows of 4 numbers (a 4x4 matrix), got " + std::to_string(rows.size()) + " rows");
  for (size_t i = 0; i < 4; ++i) {
    const JsonNode row = rows.At(i);
    if (!row.IsArray() || row.size() != 4)
      return row.Fail("must be a row of 4 numbers (a 4x4 matrix)" +
                      (row.IsArray() ? ", got " + std::to_string(row.size()) : std::string()));
    for (size_t k = 0; k < 4; ++k)
      if (!row.Number(k, kEntry, t.m[i][k])) return false;
  }
  const double* last = t.m[3];
  if (last[0] != 0 || last[1] != 0 || last[2] != 0 || last[3] != 1)
    return rows.At(3).Fail("the last row must be [0, 0, 0, 1] (an affine map; projective ones are not frames)");
  // singular relative to the axes' own lengths, so a unit change in the matrix is not mistaken for it
  double scale = 1;
  for (int k = 0; k < 3; ++k) scale *= std::sqrt(t.m[0][k] * t.m[0][k] + t.m[1][k] * t.m[1][k] + t.m[2][k] * t.m[2][k]);
  const double det = Det3(t.m);
  if (!(scale > 0) || !(std::fabs(det) > 1e-9 * scale))
    return rows.Fail("the upper 3x3 is singular (determinant " + FormatNumber(det) +
                     "): it flattens the anatomy; each of the file's axes must map to an independent direction");
  return true;
}

Result<FrameTransform> LoadTransformFile(const std::string& path) {
  auto reader = JsonReader::Load(path);
  if (!reader) {
    if (reader.error().code == ErrorCode::NotFound)
      return MakeError(ErrorCode::NotFound, path + ": no such file (a frame is lps, ras or an " +
                                                std::string(kTransformFormat) + " JSON file)");
    return reader.error();
  }
  JsonNode root = reader->Root();
  std::string format, units;
  FrameTransform t;
  t.name = path;
  const bool ok = root.ExpectObject() && root.OnlyKeys({"format", "description", "units", "matrix"}) &&
                  root.String("format", format) &&
                  (format == kTransformFormat ||
                   root.Fail("format", "'" + format + "' is not " + std::string(kTransformFormat))) &&
                  root.String("units", units) &&
                  (units == "mm" || units == "cm" || units == "m" ||
                   root.Fail("units", "'" + units + "' is not a length unit (mm, cm or m)")) &&
                  ReadMatrix(root, t);
  if (!ok) return reader->error();
  const double to_m = units == "mm" ? 1e-3 : units == "cm" ? 1e-2 : 1.0;
  for (int i = 0; i < 3; ++i) t.m[i][3] *= to_m;
  return t;
}

}  // namespace

Vec3 FrameTransform::Apply(const Vec3& p) const {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
          m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}

// [SECTION] frames ------------------------------------------------------------------------------

Result<FrameTransform> LoadFrameTransform(const std::string& spec) {
  const std::string key = Lower(spec);
  FrameTransform t;
  if (key == "lps") return t;  // the trainer's own frame
  if (key == "ras") {
    t.m[0][0] = -1;
    t.m[1][1] = -1;
    t.name = "ras";
    return t;
  }
  if (spec.empty()) return MakeError(ErrorCode::InvalidArgument, "empty frame (give lps, ras or an irsim-transform/1 JSON file)");
  return LoadTransformFile(spec);
}

namespace {

// [SECTION] units -------------------------------------------------------------------------------

struct Unit {
  const char* name;
  double scale;  // to metres
};
constexpr Unit kUnits[] = {{"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}};

double ScaleOf(const std::string& unit) {
  for (const Unit& u : kUnits)
    if (unit == u.name) return u.scale;
  return 1e-3;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::string Fmt(double v, const char* f = "%.3g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// the vessels' median radius and the extent (box diagonal) of the curves, or of the wall when
// there are no curves (unit: m)
struct Size {
  double radius = 0;  // 0 when no curve has radii
  double extent = 0;
};

Size Measure(const std::vector<const ImportedCurve*>& curves, const TriMesh* wall) {
  Size s;
  std::vector<double> r;
  Aabb box;
  for (const ImportedCurve* c : curves) {
    r.insert(r.end(), c->radius.begin(), c->radius.end());
    for (const Vec3& p : c->points) box.Add(p);
  }
  if (box.Empty() && wall)
    for (const Vec3& p : wall->vertices) box.Add(p);
  s.radius = Median(r);
  if (!box.Empty()) s.extent = Length(box.hi - box.lo);
  return s;
}

// how far (decades) a size read in a unit is from a typical patient's: 3 mm radius, 200 mm extent
double Misfit(const Size& mm_numbers, double unit_in_mm) {
  double d = 0;
  if (mm_numbers.radius > 0) d += std::fabs(std::log10(mm_numbers.radius * 1e3 * unit_in_mm / 3.0));
  if (mm_numbers.extent > 0) d += std::fabs(std::log10(mm_numbers.extent * 1e3 * unit_in_mm / 200.0));
  return d;
}

// the unit that makes sizes read as mm (in metres, as if mm) most like a patient's
const Unit& BestUnit(const Size& as_mm) {
  const Unit* best = &kUnits[0];
  for (const Unit& u : kUnits)
    if (Misfit(as_mm, u.scale / 1e-3) < Misfit(as_mm, best->scale / 1e-3)) best = &u;
  return *best;
}

void Scale(std::vector<Vec3>& pts, double k) {
  for (Vec3& p : pts) p *= k;
}

// the unit for the curves that declare none and the wall, and how it was chosen
UnitsReport ChooseUnits(std::vector<ImportedCurve>& curves, TriMesh* wall, const ImportUnits& units) {
  UnitsReport rep;
  std::vector<ImportedCurve*> undeclared;
  std::map<std::string, int> declared;
  for (ImportedCurve& c : curves) {
    if (c.units.empty()) undeclared.push_back(&c);
    else ++declared[c.units];
  }
  double wall_scale = 1e-3;  // the wall was read as mm
  if (!units.given.empty()) {
    rep.unit = units.given;
    rep.how = "given (--units)";
    wall_scale = units.scale;
  } else if (!undeclared.empty()) {
    std::vector<const ImportedCurve*> view(undeclared.begin(), undeclared.end());
    const Size as_mm = Measure(view, wall);
    const Unit& u = BestUnit(as_mm);
    rep.unit = u.name;
    rep.how = "inferred from the calibres: " +
              (as_mm.radius > 0 ? "median radius " + Fmt(as_mm.radius * 1e3) + ", " : std::string("no radii, ")) + "extent " +
              Fmt(as_mm.extent * 1e3) + " in the files' numbers, a patient's size in " + u.name + " (give --units to override)";
    wall_scale = u.scale;
    for (ImportedCurve* c : undeclared) {
      Scale(c->points, u.scale / 1e-3);
      for (double& r : c->radius) r *= u.scale / 1e-3;
    }
  } else {
    // every curve file declares its unit: the wall is taken to share the most common one
    auto most = std::max_element(declared.begin(), declared.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    rep.unit = most == declared.end() ? "mm" : most->first;
    rep.how = "declared by the centreline files";
    wall_scale = ScaleOf(rep.unit);
  }
  if (wall) Scale(wall->vertices, wall_scale / 1e-3);
  return rep;
}

double Det(const FrameTransform& t) {
  const auto& m = t.m;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// the files' direction of a trainer-frame direction d: R^-1 d (Cramer's rule)
Vec3 ToFileAxes(const FrameTransform& t, const Vec3& d) {
  const auto& m = t.m;
  const double det = Det(t);
  auto col = [&](int k) { return Vec3{m[0][k], m[1][k], m[2][k]}; };
  const Vec3 c0 = col(0), c1 = col(1), c2 = col(2);
  return {Dot(d, Cross(c1, c2)) / det, Dot(c0, Cross(d, c2)) / det, Dot(c0, Cross(c1, d)) / det};
}

std::string AxisName(const Vec3& d) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(d[i]) > std::fabs(d[k])) k = i;
  return std::string(d[k] < 0 ? "-" : "+") + "xyz"[k];
}

// [SECTION] plausibility ------------------------------------------------------------------------

std::vector<std::string> Tokens(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : name + " ") {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      cur += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    } else if (!cur.empty()) {
      out.push_back(cur);
      cur.clear();
    }
  }
  return out;
}

// a neck artery that runs along the body's cranial axis for most of its length: the common and
// internal carotids and the vertebrals, by their usual abbreviations or names. Every word of the
// name must be one of these ("RVA.1", a builder's name for a branch of RVA, and "left ICA
// petrous", a part that runs across, are not such a vessel).
bool RunsCranially(const std::string& name) {
  // "RVA.1" is a name the tree builder made for a branch of the RVA (the right subclavian's arm
  // on stEVE), not the vertebral itself
  if (name.find('.') != std::string::npos) return false;
  static const char* kIds[] = {"CCA", "LCCA", "RCCA", "ICA", "LICA", "RICA", "VA", "LVA", "RVA"};
  static const char* kWords[] = {"LEFT", "RIGHT", "L", "R", "COMMON", "INTERNAL", "CAROTID", "VERTEBRAL", "ARTERY"};
  const auto t = Tokens(name);
  bool vessel = false;
  for (const std::string& w : t) {
    const bool id = std::any_of(std::begin(kIds), std::end(kIds), [&](const char* k) { return w == k; });
    const bool word = std::any_of(std::begin(kWords), std::end(kWords), [&](const char* k) { return w == k; });
    if (!id && !word) return false;
    vessel = vessel || id || w == "VERTEBRAL";
  }
  if (vessel) return true;
  for (size_t i = 0; i + 1 < t.size(); ++i)
    if (t[i] == "COMMON" && t[i + 1] == "CAROTID") return true;
  return false;
}

// "L"/"R" and the vessel without its side ("LCCA" -> L, CCA; "left ICA" -> L, ICA), or side 0
std::pair<char, std::string> Side(const std::string& name) {
  static const char* kPaired[] = {"CCA", "ICA", "ECA", "VA", "SCA", "MCA", "ACA", "PCA"};
  auto t = Tokens(name);
  if (t.empty()) return {0, ""};
  if ((t[0] == "LEFT" || t[0] == "RIGHT") && t.size() > 1) {
    std::string rest;
    for (size_t i = 1; i < t.size(); ++i) rest += (i > 1 ? " " : "") + t[i];
    return {t[0][0], rest};
  }
  if (t.size() == 1 && t[0].size() > 2 && (t[0][0] == 'L' || t[0][0] == 'R'))
    for (const char* p : kPaired)
      if (t[0].substr(1) == p) return {t[0][0], p};
  return {0, ""};
}

double ArcLength(const std::vector<Vec3>& p) {
  double s = 0;
  for (size_t i = 1; i < p.size(); ++i) s += Distance(p[i - 1], p[i]);
  return s;
}

std::string Label(const ImportedCurve& c) { return "'" + c.name + "' (" + c.source + ")"; }

std::string UnitHint(const UnitsReport& units) {
  return units.how.rfind("declared", 0) == 0 ? " (the files declare " + units.unit + ")" : units.how.rfind("given", 0) == 0 ? " (given)" : " (inferred)";
}

Status CheckSizes(const std::vector<ImportedCurve>& curves, const TriMesh* wall, const UnitsReport& units) {
  std::vector<const ImportedCurve*> all;
  for (const ImportedCurve& c : curves) all.push_back(&c);
  const Size s = Measure(all, wall);
  const double unit_m = ScaleOf(units.unit);
  // the unit that would make these numbers a patient's: what to suggest
  const Size numbers_as_mm{s.radius / unit_m * 1e-3, s.extent / unit_m * 1e-3};
  const std::string fix = std::string(BestUnit(numbers_as_mm).name);
  const std::string option = fix != units.unit ? "give --units " + fix : "check the files' unit (--units mm|cm|m)";
  if (s.radius > 0 && !(s.radius >= 0.2e-3 && s.radius <= 25e-3))
    return MakeError(ErrorCode::Invalid, "the vessels' median radius is " + Fmt(s.radius * 1e3) + " mm with the unit " + units.unit +
                                             UnitHint(units) + ": a patient's are 0.2 to 25 mm; " + option);
  if (s.extent > 0 && !(s.extent >= 10e-3 && s.extent <= 2.0))
    return MakeError(ErrorCode::Invalid, "the centrelines span " + Fmt(s.extent * 1e3) + " mm with the unit " + units.unit + UnitHint(units) +
                                             ": a patient's vessels span 10 to 2000 mm; " + option);
  return Ok{};
}

// most centreline points must lie in the wall's box: otherwise the two are in different frames
Status CheckOverlap(const std::vector<ImportedCurve>& curves, const TriMesh& wall, const FrameTransform& frame) {
  Aabb box;
  for (const Vec3& v : wall.vertices) box.Add(v);
  if (box.Empty()) return Ok{};
  const double margin = 0.1 * Length(box.hi - box.lo) + 5e-3;
  size_t in = 0, n = 0;
  Aabb cbox;
  for (const ImportedCurve& c : curves)
    for (const Vec3& p : c.points) {
      ++n;
      cbox.Add(p);
      in += p.x >= box.lo.x - margin && p.x <= box.hi.x + margin && p.y >= box.lo.y - margin && p.y <= box.hi.y + margin &&
            p.z >= box.lo.z - margin && p.z <= box.hi.z + margin;
    }
  if (n == 0 || in * 2 >= n) return Ok{};
  auto mm = [](const Aabb& b) {
    char t[160];
    std::snprintf(t, sizeof t, "(%.0f, %.0f, %.0f)..(%.0f, %.0f, %.0f) mm", b.lo.x * 1e3, b.lo.y * 1e3, b.lo.z * 1e3, b.hi.x * 1e3,
                  b.hi.y * 1e3, b.hi.z * 1e3);
    return std::string(t);
  };
  return MakeError(ErrorCode::Invalid, "only " + Fmt(100.0 * static_cast<double>(in) / static_cast<double>(n), "%.0f") +
                                           " % of the centreline points lie in the wall's box (wall " + mm(box) + ", centrelines " + mm(cbox) +
                                           ", frame " + frame.name +
                                           "): the wall and the centrelines are not in the same frame or unit; check --frame (a curve "
                                           "file's declared LPS/RAS against the wall's) and --units");
}

Status CheckNamedAxes(const std::vector<ImportedCurve>& curves, const FrameTransform& frame) {
  for (const ImportedCurve& c : curves) {
    if (c.points.size() < 2 || !RunsCranially(c.name) || ArcLength(c.points) < 40e-3) continue;
    const Vec3 d = c.points.back() - c.points.front();
    if (Length(d) < 20e-3 || std::fabs(d.z) >= 0.5 * Length(d)) continue;
    const std::string axis = AxisName(ToFileAxes(frame, d));
    return MakeError(ErrorCode::Invalid, Label(c) + " runs " + Fmt(Length(d) * 1e3, "%.0f") + " mm from its start to its end mostly along the files' " +
                                             axis + " axis (frame " + frame.name +
                                             "), not along the patient's cranial axis +z as a neck artery does: the files' axes are not the "
                                             "patient's; give --frame TRANSFORM.json whose matrix maps the files' " + axis +
                                             " to +z (docs/import.md)");
  }
  return Ok{};
}

Status CheckSides(const std::vector<ImportedCurve>& curves, const FrameTransform& frame) {
  std::map<std::string, std::pair<const ImportedCurve*, const ImportedCurve*>> pairs;  // vessel -> (left, right)
  for (const ImportedCurve& c : curves) {
    const auto [side, vessel] = Side(c.name);
    if (side == 'L') pairs[vessel].first = &c;
    if (side == 'R') pairs[vessel].second = &c;
  }
  auto mean_x = [](const ImportedCurve& c) {
    double x = 0;
    for (const Vec3& p : c.points) x += p.x;
    return c.points.empty() ? 0.0 : x / static_cast<double>(c.points.size());
  };
  for (const auto& [vessel, lr] : pairs) {
    if (!lr.first || !lr.second) continue;
    const double gap = mean_x(*lr.second) - mean_x(*lr.first);  // > 0: the right one lies on the patient's left
    if (gap <= 5e-3) continue;
    return MakeError(ErrorCode::Invalid, Label(*lr.first) + " lies " + Fmt(gap * 1e3, "%.0f") + " mm to the patient's right of " + Label(*lr.second) +
                                             " (frame " + frame.name + ", +x is the patient's left): the files' left-right axis is "
                                             "reversed; give --frame ras if they are RAS, or a TRANSFORM.json that negates it (docs/import.md)");
  }
  return Ok{};
}

}  // namespace

Result<UnitsReport> BringToTrainerFrame(std::vector<ImportedCurve>& curves, TriMesh* wall, const ImportUnits& units,
                                        const FrameTransform& frame) {
  UnitsReport rep = ChooseUnits(curves, wall, units);
  const std::string base = frame.name == "ras" ? "ras" : "lps";  // a transform file maps LPS input
  for (ImportedCurve& c : curves) {
    if (c.frame.empty() || c.frame == base) continue;
    for (Vec3& p : c.points) p = {-p.x, -p.y, p.z};  // LPS <-> RAS
    ++rep.curves_reframed;
  }
  for (ImportedCurve& c : curves)
    for (Vec3& p : c.points) p = frame.Apply(p);
  if (wall) {
    for (Vec3& v : wall->vertices) v = frame.Apply(v);
    if (Det(frame) < 0) {
      rep.mirrored = true;  // a mirror turns every face inside out: turn them back
      for (auto& t : wall->triangles) std::swap(t[1], t[2]);
    }
  }
  return rep;
}

Status CheckImportPlausible(const std::vector<ImportedCurve>& curves, const TriMesh* wall, const FrameTransform& frame,
                            const UnitsReport& units) {
  if (auto s = CheckSizes(curves, wall, units); !s) return s;
  if (wall)
    if (auto s = CheckOverlap(curves, *wall, frame); !s) return s;
  if (auto s = CheckNamedAxes(curves, frame); !s) return s;
  return CheckSides(curves, frame);
}

Status CheckCranialDirection(const VesselTreeDesc& tree, const FrameTransform& frame) {
  for (const SegmentDesc& s : tree.segments) {
    if (s.points.size() < 2 || !RunsCranially(s.name)) continue;
    const Vec3 d = (s.points.back().p_mm - s.points.front().p_mm) * kMm;
    double len = 0;
    for (size_t i = 1; i < s.points.size(); ++i) len += Distance(s.points[i - 1].p_mm, s.points[i].p_mm) * kMm;
    if (len < 40e-3 || !(d.z < -0.3 * Length(d))) continue;
    const std::string axis = AxisName(ToFileAxes(frame, Vec3{0, 0, 1}));
    return MakeError(ErrorCode::Invalid, "'" + s.name + "' runs caudally: its distal end lies " + Fmt(-d.z * 1e3, "%.0f") +
                                             " mm below its start (frame " + frame.name +
                                             ", +z cranial), so the cranial axis points down the aorta; the files' " + axis +
                                             " axis points to the feet: give --frame TRANSFORM.json that maps it to -z (docs/import.md)");
  }
  return Ok{};
}

}  // namespace sim
