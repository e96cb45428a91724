// A densely sampled copy of a vessel tree, as a CT pipeline's centreline would be (one point per
// 0.1-0.5 mm): every centreline piece split into equal parts, points and radii interpolated
// linearly. The lumen is unchanged by this (a round cone is the union of the spheres
// interpolated between its end spheres, and the pieces' side lines are the cone's), so the
// dense tree's lumen must answer as the original's within rounding.
#pragma once

#include <cstddef>

#include "sim/anatomy_desc.h"

namespace simtest {

/// Number of centreline points of all segments.
inline size_t CountPoints(const sim::VesselTreeDesc& tree) {
  size_t n = 0;
  for (const sim::SegmentDesc& s : tree.segments) n += s.points.size();
  return n;
}

/// `tree` with every centreline piece split into `parts` equal parts (parts >= 1).
inline sim::VesselTreeDesc Densify(const sim::VesselTreeDesc& tree, int parts) {
  sim::VesselTreeDesc out = tree;
  for (sim::SegmentDesc& s : out.segments) {
    const std::vector<sim::CenterlinePoint> src = s.points;
    s.points.clear();
    s.points.reserve((src.size() - 1) * parts + 1);
    for (size_t k = 0; k + 1 < src.size(); ++k) {
      for (int j = 0; j < parts; ++j) {
        const double w = double(j) / parts;
        s.points.push_back({src[k].p_mm * (1 - w) + src[k + 1].p_mm * w,
                            src[k].radius_mm * (1 - w) + src[k + 1].radius_mm * w});
      }
    }
    s.points.push_back(src.back());
  }
  return out;
}

/// The smallest split that gives `tree` at least `points` centreline points.
inline int PartsFor(const sim::VesselTreeDesc& tree, size_t points) {
  const size_t n = CountPoints(tree), pieces = n - tree.segments.size();
  int parts = 1;
  while (n + pieces * (parts - 1) < points) ++parts;
  return parts;
}

}  // namespace simtest
