// Vessel-tree bookkeeping and validation. Messages name the JSON path of the offending field,
// with the same indices as the anatomy file, so an author can find it.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "sim/anatomy.h"

namespace sim {

int FindSegment(const VesselTreeDesc& tree, const std::string& name) {
  for (size_t i = 0; i < tree.segments.size(); ++i)
    if (tree.segments[i].name == name) return static_cast<int>(i);
  return -1;
}

Real SegmentLengthMm(const SegmentDesc& s) {
  Real len = 0;
  for (size_t i = 1; i < s.points.size(); ++i) len += Distance(s.points[i].p_mm, s.points[i - 1].p_mm);
  return len;
}

Real SegmentMeanRadiusMm(const SegmentDesc& s) {
  // length-weighted mean of the radius along the centreline
  Real len = 0, acc = 0;
  for (size_t i = 1; i < s.points.size(); ++i) {
    const Real l = Distance(s.points[i].p_mm, s.points[i - 1].p_mm);
    len += l;
    acc += l * 0.5 * (s.points[i].radius_mm + s.points[i - 1].radius_mm);
  }
  if (len <= 0) return s.points.empty() ? 0 : s.points[0].radius_mm;
  return acc / len;
}

// distance from p to the parent's centreline polyline and the parent's radius there (unit: mm)
static void NearestOnCentreline(const SegmentDesc& parent, const Vec3& p, Real& distance, Real& radius) {
  distance = 1e300;
  radius = 0;
  const auto& c = parent.points;
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    const Vec3 ab = c[i + 1].p_mm - c[i].p_mm;
    const Real l2 = Dot(ab, ab);
    const Real w = l2 > 0 ? std::clamp(Dot(p - c[i].p_mm, ab) / l2, 0.0, 1.0) : 0;
    const Real d = Distance(p, c[i].p_mm + ab * w);
    if (d < distance) distance = d, radius = c[i].radius_mm * (1 - w) + c[i + 1].radius_mm * w;
  }
}

Real OstiumArcMm(const VesselTreeDesc& tree, int segment) {
  if (segment < 0 || segment >= static_cast<int>(tree.segments.size())) return 0;
  const SegmentDesc& g = tree.segments[segment];
  const int pi = g.parent.empty() ? -1 : FindSegment(tree, g.parent);
  if (pi < 0 || g.points.empty()) return 0;
  const SegmentDesc& p = tree.segments[pi];
  // a continuation starts at its parent's end: its ostium is its start
  if (p.points.empty() || Distance(g.points.front().p_mm, p.points.back().p_mm) <= 1e-6) return 0;
  // the first crossing of the parent's wall (outside minus inside changes sign), interpolated
  // between the two centreline points around it
  Real arc = 0, prev_excess = 0;
  for (size_t i = 0; i < g.points.size(); ++i) {
    const Real step = i > 0 ? Distance(g.points[i].p_mm, g.points[i - 1].p_mm) : 0;
    Real d, r;
    NearestOnCentreline(p, g.points[i].p_mm, d, r);
    const Real excess = d - r;
    if (excess >= 0) {
      if (i == 0) return 0;  // it starts on the parent's wall or outside it
      return arc + step * (-prev_excess / (excess - prev_excess));
    }
    arc += step;
    prev_excess = excess;
  }
  return arc;  // never leaves the parent (a degenerate tree): all of it is inside
}

Real SegmentLengthBeyondOstiumMm(const VesselTreeDesc& tree, int segment) {
  if (segment < 0 || segment >= static_cast<int>(tree.segments.size())) return 0;
  return std::max(0.0, SegmentLengthMm(tree.segments[segment]) - OstiumArcMm(tree, segment));
}

static Error Invalid(const std::string& where, const std::string& path, const std::string& reason) {
  return MakeError(ErrorCode::Invalid, where + ": $." + path + ": " + reason);  // JSONPath, as JsonReader
}

static std::string Quote(const std::string& s) { return "'" + s + "'"; }

static Status ValidateLesion(const VesselTreeDesc& tree, const LesionDesc& l, const std::string& path,
                             const std::string& where) {
  if (l.id.empty()) return Invalid(where, path + ".id", "empty lesion id");
  const int seg = FindSegment(tree, l.segment);
  if (seg < 0) return Invalid(where, path + ".segment", "unknown segment " + Quote(l.segment));
  const Real seg_len = SegmentLengthMm(tree.segments[seg]);
  if (!(l.position >= 0 && l.position <= 1))
    return Invalid(where, path + ".position", "must be a fraction of the segment's length in [0, 1]");
  switch (l.kind) {
    case LesionKind::Stenosis:
      if (!(l.percent_diameter > 0 && l.percent_diameter < 100))
        return Invalid(where, path + ".percent_diameter", "a stenosis narrows the diameter by more than 0 and less than 100 %");
      if (!(l.eccentricity >= 0 && l.eccentricity <= 1))
        return Invalid(where, path + ".eccentricity", "must be in [0, 1]");
      [[fallthrough]];
    case LesionKind::Occlusion:
      if (!(l.length_mm > 0))
        return Invalid(where, path + ".length_mm", "must be positive");
      if (l.length_mm >= seg_len)
        return Invalid(where, path + ".length_mm",
                       "lesion is longer than its segment " + Quote(l.segment) + " (" + std::to_string(seg_len) + " mm)");
      break;
    case LesionKind::Aneurysm:
      if (!(l.neck_mm > 0)) return Invalid(where, path + ".neck_mm", "must be positive");
      if (!(l.dome_mm > 0)) return Invalid(where, path + ".dome_mm", "must be positive");
      if (l.neck_mm > l.dome_mm) return Invalid(where, path + ".neck_mm", "neck is wider than the dome");
      break;
  }
  if (!std::isfinite(l.angle_deg)) return Invalid(where, path + ".angle_deg", "not a finite number");
  return Ok{};
}

static Status ValidateLesions(const VesselTreeDesc& tree, const std::vector<LesionDesc>& lesions,
                              const std::string& path, const std::string& where) {
  std::set<std::string> ids;
  for (size_t i = 0; i < lesions.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    if (auto s = ValidateLesion(tree, lesions[i], p, where); !s) return s;
    if (!ids.insert(lesions[i].id).second) return Invalid(where, p + ".id", "duplicate lesion id " + Quote(lesions[i].id));
  }
  return Ok{};
}

Status ValidateTree(const VesselTreeDesc& tree, const std::string& where) {
  if (tree.name.empty()) return Invalid(where, "name", "empty anatomy name");
  if (tree.segments.empty()) return Invalid(where, "segments", "no segments");
  std::map<std::string, int> index;
  for (size_t i = 0; i < tree.segments.size(); ++i) {
    const SegmentDesc& s = tree.segments[i];
    const std::string p = "segments[" + std::to_string(i) + "]";
    if (s.name.empty()) return Invalid(where, p + ".name", "empty segment name");
    if (!index.emplace(s.name, static_cast<int>(i)).second)
      return Invalid(where, p + ".name", "duplicate segment name " + Quote(s.name));
  }
  // roots, parents, joins
  for (size_t i = 0; i < tree.segments.size(); ++i) {
    const SegmentDesc& s = tree.segments[i];
    const std::string p = "segments[" + std::to_string(i) + "] (" + Quote(s.name) + ")";
    if (s.parent.empty()) {
      if (i != 0) return Invalid(where, p + ".parent", "only the first segment (the access vessel) may have no parent");
    } else {
      if (i == 0) return Invalid(where, p + ".parent", "the first segment is the access vessel and must have no parent");
      if (!index.count(s.parent)) return Invalid(where, p + ".parent", "unknown parent " + Quote(s.parent));
      if (s.parent == s.name) return Invalid(where, p + ".parent", "a segment cannot be its own parent");
    }
    if (!s.joins.empty()) {
      if (!index.count(s.joins)) return Invalid(where, p + ".joins", "unknown segment " + Quote(s.joins));
      if (s.joins == s.name) return Invalid(where, p + ".joins", "a segment cannot join itself");
    }
    if (s.points.size() < 2) return Invalid(where, p + ".points_mm", "needs at least 2 points");
    for (size_t k = 0; k < s.points.size(); ++k) {
      const CenterlinePoint& c = s.points[k];
      const std::string pk = p + ".points_mm[" + std::to_string(k) + "]";
      if (!IsFinite(c.p_mm)) return Invalid(where, pk, "position is not finite");
      if (!std::isfinite(c.radius_mm) || c.radius_mm <= 0)
        return Invalid(where, pk + "[3]", "radius must be positive, got " + std::to_string(c.radius_mm));
      if (k > 0 && Distance(c.p_mm, s.points[k - 1].p_mm) <= 1e-9)
        return Invalid(where, pk, "repeats the previous point");
    }
    if (!(s.rupture_force_N > 0)) return Invalid(where, p + ".rupture_force_N", "must be positive");
    if (!(s.warning_force_N > 0 && s.warning_force_N <= s.rupture_force_N))
      return Invalid(where, p + ".warning_force_N", "must be positive and at most rupture_force_N");
    if (!(s.flow_share > 0 && s.flow_share <= 1)) return Invalid(where, p + ".flow_share", "must be in (0, 1]");
    if (!(s.mean_velocity_m_s >= 0 && std::isfinite(s.mean_velocity_m_s)))
      return Invalid(where, p + ".mean_velocity_m_s", "must be a non-negative number");
  }
  // cycles: walking up from any segment must reach the root within N steps
  const int n = static_cast<int>(tree.segments.size());
  for (int i = 0; i < n; ++i) {
    int cur = i, steps = 0;
    while (!tree.segments[cur].parent.empty()) {
      cur = index[tree.segments[cur].parent];
      if (++steps > n)
        return Invalid(where, "segments[" + std::to_string(i) + "] (" + Quote(tree.segments[i].name) + ").parent",
                       "parent links form a cycle and never reach the access vessel");
    }
  }
  if (auto s = ValidateLesions(tree, tree.lesions, "lesions", where); !s) return s;
  std::set<std::string> preset_names;
  for (size_t i = 0; i < tree.presets.size(); ++i) {
    const std::string p = "presets[" + std::to_string(i) + "]";
    if (tree.presets[i].name.empty()) return Invalid(where, p + ".name", "empty preset name");
    if (!preset_names.insert(tree.presets[i].name).second)
      return Invalid(where, p + ".name", "duplicate preset name " + Quote(tree.presets[i].name));
    if (auto s = ValidateLesions(tree, tree.presets[i].lesions, p + ".lesions", where); !s) return s;
  }
  return Ok{};
}

Result<VesselTreeDesc> ApplyPreset(const VesselTreeDesc& tree, const std::string& preset) {
  for (const LesionPreset& p : tree.presets) {
    if (p.name != preset) continue;
    VesselTreeDesc out = tree;
    for (const LesionDesc& l : p.lesions) out.lesions.push_back(l);
    if (auto s = ValidateTree(out, tree.name + ":" + preset); !s) return s.error();
    return out;
  }
  std::string known;
  for (const LesionPreset& p : tree.presets) known += (known.empty() ? "" : ", ") + p.name;
  return MakeError(ErrorCode::NotFound, "anatomy '" + tree.name + "' has no lesion preset '" + preset +
                                            "' (presets: " + (known.empty() ? "none" : known) + ")");
}

}  // namespace sim
