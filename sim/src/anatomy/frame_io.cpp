// TEMPORARY (h-drr): a minimal LoadFrameTransform until h-import's lands; replaced at merge by
// h-import's frame_io.cpp (the same declarations in sim/anatomy_import.h).
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "sim/anatomy_import.h"

namespace sim {

Vec3 FrameTransform::Apply(const Vec3& p) const {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3], m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}

Result<FrameTransform> LoadFrameTransform(const std::string& spec) {
  FrameTransform t;
  if (spec == "lps") return t;
  if (spec == "ras") {
    t.m[0][0] = t.m[1][1] = -1;
    t.name = "ras";
    return t;
  }
  std::ifstream in(spec);
  if (!in) return MakeError(ErrorCode::NotFound, "transform " + spec + ": no such file (or give lps or ras)");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return MakeError(ErrorCode::Parse, "transform " + spec + ": not JSON");
  if (j.value("format", "") != "irsim-transform/1")
    return MakeError(ErrorCode::Invalid, "transform " + spec + ": format must be \"irsim-transform/1\"");
  const std::string units = j.value("units", "mm");
  const double scale = units == "mm" ? 1e-3 : units == "cm" ? 1e-2 : units == "m" ? 1.0 : 0.0;
  if (scale == 0) return MakeError(ErrorCode::Invalid, "transform " + spec + ": units must be mm, cm or m");
  const auto& mat = j["matrix"];
  if (!mat.is_array() || mat.size() != 4) return MakeError(ErrorCode::Invalid, "transform " + spec + ": matrix must be 4x4");
  for (int r = 0; r < 4; ++r) {
    if (!mat[r].is_array() || mat[r].size() != 4) return MakeError(ErrorCode::Invalid, "transform " + spec + ": matrix must be 4x4");
    for (int c = 0; c < 4; ++c) {
      if (!mat[r][c].is_number()) return MakeError(ErrorCode::Invalid, "transform " + spec + ": matrix must hold numbers");
      t.m[r][c] = mat[r][c].get<double>() * (c == 3 && r < 3 ? scale : 1.0);
    }
  }
  if (t.m[3][0] != 0 || t.m[3][1] != 0 || t.m[3][2] != 0 || t.m[3][3] != 1)
    return MakeError(ErrorCode::Invalid, "transform " + spec + ": the last row must be 0 0 0 1");
  t.name = spec;
  return t;
}

}  // namespace sim
