// Polyline queries shared by the contrast transport and the intubation check. Private to sim.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/types.h"

namespace sim {

/// Arc length along the polyline `c` of its point closest to `p` (unit: m): the projection on
/// its edges, not the nearest vertex (vertices lie millimetres apart). Allocation-free.
inline Real ProjectArc(const std::vector<Vec3>& c, const Vec3& p) {
  Real best = 1e300, best_s = 0, acc = 0;
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    const Vec3 e = c[i + 1] - c[i];
    const Real l2 = LengthSq(e), l = std::sqrt(l2);
    const Real t = l2 > 0 ? std::clamp(Dot(p - c[i], e) / l2, 0.0, 1.0) : 0.0;
    const Real dd = LengthSq(c[i] + e * t - p);
    if (dd < best) {
      best = dd;
      best_s = acc + t * l;
    }
    acc += l;
  }
  return best_s;
}

}  // namespace sim
