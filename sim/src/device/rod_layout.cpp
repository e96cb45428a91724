// The rod's layout: creation (every buffer reserved at capacity), building the nodes in a
// section's rest shape or from given points and frames, the proximal boundary's insertion and
// retraction, and adaptive resampling without shape jumps (seed 002: spacing grows from the tip
// and shrinks where the rod is curved). Node arrays shift in place; nothing allocates after Create.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "device/rod.h"

namespace sim {

using rodmath::OrthoUnit;
using rodmath::Rotate;
using rodmath::SignedAngle;
using rodmath::Transport;

namespace {

template <class T>
void ShiftUp(std::vector<T>& v, int from, int count) {  // v[from..from+count) -> v[from+1..]
  std::copy_backward(v.begin() + from, v.begin() + from + count, v.begin() + from + count + 1);
}
template <class T>
void ShiftDown(std::vector<T>& v, int from, int count) {  // v[from..from+count) -> v[from-1..]
  std::copy(v.begin() + from, v.begin() + from + count, v.begin() + from - 1);
}

}  // namespace

// [SECTION] creation + layout

Result<Rod> Rod::Create(const RodParams& p) {
  if (p.max_nodes < 3) return MakeError(ErrorCode::InvalidArgument, "RodParams.max_nodes must be >= 3");
  if (!(p.dt > 0)) return MakeError(ErrorCode::InvalidArgument, "RodParams.dt must be > 0");
  if (!(p.spacing_tip > 0) || !(p.spacing_max >= p.spacing_tip))
    return MakeError(ErrorCode::InvalidArgument, "RodParams spacing: need 0 < spacing_tip <= spacing_max");
  if (p.max_contacts < 0) return MakeError(ErrorCode::InvalidArgument, "RodParams.max_contacts must be >= 0");
  if (!(p.contact_stiffness >= 0)) return MakeError(ErrorCode::InvalidArgument, "RodParams.contact_stiffness must be >= 0 N/m");
  if (!(p.contact_yield >= 0)) return MakeError(ErrorCode::InvalidArgument, "RodParams.contact_yield must be >= 0");
  Rod r;
  r.params_ = p;
  const size_t n = static_cast<size_t>(p.max_nodes);
  for (auto* v : {&r.x_, &r.v_, &r.x0_, &r.xtilde_, &r.fext_, &r.fcontact_, &r.dx_, &r.xtrial_, &r.grad_, &r.d1_,
                  &r.tan_, &r.kbar_, &r.x_start_, &r.v_start_, &r.d1_start_, &r.x_lin_})
    v->assign(n, Vec3{});
  r.twist_lin_.assign(n, rodterm::LinearTwist{});
  for (auto* v : {&r.roll_friction_, &r.s_, &r.rest_turn1_, &r.rest_turn2_, &r.theta_, &r.ext_torque_, &r.twist_ref_, &r.tri_a_, &r.tri_b_,
                  &r.tri_c_, &r.tri_r_, &r.theta_start_, &r.twist_ref_start_})
    v->assign(n, 0.0);
  r.props_.assign(n, SectionProps{});
  r.relabel_s_.assign(n, 0.0);
  r.relabel_x_.assign(n, Vec3{});
  r.relabel_m1_.assign(n, Vec3{});
  r.band_.assign(3 * n * band::kW, 0.0);
  r.band_copy_.assign(3 * n * band::kW, 0.0);
  r.rhs_.assign(3 * n, 0.0);
  r.inv_d_.assign(3 * n, 0.0);
  const size_t nc = static_cast<size_t>(p.max_contacts);
  r.wall_.assign(nc, rodterm::Wall{});
  r.contact_stage_.assign(nc, ContactStage::Off);
  return r;
}

void Rod::CopyStateFrom(const Rod& o) {
  // the two visits list the same fields in the same order; n_ comes first, so the arrays after
  // it are copied at o's node count
  struct Part {
    void* dst;
    size_t bytes;
  };
  Part parts[48];  // more than Visit lists
  int count = 0;
  auto collect = [&](auto* p, int n) { parts[count++] = Part{p, sizeof(*p) * static_cast<size_t>(n)}; };
  Rod& self = *this;
  self.n_ = o.n_;
  Visit(self, collect);
  int i = 0;
  auto copy = [&](const auto* p, int) {
    std::memcpy(parts[i].dst, p, parts[i].bytes);
    ++i;
  };
  Visit(o, copy);
}

Status Rod::Relabel(const SectionSource& src, Real shift, const RodBoundary& boundary, Real turn) {
  const int n = n_, cap = params_.max_nodes;
  Real* ns = relabel_s_.data();
  Vec3* nx = relabel_x_.data();
  Vec3* nm1 = relabel_m1_.data();
  int out_n = 0;
  if (shift > 0) {
    // the new leader is ahead: new nodes in front of the first node, along its direction, each
    // at its material distance from it (the first node is at s = 0, see below, but measure)
    const Vec3 tip = x_[0], dir = tip_direction();
    const Real ahead = shift + s_[0];
    const int extra = std::max(1, static_cast<int>(std::ceil(ahead / params_.spacing_tip)));
    if (extra >= cap) return Build(src, 0, boundary);
    for (int e = 0; e < extra; ++e) {
      const Real s = ahead * e / extra;
      ns[out_n] = s;
      nx[out_n++] = tip + dir * (ahead - s);
    }
  }
  for (int i = 0; i < n && out_n < cap; ++i) {
    const Real s = s_[i] + shift;
    if (s < 0) continue;  // beyond the new leader's tip: the old leader withdrew from there
    if (out_n == 0 && s > 1e-7 && i > 0) {
      // the new tip lies between two old nodes: a node exactly there, so that the rod starts at
      // the tip (a first node behind it would be taken for the tip, and a later lead change
      // measured from it would build an edge far shorter than its rest length)
      const Real s0 = s_[i - 1] + shift;
      const Real f = s / (s - s0);
      ns[out_n] = 0;
      nx[out_n++] = x_[i] * (1 - f) + x_[i - 1] * f;
      if (s < 0.2 * params_.spacing_tip) continue;  // too close to the new node: drop it
    }
    if (out_n > 0 && s <= ns[out_n - 1] + 1e-7) continue;
    ns[out_n] = s;
    nx[out_n++] = x_[i];
  }
  // each new edge keeps the material frame of the old edge at its middle (the shared frame is
  // the leader's material frame, turned below by the roll between the two leaders)
  for (int j = 0, e = 0; j + 1 < out_n; ++j) {
    const Real mid = 0.5 * (ns[j] + ns[j + 1]) - shift;  // old material coordinate
    while (e + 2 < n && s_[e + 1] < mid) ++e;
    nm1[j] = material_m1(e);
  }
  if (out_n < 2 || !BuildFromPoints(src, ns, nx, out_n, boundary, nm1, turn)) return Build(src, 0, boundary);
  return Ok{};
}

Real Rod::TargetSpacing(Real s, Real kappa) const {
  Real h = std::min(params_.spacing_max, params_.spacing_tip + params_.spacing_growth * std::max(s, 0.0));
  if (kappa > 1e-9) h = std::min(h, params_.max_turn_per_edge / kappa);
  return std::max(h, 0.25 * params_.spacing_tip);
}

// integrated rest curvature over the vertex's Voronoi cell (the part beyond the proximal node
// lies in the sheath, straightened, so it counts as zero)
void Rod::ComputeRestTurn(const SectionSource& src, int i) {
  rest_turn1_[i] = rest_turn2_[i] = 0;
  if (i <= 0 || i >= n_) return;
  const Real a = s_[i] - 0.5 * (s_[i] - s_[i - 1]);
  const Real b = i + 1 < n_ ? s_[i] + 0.5 * (s_[i + 1] - s_[i]) : s_[i];
  src.RestTurn(a, b, rest_turn1_[i], rest_turn2_[i]);
  // the sheath holds the material inside it straight, and material just out of it takes its
  // rest shape over a ramp of kSheathRampTips tip spacings, not at once: a node inserted (or
  // removed) at the sheath where the device is shaped (a J-tip leaving the sheath, a JL4 pulled
  // in) then does not bring its whole rest turn in one step
  const Real w = SheathRamp(s_[n_ - 1] - s_[i]);
  rest_turn1_[i] *= w;
  rest_turn2_[i] *= w;
}

Real Rod::SheathRamp(Real d) const {
  const Real t = std::clamp(d / (kSheathRampTips * params_.spacing_tip), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

void Rod::RefreshSheathRamp(const SectionSource& src) {
  // the vertices within the ramp, and the first one past it (it has just left it)
  const Real reach = kSheathRampTips * params_.spacing_tip;
  for (int i = n_ - 3; i >= 1; --i) {
    ComputeRestTurn(src, i);
    if (s_[n_ - 1] - s_[i] > reach) break;
  }
}

void Rod::SetSpacing(Real spacing_tip, Real spacing_max, Real spacing_growth) {
  if (spacing_tip > 0 && spacing_max >= spacing_tip && spacing_growth >= 0) {
    params_.spacing_tip = spacing_tip;
    params_.spacing_max = spacing_max;
    params_.spacing_growth = spacing_growth;
  }
}

void Rod::RefreshProperties(const SectionSource& src) {
  for (int i = 0; i < n_; ++i) props_[i] = src.At(s_[i]);
  for (int i = 0; i < n_; ++i) ComputeRestTurn(src, i);
}

void Rod::RefreshProperties(const SectionSource& src, Real s_from, Real s_to) {
  // nodes are sorted by s: find the range, then widen by one for the Voronoi cells
  int i0 = 0;
  while (i0 < n_ && s_[i0] < s_from) ++i0;
  int i1 = i0;
  while (i1 < n_ && s_[i1] <= s_to) ++i1;
  for (int i = i0; i < i1; ++i) props_[i] = src.At(s_[i]);
  const int a = std::max(0, i0 - 1), b = std::min(n_, i1 + 1);
  for (int i = a; i < b; ++i) ComputeRestTurn(src, i);
}

Status Rod::Build(const SectionSource& src, Real s_tip, const RodBoundary& b) {
  if (!(b.insertion > s_tip)) return MakeError(ErrorCode::InvalidArgument, "Rod::Build: insertion must exceed s_tip");
  // material stations from the tip, spacing from TargetSpacing with a curvature look-ahead
  std::vector<Real>& s = tri_r_;  // reuse scratch (capacity max_nodes)
  int n = 0;
  Real cur = s_tip;
  s[n++] = cur;
  while (true) {
    Real h = TargetSpacing(cur, 0);
    for (int k = 0; k <= 4; ++k) {  // look ahead over the candidate edge for curved parts
      const SectionProps p = src.At(cur + h * k / 4.0);
      h = std::min(h, TargetSpacing(cur, std::hypot(p.kappa1, p.kappa2)));
    }
    if (cur + 1.5 * h >= b.insertion) break;
    cur += h;
    if (n >= params_.max_nodes - 1) return MakeError(ErrorCode::InvalidArgument, "Rod::Build: more nodes than max_nodes");
    s[n++] = cur;
  }
  s[n++] = b.insertion;
  if (n < 2) return MakeError(ErrorCode::InvalidArgument, "Rod::Build: too short");
  for (int i = 0; i < n; ++i) s_[i] = s[i];
  n_ = n;
  boundary_ = b;
  boundary_.direction = Normalized(b.direction);
  last_good_boundary_ = boundary_;
  RefreshProperties(src);
  // integrate the rest shape from the proximal node toward the tip (edges point proximally)
  Vec3 t = -boundary_.direction;  // ghost edge tangent
  ghost_d1_ = AnyPerpendicular(t);
  ghost_dir_ = boundary_.direction;
  // roll is about the distal direction; theta turns about the (proximal) edge tangent
  Vec3 m1 = Rotate(ghost_d1_, t, -boundary_.roll);
  d1_[n_ - 1] = ghost_d1_;
  theta_[n_ - 1] = -boundary_.roll;
  x_[n_ - 1] = boundary_.position;
  for (int i = n_ - 1; i >= 1; --i) {
    // vertex i turns edge i-1 into edge i by |Phi| about t_v x n (invariant frame argument)
    const Real p1 = rest_turn1_[i], p2 = rest_turn2_[i];
    const Real phi = std::hypot(p1, p2);
    if (phi > 1e-14) {
      const Vec3 m2 = Cross(t, m1);
      const Vec3 nrm = (m1 * p1 + m2 * p2) / phi;
      const Vec3 axis = Normalized(Cross(t, nrm));
      t = Normalized(Rotate(t, axis, -phi));
      m1 = OrthoUnit(Rotate(m1, axis, -phi), t);
    }
    d1_[i - 1] = m1;
    theta_[i - 1] = 0;
    x_[i - 1] = x_[i] - t * (s_[i] - s_[i - 1]);
  }
  for (int i = 0; i < n_; ++i) {
    v_[i] = Vec3{};
    fext_[i] = Vec3{};
    fcontact_[i] = Vec3{};
    ext_torque_[i] = 0;
    twist_ref_[i] = 0;
  }
  return Status(Ok{});
}

Status Rod::BuildFromPoints(const SectionSource& src, const Real* s, const Vec3* x, int n, const RodBoundary& b,
                            const Vec3* m1, Real turn) {
  if (n < 2 || n > params_.max_nodes) return MakeError(ErrorCode::InvalidArgument, "Rod::BuildFromPoints: bad node count");
  for (int i = 1; i < n; ++i)
    if (!(s[i] > s[i - 1])) return MakeError(ErrorCode::InvalidArgument, "Rod::BuildFromPoints: s must ascend");
  n_ = n;
  for (int i = 0; i < n; ++i) {
    s_[i] = s[i];
    x_[i] = x[i];
    v_[i] = Vec3{};
    fext_[i] = Vec3{};
    fcontact_[i] = Vec3{};
    ext_torque_[i] = 0;
    twist_ref_[i] = 0;
  }
  boundary_ = b;
  boundary_.direction = Normalized(b.direction);
  last_good_boundary_ = boundary_;
  RefreshProperties(src);
  // reference frames: space-parallel transport from the sheath edge to the tip, uniform roll
  Vec3 t = -boundary_.direction;
  ghost_d1_ = AnyPerpendicular(t);
  ghost_dir_ = boundary_.direction;
  d1_[n_ - 1] = ghost_d1_;
  theta_[n_ - 1] = -boundary_.roll;
  Vec3 d = ghost_d1_;
  const Real cos_turn = std::cos(turn), sin_turn = std::sin(turn);
  for (int j = n_ - 2; j >= 0; --j) {
    const Vec3 tj = Normalized(x_[j + 1] - x_[j]);
    d = OrthoUnit(Transport(d, t, tj), tj);
    d1_[j] = d;
    theta_[j] = -boundary_.roll;
    if (m1) {
      // the given material direction turned by `turn` about the edge (m1 is normal to it), as an
      // angle from the reference frame, unwrapped against the edge before it (the twist between
      // them is well below a turn)
      const Vec3 mt = m1[j] * cos_turn + Cross(tj, m1[j]) * sin_turn;
      if (LengthSq(mt - tj * Dot(mt, tj)) > 1e-12) {
        const Real prev = theta_[j + 1];
        theta_[j] = prev + std::remainder(SignedAngle(d, OrthoUnit(mt, tj), tj) - prev, 2 * kPi);
      }
    }
    t = tj;
  }
  return Status(Ok{});
}

// [SECTION] boundary + resampling

void Rod::InsertNode(const SectionSource& src, int at, Real s, const Vec3& x) {
  // node arrays [at, n) move up; edge arrays [at-1, n) move up (edge at-1 is split, both halves
  // keep its frame and twist; index n-1 is the ghost edge)
  const int cnt = n_ - at;
  for (auto* v : {&x_, &v_, &fext_, &fcontact_, &x0_}) ShiftUp(*v, at, cnt);
  ShiftUp(s_, at, cnt);
  ShiftUp(props_, at, cnt);
  ShiftUp(rest_turn1_, at, cnt);
  ShiftUp(rest_turn2_, at, cnt);
  ShiftUp(twist_ref_, at, cnt);
  ShiftUp(roll_friction_, at, cnt);
  roll_friction_[at] = 0;
  ShiftUp(d1_, at - 1, cnt + 1);
  ShiftUp(tan_, at - 1, cnt + 1);
  ShiftUp(theta_, at - 1, cnt + 1);
  ShiftUp(ext_torque_, at - 1, cnt + 1);
  ++n_;
  s_[at] = s;
  x_[at] = x;
  x0_[at] = x;
  v_[at] = (v_[at - 1] + v_[at + 1]) * 0.5;
  fext_[at] = Vec3{};
  fcontact_[at] = Vec3{};
  props_[at] = src.At(s);
  twist_ref_[at] = 0;  // both halves of the split edge share its frame
  for (int i = std::max(1, at - 1); i <= std::min(n_ - 1, at + 1); ++i) ComputeRestTurn(src, i);
}

void Rod::RemoveNode(int at) {
  // interior node only: edges at-1 and at merge into at-1
  const int cnt = n_ - at - 1;
  // the merged edge keeps edge at-1's frame: the next vertex inherits both reference twists
  if (at + 1 < n_) twist_ref_[at + 1] += twist_ref_[at];
  ShiftDown(twist_ref_, at + 1, cnt);
  ShiftDown(roll_friction_, at + 1, cnt);
  for (auto* v : {&x_, &v_, &fext_, &fcontact_, &x0_}) ShiftDown(*v, at + 1, cnt);
  ShiftDown(s_, at + 1, cnt);
  ShiftDown(props_, at + 1, cnt);
  ShiftDown(rest_turn1_, at + 1, cnt);
  ShiftDown(rest_turn2_, at + 1, cnt);
  ShiftDown(d1_, at + 1, cnt);
  ShiftDown(tan_, at + 1, cnt);
  ShiftDown(theta_, at + 1, cnt);
  ShiftDown(ext_torque_, at + 1, cnt);
  --n_;
}

void Rod::UpdateProximal(const SectionSource& src, RodStepReport& rep) {
  // the proximal node's material coordinate is the inserted length; keep at least 2 nodes
  const Real min_edge = 0.05 * params_.spacing_tip;
  const Real ins_wanted = boundary_.insertion;
  Real ins = ins_wanted;
  // retract: drop the node next to the sheath once it is within a quarter spacing of it
  while (n_ > 2 && ins < s_[n_ - 2] + 0.25 * TargetSpacing(s_[n_ - 2], 0)) {
    RemoveNode(n_ - 2);
    ++rep.nodes_removed;
  }
  ins = std::max(ins, s_[n_ - 2] + min_edge);
  s_[n_ - 1] = ins;
  props_[n_ - 1] = src.At(ins);
  // push: split the last edge while it is longer than 1.5x the target spacing; the new node lies
  // on the chord at its material fraction, so the shape does not jump
  while (n_ < params_.max_nodes) {
    const Real h = TargetSpacing(s_[n_ - 2], 0);
    if (s_[n_ - 1] - s_[n_ - 2] <= 1.5 * h) break;
    const Real snew = s_[n_ - 2] + h;
    const Real f = (snew - s_[n_ - 2]) / (s_[n_ - 1] - s_[n_ - 2]);
    const Vec3 xnew = x_[n_ - 2] + (x_[n_ - 1] - x_[n_ - 2]) * f;
    InsertNode(src, n_ - 1, snew, xnew);
    ++rep.nodes_added;
  }
  ComputeRestTurn(src, n_ - 2);
  ComputeRestTurn(src, n_ - 1);
  RefreshSheathRamp(src);
}

int Rod::Resample(const SectionSource& src) {
  int changed = 0;
  // split long edges at the chord midpoint: the rod is inextensible, so the old chord is the
  // rest length and only its midpoint gives both halves their rest length (a Hermite point off
  // the chord would be stretched by EA). Existing nodes keep their positions; the new vertex's
  // rest turn then bends the rod smoothly into the finer discretisation over a few steps.
  for (int j = 0; j + 1 < n_ && n_ < params_.max_nodes; ++j) {
    const Real smid = 0.5 * (s_[j] + s_[j + 1]);
    const SectionProps p = src.At(smid);
    const Real target = TargetSpacing(smid, std::hypot(p.kappa1, p.kappa2));
    const Real len = s_[j + 1] - s_[j];
    if (len <= 1.5 * target) continue;
    // m equal pieces along the chord
    const int m = std::min(static_cast<int>(std::ceil(len / target)), params_.max_nodes - n_ + 1);
    const Vec3 xa = x_[j], xb = x_[j + 1];
    const Real sa = s_[j];
    for (int q = 1; q < m; ++q) {
      const Real f = static_cast<Real>(q) / m;
      InsertNode(src, j + q, sa + len * f, xa + (xb - xa) * f);
      ++changed;
    }
    j += m - 1;
  }
  // merge short edges in straight parts (both neighbours short, little rest and actual curvature);
  // a node is re-checked after its neighbour went, so one call coarsens by more than 2x
  for (int i = 1; i + 1 < n_ - 1; ++i) {
    while (i + 1 < n_ - 1) {
      const Real target = TargetSpacing(s_[i], std::hypot(props_[i].kappa1, props_[i].kappa2));
      if (s_[i + 1] - s_[i - 1] > 0.9 * target) break;
      if (std::hypot(rest_turn1_[i], rest_turn2_[i]) > 1e-3) break;
      if (sim::Length(rodmath::Curvature(x_[i - 1], x_[i], x_[i + 1], false).kb) > 0.02) break;
      RemoveNode(i);
      ComputeRestTurn(src, i - 1 >= 1 ? i - 1 : 1);
      ComputeRestTurn(src, i);
      ++changed;
    }
  }
  return changed;
}

void Rod::ClearExternal() {
  for (int i = 0; i < n_; ++i) {
    fext_[i] = Vec3{};
    ext_torque_[i] = 0;
  }
}

}  // namespace sim
