// Analytic lumen of a generated (or authored) vessel tree: the union of round cones along each
// segment's lesion-shaped lumen polyline, with smooth fillets where a branch leaves its parent
// and where an aneurysm dome meets its vessel. Private to sim.
#pragma once

#include <vector>

#include "sim/anatomy.h"
#include "sim/lumen.h"

namespace sim {

/// A lumen primitive: a round cone between spheres (a, ra) and (b, rb); a sphere when a == b.
struct LumenPrimitive {
  Vec3 a, b;
  Real ra = 0, rb = 0;
  int segment = -1;
  /// Smooth-union partner segment (the parent for a branch's first cones, the vessel for an
  /// aneurysm dome), or -1; blend is the fillet radius (unit: m).
  int blend_with = -1;
  Real blend = 0;
};

/// What RoundConeDistance needs of a primitive besides its ends, computed once (axis, length,
/// the side line's slope).
struct ConeConstants {
  Vec3 u;
  Real l = 0, st = 0, ct = 0;
  bool sphere = false;  // a sphere, or one end sphere swallows the other
};
ConeConstants MakeConeConstants(const LumenPrimitive& c);

class TreeLumen final : public LumenQuery {
 public:
  explicit TreeLumen(std::vector<LumenPrimitive> prims);
  LumenSample Query(const Vec3& p, LumenCache* cache) const override;
  Aabb Bounds() const override { return bounds_; }
  bool Prepare(const Vec3& center, Real radius, LumenCache* cache) const override;
  const std::vector<LumenPrimitive>& primitives() const { return prims_; }

 private:
  struct Node {
    Aabb box;
    Real max_radius = 0;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf range in order_
  };
  int Build(int first, int count);
  // lower bound of the signed distance of anything in the node
  Real NodeBound(const Node& n, const Vec3& p) const;
  // every primitive whose distance may be <= threshold, into ids; returns the count (may exceed cap)
  int Collect(const Vec3& p, Real threshold, int32_t* ids, int cap) const;
  Real Nearest(const Vec3& p) const;
  LumenSample Evaluate(const Vec3& p, const int32_t* ids, int count) const;

  std::vector<LumenPrimitive> prims_;
  std::vector<Aabb> prim_box_;
  std::vector<ConeConstants> cones_;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
  Aabb bounds_;
  std::vector<int> partner_first_, partners_;  // fillet partners of each primitive (CSR)
  Real max_blend_ = 0;  // 1.25 x the largest fillet radius: how far a fillet reaches (unit: m)
};

/// Builds the lesion-shaped lumen polylines of every segment (SegmentGeometry::lumen_*) and the
/// primitives of the tree's analytic lumen.
std::vector<LumenPrimitive> BuildLumenPrimitives(const VesselTreeDesc& tree, std::vector<SegmentGeometry>& segments);

/// Signed distance of p to a round cone, with its gradient (unit outward direction).
Real RoundConeDistance(const LumenPrimitive& c, const Vec3& p, Vec3* grad);
Real RoundConeDistance(const LumenPrimitive& c, const ConeConstants& k, const Vec3& p, Vec3* grad);

}  // namespace sim
