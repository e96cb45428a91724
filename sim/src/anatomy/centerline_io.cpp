// Centreline curves from the field's files (issue 27): VMTK / VTK PolyData (`.vtp`, legacy
// `.vtk`: one curve per line cell, the radius from `MaximumInscribedSphereRadius` or `Radius`),
// 3D Slicer markup curves (`.mrk.json`: control points, the `Radius` measurement, the declared
// coordinateSystem and coordinateUnits) and the trainer's own anatomy JSON (one curve per
// segment). A directory reads every such file in it, sorted by name.
//
// Curve names: a markup's own name when it has one, else the file's name without `.mrk.json` and
// without a leading `cl_` / `centerline_` / `centreline_` (stEVE's `cl_LCCA.mrk.json` is `LCCA`);
// a name that is only a number (`cl_3`) is an order, not a vessel, and the tree builder treats it
// so. VTK line cells have no names.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "anatomy/vtk_io.h"
#include "sim/anatomy.h"
#include "sim/anatomy_import.h"
#include "sim/json_reader.h"

namespace sim {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && Lower(s.substr(s.size() - tail.size())) == tail;
}

enum class Kind { Vtp, LegacyVtk, Markups, TrainerJson, Unknown };

Kind KindOf(const std::string& path) {
  if (EndsWith(path, ".vtp")) return Kind::Vtp;
  if (EndsWith(path, ".vtk")) return Kind::LegacyVtk;
  if (EndsWith(path, ".mrk.json")) return Kind::Markups;
  if (EndsWith(path, ".json")) return Kind::TrainerJson;
  return Kind::Unknown;
}

Error Invalid(const std::string& where, const std::string& what) { return MakeError(ErrorCode::Invalid, where + ": " + what); }

// a radius value as read: positive and finite, or the point that is not
Status CheckRadius(double r, const std::string& where, size_t point) {
  if (!std::isfinite(r) || !(r > 0))
    return Invalid(where, "point " + std::to_string(point) + " has radius " + FormatNumber(r) + ": a radius must be positive and finite");
  return Ok{};
}

// [SECTION] VTK PolyData -----------------------------------------------------------------------

const vtk::Array* RadiusArray(const vtk::PolyData& pd) {
  for (const char* want : {"maximuminscribedsphereradius", "radius"})
    for (const vtk::Array& a : pd.point_data)
      if (Lower(a.name) == want) return &a;
  return nullptr;
}

Result<std::vector<ImportedCurve>> CurvesFromPolyData(const vtk::PolyData& pd, const std::string& path, const ImportUnits& units) {
  if (pd.lines.empty()) {
    if (!pd.polys.empty())
      return Invalid(path, "has no line cells but " + std::to_string(pd.polys.size()) +
                               " polygons: it is a surface; give it as --wall, and its centrelines (VMTK's vmtkcenterlines, "
                               "Slicer's Extract Centerline) as --centerlines");
    return Invalid(path, "has no line cells (polylines): it holds no centreline");
  }
  const vtk::Array* radius = RadiusArray(pd);
  if (radius) {
    if (radius->components != 1)
      return Invalid(radius->where, "has " + std::to_string(radius->components) + " components; a radius has 1");
    if (radius->values.size() != pd.points.size())
      return Invalid(radius->where, "holds " + std::to_string(radius->values.size()) + " radii for " + std::to_string(pd.points.size()) +
                                        " points (a radius array has one value per point)");
  }
  std::vector<ImportedCurve> out;
  for (size_t k = 0; k < pd.lines.size(); ++k) {
    ImportedCurve c;
    c.source = path + ": line cell " + std::to_string(k);
    for (int64_t i : pd.lines[k]) {
      c.points.push_back(pd.points[static_cast<size_t>(i)] * units.scale);
      if (radius) {
        const double r = radius->values[static_cast<size_t>(i)];
        if (auto s = CheckRadius(r, radius->where, static_cast<size_t>(i)); !s) return s.error();
        c.radius.push_back(r * units.scale);
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

// [SECTION] Slicer markups ---------------------------------------------------------------------

constexpr NumberSpec kCoordinate{.what = "coordinate", .min = -1e7, .max = 1e7};
constexpr NumberSpec kMarkupRadius{.what = "radius", .min = 0, .max = 1e6, .min_open = true};

std::string NameFromFile(const std::string& path) {
  std::string stem = fs::path(path).filename().string();
  for (const char* tail : {".mrk.json", ".json", ".vtp", ".vtk"})
    if (EndsWith(stem, tail)) {
      stem.resize(stem.size() - std::string(tail).size());
      break;
    }
  for (const char* head : {"cl_", "cl-", "centerline_", "centreline_", "centerline-", "centreline-"}) {
    const std::string h(head);
    if (stem.size() > h.size() && Lower(stem.substr(0, h.size())) == h) return stem.substr(h.size());
  }
  return stem;
}

bool UnitScale(const std::string& unit, double& scale) {
  const std::string u = Lower(unit);
  if (u == "mm") scale = 1e-3;
  else if (u == "cm") scale = 1e-2;
  else if (u == "m") scale = 1;
  else if (u == "um") scale = 1e-6;
  else return false;
  return true;
}

// one curve markup: its control points (undefined ones skipped), its Radius measurement
bool ReadMarkup(const JsonNode& m, const std::string& path, size_t index, bool named_by_file, const ImportUnits& units,
                ImportedCurve& c) {
  std::string system = "LPS", unit = "mm", name;
  JsonNode points, measures;
  if (!m.String("coordinateSystem", system, Need::Optional) || !m.String("coordinateUnits", unit, Need::Optional) ||
      !m.String("name", name, Need::Optional) || !m.Array("controlPoints", points) ||
      !m.Array("measurements", measures, Need::Optional))
    return false;
  const std::string sys = Lower(system);
  if (sys != "lps" && sys != "ras") return m.Fail("coordinateSystem", "'" + system + "' is not LPS or RAS");
  double file_scale = 1e-3;
  if (!UnitScale(unit, file_scale)) return m.Fail("coordinateUnits", "'" + unit + "' is not a length unit (mm, cm, m, um)");
  const double scale = units.given.empty() ? file_scale : units.scale;  // --units overrides a declaration
  c.frame = sys;
  if (units.given.empty()) c.units = Lower(unit);
  c.name = !name.empty() ? name : named_by_file ? NameFromFile(path) : NameFromFile(path) + " " + std::to_string(index + 1);
  c.source = path + (named_by_file ? std::string() : ": markups[" + std::to_string(index) + "]");
  // the Radius measurement: one value per control point
  JsonNode radius;
  for (size_t k = 0; k < measures.size(); ++k) {
    const JsonNode meas = measures.At(k);
    std::string mname;
    if (!meas.ExpectObject() || !meas.String("name", mname, Need::Optional)) return false;
    if (Lower(mname) != "radius") continue;
    if (!meas.Array("controlPointValues", radius, Need::Optional)) return false;
    if (radius.present() && radius.size() != points.size())
      return radius.Fail("holds " + std::to_string(radius.size()) + " radii for " + std::to_string(points.size()) +
                         " control points (one value per control point)");
    break;
  }
  for (size_t i = 0; i < points.size(); ++i) {
    const JsonNode p = points.At(i);
    std::string status = "defined";
    JsonNode pos;
    if (!p.ExpectObject() || !p.String("positionStatus", status, Need::Optional)) return false;
    if (status == "undefined" || status == "missing") continue;  // placed later in Slicer, or never
    if (!p.Array("position", pos)) return false;
    if (pos.size() != 3) return pos.Fail("must be [x, y, z], got " + std::to_string(pos.size()) + " numbers");
    Vec3 v;
    if (!pos.Number(size_t{0}, kCoordinate, v.x) || !pos.Number(1, kCoordinate, v.y) || !pos.Number(2, kCoordinate, v.z)) return false;
    c.points.push_back(v * scale);
    if (radius.present()) {
      double r = 0;
      if (!radius.Number(i, kMarkupRadius, r)) return false;
      c.radius.push_back(r * scale);
    }
  }
  if (c.points.empty()) return points.Fail("has no defined control point");
  return true;
}

Result<std::vector<ImportedCurve>> ReadMarkups(const std::string& path, const ImportUnits& units, bool in_directory) {
  auto reader = JsonReader::Load(path);
  if (!reader) return reader.error();
  JsonNode root = reader->Root(), markups;
  if (!root.ExpectObject() || !root.Array("markups", markups)) return reader->error();
  // the curves of the file; other markups (Slicer's endpoint fiducials) are skipped in a folder
  std::vector<size_t> curves;
  for (size_t k = 0; k < markups.size(); ++k) {
    const JsonNode m = markups.At(k);
    std::string type;
    if (!m.ExpectObject() || !m.String("type", type)) return reader->error();
    if (type == "Curve" || type == "OpenCurve") curves.push_back(k);
    else if (!in_directory) {
      m.Fail("type", "'" + type + "' is not a curve (Curve): a centreline is a markup curve");
      return reader->error();
    }
  }
  std::vector<ImportedCurve> out;
  for (size_t k : curves) {
    ImportedCurve c;
    if (!ReadMarkup(markups.At(k), path, k, curves.size() == 1, units, c)) return reader->error();
    out.push_back(std::move(c));
  }
  return out;
}

// [SECTION] the trainer's own JSON -------------------------------------------------------------

Result<std::vector<ImportedCurve>> ReadTrainerJson(const std::string& path) {
  auto tree = LoadAnatomyFile(path);
  if (!tree) return tree.error();
  std::vector<ImportedCurve> out;
  for (size_t i = 0; i < tree->segments.size(); ++i) {
    const SegmentDesc& s = tree->segments[i];
    ImportedCurve c;
    c.name = s.name;
    c.source = path + ": $.segments[" + std::to_string(i) + "]";
    c.frame = "lps";  // the trainer's frame
    c.units = "mm";  // points_mm
    for (const CenterlinePoint& p : s.points) {
      c.points.push_back(p.p_mm * kMm);
      c.radius.push_back(p.radius_mm * kMm);
    }
    out.push_back(std::move(c));
  }
  return out;
}

// a plain .json in a folder is a centreline file only if it is an anatomy (not a names map or a
// transform kept beside the curves)
bool LooksLikeAnatomy(const std::string& path) {
  auto text = ReadContentFile(path);
  return text && (text->find("\"segments\"") != std::string::npos || text->find("irsim-anatomy/1") != std::string::npos);
}

Result<std::vector<ImportedCurve>> ReadOne(const std::string& path, const ImportUnits& units, bool in_directory) {
  switch (KindOf(path)) {
    case Kind::Vtp: {
      auto pd = vtk::ReadVtp(path);
      if (!pd) return pd.error();
      return CurvesFromPolyData(pd.value(), path, units);
    }
    case Kind::LegacyVtk: {
      auto pd = vtk::ReadLegacyVtk(path);
      if (!pd) return pd.error();
      return CurvesFromPolyData(pd.value(), path, units);
    }
    case Kind::Markups: return ReadMarkups(path, units, in_directory);
    case Kind::TrainerJson: return ReadTrainerJson(path);
    case Kind::Unknown: break;
  }
  return MakeError(ErrorCode::InvalidArgument,
                   path + ": unknown centreline format (.vtp, .vtk, .mrk.json, or the trainer's anatomy .json)");
}

}  // namespace

Result<std::vector<ImportedCurve>> ReadCenterlines(const std::string& path, const ImportUnits& units) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return ReadOne(path, units, false);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string p = e.path().string();
    if (!e.is_regular_file(ec) || KindOf(p) == Kind::Unknown) continue;
    if (KindOf(p) == Kind::TrainerJson && !LooksLikeAnatomy(p)) continue;
    files.push_back(p);
  }
  if (ec) return MakeError(ErrorCode::Io, path + ": cannot list the folder (" + ec.message() + ")");
  if (files.empty())
    return MakeError(ErrorCode::NotFound, path + ": no centreline files in the folder (.vtp, .vtk, .mrk.json, or an anatomy .json)");
  std::sort(files.begin(), files.end());
  std::vector<ImportedCurve> out;
  for (const std::string& f : files) {
    auto curves = ReadOne(f, units, true);
    if (!curves) return curves.error();
    for (auto& c : curves.value()) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace sim
