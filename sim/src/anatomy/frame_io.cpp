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
#include <cctype>
#include <cmath>
#include <string>

#include "sim/anatomy_import.h"
#include "sim/json_reader.h"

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

}  // namespace sim
