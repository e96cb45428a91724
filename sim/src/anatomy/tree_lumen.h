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
  /// Fillet partner lists are stored while they hold at most `max_partner_ids` ids in all (a
  /// densely sampled vessel would need millions); past that each partner search walks the BVH.
  /// Either way a query gives the same result, bit for bit.
  static constexpr size_t kMaxPartnerIds = 1 << 20;
  explicit TreeLumen(std::vector<LumenPrimitive> prims, size_t max_partner_ids = kMaxPartnerIds);
  LumenSample Query(const Vec3& p, LumenCache* cache) const override;
  Aabb Bounds() const override { return bounds_; }
  bool Prepare(const Vec3& center, Real radius, LumenCache* cache) const override;
  const std::vector<LumenPrimitive>& primitives() const { return prims_; }
  /// The query without a candidate set: branch and bound over the BVH, logarithmic in the
  /// primitives. Bit-identical to Query (the answer of a candidate set that holds the nearest
  /// primitive and every fillet below it does not depend on the rest of the set).
  LumenSample Exact(const Vec3& p) const;
  /// True when the fillet partner lists are stored (see the constructor).
  bool partner_lists() const { return !partner_first_.empty(); }

 private:
  // the BVH walk over primitive i's fillet partners (the primitives of its partner segment near
  // it): whole(node) may take a node as a whole and return true, else each partner primitive j
  // goes to partner(j)
  template <class Whole, class Partner>
  void VisitPartners(int i, const Whole& whole, const Partner& partner) const;

  struct Node {
    Aabb box;
    Real max_radius = 0;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf range in order_
  };
  // what the exact query needs of a node besides its box (apart, so the cached path's traversal
  // stays as compact as it was)
  struct NodeExtra {
    LumenPrimitive cone;  // a round cone holding every primitive of the node (see Build)
    ConeConstants cone_k;
    Real max_blend = 0;            // largest fillet radius of a primitive in the node, 0: none
    int seg_lo = 0, seg_hi = 0;    // range of the primitives' segments
    int partner = -1;              // the one partner segment of its blended primitives, or -1
    bool dome = false;             // holds an aneurysm dome
  };
  // the box around a blended primitive's fillet partners and their largest radius: a lower
  // bound of its partner distance
  struct PartnerHull {
    Aabb box;
    Real max_radius = 0;
  };
  int Build(int first, int count);
  // lower bound of the signed distance of anything in the node
  Real NodeBound(const Node& n, const Vec3& p) const;
  // NodeBound tightened by the node's round cone
  Real TightBound(int node, const Vec3& p) const;
  // every primitive whose distance may be <= threshold, into ids; returns the count (cap + 1 if
  // more)
  int Collect(const Vec3& p, Real threshold, int32_t* ids, int cap) const;
  Real Nearest(const Vec3& p) const;
  LumenSample Evaluate(const Vec3& p, const int32_t* ids, int count) const;
  // the nearest non-dome primitive of `segment` (-1: any non-dome primitive), lowest id among
  // equals; with `near_box` >= 0 only those whose box is within 2 x its blend of that
  // primitive's box (its fillet partners). Returns the distance (1e300: none), *id and *grad.
  Real NearestOf(const Vec3& p, int segment, int near_box, int32_t* id, Vec3* grad) const;
  // distance and gradient of primitive id's partner vessel at p (1e300: no partner)
  Real PartnerDistance(int32_t id, const Vec3& p, Vec3* grad) const;
  // the fillet of blended primitive id (own distance d, gradient g) replaces `out` if below it
  void ApplyFillet(int32_t id, const Vec3& p, Real d, const Vec3& g, LumenSample* out) const;
  // the same with its partner distance dp and gradient gp known
  void Blend(int32_t id, Real d, const Vec3& g, Real dp, const Vec3& gp, LumenSample* out) const;

  std::vector<LumenPrimitive> prims_;
  std::vector<Aabb> prim_box_;
  std::vector<ConeConstants> cones_;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
  std::vector<NodeExtra> extra_;
  Aabb bounds_;
  std::vector<int> partner_first_, partners_;  // fillet partners of each primitive (CSR), or empty
  std::vector<int32_t> hull_of_;  // index into hulls_ of a blended primitive, -1 without partners
  std::vector<PartnerHull> hulls_;
  Real max_blend_ = 0;  // 1.25 x the largest fillet radius: how far a fillet reaches (unit: m)
};

/// Simplification of a densely sampled lumen (an imported CT centreline): a lumen sample is left
/// out of the round cones where both its gaps are below kDenseGap (generated trees sample at
/// point_spacing_mm, 2 mm unless set) and the cone over it stays within SimplifyTolerance of it
/// (centre to axis plus radius to the cone's radius). Samples inside a lesion's extent, at a
/// closed stretch or where the fillet changes are kept. The segment's lumen polylines
/// (SegmentGeometry::lumen_*) keep every sample.
constexpr Real kDenseGap = 0.6e-3;            // unit: m
constexpr Real kSimplifyTolerance = 2e-6;     // unit: m
constexpr Real kSimplifyRelative = 0.002;     // of the sample's radius
/// min(kSimplifyTolerance, kSimplifyRelative x radius) (unit: m).
Real SimplifyTolerance(Real radius);

/// Builds the lesion-shaped lumen polylines of every segment (SegmentGeometry::lumen_*) and the
/// primitives of the tree's analytic lumen, simplified where densely sampled (see kDenseGap) unless
/// `simplify` is false.
std::vector<LumenPrimitive> BuildLumenPrimitives(const VesselTreeDesc& tree, std::vector<SegmentGeometry>& segments,
                                                 bool simplify = true);

/// Signed distance of p to a round cone, with its gradient (unit outward direction).
Real RoundConeDistance(const LumenPrimitive& c, const Vec3& p, Vec3* grad);
Real RoundConeDistance(const LumenPrimitive& c, const ConeConstants& k, const Vec3& p, Vec3* grad);

}  // namespace sim
