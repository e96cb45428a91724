// Rod model: discrete elastic rod, implicit (backward Euler) Newton step with a banded matrix.
//
// Why this model. Guidewires and catheters are thin, nearly inextensible, isotropic rods moving
// through blood, where drag dominates inertia by orders of magnitude. Discrete Elastic Rods
// (Bergou, Wardetzky, Robinson, Audoly, Grinspun, SIGGRAPH 2008) give a centreline-only model
// (3 DOF per node + one twist angle per edge) whose bending energy converges to Kirchhoff's, and
// for a round cross-section bending and twist couple only through the rest-curvature direction.
// A backward-Euler step on such a chain is the minimiser of an incremental potential whose
// Newton matrix is banded (half bandwidth 8 scalars), so each Newton iteration is O(n) with a
// banded LDL^T (band_ldlt.h) and unconditionally stable; a backtracking line search on the same
// potential makes every iteration decrease it, so the stiffest device cannot blow up at 1 ms.
// Twist is solved after positions (staggered, "quasi-static twist" as in Bergou 2008 §5 and
// Bergou et al. 2010 "Discrete Viscous Threads"), as a tridiagonal Newton step.
//
// Energies (SI, l = rest edge length, lbar_i = (l_{i-1} + l_i) / 2 the Voronoi length):
//   stretch  E_s = 1/2 EA / l (|e_j| - l_j)^2                           (nearly inextensible)
//   bend     E_b = 1/2 EI / lbar |kb_i - kbbar_i|^2                   (Bergou 2008 eq. 4 with the
//            curvature binormal kb_i = 2 e_{i-1} x e_i / (|e_{i-1}||e_i| + e_{i-1}.e_i), §4.2 eq. 1)
//   twist    E_t = 1/2 GJ / lbar (theta_i - theta_{i-1} + ref_twist_i)^2   (Bergou 2008 §4.2, eq. 5)
//   kbbar_i  = 2 tan(|Phi_i|/2) t_i x n_i: the rest turning angle Phi_i (integrated rest curvature
//            over the Voronoi cell) about the direction n_i = Phi_1 m1 + Phi_2 m2 of the vertex's
//            material frame. Rolling the proximal end rolls m1, m2 and so turns a shaped tip.
// Gradient of kb (exact, from differentiating the definition; reduces to Bergou 2008 §7 eq. for
// unit edges):  d kb / d x_{i+1} = (2 [e_{i-1}]x - kb (|e_{i-1}| t_i + e_{i-1})^T) / D,
//               d kb / d x_{i-1} = (2 [e_i]x + kb (|e_i| t_{i-1} + e_i)^T) / D,   d/dx_i = -(sum).
// The Hessian is Gauss-Newton for bending (J^T B J, SPD) plus the exact stretch Hessian with the
// compressive geometric part clamped (standard PSD projection), so the Newton matrix is SPD and
// every direction descends; the gradient is exact, so the converged state is the exact equilibrium.
//
// Step (backward Euler, Baraff & Witkin 1998 as an optimisation, e.g. Gast et al. 2015 eq. 4):
//   x = argmin  E(x) + sum_i m_i/(2h^2) |x_i - x~_i|^2 + c_i/(2h) |x_i - x0_i|^2 - f.x + E_contact
// with x~ = x0 + h v0 and c_i the blood drag of the node's length.
// Contacts: E_c = 1/2 k min(0, gap + n.(x - x0))^2 (stiff penalty, k = EA / lbar), regularised
// Coulomb friction as a lagged quadratic 1/2 k_f |P_t (x - x0)|^2 with
// k_f = mu N / (h max(|v_t|, v_eps)) (the lagged-friction potential of Li et al. 2020 "IPC" §5).
//
// [SECTION] small math   [SECTION] DeviceSectionSource / composite   [SECTION] creation + layout
// [SECTION] boundary + resampling   [SECTION] position solve   [SECTION] twist   [SECTION] queries
#include "sim/rod.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "device/band_ldlt.h"

namespace sim {

namespace {

// [SECTION] small math

struct M3 {
  Real m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  Real& operator()(int r, int c) { return m[3 * r + c]; }
  Real operator()(int r, int c) const { return m[3 * r + c]; }
};

M3 Outer(const Vec3& a, const Vec3& b) {
  M3 o;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o(r, c) = a[r] * b[c];
  return o;
}
M3 Scale(const M3& a, Real s) {
  M3 o;
  for (int k = 0; k < 9; ++k) o.m[k] = a.m[k] * s;
  return o;
}
Vec3 MulT(const M3& a, const Vec3& v) {  // a^T v
  return {a(0, 0) * v.x + a(1, 0) * v.y + a(2, 0) * v.z, a(0, 1) * v.x + a(1, 1) * v.y + a(2, 1) * v.z,
          a(0, 2) * v.x + a(1, 2) * v.y + a(2, 2) * v.z};
}
// out = s * a^T b
void AtB(const M3& a, const M3& b, Real s, Real out[9]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = s * (a(0, r) * b(0, c) + a(1, r) * b(1, c) + a(2, r) * b(2, c));
}

// parallel transport of v from unit tangent a to unit tangent b (Rodrigues about a x b)
Vec3 Transport(const Vec3& v, const Vec3& a, const Vec3& b) {
  const Vec3 k = Cross(a, b);
  const Real c = Dot(a, b);
  if (c < -0.999999) return v - 2 * Dot(v, a) * a;  // reversal: reflect (degenerate, not expected)
  return v * c + Cross(k, v) + k * (Dot(k, v) / (1 + c));
}
// rotation of v about unit axis by angle
Vec3 Rotate(const Vec3& v, const Vec3& axis, Real ang) {
  const Real c = std::cos(ang), s = std::sin(ang);
  return v * c + Cross(axis, v) * s + axis * (Dot(axis, v) * (1 - c));
}
// signed angle from a to b about unit axis t (a, b perpendicular to t)
Real SignedAngle(const Vec3& a, const Vec3& b, const Vec3& t) { return std::atan2(Dot(Cross(a, b), t), Dot(a, b)); }

Vec3 OrthoUnit(const Vec3& d, const Vec3& t) {
  const Vec3 p = d - t * Dot(d, t);
  const Real l = sim::Length(p);
  return l > 1e-12 ? p / l : AnyPerpendicular(t);
}

// curvature binormal at a vertex and its Jacobians (3x3 per stencil node), Bergou 2008 §4.2 / §7
struct Curv {
  Vec3 kb;
  M3 jm, j0, jp;  // d kb / d x_{i-1}, x_i, x_{i+1}
};
Curv Curvature(const Vec3& xm, const Vec3& x0, const Vec3& xp, bool jacobians) {
  Curv c;
  const Vec3 e0 = x0 - xm, e1 = xp - x0;
  const Real l0 = sim::Length(e0), l1 = sim::Length(e1);
  const Real d = std::max(l0 * l1 + Dot(e0, e1), 1e-30);
  c.kb = Cross(e0, e1) * (2.0 / d);
  if (!jacobians) return c;
  const Vec3 a = (l0 > 0 ? e0 * (l1 / l0) : Vec3{}) + e1;  // |e1| t0 + e1
  const Vec3 b = (l1 > 0 ? e1 * (l0 / l1) : Vec3{}) + e0;  // |e0| t1 + e0
  const Real inv = 1.0 / d;
  // jm = (2 [e1]x + kb a^T) / D,  jp = (2 [e0]x - kb b^T) / D,  j0 = -(jm + jp)
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) {
      c.jm(r, q) = c.kb[r] * a[q] * inv;
      c.jp(r, q) = -c.kb[r] * b[q] * inv;
    }
  const Real s1 = 2 * inv;
  c.jm(0, 1) -= s1 * e1.z; c.jm(0, 2) += s1 * e1.y; c.jm(1, 0) += s1 * e1.z;
  c.jm(1, 2) -= s1 * e1.x; c.jm(2, 0) -= s1 * e1.y; c.jm(2, 1) += s1 * e1.x;
  c.jp(0, 1) -= s1 * e0.z; c.jp(0, 2) += s1 * e0.y; c.jp(1, 0) += s1 * e0.z;
  c.jp(1, 2) -= s1 * e0.x; c.jp(2, 0) -= s1 * e0.y; c.jp(2, 1) += s1 * e0.x;
  for (int k = 0; k < 9; ++k) c.j0.m[k] = -(c.jm.m[k] + c.jp.m[k]);
  return c;
}

template <class T>
void ShiftUp(std::vector<T>& v, int from, int count) {  // v[from..from+count) -> v[from+1..]
  std::copy_backward(v.begin() + from, v.begin() + from + count, v.begin() + from + count + 1);
}
template <class T>
void ShiftDown(std::vector<T>& v, int from, int count) {  // v[from..from+count) -> v[from-1..]
  std::copy(v.begin() + from, v.begin() + from + count, v.begin() + from - 1);
}

}  // namespace

// [SECTION] DeviceSectionSource / composite

void SectionSource::RestTurn(Real a, Real b, Real& turn1, Real& turn2) const {
  turn1 = turn2 = 0;
  const int kSamples = 8;
  const Real h = (b - a) / kSamples;
  for (int k = 0; k < kSamples; ++k) {
    const SectionProps p = At(a + (k + 0.5) * h);
    turn1 += p.kappa1 * h;
    turn2 += p.kappa2 * h;
  }
}

void DeviceSectionSource::RestTurn(Real a, Real b, Real& turn1, Real& turn2) const {
  // arcs have constant curvature: exact overlap integral
  turn1 = turn2 = 0;
  const Real a_mm = (a + offset_) / kMm, b_mm = (b + offset_) / kMm;
  for (const auto& arc : d_->tip.arcs) {
    const Real lo = std::max(a_mm, arc.from_mm), hi = std::min(b_mm, arc.to_mm);
    if (hi <= lo) continue;
    const Real turn = arc.angle_deg * kDeg * (hi - lo) / (arc.to_mm - arc.from_mm);
    turn1 += turn * std::cos(arc.plane_deg * kDeg);
    turn2 += turn * std::sin(arc.plane_deg * kDeg);
  }
}

void CompositeSectionSource::RestTurn(Real a, Real b, Real& turn1, Real& turn2) const {
  // EI-weighted at 4 midpoints, evaluating only EI and curvature of each layer
  turn1 = turn2 = 0;
  const int kSamples = 4;
  const Real h = (b - a) / kSamples;
  for (int k = 0; k < kSamples; ++k) {
    const Real u = a + (k + 0.5) * h;
    Real ei = 0, k1 = 0, k2 = 0;
    for (int i = 0; i < count_; ++i) {
      const auto& l = layers_[i];
      if (!l.device || u < l.tip_u || u > l.end_u || u - l.tip_u > l.device->length_mm * kMm) continue;
      const Real e = DeviceEI(*l.device, u - l.tip_u);
      Real c1, c2;
      DeviceRestCurvature(*l.device, u - l.tip_u, c1, c2);
      const Real c = cos_roll_[i], s = sin_roll_[i];
      ei += e;
      k1 += e * (c * c1 - s * c2);
      k2 += e * (s * c1 + c * c2);
    }
    if (ei > 0) {
      turn1 += k1 / ei * h;
      turn2 += k2 / ei * h;
    }
  }
}

SectionProps DeviceSectionSource::At(Real s) const {
  SectionProps p;
  const Real sd = s + offset_;
  p.ei = DeviceEI(*d_, sd);
  p.gj = DeviceGJ(*d_, sd, p.ei);
  p.ea = DeviceEA(*d_, sd);
  p.mass_per_length = DeviceMassPerLength(*d_);
  p.radius = 0.5 * d_->outer_diameter_mm * kMm;
  DeviceRestCurvature(*d_, sd, p.kappa1, p.kappa2);
  p.mu = d_->friction;
  return p;
}

CompositeSectionSource::CompositeSectionSource(const CoaxialLayer* layers, int count) {
  count_ = std::min(std::max(count, 0), kMaxLayers);
  for (int i = 0; i < count_; ++i) {
    layers_[i] = layers[i];
    cos_roll_[i] = std::cos(layers[i].roll);
    sin_roll_[i] = std::sin(layers[i].roll);
  }
}

int CompositeSectionSource::Outermost(Real u) const {
  int best = -1;
  for (int i = 0; i < count_; ++i) {
    const auto& l = layers_[i];
    if (!l.device || u < l.tip_u || u > l.end_u || u - l.tip_u > l.device->length_mm * kMm) continue;
    if (best < 0 || l.device->outer_diameter_mm > layers_[best].device->outer_diameter_mm) best = i;
  }
  return best;
}

int CompositeSectionSource::Leading() const {
  int best = -1;
  for (int i = 0; i < count_; ++i)
    if (layers_[i].device && (best < 0 || layers_[i].tip_u < layers_[best].tip_u)) best = i;
  return best;
}

SectionProps CompositeSectionSource::At(Real u) const {
  SectionProps sum;
  sum.mu = 0;
  Real k1 = 0, k2 = 0;
  for (int i = 0; i < count_; ++i) {
    const auto& l = layers_[i];
    if (!l.device || u < l.tip_u || u > l.end_u || u - l.tip_u > l.device->length_mm * kMm) continue;
    const SectionProps p = DeviceSectionSource(*l.device).At(u - l.tip_u);
    // summed stiffness: coaxial layers bend together (parallel springs)
    sum.ei += p.ei;
    sum.gj += p.gj;
    sum.ea += p.ea;
    sum.mass_per_length += p.mass_per_length;
    // rest curvature: EI-weighted, each layer's frame rolled by its roll
    const Real c = cos_roll_[i], s = sin_roll_[i];
    k1 += p.ei * (c * p.kappa1 - s * p.kappa2);
    k2 += p.ei * (s * p.kappa1 + c * p.kappa2);
  }
  if (sum.ei > 0) {
    sum.kappa1 = k1 / sum.ei;
    sum.kappa2 = k2 / sum.ei;
  }
  const int o = Outermost(u);
  if (o >= 0) {
    sum.radius = 0.5 * layers_[o].device->outer_diameter_mm * kMm;
    sum.mu = layers_[o].device->friction;
  }
  return sum;
}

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
  r.dtw_.assign(2 * n, Vec3{});
  for (auto* v : {&r.tw0_, &r.roll_friction_, &r.s_, &r.rest_turn1_, &r.rest_turn2_, &r.theta_, &r.text_, &r.twist_ref_, &r.tri_a_, &r.tri_b_,
                  &r.tri_c_, &r.tri_r_, &r.theta_start_, &r.twist_ref_start_})
    v->assign(n, 0.0);
  r.props_.assign(n, SectionProps{});
  r.band_.assign(3 * n * band::kW, 0.0);
  r.band_copy_.assign(3 * n * band::kW, 0.0);
  r.rhs_.assign(3 * n, 0.0);
  r.inv_d_.assign(3 * n, 0.0);
  const size_t nc = static_cast<size_t>(p.max_contacts);
  r.contact_k_.assign(nc, 0.0);
  r.contact_k2_.assign(nc, 0.0);
  r.contact_y_.assign(nc, 0.0);
  r.friction_k_.assign(nc, 0.0);
  r.contact_on_.assign(nc, 0);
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

Vec3 Rod::Ghost() const {
  const Real lg = n_ >= 2 ? std::max(s_[n_ - 1] - s_[n_ - 2], params_.spacing_tip) : params_.spacing_tip;
  return x_[n_ - 1] - boundary_.direction * lg;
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
    text_[i] = 0;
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
    text_[i] = 0;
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
  ShiftUp(text_, at - 1, cnt + 1);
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
  ShiftDown(text_, at + 1, cnt);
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
      if (sim::Length(Curvature(x_[i - 1], x_[i], x_[i + 1], false).kb) > 0.02) break;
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
    text_[i] = 0;
  }
}

// [SECTION] position solve

namespace {
// rest-curvature binormal of vertex i from the lagged material frame (see file header)
struct FrameView {
  const Vec3* x;
  const Vec3* d1;
  const Real* theta;
  int n;
  Vec3 ghost;
  bool clamped;
  Vec3 Node(int i) const { return i < n ? x[i] : ghost; }
};
}  // namespace

// vertex material frame (m1, m2), tangent and the reference twist of vertex i. The reference
// twist is kept continuous in time (unwrapped against its last value `ref_prev`), as Bergou et al.
// 2010 ("Discrete Viscous Threads", §4.2) do: a raw angle in (-pi, pi] would jump by 2 pi once the
// edge frames' holonomy passes pi (a whirling shaped tip) and inject 2 pi of twist.
static void VertexFrame(const FrameView& f, int i, Real ref_prev, Vec3& tv, Vec3& m1, Vec3& m2, Real& ref_twist) {
  const Vec3 t0 = Normalized(f.Node(i) - f.Node(i - 1));
  const Vec3 t1 = Normalized(f.Node(i + 1) - f.Node(i));
  tv = Normalized(t0 + t1);
  const Vec3 p = OrthoUnit(Transport(f.d1[i - 1], t0, t1), t1);
  const Real raw = SignedAngle(p, OrthoUnit(f.d1[i], t1), t1);
  ref_twist = ref_prev + std::remainder(raw - ref_prev, 2 * kPi);
  const Vec3 dv = OrthoUnit(Transport(f.d1[i - 1], t0, tv), tv);
  // material angle at the vertex, measured from dv: theta_{i-1} + half the edge-to-edge twist
  const Real a = f.theta[i - 1] + 0.5 * (f.theta[i] + ref_twist - f.theta[i - 1]);
  const Vec3 bv = Cross(tv, dv);
  m1 = dv * std::cos(a) + bv * std::sin(a);
  m2 = Cross(tv, m1);
}

RodStepReport Rod::Step(const SectionSource& src, const RodContact* contacts, int contact_count) {
  RodStepReport rep;
  if (n_ < 2) return rep;
  // reject a bad boundary before touching state: keep the last good one
  {
    const RodBoundary& b = boundary_;
    const bool good = IsFinite(b.position) && IsFinite(b.direction) && LengthSq(b.direction) > 1e-24 &&
                      std::isfinite(b.roll) && std::isfinite(b.insertion);
    if (good) last_good_boundary_ = boundary_;
    else {
      boundary_ = last_good_boundary_;
      rep.bad_input = true;
    }
  }
  // proximal boundary: insertion adds / removes nodes behind the sheath node
  UpdateProximal(src, rep);
  // backup for rollback, start-of-step positions, tangents for time-parallel transport
  for (int i = 0; i < n_; ++i) {
    x_start_[i] = x_[i];
    v_start_[i] = v_[i];
    d1_start_[i] = d1_[i];
    theta_start_[i] = theta_[i];
    twist_ref_start_[i] = twist_ref_[i];
    x0_[i] = x_[i];
  }
  const Vec3 old_dir = ghost_dir_;
  for (int j = 0; j + 1 < n_; ++j) tan_[j] = Normalized(x_[j + 1] - x_[j]);
  // drive the proximal node
  const Vec3 new_dir = Normalized(boundary_.direction);
  boundary_.direction = new_dir;
  if (boundary_.mode != ProximalMode::Free) x_[n_ - 1] = boundary_.position;
  ghost_d1_ = OrthoUnit(Transport(ghost_d1_, old_dir * -1.0, new_dir * -1.0), new_dir * -1.0);
  d1_[n_ - 1] = ghost_d1_;
  ghost_dir_ = new_dir;
  if (boundary_.mode == ProximalMode::Clamped) theta_[n_ - 1] = -boundary_.roll;
  // inertial prediction (in the step potential's inertia term). The first iterate is the
  // step-start state (the driven node already moved), not the prediction: the line search only
  // ever lowers the step potential, so it stays below the first iterate's, and a step the two Newton
  // iterations leave unconverged damps instead of carrying its error into the next step's
  // velocity. From the prediction x0 + v h an unconverged step kept part of a velocity the
  // solve had not balanced: with a soft wall a free span of the body swung 1-2 mm per step, a
  // self-sustained oscillation that eight iterations removed and four did not.
  const Real h = params_.dt;
  for (int i = 0; i + 1 < n_; ++i) xtilde_[i] = x0_[i] + v_[i] * h;
  xtilde_[n_ - 1] = x_[n_ - 1];
  if (boundary_.mode == ProximalMode::Free) xtilde_[n_ - 1] = x0_[n_ - 1] + v_[n_ - 1] * h;

  RodStepReport s = Solve(contacts, contact_count, true, params_.newton_iterations, params_.newton_tolerance);
  s.nodes_added = rep.nodes_added;
  s.nodes_removed = rep.nodes_removed;
  s.bad_input = rep.bad_input;

  // diverged: roll back, report, never throw
  bool finite = true;
  for (int i = 0; i < n_; ++i) finite = finite && IsFinite(x_[i]);
  if (!finite) {
    for (int i = 0; i < n_; ++i) {
      x_[i] = x_start_[i];
      v_[i] = v_start_[i];
      d1_[i] = d1_start_[i];
      theta_[i] = theta_start_[i];
      twist_ref_[i] = twist_ref_start_[i];
    }
    s.ok = false;
    return s;
  }
  // velocities, frames transported in time along the new tangents, then twist
  for (int i = 0; i < n_; ++i) v_[i] = (x_[i] - x0_[i]) / h;
  TransportFrames();
  for (int k = 0; k < params_.twist_iterations; ++k) SolveTwist();
  ReportProximal(s);
  return s;
}

void Rod::TransportFrames() {
  for (int j = 0; j + 1 < n_; ++j) {
    const Vec3 t = Normalized(x_[j + 1] - x_[j]);
    d1_[j] = OrthoUnit(Transport(d1_[j], tan_[j], t), t);
    tan_[j] = t;
  }
}

RodStepReport Rod::SolveStatic(const RodContact* contacts, int contact_count, int max_iterations, Real tol) {
  for (int i = 0; i < n_; ++i) {
    x0_[i] = x_[i];
    theta_start_[i] = theta_[i];
  }
  for (int j = 0; j + 1 < n_; ++j) tan_[j] = Normalized(x_[j + 1] - x_[j]);
  if (boundary_.mode != ProximalMode::Free) x_[n_ - 1] = boundary_.position;
  RodStepReport rep = Solve(contacts, contact_count, false, max_iterations, tol);
  TransportFrames();
  for (int k = 0; k < 4; ++k) SolveTwist();
  for (int i = 0; i < n_; ++i) v_[i] = Vec3{};
  ReportProximal(rep);
  return rep;
}

// tangential slip of the touching surface over the wall this step: the node's displacement plus
// what the surface moves relative to it (RodContact::surface_slip), without the normal part
static Vec3 TangentSlip(const RodContact& ct, const Vec3& dx, Real h) {
  const Vec3 d = dx + ct.surface_slip * h;
  return d - ct.normal * Dot(ct.normal, d);
}

// a node this close to the wall (a fraction of its radius) touches it: the Newton matrix carries
// the wall's stiffness
constexpr Real kTouch = 1e-3;

// the wall's normal force and energy at gap g (< 0: into it): stiffness k1, and k2 more past the
// yield y (RodParams::contact_yield)
static Real WallForce(Real k1, Real k2, Real y, Real g) {
  if (!(g < 0)) return 0;
  return -k1 * g + (g < -y ? -k2 * (g + y) : 0.0);
}
static Real WallEnergy(Real k1, Real k2, Real y, Real g) {
  if (!(g < 0)) return 0;
  return 0.5 * k1 * g * g + (g < -y ? 0.5 * k2 * (g + y) * (g + y) : 0.0);
}

inline Real Rod::LinearTwist(const Vec3* x, int i) const {
  // dm/dx of the three nodes are a, -(a + c), c times the same vector (dtw_[2i]; a, c in dtw_[2i+1])
  const Real a = dtw_[2 * i + 1].x, c = dtw_[2 * i + 1].y;
  Vec3 d = (x[i - 1] - x_lin_[i - 1]) * a - (x[i] - x_lin_[i]) * (a + c);
  if (i + 1 < n_) d += (x[i + 1] - x_lin_[i + 1]) * c;
  return tw0_[i] + Dot(dtw_[2 * i], d);
}

// total potential of the step at positions x (the line-search merit function)
Real Rod::Potential(const Vec3* x, const RodContact* contacts, int count, bool dynamic) const {
  const int n = n_;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const Vec3 ghost = x[n - 1] - boundary_.direction * std::max(s_[n - 1] - s_[n - 2], params_.spacing_tip);
  Real e = 0;
  for (int j = 0; j + 1 < n; ++j) {
    const Real l = s_[j + 1] - s_[j];
    const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
    const Real d = Distance(x[j + 1], x[j]) - l;
    e += 0.5 * ea / l * d * d;
  }
  const int last_vertex = clamped ? n - 1 : n - 2;
  for (int i = 1; i <= last_vertex; ++i) {
    const Vec3 xp = i + 1 < n ? x[i + 1] : ghost;
    const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
    const Curv c = Curvature(x[i - 1], x[i], xp, false);
    const Vec3 r = c.kb - kbar_[i];
    e += 0.5 * props_[i].ei / lbar * Dot(r, r);
    if (props_[i].gj > 0) {
      const Real m = LinearTwist(x, i);
      e += 0.5 * props_[i].gj / lbar * m * m;
    }
  }
  const Real h = params_.dt;
  for (int i = 0; i < n; ++i) {
    const Real lbar = 0.5 * ((i > 0 ? s_[i] - s_[i - 1] : 0) + (i + 1 < n ? s_[i + 1] - s_[i] : 0));
    const Real m = props_[i].mass_per_length * lbar;
    if (dynamic) {
      const Real c = params_.drag_per_length * lbar;
      e += 0.5 * m / (h * h) * LengthSq(x[i] - xtilde_[i]) + 0.5 * c / h * LengthSq(x[i] - x0_[i]);
    }
    e -= Dot(fext_[i] + params_.gravity * m, x[i]);
  }
  for (int k = 0; k < count; ++k) {
    const RodContact& ct = contacts[k];
    const Vec3 dx = x[ct.node] - x0_[ct.node];
    const Real g = ct.gap + Dot(ct.normal, dx);
    e += WallEnergy(contact_k_[k], contact_k2_[k], contact_y_[k], g);
    const Vec3 dt = TangentSlip(ct, dx, params_.dt);
    e += 0.5 * friction_k_[k] * LengthSq(dt);
  }
  return e;
}

RodStepReport Rod::Solve(const RodContact* contacts, int count, bool dynamic, int max_iterations, Real tol) {
  RodStepReport rep;
  const int n = n_;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const int nf = boundary_.mode == ProximalMode::Free ? n : n - 1;  // free nodes 0..nf-1
  const int ndof = 3 * nf;
  count = std::min(count, params_.max_contacts);
  const Real h = params_.dt;
  // lagged rest-curvature binormals from the material frames at the solve start
  {
    FrameView fv{x_.data(), d1_.data(), theta_.data(), n, Ghost(), clamped};
    const int last_vertex = clamped ? n - 1 : n - 2;
    for (int i = 1; i <= last_vertex; ++i) {
      const Real p1 = rest_turn1_[i], p2 = rest_turn2_[i];
      const Real phi = std::hypot(p1, p2);
      if (phi < 1e-14) {
        kbar_[i] = Vec3{};
        continue;
      }
      Vec3 tv, m1, m2;
      Real rt;
      VertexFrame(fv, i, twist_ref_[i], tv, m1, m2, rt);
      twist_ref_[i] = rt;
      const Vec3 nrm = (m1 * p1 + m2 * p2) / phi;
      kbar_[i] = Cross(tv, nrm) * (2.0 * std::tan(0.5 * std::min(phi, 3.0)));
    }
    kbar_[0] = Vec3{};
    if (!clamped) kbar_[n - 1] = Vec3{};
  }
  // contact stiffness per contact (auto: EA / lbar of the node)
  for (int k = 0; k < count; ++k) {
    const int i = contacts[k].node;
    contact_on_[k] = (i >= 0 && i < nf) ? 1 : 0;
    friction_k_[k] = 0;
    contact_k_[k] = contact_k2_[k] = contact_y_[k] = 0;
    if (!contact_on_[k]) continue;
    contact_y_[k] = params_.contact_yield * props_[i].radius;
    const Real lbar = 0.5 * ((i > 0 ? s_[i] - s_[i - 1] : 0) + (i + 1 < n ? s_[i + 1] - s_[i] : 0));
    const Real rigid = props_[i].ea / std::max(lbar, 1e-6);
    contact_k_[k] = params_.contact_stiffness > 0 ? params_.contact_stiffness : rigid;
    if (params_.contact_stiffness > 0 && params_.contact_yield > 0) contact_k2_[k] = rigid;
  }
  // lagged friction: normal force and slip at the step's first iterate, kept through its
  // iterations so that each one minimises the same potential
  for (int k = 0; k < count; ++k) {
    if (!contact_on_[k]) continue;
    const RodContact& ct = contacts[k];
    const Vec3 dx = x_[ct.node] - x0_[ct.node];
    const Real g = ct.gap + Dot(ct.normal, dx);
    const Real nforce = WallForce(contact_k_[k], contact_k2_[k], contact_y_[k], g);
    const Real mu = ct.mu >= 0 ? ct.mu : props_[ct.node].mu;
    const Vec3 dt = TangentSlip(ct, dx, h);
    // slip speed: the first iterate's (in a dynamic step the start state, so only the
    // surface's own slip), or the node's tangential speed over the wall at the start of the
    // step when that is larger: a friction stiffness from zero slip
    // would hold a sliding node with far more than mu N; the step-start velocity keeps a
    // sliding node's friction at mu N (Coulomb) from its second step
    const Vec3 v0 = v_start_[ct.node] + ct.surface_slip;
    const Real v0t = sim::Length(v0 - ct.normal * Dot(ct.normal, v0));
    const Real vt = std::max({sim::Length(dt) / h, v0t, slip_floor_});
    friction_k_[k] = dynamic ? mu * nforce / (h * std::max(vt, params_.friction_velocity)) : 0;
  }
  // The twist energy depends on the centreline too: the reference frames are carried by the
  // edges, so moving the nodes changes the reference twist (Bergou 2008 §7: d m_i / d x_{i-1} =
  // kb_i / (2 |e_{i-1}|), d m_i / d x_{i+1} = -kb_i / (2 |e_i|), d m_i / d x_i = minus their sum;
  // our reference twist is measured the other way round, so the signs flip). It is linearised
  // at this first iterate and kept in the step potential, so the positions feel the twist they
  // make. Without it the staggered position and twist solves feed each other where a section
  // stiff in torsion has a rest curve (a braided catheter's): a free Simmons curve whirled with
  // growing energy.
  // (tw0_ and dtw_ are set in the first iteration's bending pass, from its curvatures)
  for (int i = 0; i < n; ++i) x_lin_[i] = x_[i];
  // contacts on fixed nodes are dropped (the driver holds them)
  int used = 0;
  Real lambda_reg = 0;
  for (int it = 0; it < max_iterations; ++it) {
    // assemble gradient and banded Hessian
    Real* a = band_.data();
    std::fill(band_.begin(), band_.begin() + ndof * band::kW, 0.0);
    for (int i = 0; i < n; ++i) grad_[i] = Vec3{};
    const Vec3 ghost = Ghost();
    Real e_asm = 0;  // the step potential at x_, same terms as Potential()
    // stretch
    for (int j = 0; j + 1 < n; ++j) {
      const Real l = s_[j + 1] - s_[j];
      const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
      const Vec3 e = x_[j + 1] - x_[j];
      const Real le = sim::Length(e);
      const Vec3 t = e / le;
      const Real f = ea / l * (le - l);
      e_asm += 0.5 * ea / l * (le - l) * (le - l);
      grad_[j + 1] += t * f;
      grad_[j] -= t * f;
      // exact Hessian with the compressive geometric part clamped (PSD)
      M3 hs = Scale(Outer(t, t), ea / l);
      const Real g = std::max(f / le, 0.0);
      for (int p = 0; p < 3; ++p) hs(p, p) += g;
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) hs(p, q) -= g * t[p] * t[q];
      if (j < nf) band::AddBlock(a, j, j, hs.m);
      if (j + 1 < nf) {
        band::AddBlock(a, j + 1, j + 1, hs.m);
        const M3 neg = Scale(hs, -1.0);
        band::AddBlock(a, j + 1, j, neg.m);
      }
    }
    // bend (Gauss-Newton)
    const int last_vertex = clamped ? n - 1 : n - 2;
    for (int i = 1; i <= last_vertex; ++i) {
      const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
      const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
      const Real bk = props_[i].ei / lbar;
      const Curv c = Curvature(x_[i - 1], x_[i], xp, true);
      if (it == 0) {
        // d m / d x_{i-1} = -kb / (2 |e_{i-1}|), d m / d x_{i+1} = kb / (2 |e_i|) (0 for the ghost,
        // which moves with the driven node), d m / d x_i = minus their sum
        const Real l0 = std::max(Distance(x_[i], x_[i - 1]), 1e-12), l1 = std::max(Distance(xp, x_[i]), 1e-12);
        tw0_[i] = theta_[i] + twist_ref_[i] - theta_[i - 1];
        dtw_[2 * i] = c.kb;
        dtw_[2 * i + 1] = Vec3{-0.5 / l0, i + 1 < n ? 0.5 / l1 : 0.0, 0};
      }
      const Vec3 dk = c.kb - kbar_[i];
      e_asm += 0.5 * bk * Dot(dk, dk);
      const Vec3 r = dk * bk;
      const M3* js[3] = {&c.jm, &c.j0, &c.jp};
      const int nodes[3] = {i - 1, i, i + 1};
      for (int u = 0; u < 3; ++u) {
        if (nodes[u] >= n) continue;
        grad_[nodes[u]] += MulT(*js[u], r);
      }
      // J^T B J with j0 = -(jm + jp): three products give all six blocks
      Real hmm[9], hpp[9], hpm[9];
      AtB(c.jm, c.jm, bk, hmm);
      AtB(c.jp, c.jp, bk, hpp);
      AtB(c.jp, c.jm, bk, hpm);  // rows: node i+1, columns: node i-1
      Real h00[9], h0m[9], hp0[9];
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) {
          const int k = 3 * p + q;
          h0m[k] = -(hmm[k] + hpm[k]);                    // j0^T jm
          hp0[k] = -(hpm[k] + hpp[k]);                    // jp^T j0
          h00[k] = hmm[k] + hpp[k] + hpm[k] + hpm[3 * q + p];
        }
      // twist (linearised, Gauss-Newton kt dm dm^T on the same blocks)
      const Real kt = props_[i].gj / lbar;
      if (kt > 0) {
        const Real m = LinearTwist(x_.data(), i);
        e_asm += 0.5 * kt * m * m;
        const Vec3& kb0 = dtw_[2 * i];
        const Real ca = dtw_[2 * i + 1].x, cc = dtw_[2 * i + 1].y, cb = -(ca + cc);
        const Vec3 g = kb0 * (kt * m);
        grad_[i - 1] += g * ca;
        grad_[i] += g * cb;
        if (i + 1 < n) grad_[i + 1] += g * cc;
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < 3; ++q) {
            const int k = 3 * p + q;
            const Real kk = kt * kb0[p] * kb0[q];
            hmm[k] += ca * ca * kk;
            h00[k] += cb * cb * kk;
            h0m[k] += cb * ca * kk;
            hpp[k] += cc * cc * kk;
            hpm[k] += cc * ca * kk;
            hp0[k] += cc * cb * kk;
          }
      }
      const bool free_p = i + 1 < nf;  // node i+1 is free (not the driven node or the ghost)
      const bool free_0 = i < nf;
      band::AddBlock(a, i - 1, i - 1, hmm);
      if (free_0) {
        band::AddBlock(a, i, i, h00);
        band::AddBlock(a, i, i - 1, h0m);
      }
      if (free_p) {
        band::AddBlock(a, i + 1, i + 1, hpp);
        band::AddBlock(a, i + 1, i - 1, hpm);
        band::AddBlock(a, i + 1, i, hp0);
      }
    }
    // inertia, drag, external and gravity
    for (int i = 0; i < n; ++i) {
      const Real lbar = 0.5 * ((i > 0 ? s_[i] - s_[i - 1] : 0) + (i + 1 < n ? s_[i + 1] - s_[i] : 0));
      const Real m = props_[i].mass_per_length * lbar;
      grad_[i] -= fext_[i] + params_.gravity * m;
      e_asm -= Dot(fext_[i] + params_.gravity * m, x_[i]);
      if (dynamic) {
        const Real c = params_.drag_per_length * lbar;
        e_asm += 0.5 * m / (h * h) * LengthSq(x_[i] - xtilde_[i]) + 0.5 * c / h * LengthSq(x_[i] - x0_[i]);
        grad_[i] += (x_[i] - xtilde_[i]) * (m / (h * h)) + (x_[i] - x0_[i]) * (c / h);
        if (i < nf) {
          const Real dg = m / (h * h) + c / h;
          for (int p = 0; p < 3; ++p) band::AddEntry(a, 3 * i + p, 3 * i + p, dg);
        }
      }
    }
    // contacts: stiff penalty + lagged friction
    used = 0;
    for (int k = 0; k < count; ++k) {
      if (!contact_on_[k]) continue;
      const RodContact& ct = contacts[k];
      const Vec3 nn = ct.normal;
      const Vec3 dx = x_[ct.node] - x0_[ct.node];
      const Real g = ct.gap + Dot(nn, dx);
      M3 hc;
      if (g < 0) {
        e_asm += WallEnergy(contact_k_[k], contact_k2_[k], contact_y_[k], g);
        grad_[ct.node] -= nn * WallForce(contact_k_[k], contact_k2_[k], contact_y_[k], g);
        ++used;
      }
      // the Hessian carries each stage of the wall the node is in: the wall where it touches
      // it, the rigid stage from the yield on (both within kTouch of the radius; a step that would take it into a
      // stage it is not in is solved again below with that stage active)
      const Real touch = kTouch * props_[ct.node].radius;
      Real kn = g < touch ? contact_k_[k] : 0.0;
      if (g < touch - contact_y_[k]) kn += contact_k2_[k];
      if (kn > 0) hc = Scale(Outer(nn, nn), kn);
      const Real kf = friction_k_[k];
      if (kf > 0) {
        const Vec3 dt = TangentSlip(ct, dx, h);
        e_asm += 0.5 * kf * LengthSq(dt);
        grad_[ct.node] += dt * kf;
        for (int p = 0; p < 3; ++p) {
          hc(p, p) += kf;
          for (int q = 0; q < 3; ++q) hc(p, q) -= kf * nn[p] * nn[q];
        }
      }
      band::AddBlock(a, ct.node, ct.node, hc.m);
    }
    // residual check
    Real res = 0;
    for (int i = 0; i < nf; ++i) res = std::max({res, std::fabs(grad_[i].x), std::fabs(grad_[i].y), std::fabs(grad_[i].z)});
    rep.residual = res;
    if (tol > 0 && res < tol) break;
    // static solves of under-constrained setups (pinned, free) get a tiny proximal-point term
    Real dmax = 0;
    for (int r = 0; r < ndof; ++r) dmax = std::max(dmax, a[r * band::kW]);
    lambda_reg = dynamic ? 0 : 1e-10 * dmax;
    for (int r = 0; r < ndof; ++r) a[r * band::kW] += lambda_reg;
    // Newton direction
    for (int i = 0; i < nf; ++i)
      for (int p = 0; p < 3; ++p) rhs_[3 * i + p] = -grad_[i][p];
    if (count > 0) std::copy(a, a + ndof * band::kW, band_copy_.data());
    band::Factor(a, ndof, 1e-12 * std::max(dmax, 1e-30), inv_d_.data());
    band::Solve(a, inv_d_.data(), ndof, rhs_.data());
    for (int i = 0; i < nf; ++i) dx_[i] = {rhs_[3 * i], rhs_[3 * i + 1], rhs_[3 * i + 2]};
    // contacts the step closes (a node outside the wall that it takes into it, or one in the
    // soft stage that it takes past the yield): the step was computed without that stage, which
    // would have pressed back. Solve again with it active, its penalty taken as the spring
    // k (g + n dx - g_s)^2 / 2 about the stage's surface g_s (0 or -yield; gradient k (g - g_s) n,
    // Hessian k n n^T), so the node lands on it pressed by what pushes it, and the rod around it
    // bends as it would. (Carrying a stage in the Hessian of nodes still short of it instead
    // stalls them, f / k per iteration: a J wire's tip held 13 N in the soft stage for 50 ms;
    // leaving it out lets one node's overshoot into a stiff wall halve the whole rod's step in
    // the line search.) A node outside the wall gets the soft stage first, the rigid one when
    // the next iteration takes it past the yield.
    int closing = 0;
    for (int k = 0; k < count; ++k) {
      if (!contact_on_[k]) continue;
      const RodContact& ct = contacts[k];
      const Real g = ct.gap + Dot(ct.normal, x_[ct.node] - x0_[ct.node]);
      const Real g1 = g + Dot(ct.normal, dx_[ct.node]);
      const Real touch = kTouch * props_[ct.node].radius, y = contact_y_[k];
      int flags = 0;
      if (g >= touch && g1 < 0) flags = 2;
      else if (g < touch && contact_k2_[k] > 0 && g >= touch - y && g1 < -y) flags = 4;
      if (!flags) continue;
      contact_on_[k] = 1 | flags;
      ++closing;
    }
    if (closing > 0) {
      std::copy(band_copy_.data(), band_copy_.data() + ndof * band::kW, a);
      for (int i = 0; i < nf; ++i)
        for (int p = 0; p < 3; ++p) rhs_[3 * i + p] = -grad_[i][p];
      for (int k = 0; k < count; ++k) {
        if (!(contact_on_[k] & 6)) continue;  // not flagged (or off: a fixed node's)
        const bool rigid = contact_on_[k] & 4;
        contact_on_[k] = 1;
        const RodContact& ct = contacts[k];
        const Real g = ct.gap + Dot(ct.normal, x_[ct.node] - x0_[ct.node]);
        const Real ks = rigid ? contact_k2_[k] : contact_k_[k];
        const Real gs = rigid ? -contact_y_[k] : 0.0;
        const M3 hc = Scale(Outer(ct.normal, ct.normal), ks);
        band::AddBlock(a, ct.node, ct.node, hc.m);
        for (int p = 0; p < 3; ++p) rhs_[3 * ct.node + p] -= ks * (g - gs) * ct.normal[p];
      }
      band::Factor(a, ndof, 1e-12 * std::max(dmax, 1e-30), inv_d_.data());
      band::Solve(a, inv_d_.data(), ndof, rhs_.data());
      Real slope2 = 0;
      for (int i = 0; i < nf; ++i) slope2 += rhs_[3 * i] * grad_[i].x + rhs_[3 * i + 1] * grad_[i].y + rhs_[3 * i + 2] * grad_[i].z;
      if (slope2 < 0)
        for (int i = 0; i < nf; ++i) dx_[i] = {rhs_[3 * i], rhs_[3 * i + 1], rhs_[3 * i + 2]};
    }
    Real slope = 0;
    for (int i = 0; i < nf; ++i) slope += Dot(dx_[i], grad_[i]);
    ++rep.iterations;
    if (!(slope < 0)) break;  // no descent (converged to round-off)
    // backtracking line search on the step potential (Armijo)
    const Real e0 = e_asm;
    Real alpha = 1.0;
    bool accepted = false;
    Real e1 = e0;
    for (int ls = 0; ls < 12; ++ls) {
      for (int i = 0; i < n; ++i) xtrial_[i] = i < nf ? x_[i] + dx_[i] * alpha : x_[i];
      e1 = Potential(xtrial_.data(), contacts, count, dynamic);
      ++rep.line_search_trials;
      if (std::isfinite(e1) && e1 <= e0 + 1e-4 * alpha * slope) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;
    for (int i = 0; i < nf; ++i) x_[i] = xtrial_[i];
  }
  // contact forces on the final state
  for (int i = 0; i < n; ++i) {
    fcontact_[i] = Vec3{};
    roll_friction_[i] = 0;
  }
  int active = 0;
  for (int k = 0; k < count; ++k) {
    if (!contact_on_[k]) continue;
    const RodContact& ct = contacts[k];
    const Vec3 dx = x_[ct.node] - x0_[ct.node];
    const Real g = ct.gap + Dot(ct.normal, dx);
    if (g < 0) {
      const Real fn = WallForce(contact_k_[k], contact_k2_[k], contact_y_[k], g);
      fcontact_[ct.node] += ct.normal * fn;
      const Real mu = ct.mu >= 0 ? ct.mu : props_[ct.node].mu;
      if (dynamic) roll_friction_[ct.node] += mu * fn * props_[ct.node].radius;
      ++active;
    }
    const Vec3 dt = TangentSlip(ct, dx, params_.dt);
    fcontact_[ct.node] -= dt * friction_k_[k];
  }
  (void)used;
  rep.active_contacts = active;
  return rep;
}

// [SECTION] twist: tridiagonal Newton on theta with the bend-twist coupling (Gauss-Newton)

void Rod::SolveTwist() {
  const int n = n_;
  const int ne = n - 1;  // real edges 0..n-2; theta_[n-1] is the ghost (sheath) edge
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  FrameView fv{x_.data(), d1_.data(), theta_.data(), n, Ghost(), clamped};
  Real* lo = tri_a_.data();  // sub-diagonal A(j, j-1)
  Real* di = tri_b_.data();
  Real* up = tri_c_.data();  // super-diagonal A(j, j+1)
  Real* g = tri_r_.data();
  for (int j = 0; j < ne; ++j) lo[j] = di[j] = up[j] = g[j] = 0;
  const int last_vertex = clamped ? n - 1 : n - 2;
  Real kmax = 0;
  for (int i = 1; i <= last_vertex; ++i) {
    Vec3 tv, m1, m2;
    Real rt;
    const Real p1 = rest_turn1_[i], p2 = rest_turn2_[i];
    const Real phi = std::hypot(p1, p2);
    if (phi > 1e-14) {
      VertexFrame(fv, i, twist_ref_[i], tv, m1, m2, rt);
    } else {
      // no rest curvature: only the reference twist is needed (tangents from TransportFrames)
      const Vec3& t0 = tan_[i - 1];
      const Vec3 t1 = i + 1 < n ? tan_[i] : -boundary_.direction;
      const Vec3 pp = Transport(fv.d1[i - 1], t0, t1);
      const Real raw = SignedAngle(pp, fv.d1[i], t1);
      rt = twist_ref_[i] + std::remainder(raw - twist_ref_[i], 2 * kPi);
    }
    twist_ref_[i] = rt;
    const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
    const Real k = props_[i].gj / lbar;
    kmax = std::max(kmax, k);
    // twist energy 1/2 k (theta_i + ref - theta_{i-1})^2  (Bergou 2008 eq. 5, zero rest twist)
    const Real tw = theta_[i] + rt - theta_[i - 1];
    const bool right_free = i < ne;
    g[i - 1] -= k * tw;
    di[i - 1] += k;
    if (right_free) {
      g[i] += k * tw;
      di[i] += k;
      up[i - 1] -= k;
      lo[i] -= k;
    }
    // coupling through the rest curvature direction: dE/dbeta = B K kb.n, GN Hessian B K^2
    if (phi > 1e-14) {
      const Vec3 xp = i + 1 < n ? x_[i + 1] : fv.ghost;
      const Curv c = Curvature(x_[i - 1], x_[i], xp, false);
      const Vec3 nrm = (m1 * p1 + m2 * p2) / phi;
      const Real kk = 2.0 * std::tan(0.5 * std::min(phi, 3.0));
      const Real b = props_[i].ei / lbar;
      const Real gb = b * kk * Dot(c.kb, nrm);
      const Real hb = b * kk * kk;
      g[i - 1] += 0.5 * gb;
      di[i - 1] += 0.25 * hb;
      if (right_free) {
        g[i] += 0.5 * gb;
        di[i] += 0.25 * hb;
        up[i - 1] += 0.25 * hb;
        lo[i] += 0.25 * hb;
      }
    }
  }
  for (int j = 0; j < ne; ++j) g[j] -= text_[j];
  // wall friction against rolling: lagged regularised Coulomb torque mu N r on the node's two
  // edges, as a stiffness on the roll of this step (same scheme as the positional friction)
  const Real h = params_.dt;
  for (int i = 0; i < n; ++i) {
    if (roll_friction_[i] <= 0) continue;
    const Real r = std::max(props_[i].radius, 1e-6);
    for (int j = i - 1; j <= i; ++j) {
      if (j < 0 || j >= ne) continue;
      const Real dth = theta_[j] - theta_start_[j];
      // as for sliding (SetSlipFloor): a roll the hand is turning meets at most mu N r
      const Real k = 0.5 * roll_friction_[i] /
                     std::max({std::fabs(dth), params_.friction_velocity * h / r, roll_slip_floor_ * h});
      g[j] += k * dth;
      di[j] += k;
    }
  }
  // without a driven roll the twist has a free rotation: a tiny diagonal keeps it regular
  if (!clamped || ne == 1)
    for (int j = 0; j < ne; ++j) di[j] += 1e-9 * std::max(kmax, 1e-30);
  // Thomas algorithm on A d = -g
  for (int j = 0; j < ne; ++j) g[j] = -g[j];
  for (int j = 1; j < ne; ++j) {
    const Real w = lo[j] / di[j - 1];
    di[j] -= w * up[j - 1];
    g[j] -= w * g[j - 1];
  }
  g[ne - 1] /= di[ne - 1];
  for (int j = ne - 2; j >= 0; --j) g[j] = (g[j] - up[j] * g[j + 1]) / di[j];
  for (int j = 0; j < ne; ++j)
    if (std::isfinite(g[j])) theta_[j] += g[j];
}

void Rod::ReportProximal(RodStepReport& rep) const {
  // driver force = dE/dx of the proximal node and the ghost it carries (elastic terms only)
  const int n = n_;
  if (boundary_.mode == ProximalMode::Free || n < 2) return;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const Vec3 ghost = Ghost();
  Vec3 f{};
  {
    const int j = n - 2;
    const Real l = s_[j + 1] - s_[j];
    const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
    const Vec3 e = x_[j + 1] - x_[j];
    const Real le = sim::Length(e);
    f += e / le * (ea / l * (le - l));
  }
  for (int i = std::max(1, n - 2); i <= (clamped ? n - 1 : n - 2); ++i) {
    const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
    const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
    const Curv c = Curvature(x_[i - 1], x_[i], xp, true);
    const Vec3 r = (c.kb - kbar_[i]) * (props_[i].ei / lbar);
    // the proximal node and the ghost move together with the driver
    if (i + 1 == n) f += MulT(c.j0, r) + MulT(c.jp, r);
    else f += MulT(c.jp, r);
  }
  rep.proximal_force = f;
  rep.axial_force = Dot(f, boundary_.direction);
  if (clamped) {
    const int i = n - 1;
    const Real lbar = 0.5 * (s_[i] - s_[i - 1]);
    const Real k = props_[i].gj / lbar;
    // dE/dtheta_ghost is the torque about the proximal tangent; report it about `direction`
    rep.torque = -k * (theta_[i] + twist_ref_[i] - theta_[i - 1]);
  }
}

// [SECTION] buckling: inertia count of the tangent stiffness along the axial load

Real Rod::CriticalAxialLoad(Real p_max) const {
  const int n = n_;
  if (n < 3 || boundary_.mode != ProximalMode::Clamped) return 0;
  const int nf = n - 1, ndof = 3 * nf;
  std::vector<Real> a(static_cast<size_t>(ndof) * band::kW);
  std::vector<Vec3> x(n);
  const Vec3 axis = Normalized(x_[0] - x_[n - 1]);  // distal direction of the straight rod
  auto unstable = [&](Real p) {
    // straight equilibrium under compression p: each edge shortened by p / EA
    x[n - 1] = x_[n - 1];
    for (int j = n - 2; j >= 0; --j) {
      const Real l = s_[j + 1] - s_[j];
      const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
      x[j] = x[j + 1] + axis * (l * (1 - p / ea));
    }
    const Vec3 ghost = x[n - 1] - axis * std::max(s_[n - 1] - s_[n - 2], params_.spacing_tip);
    std::fill(a.begin(), a.end(), 0.0);
    for (int j = 0; j + 1 < n; ++j) {
      const Real l = s_[j + 1] - s_[j];
      const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
      const Vec3 e = x[j + 1] - x[j];
      const Real le = sim::Length(e);
      const Vec3 t = e / le;
      const Real g = ea / l * (le - l) / le;  // exact geometric stiffness (negative in compression)
      M3 hs = Scale(Outer(t, t), ea / l - g);
      for (int q = 0; q < 3; ++q) hs(q, q) += g;
      if (j < nf) band::AddBlock(a.data(), j, j, hs.m);
      if (j + 1 < nf) {
        band::AddBlock(a.data(), j + 1, j + 1, hs.m);
        const M3 neg = Scale(hs, -1.0);
        band::AddBlock(a.data(), j + 1, j, neg.m);
      }
    }
    for (int i = 1; i <= n - 1; ++i) {
      const Vec3 xp = i + 1 < n ? x[i + 1] : ghost;
      const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
      const Curv c = Curvature(x[i - 1], x[i], xp, true);  // straight: kb = 0, GN is exact
      const M3* js[3] = {&c.jm, &c.j0, &c.jp};
      const int nodes[3] = {i - 1, i, i + 1};
      for (int u = 0; u < 3; ++u)
        for (int w = 0; w <= u; ++w) {
          if (nodes[u] >= nf || nodes[w] >= nf) continue;
          Real blk[9];
          AtB(*js[u], *js[w], props_[i].ei / lbar, blk);
          band::AddBlock(a.data(), nodes[u], nodes[w], blk);
        }
    }
    Real dmax = 0;
    for (int r = 0; r < ndof; ++r) dmax = std::max(dmax, a[r * band::kW]);
    std::vector<Real> inv_d(ndof);
    return band::Factor(a.data(), ndof, 1e-14 * dmax, inv_d.data()) > 0;
  };
  if (!unstable(p_max)) return p_max;
  Real lo = 0, hi = p_max;
  for (int it = 0; it < 60; ++it) {
    const Real mid = 0.5 * (lo + hi);
    (unstable(mid) ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// [SECTION] queries

Vec3 Rod::material_m1(int j) const {
  const Vec3 t = j + 1 < n_ ? Normalized(x_[j + 1] - x_[j]) : -boundary_.direction;
  const Vec3 d1 = OrthoUnit(d1_[j], t);
  return Rotate(d1, t, theta_[j]);
}

void Rod::EdgeRolls(Real* out) const {
  // twist at vertex v (between edges v - 1 and v) is theta_v + ref_v - theta_{v-1}, so edge j's
  // roll is -(theta_j - sum of ref_v for v > j) (the material angle is minus the roll)
  Real ref = 0;
  for (int j = n_ - 2; j >= 0; --j) {
    ref += twist_ref_[j + 1];
    out[j] = -(theta_[j] - ref);
  }
}

Vec3 Rod::tip_direction() const { return n_ >= 2 ? Normalized(x_[0] - x_[1]) : Vec3{}; }

Real Rod::ElasticEnergy() const {
  const int n = n_;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const Vec3 ghost = Ghost();
  Real e = 0;
  for (int j = 0; j + 1 < n; ++j) {
    const Real l = s_[j + 1] - s_[j];
    const Real ea = 0.5 * (props_[j].ea + props_[j + 1].ea);
    const Real d = Distance(x_[j + 1], x_[j]) - l;
    e += 0.5 * ea / l * d * d;
  }
  for (int i = 1; i <= (clamped ? n - 1 : n - 2); ++i) {
    const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
    const Real lbar = 0.5 * ((s_[i] - s_[i - 1]) + (i + 1 < n ? s_[i + 1] - s_[i] : 0.0));
    const Vec3 r = Curvature(x_[i - 1], x_[i], xp, false).kb - kbar_[i];
    e += 0.5 * props_[i].ei / lbar * Dot(r, r);
    const Real tw = theta_[i] + twist_ref_[i] - theta_[i - 1];
    if (i + 1 < n || clamped) e += 0.5 * props_[i].gj / lbar * tw * tw;
  }
  return e;
}

Real Rod::KineticEnergy() const {
  Real e = 0;
  for (int i = 0; i < n_; ++i) {
    const Real lbar = 0.5 * ((i > 0 ? s_[i] - s_[i - 1] : 0) + (i + 1 < n_ ? s_[i + 1] - s_[i] : 0));
    e += 0.5 * props_[i].mass_per_length * lbar * LengthSq(v_[i]);
  }
  return e;
}

Real Rod::Length() const {
  Real l = 0;
  for (int i = 0; i + 1 < n_; ++i) l += Distance(x_[i], x_[i + 1]);
  return l;
}

}  // namespace sim
