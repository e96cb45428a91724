// Analytic lumen of a vessel tree.
//
// Why analytic: the generated tree is known exactly as round cones (tapered capsules) between
// centreline samples, so the signed distance, its gradient (the wall normal) and the nearest
// segment come straight from the geometry, exact to rounding, at any resolution, with no grid to
// store. The wall mesh is the zero set of this same function (mesher.cpp), so what the trainee
// sees and what the wire touches agree. Imported meshes use mesh_lumen.cpp instead.
//
// Branch junctions and aneurysm necks get a smooth union (polynomial smooth minimum, Quilez,
// "Smooth minimum", iquilezles.org/articles/smin, 2013: h = clamp(1/2 + (b - a)/(2k), 0, 1),
// f = mix(b, a, h) - k h (1 - h)); its gradient is exactly h grad(a) + (1 - h) grad(b), so it
// stays 1-Lipschitz and the normal needs no finite differences.
//
// Coherence: each moving point keeps the set of primitives that can be nearest while it stays
// within `reach` of where the set was gathered (LumenCache); a query then evaluates only those.
//
// Scale: the primitives are indexed by a BVH built once with the lumen. Where a point's set does
// not fit its cache (a densely sampled centreline, as CT pipelines write, puts hundreds of
// primitives within reach), the query is an exact branch and bound over the BVH instead
// (TreeLumen::Exact), logarithmic in the primitives; nodes carry a round cone holding their
// primitives, so the bound stays tight where all boxes overlap. Both ways give the same answer
// bit for bit (see Exact).
// Before that, a densely sampled centreline is simplified where the geometry does not need its
// samples (KeptLumenSamples: greedy chain simplification within a tolerance, as Douglas-Peucker
// in spirit, tested on the spheres rather than the points), so a straight, smooth stretch of a
// CT centreline costs what a generated one does; generated trees (2 mm spacing unless set; every
// spacing from 0.8 mm up is tested) keep every sample.
#include "tree_lumen.h"

#include <algorithm>
#include <cmath>

#include "anatomy/bvh_walk.h"

namespace sim {

// [SECTION] round cone ------------------------------------------------------------------------

ConeConstants MakeConeConstants(const LumenPrimitive& c) {
  ConeConstants k;
  const Vec3 ba = c.b - c.a;
  k.l = Length(ba);
  // sphere, or one end sphere swallows the other
  k.sphere = k.l <= std::fabs(c.ra - c.rb) || k.l < 1e-12;
  if (k.sphere) return k;
  k.u = ba / k.l;
  // outward normal of the tangent side line: n = (sin t, cos t), sin t = (ra - rb) / l
  k.st = (c.ra - c.rb) / k.l;
  k.ct = std::sqrt(std::max(0.0, 1 - k.st * k.st));
  return k;
}

Real RoundConeDistance(const LumenPrimitive& c, const ConeConstants& k, const Vec3& p, Vec3* grad) {
  const Vec3 pa = p - c.a;
  if (k.sphere) {
    const bool use_a = c.ra >= c.rb || k.l < 1e-12;
    const Vec3 q = use_a ? pa : p - c.b;
    const Real r = use_a ? c.ra : c.rb;
    const Real ql = Length(q);
    if (grad) *grad = ql > 1e-15 ? q / ql : Vec3{0, 0, 1};
    return ql - r;
  }
  // 2D frame: x along the axis, y radial (the round cone is the convex hull of two circles)
  const Vec3& u = k.u;
  const Real x = Dot(pa, u);
  Vec3 radial = pa - u * x;
  Real y = Length(radial);
  // the unit radial direction, only where a gradient is wanted
  auto er = [&] { return y > 1e-15 ? radial / y : AnyPerpendicular(u); };
  const Real st = k.st, ct = k.ct, l = k.l;
  // side direction t = (ct, -st); tangent points are at parameter 0 (circle a) and l*ct (circle b)
  const Real along = x * ct - y * st;
  if (along < 0) {
    const Real ql = std::sqrt(x * x + y * y);
    if (grad) *grad = ql > 1e-15 ? (u * x + er() * y) / ql : -u;
    return ql - c.ra;
  }
  if (along > l * ct) {
    const Real xb = x - l;
    const Real ql = std::sqrt(xb * xb + y * y);
    if (grad) *grad = ql > 1e-15 ? (u * xb + er() * y) / ql : u;
    return ql - c.rb;
  }
  if (grad) *grad = u * st + er() * ct;
  return x * st + y * ct - c.ra;
}

Real RoundConeDistance(const LumenPrimitive& c, const Vec3& p, Vec3* grad) {
  return RoundConeDistance(c, MakeConeConstants(c), p, grad);
}

// Polynomial smooth minimum with gradient weight h (see top of file).
static Real SmoothMin(Real a, Real b, Real k, Real* h_out) {
  const Real h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  *h_out = h;
  return b + (a - b) * h - k * h * (1 - h);
}

// [SECTION] BVH --------------------------------------------------------------------------------

static Aabb PrimitiveBox(const LumenPrimitive& c) {
  Aabb b;
  const Real r = std::max(c.ra, c.rb);
  b.Add(Min(c.a, c.b) - Vec3{r, r, r});
  b.Add(Max(c.a, c.b) + Vec3{r, r, r});
  return b;
}

static Real BoxDistance(const Aabb& b, const Vec3& p) {
  const Real dx = std::max({b.lo.x - p.x, 0.0, p.x - b.hi.x});
  const Real dy = std::max({b.lo.y - p.y, 0.0, p.y - b.hi.y});
  const Real dz = std::max({b.lo.z - p.z, 0.0, p.z - b.hi.z});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// distance from p to segment ab
static Real SegmentDistance(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const Real l2 = LengthSq(ab);
  Real t = l2 > 0 ? Dot(p - a, ab) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return Distance(p, a + ab * t);
}

// is box b within k of box a (per axis)? The fillet partner test, the same expression everywhere
static bool Near(const Aabb& a, const Aabb& b, Real k) {
  return a.lo.x - k <= b.hi.x && b.lo.x <= a.hi.x + k && a.lo.y - k <= b.hi.y && b.lo.y <= a.hi.y + k &&
         a.lo.z - k <= b.hi.z && b.lo.z <= a.hi.z + k;
}

// a lumen primitive lies inside the capsule of its axis with its larger radius
static Real PlainBound(const LumenPrimitive& c, const Vec3& p) {
  return SegmentDistance(c.a, c.b, p) - std::max(c.ra, c.rb);
}

// bounds and distances round differently: candidate sets keep a nanometre of margin, the exact
// search a picometre (rounding is ~1e-16 m here; a wider margin would keep the neighbours of
// the nearest primitive in a densely sampled vessel, whose distances differ by less) (unit: m)
constexpr Real kBoundMargin = 1e-9;
constexpr Real kExactMargin = 1e-12;
// a point whose candidate set did not fit its cache takes exact queries while it stays this
// close to where that happened, then tries to gather a set again (unit: m)
constexpr Real kExactSpan = 2e-3;

template <class Whole, class Partner>
void TreeLumen::VisitPartners(int i, const Whole& whole, const Partner& partner) const {
  const LumenPrimitive& c = prims_[i];
  const Real k = 2 * c.blend;
  const Aabb& a = prim_box_[i];
  WalkBvh(0, [&](const BvhEntry& en, BvhStack& stack) {
    const Node& nd = nodes_[en.node];
    const NodeExtra& e = extra_[en.node];
    if (c.blend_with < e.seg_lo || c.blend_with > e.seg_hi || !Near(a, nd.box, k)) return;
    if (whole(nd, e)) return;
    if (nd.left >= 0) {
      stack.Push(nd.left);
      stack.Push(nd.right);
      return;
    }
    for (int q = nd.first; q < nd.first + nd.count; ++q) {
      const int32_t j = order_[q];
      const LumenPrimitive& o = prims_[j];
      // the partner's own vessel, not a dome on it
      if (j == i || o.segment != c.blend_with || o.blend_with == o.segment || !Near(a, prim_box_[j], k)) continue;
      partner(j);
    }
  });
}

TreeLumen::TreeLumen(std::vector<LumenPrimitive> prims, size_t max_partner_ids) : prims_(std::move(prims)) {
  const int n = static_cast<int>(prims_.size());
  prim_box_.resize(n);
  cones_.resize(n);
  order_.resize(n);
  for (int i = 0; i < n; ++i) {
    prim_box_[i] = PrimitiveBox(prims_[i]);
    cones_[i] = MakeConeConstants(prims_[i]);
    bounds_.Add(prim_box_[i]);
    order_[i] = i;
  }
  for (const auto& c : prims_) max_blend_ = std::max(max_blend_, 1.25 * c.blend);
  nodes_.reserve(2 * n + 1);
  extra_.reserve(2 * n + 1);
  if (n > 0) Build(0, n);
  // fillet partners: for each blended primitive, the primitives of its partner segment near it.
  // The fillet uses exactly these, so the value at a point does not depend on which candidate
  // set a cache holds (neighbouring mesher blocks and cached/uncached queries agree bit for bit).
  // Found by a walk of the BVH, in ascending id order; dropped when they grow past
  // max_partner_ids (then PartnerDistance finds the same set in the BVH per query).
  partner_first_.assign(n + 1, 0);
  std::vector<int32_t> found;
  for (int i = 0; i < n; ++i) {
    partner_first_[i] = static_cast<int>(partners_.size());
    const LumenPrimitive& c = prims_[i];
    if (c.blend_with < 0) continue;
    found.clear();
    VisitPartners(i, [](const Node&, const NodeExtra&) { return false; }, [&](int32_t j) { found.push_back(j); });
    std::sort(found.begin(), found.end());
    partners_.insert(partners_.end(), found.begin(), found.end());
    if (partners_.size() > max_partner_ids) {
      partner_first_.clear();
      partners_.clear();
      partners_.shrink_to_fit();
      break;
    }
  }
  if (!partner_first_.empty()) partner_first_[n] = static_cast<int>(partners_.size());
  // the partners' hulls, from whole nodes where a node lies inside the partner region (so this
  // costs about the region's boundary, not its content)
  hull_of_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const LumenPrimitive& c = prims_[i];
    if (c.blend_with < 0) continue;
    const Real k = 2 * c.blend;
    const Aabb& a = prim_box_[i];
    PartnerHull h;
    auto whole = [&](const Node& nd, const NodeExtra& e) {
      const bool inside = nd.box.lo.x >= a.lo.x - k && nd.box.hi.x <= a.hi.x + k && nd.box.lo.y >= a.lo.y - k &&
                          nd.box.hi.y <= a.hi.y + k && nd.box.lo.z >= a.lo.z - k && nd.box.hi.z <= a.hi.z + k;
      if (!(inside && e.seg_lo == e.seg_hi && !e.dome)) return false;
      h.box.Add(nd.box);  // every primitive of the node is a partner
      h.max_radius = std::max(h.max_radius, nd.max_radius);
      return true;
    };
    VisitPartners(i, whole, [&](int32_t j) {
      h.box.Add(prim_box_[j]);
      h.max_radius = std::max({h.max_radius, prims_[j].ra, prims_[j].rb});
    });
    if (h.box.Empty()) continue;  // no partner near: no fillet
    hull_of_[i] = static_cast<int32_t>(hulls_.size());
    hulls_.push_back(h);
  }
}

int TreeLumen::Build(int first, int count) {
  Node node;
  NodeExtra extra;
  extra.seg_lo = prims_[order_[first]].segment;
  extra.seg_hi = extra.seg_lo;
  bool blended = false, one_partner = true;
  for (int i = first; i < first + count; ++i) {
    const LumenPrimitive& c = prims_[order_[i]];
    node.box.Add(prim_box_[order_[i]]);
    node.max_radius = std::max({node.max_radius, c.ra, c.rb});
    extra.seg_lo = std::min(extra.seg_lo, c.segment);
    extra.seg_hi = std::max(extra.seg_hi, c.segment);
    if (c.blend_with < 0) continue;
    if (c.blend_with == c.segment) extra.dome = true;
    if (!blended) extra.partner = c.blend_with;
    if (extra.partner != c.blend_with) one_partner = false;
    blended = true;
    extra.max_blend = std::max(extra.max_blend, c.blend);
  }
  if (!one_partner) extra.partner = -1;
  // the node's own round cone, holding every primitive (so its distance bounds theirs from
  // below, tight along a densely sampled vessel where all boxes overlap): the chord between the
  // axis ends farthest apart along the box's widest axis, with their radii, widened by the most
  // any primitive's end sphere pokes out of it (the round cone is the union of the spheres
  // interpolated between its ends, and it is convex, so it then holds each primitive's hull)
  {
    const Vec3 ext = node.box.hi - node.box.lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    LumenPrimitive& k = extra.cone;
    k.a = k.b = prims_[order_[first]].a;
    k.ra = k.rb = prims_[order_[first]].ra;
    for (int i = first; i < first + count; ++i) {
      const LumenPrimitive& c = prims_[order_[i]];
      if (c.a[axis] < k.a[axis]) k.a = c.a, k.ra = c.ra;
      if (c.b[axis] < k.a[axis]) k.a = c.b, k.ra = c.rb;
      if (c.a[axis] > k.b[axis]) k.b = c.a, k.rb = c.ra;
      if (c.b[axis] > k.b[axis]) k.b = c.b, k.rb = c.rb;
    }
    const Vec3 ab = k.b - k.a;
    const Real l2 = LengthSq(ab);
    Real widen = 0;
    for (int i = first; i < first + count; ++i) {
      const LumenPrimitive& c = prims_[order_[i]];
      for (int end = 0; end < 2; ++end) {
        const Vec3& e = end ? c.b : c.a;
        const Real t = l2 > 0 ? std::clamp(Dot(e - k.a, ab) / l2, 0.0, 1.0) : 0;
        widen = std::max(widen, Distance(e, k.a + ab * t) + (end ? c.rb : c.ra) - (k.ra + (k.rb - k.ra) * t));
      }
    }
    k.ra += widen;
    k.rb += widen;
    extra.cone_k = MakeConeConstants(k);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  extra_.push_back(extra);
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // median split on the widest axis of the centres; ties broken by index (a total order, so the
  // tree is the same with any standard library)
  Aabb centres;
  for (int i = first; i < first + count; ++i) {
    const Aabb& b = prim_box_[order_[i]];
    centres.Add((b.lo + b.hi) * 0.5);
  }
  const Vec3 ext = centres.hi - centres.lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  auto key = [&](int32_t i) { return prim_box_[i].lo[axis] + prim_box_[i].hi[axis]; };
  std::sort(order_.begin() + first, order_.begin() + first + count,
            [&](int32_t a, int32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
  const int half = count / 2;
  const int left = Build(first, half);
  const int right = Build(first + half, count - half);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

Real TreeLumen::NodeBound(const Node& n, const Vec3& p) const {
  const Real d = BoxDistance(n.box, p);
  return d > 0 ? d : -n.max_radius;
}

Real TreeLumen::TightBound(int node, const Vec3& p) const {
  const Node& n = nodes_[node];
  const NodeExtra& e = extra_[node];
  return std::max(NodeBound(n, p), RoundConeDistance(e.cone, e.cone_k, p, nullptr));
}

// lower bound of a primitive's signed distance, lowered for a blended primitive by how far its
// fillet can reach: the fillet f = smin(d_i, d_p, k) differs from min only where |d_i - d_p| < k
// and lies at most k/4 below both, and its partner d_p is a plain distance >= the nearest one,
// so it can be the lumen's value only where d_i < nearest + 1.25 k
static Real PrimitiveBound(const LumenPrimitive& c, const Vec3& p) {
  const Real lb = PlainBound(c, p);
  return c.blend_with >= 0 ? lb - 1.25 * c.blend : lb;
}

Real TreeLumen::Nearest(const Vec3& p) const {
  // best plain distance (an upper bound of the lumen's distance), branch and bound
  Real best = 1e300;
  if (nodes_.empty()) return best;
  WalkBvh(0, [&](const BvhEntry& en, BvhStack& stack) {
    const Node& n = nodes_[en.node];
    if (NodeBound(n, p) >= best) return;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const LumenPrimitive& c = prims_[order_[i]];
        if (PrimitiveBound(c, p) >= best) continue;
        best = std::min(best, RoundConeDistance(c, cones_[order_[i]], p, nullptr));
      }
      return;
    }
    // nearer child last, so it is popped first
    const Real dl = NodeBound(nodes_[n.left], p), dr = NodeBound(nodes_[n.right], p);
    stack.Push(dl < dr ? n.right : n.left);
    stack.Push(dl < dr ? n.left : n.right);
  });
  return best;
}

int TreeLumen::Collect(const Vec3& p, Real threshold, int32_t* ids, int cap) const {
  threshold += kBoundMargin;
  int count = 0;
  if (nodes_.empty()) return 0;
  WalkBvh(0, [&](const BvhEntry& en, BvhStack& stack) {
    const Node& n = nodes_[en.node];
    if (NodeBound(n, p) > threshold + max_blend_) return;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const int32_t id = order_[i];
        const LumenPrimitive& c = prims_[id];
        if (PrimitiveBound(c, p) > threshold) continue;
        if (count > cap - 1) {  // does not fit: the caller takes another way
          count = cap + 1;
          stack.Clear();
          return;
        }
        ids[count++] = id;
      }
      return;
    }
    stack.Push(n.left);
    stack.Push(n.right);
  });
  if (count > cap) return cap + 1;
  // a fixed order for the same set, whatever the traversal
  std::sort(ids, ids + count);
  return count;
}

Real TreeLumen::NearestOf(const Vec3& p, int segment, int near_box, int32_t* id, Vec3* grad) const {
  Real best = 1e300;
  int32_t best_id = -1;
  const Aabb* nb = near_box >= 0 ? &prim_box_[near_box] : nullptr;
  const Real k = nb ? 2 * prims_[near_box].blend : 0;
  // depth-first branch and bound, nearer child first; a node's bound travels with it
  if (!nodes_.empty()) WalkBvh(TightBound(0, p), [&](const BvhEntry& en, BvhStack& stack) {
    if (en.bound > best + kExactMargin) return;
    const Node& n = nodes_[en.node];
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const int32_t j = order_[i];
        const LumenPrimitive& c = prims_[j];
        if (segment >= 0 && (c.segment != segment || c.blend_with == c.segment)) continue;
        if (nb && (j == near_box || !Near(*nb, prim_box_[j], k))) continue;
        if (PlainBound(c, p) > best + kExactMargin) continue;
        const Real d = RoundConeDistance(c, cones_[j], p, nullptr);
        if (d < best || (d == best && j < best_id)) {
          best = d;
          best_id = j;
        }
      }
      return;
    }
    BvhEntry child[2];
    int m = 0;
    for (const int c : {n.left, n.right}) {
      if (segment >= 0 && (segment < extra_[c].seg_lo || segment > extra_[c].seg_hi)) continue;
      if (nb && !Near(*nb, nodes_[c].box, k)) continue;
      child[m++] = {c, TightBound(c, p)};
    }
    if (m == 2 && child[0].bound < child[1].bound) std::swap(child[0], child[1]);
    for (int c = 0; c < m; ++c) stack.Push(child[c].node, child[c].bound);
  });
  *id = best_id;
  if (grad && best_id >= 0) RoundConeDistance(prims_[best_id], cones_[best_id], p, grad);
  return best;
}

Real TreeLumen::PartnerDistance(int32_t id, const Vec3& p, Vec3* grad) const {
  if (partner_first_.empty()) {
    int32_t j;
    return NearestOf(p, prims_[id].blend_with, id, &j, grad);
  }
  Real dp = 1e300;
  for (int k = partner_first_[id]; k < partner_first_[id + 1]; ++k) {
    Vec3 g2;
    const Real d2 = RoundConeDistance(prims_[partners_[k]], cones_[partners_[k]], p, &g2);
    if (d2 < dp) {
      dp = d2;
      *grad = g2;
    }
  }
  return dp;
}

void TreeLumen::ApplyFillet(int32_t id, const Vec3& p, Real d, const Vec3& g, LumenSample* out) const {
  Vec3 gp;
  const Real dp = PartnerDistance(id, p, &gp);
  Blend(id, d, g, dp, gp, out);
}

void TreeLumen::Blend(int32_t id, Real d, const Vec3& g, Real dp, const Vec3& gp, LumenSample* out) const {
  const LumenPrimitive& c = prims_[id];
  if (dp >= 1e300) return;
  Real h;
  const Real f = SmoothMin(d, dp, c.blend, &h);
  if (f < out->distance) {
    out->distance = f;
    out->normal = Normalized(g * h + gp * (1 - h));
    out->segment = d <= dp ? c.segment : c.blend_with;
  }
}

LumenSample TreeLumen::Evaluate(const Vec3& p, const int32_t* ids, int count) const {
  constexpr int kMax = 256;
  // the blended candidates' own distances and gradients, for their fillets below (plain arrays:
  // a Vec3[kMax] would be zero-filled, 6 kB, at every query)
  Real d[kMax], gx[kMax], gy[kMax], gz[kMax];
  count = std::min(count, kMax);
  LumenSample out;
  out.distance = 1e300;
  for (int i = 0; i < count; ++i) {
    Vec3 g;
    d[i] = RoundConeDistance(prims_[ids[i]], cones_[ids[i]], p, &g);
    gx[i] = g.x;
    gy[i] = g.y;
    gz[i] = g.z;
    if (d[i] < out.distance) {
      out.distance = d[i];
      out.normal = g;
      out.segment = prims_[ids[i]].segment;
    }
  }
  // fillets: each blended primitive against its partner vessel (its fixed partner list), in
  // ascending id order: the first lowest one wins
  for (int i = 0; i < count; ++i)
    if (prims_[ids[i]].blend_with >= 0) ApplyFillet(ids[i], p, d[i], Vec3{gx[i], gy[i], gz[i]}, &out);
  if (count == 0) {  // far from everything (outside the body's box): distance to the bounds
    out.distance = 1e3;
    out.normal = Vec3{0, 0, 1};
  }
  return out;
}

// The answer of Evaluate depends only on the nearest primitive (the lowest id among equals) and
// the fillets that come out below its distance D (the lowest id among equals): any candidate set
// holding those gives it. Exact finds exactly those by branch and bound. A fillet
// smin(d_i, d_p, k) is monotone in d_i and d_p and falls with k, so smin(lower bound of d_i,
// nearest distance of the partner segment, k) bounds it from below, and it can be below D only
// where d_i < D + 1.25 k (see PrimitiveBound).
LumenSample TreeLumen::Exact(const Vec3& p) const {
  LumenSample out;
  int32_t nearest = -1;
  const Real d_min = NearestOf(p, -1, -1, &nearest, &out.normal);
  if (nearest < 0) {  // no primitives, as Evaluate with none
    out.distance = 1e3;
    out.normal = Vec3{0, 0, 1};
    return out;
  }
  out.distance = d_min;
  out.segment = prims_[nearest].segment;
  if (max_blend_ <= 0) return out;
  // nearest distance of each partner segment met (a few at a junction); the nearest overall
  // where more are met (a lower bound too)
  // (with the primitive that has it: where it is among a primitive's partners, it is the partner
  // distance, the lowest id among equals there too)
  constexpr int kFloors = 8;
  struct Floor {
    int segment;
    Real value;
    int32_t id;
    Vec3 grad;
  };
  Floor floor_of[kFloors];
  int floors = 0;
  auto find_floor = [&](int s) -> const Floor* {
    if (s < 0) return nullptr;
    for (int i = 0; i < floors; ++i)
      if (floor_of[i].segment == s) return &floor_of[i];
    if (floors == kFloors) return nullptr;
    Floor& f = floor_of[floors++];
    f.segment = s;
    f.value = NearestOf(p, s, -1, &f.id, &f.grad);
    return &f;
  };
  auto partner_floor = [&](int s) {
    const Floor* f = find_floor(s);
    return f ? f->value : d_min;
  };
  auto smin = [](Real a, Real b, Real k) {
    Real h;
    return SmoothMin(a, b, k, &h);
  };
  // the fillets below d_min: the lowest value, the lowest id among equals
  Real best = d_min;
  int32_t winner = -1;
  auto try_fillet = [&](int32_t id) {
    const LumenPrimitive& c = prims_[id];
    if (c.blend_with < 0 || hull_of_[id] < 0) return;  // no partner: no fillet
    const Real lbi = PlainBound(c, p);
    if (lbi > d_min + 1.25 * c.blend + kExactMargin) return;
    // the partner distance is at least the partner segment's nearest and its hull's bound
    const PartnerHull& hull = hulls_[hull_of_[id]];
    const Real hull_d = BoxDistance(hull.box, p);
    const Real floor = std::max(partner_floor(c.blend_with), hull_d > 0 ? hull_d : -hull.max_radius);
    if (smin(lbi, floor, c.blend) > best + kExactMargin) return;
    Vec3 g;
    const Real d = RoundConeDistance(c, cones_[id], p, &g);
    if (smin(d, floor, c.blend) > best + kExactMargin) return;
    LumenSample f;
    f.distance = winner >= 0 && id < winner ? std::nextafter(best, 1e300) : best;
    const Floor* pf = find_floor(c.blend_with);
    if (pf && pf->id >= 0 && pf->id != id && Near(prim_box_[id], prim_box_[pf->id], 2 * c.blend))
      Blend(id, d, g, pf->value, pf->grad, &f);
    else
      ApplyFillet(id, p, d, g, &f);
    if (f.segment < 0) return;  // not below
    best = f.distance;
    winner = id;
    out = f;
  };
  // the nearest primitive's own fillet first (usually the lowest one: a tight bound early),
  // then the rest best first
  try_fillet(nearest);
  auto node_bound = [&](int ni) {
    const NodeExtra& e = extra_[ni];
    if (e.max_blend <= 0) return 1e300;
    const Real lb = TightBound(ni, p);
    if (lb > d_min + 1.25 * e.max_blend + kExactMargin) return 1e300;
    return smin(lb, partner_floor(e.partner), e.max_blend);
  };
  WalkBvh(node_bound(0), [&](const BvhEntry& en, BvhStack& stack) {
    if (en.bound > best + kExactMargin) return;
    const Node& n = nodes_[en.node];
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i)
        if (order_[i] != nearest) try_fillet(order_[i]);
      return;
    }
    BvhEntry l{n.left, node_bound(n.left)}, r{n.right, node_bound(n.right)};
    if (l.bound < r.bound) std::swap(l, r);
    stack.Push(l.node, l.bound);
    stack.Push(r.node, r.bound);
  });
  return out;
}

bool TreeLumen::Prepare(const Vec3& center, Real radius, LumenCache* cache) const {
  const Real best = Nearest(center);
  const int n = Collect(center, best + 2 * radius, cache->ids, LumenCache::kMaxIds);
  if (n > LumenCache::kMaxIds) {
    cache->Reset();
    return false;
  }
  cache->anchor = center;
  cache->reach = radius;
  cache->count = n;
  return true;
}

LumenSample TreeLumen::Query(const Vec3& p, LumenCache* cache) const {
  if (cache && cache->block == this) {
    // this point's candidate set did not fit its cache (a densely sampled vessel): exact queries
    // until it has moved on
    if (LengthSq(p - cache->anchor) <= kExactSpan * kExactSpan) return Exact(p);
    cache->Reset();
  }
  if (cache && cache->reach >= 0 && LengthSq(p - cache->anchor) <= cache->reach * cache->reach)
    return Evaluate(p, cache->ids, cache->count);
  const Real best = Nearest(p);
  if (cache) {
    // the set stays exact while the point moves at most `reach`: every primitive that can be
    // within the slack of the nearest at p was within slack + 2 reach at the anchor (1-Lipschitz)
    const Real reach = std::clamp(0.5 * std::fabs(best), 0.3e-3, 1.5e-3);
    const int n = Collect(p, best + 2 * reach, cache->ids, LumenCache::kMaxIds);
    if (n <= LumenCache::kMaxIds) {
      cache->anchor = p;
      cache->reach = reach;
      cache->count = n;
      return Evaluate(p, cache->ids, n);
    }
    cache->Reset();
    cache->block = this;
    cache->anchor = p;
    return Exact(p);
  }
  int32_t local[256];
  const int n = Collect(p, best, local, 256);
  if (n > 256) return Exact(p);
  return Evaluate(p, local, n);
}

// [SECTION] lumen of the tree, with lesions ---------------------------------------------------

namespace {

struct Frame {
  Vec3 t, n, b;
};

// parallel-transported frames along a polyline (projection form of the double reflection)
std::vector<Frame> TransportFrames(const std::vector<Vec3>& c) {
  std::vector<Frame> f(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    const Vec3 t = i + 1 < c.size() ? Normalized(c[i + 1] - c[i]) : Normalized(c[i] - c[i - 1]);
    Vec3 n = i == 0 ? AnyPerpendicular(t) : f[i - 1].n;
    n = Normalized(n - t * Dot(n, t));
    if (LengthSq(n) < 0.5) n = AnyPerpendicular(t);
    f[i] = {t, n, Cross(t, n)};
  }
  return f;
}

// index i with s[i] <= x < s[i + 1] (clamped) and the fraction between them
void Locate(const std::vector<Real>& s, Real x, size_t& i, Real& w) {
  if (x <= s.front()) { i = 0; w = 0; return; }
  if (x >= s.back()) { i = s.size() - 2; w = 1; return; }
  i = static_cast<size_t>(std::upper_bound(s.begin(), s.end(), x) - s.begin()) - 1;
  i = std::min(i, s.size() - 2);
  w = (x - s[i]) / (s[i + 1] - s[i]);
}

// how far the access vessel's lumen goes on behind the puncture (unit: m)
constexpr Real kAccessContinuation = 30e-3;

// severity in [0, 1] of a stenosis/occlusion at arc length s
Real Severity(const LesionDesc& l, Real s, Real centre) {
  const Real half = 0.5 * l.length_mm * kMm;
  const Real u = std::fabs(s - centre) / half;
  if (u >= 1) return 0;
  if (l.kind == LesionKind::Occlusion) {
    // flat closed core over the middle 60 %, cosine shoulders
    if (u <= 0.6) return 1;
    return 0.5 * (1 + std::cos(kPi * (u - 0.6) / 0.4));
  }
  // smooth cosine narrowing, deepest at the centre
  return 0.5 * (1 + std::cos(kPi * u)) * l.percent_diameter / 100.0;
}

// how far a dropped lumen sample's sphere may lie from the round cone that replaces it: its
// centre's distance to the cone's axis plus its radius's difference to the cone's radius there
Real SimplifyDeviation(const Vec3& a, Real ra, const Vec3& b, Real rb, const Vec3& c, Real r) {
  const Vec3 ab = b - a;
  const Real l2 = LengthSq(ab);
  const Real t = l2 > 0 ? std::clamp(Dot(c - a, ab) / l2, 0.0, 1.0) : 0;
  return Distance(c, a + ab * t) + std::fabs(r - (ra + (rb - ra) * t));
}

}  // namespace

Real SimplifyTolerance(Real radius) { return std::min(kSimplifyTolerance, kSimplifyRelative * radius); }

// Greedy, from the segment's start: each cone reaches as far as every sample it passes over is
// droppable and within SimplifyTolerance of it (galloping, then bisection, so a run of n samples
// costs about n log n deviation tests). A sample is droppable where it is as dense as only an
// import is (both gaps below kDenseGap), open, outside every lesion's extent, and the cones on
// both sides have the same fillet. Union of balls: each dropped sphere is within its tolerance
// of the cone's sphere at its projection, and the spheres between two samples interpolate to
// the cone's between their projections, so the lumen moves by at most the tolerance.
template <class FilletOf>
std::vector<char> KeptLumenSamples(const VesselTreeDesc& tree, const SegmentGeometry& g, const std::string& name,
                                   Real closed, const FilletOf& fillet_of) {
  const std::vector<Real>& ls = g.lumen_s;
  const size_t n = ls.size();
  std::vector<char> keep(n, 1), droppable(n, 0);
  for (size_t k = 1; k + 1 < n; ++k) {
    if (ls[k] - ls[k - 1] >= kDenseGap || ls[k + 1] - ls[k] >= kDenseGap) continue;
    if (g.lumen_radius[k - 1] <= closed || g.lumen_radius[k] <= closed || g.lumen_radius[k + 1] <= closed) continue;
    if (fillet_of(k - 1) != fillet_of(k)) continue;
    bool in_lesion = false;
    for (const LesionDesc& l : tree.lesions) {
      if (l.segment != name) continue;
      const Real c = l.position * g.length;
      const Real half = 0.5 * std::max({l.length_mm, l.neck_mm, l.dome_mm}) * kMm;
      if (ls[k] >= c - half - 1e-7 && ls[k] <= c + half + 1e-7) in_lesion = true;
    }
    droppable[k] = !in_lesion;
  }
  const std::vector<Vec3>& c = g.lumen_center;
  const std::vector<Real>& r = g.lumen_radius;
  auto fits = [&](size_t i, size_t j) {
    for (size_t k = i + 1; k < j; ++k)
      if (SimplifyDeviation(c[i], r[i], c[j], r[j], c[k], r[k]) > SimplifyTolerance(r[k])) return false;
    return true;
  };
  size_t i = 0;
  while (i + 1 < n) {
    size_t run = 0;  // droppable samples after i
    while (i + 1 + run < n && droppable[i + 1 + run]) ++run;
    size_t good = i + 1, bad = i + run + 2;  // j = good fits; j >= bad does not (or is past the run)
    for (size_t step = 1; good + step < bad; step *= 2) {
      if (!fits(i, good + step)) {
        bad = good + step;
        break;
      }
      good += step;
    }
    while (bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      (fits(i, mid) ? good : bad) = mid;
    }
    for (size_t k = i + 1; k < good; ++k) keep[k] = 0;
    i = good;
  }
  return keep;
}

std::vector<LumenPrimitive> BuildLumenPrimitives(const VesselTreeDesc& tree, std::vector<SegmentGeometry>& segs,
                                                 bool simplify) {
  std::vector<LumenPrimitive> prims;
  const int nseg = static_cast<int>(tree.segments.size());
  for (int si = 0; si < nseg; ++si) {
    SegmentGeometry& g = segs[si];
    const SegmentDesc& sd = tree.segments[si];
    // arc length of the centreline points
    std::vector<Real> s(g.centerline.size(), 0.0);
    for (size_t i = 1; i < s.size(); ++i) s[i] = s[i - 1] + Distance(g.centerline[i], g.centerline[i - 1]);
    const std::vector<Frame> frames = TransportFrames(g.centerline);
    // lumen samples: the centreline points, refined across each stenosis or occlusion
    std::vector<Real> ls = s;
    for (const LesionDesc& l : tree.lesions) {
      if (l.segment != sd.name || l.kind == LesionKind::Aneurysm) continue;
      const Real c = l.position * g.length, half = 0.5 * l.length_mm * kMm;
      const Real step = std::min(0.25e-3, half / 12);
      for (Real x = std::max(0.0, c - half); x <= std::min(g.length, c + half) + 1e-12; x += step) ls.push_back(x);
    }
    std::sort(ls.begin(), ls.end());
    ls.erase(std::unique(ls.begin(), ls.end(), [](Real a, Real b) { return std::fabs(a - b) < 1e-7; }), ls.end());
    g.lumen_s = ls;
    g.lumen_center.resize(ls.size());
    g.lumen_radius.resize(ls.size());
    for (size_t k = 0; k < ls.size(); ++k) {
      size_t i;
      Real w;
      Locate(s, ls[k], i, w);
      Vec3 c = g.centerline[i] * (1 - w) + g.centerline[i + 1] * w;
      const Real ref = g.radius[i] * (1 - w) + g.radius[i + 1] * w;
      const Frame& f = frames[w < 0.5 ? i : i + 1];
      Real r = ref;
      for (const LesionDesc& l : tree.lesions) {
        if (l.segment != sd.name || l.kind == LesionKind::Aneurysm) continue;
        const Real sev = Severity(l, ls[k], l.position * g.length);
        if (sev <= 0) continue;
        const Real rl = ref * (1 - sev);
        // eccentric plaque sits on the side `angle`; the lumen is pushed to the other side
        const Real a = l.angle_deg * kDeg;
        const Vec3 side = f.n * std::cos(a) + f.b * std::sin(a);
        c -= side * (l.eccentricity * (r - rl));
        r = std::min(r, rl);
      }
      g.lumen_center[k] = c;
      g.lumen_radius[k] = r;
    }
    // round cones between open lumen samples; an occluded stretch leaves a sealed stump
    const Real closed = 0.05 * g.radius.front();
    const Real r0 = g.radius.front();
    const Real parent_r = g.parent >= 0 ? segs[g.parent].radius.front() : 0;
    // a side branch gets a fillet; a continuation (a vessel split into named parts, starting at
    // its parent's last point) joins smoothly without one
    const bool side_branch =
        g.parent >= 0 && Distance(g.centerline.front(), segs[g.parent].centerline.back()) > 1e-6;
    const bool joins_side = g.joins >= 0 && Distance(g.centerline.back(), segs[g.joins].centerline.front()) > 1e-6;
    // the access vessel goes on past the puncture (below a femoral puncture, the femoral artery
    // continues down the thigh): the lumen extends kAccessContinuation straight on behind it at
    // its radius, so that a device leaving the sheath has vessel behind it too (a J-tip forms
    // curling back toward the puncture) instead of the closed end of the tree
    if (g.parent < 0 && si == 0 && g.centerline.size() >= 2 && g.lumen_radius.front() > closed) {
      const Vec3 back = Normalized(g.centerline[0] - g.centerline[1]);
      const Vec3 a = g.lumen_center.front();
      const Real r = g.lumen_radius.front();
      prims.push_back(LumenPrimitive{a + back * kAccessContinuation, a, r, r, si, -1, 0});
    }
    // the fillet of the cone from sample k to k + 1: where the branch leaves its parent, and
    // where a loop vessel merges into another (0: none, 1: parent, 2: joined vessel)
    auto fillet_of = [&](size_t k) {
      if (side_branch && ls[k] < 2.5 * parent_r + 3 * r0) return 1;
      if (joins_side && ls[k + 1] > g.length - (2.5 * segs[g.joins].radius.front() + 3 * r0)) return 2;
      return 0;
    };
    const std::vector<char> keep = simplify ? KeptLumenSamples(tree, g, sd.name, closed, fillet_of)
                                            : std::vector<char>(ls.size(), 1);
    for (size_t k = 0; k + 1 < ls.size(); ++k) {
      if (!keep[k]) continue;
      size_t j = k + 1;
      while (!keep[j]) ++j;  // the last sample is always kept
      if (g.lumen_radius[k] <= closed || g.lumen_radius[j] <= closed) continue;
      LumenPrimitive c{g.lumen_center[k], g.lumen_center[j], g.lumen_radius[k], g.lumen_radius[j], si, -1, 0};
      const int fillet = fillet_of(k);  // the same for every cone merged into this one
      if (fillet == 1) {
        c.blend_with = g.parent;
        c.blend = 0.6 * r0;
      } else if (fillet == 2) {
        c.blend_with = g.joins;
        c.blend = 0.6 * g.radius.back();
      }
      prims.push_back(c);
    }
    // saccular aneurysms: a dome sphere whose intersection with the wall is the neck
    for (const LesionDesc& l : tree.lesions) {
      if (l.segment != sd.name || l.kind != LesionKind::Aneurysm) continue;
      const Real sc = l.position * g.length;
      size_t i;
      Real w;
      Locate(s, sc, i, w);
      const Vec3 c = g.centerline[i] * (1 - w) + g.centerline[i + 1] * w;
      const Real ref = g.radius[i] * (1 - w) + g.radius[i + 1] * w;
      const Frame& f = frames[w < 0.5 ? i : i + 1];
      const Real a = l.angle_deg * kDeg;
      const Vec3 dir = f.n * std::cos(a) + f.b * std::sin(a);
      const Real rho = 0.5 * l.dome_mm * kMm, half_neck = 0.5 * l.neck_mm * kMm;
      const Real offset = ref + std::sqrt(std::max(0.0, rho * rho - half_neck * half_neck));
      const Vec3 centre = c + dir * offset;
      prims.push_back({centre, centre, rho, rho, si, si, 0.3 * half_neck});
    }
  }
  return prims;
}

}  // namespace sim
