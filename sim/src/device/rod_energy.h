// The rod's energy terms, each in one place: stretch, bend, twist, inertia with drag, the
// external load and the wall (normal penalty and lagged friction). Every term gives its energy,
// gradient and Hessian from the same expressions, and every user calls it: the step potential
// (the line search's merit), the Newton assembly, the elastic-energy and driver-force queries, the
// buckling bench and tests/sim/rod_energy_test.cpp, which checks each gradient and Hessian against
// finite differences of its energy. Notation and sources: the header of rod_solve.cpp.
// Header-only: the solver's loops inline these; the operations and their order are the solver's.
#pragma once

#include <algorithm>
#include <cmath>

#include "device/band_ldlt.h"
#include "device/rod_geometry.h"
#include "device/rod_section.h"
#include "sim/types.h"

namespace sim::rodterm {

using rodmath::Curv;
using rodmath::M3;

/// Voronoi length of node i: half of each rest edge next to it (unit: m).
inline Real VoronoiLength(const Real* s, int n, int i) {
  return 0.5 * ((i > 0 ? s[i] - s[i - 1] : 0) + (i + 1 < n ? s[i + 1] - s[i] : 0));
}

/// Adds an edge's Hessian h (d²E/dx_a², = d²E/dx_b² = -d²E/dx_a dx_b) for nodes a = j, b = j + 1
/// to the band, rows of free nodes (< nf) only.
inline void AddEdgeHessian(Real* band, int j, int nf, const M3& h) {
  if (j < nf) band::AddBlock(band, j, j, h.m);
  if (j + 1 < nf) {
    band::AddBlock(band, j + 1, j + 1, h.m);
    const M3 neg = rodmath::Scale(h, -1.0);
    band::AddBlock(band, j + 1, j, neg.m);
  }
}

/// The six distinct 3x3 blocks of a vertex stencil's symmetric Hessian (nodes i-1, i, i+1).
struct StencilHessian {
  Real mm[9], pp[9], pm[9];  ///< (i-1, i-1), (i+1, i+1), (i+1, i-1)
  Real oo[9], om[9], po[9];  ///< (i, i), (i, i-1), (i+1, i)
};

/// Adds a vertex stencil's Hessian blocks (nodes i-1, i, i+1) to the band, rows of free nodes
/// (< nf) only; node i-1 is always free.
inline void AddStencilHessian(Real* band, int i, int nf, const StencilHessian& h) {
  band::AddBlock(band, i - 1, i - 1, h.mm);
  if (i < nf) {
    band::AddBlock(band, i, i, h.oo);
    band::AddBlock(band, i, i - 1, h.om);
  }
  if (i + 1 < nf) {  // node i+1 is free (not the driven node or the ghost)
    band::AddBlock(band, i + 1, i + 1, h.pp);
    band::AddBlock(band, i + 1, i - 1, h.pm);
    band::AddBlock(band, i + 1, i, h.po);
  }
}

// [SECTION] stretch

/// Edge j between nodes a = x_j and b = x_{j+1}: E = 1/2 EA / l (|e| - l)^2, EA the mean of the
/// two nodes', l the rest length.
struct Stretch {
  Real ea = 0, l = 0;
  /// Whether the Hessian keeps the compressive geometric stiffness (buckling) or clamps it to
  /// zero (the solve's PSD projection, so every Newton direction descends).
  enum class Geometric { Clamped, Exact };
  struct Eval {
    Real energy = 0;
    Vec3 grad_b;  ///< dE/dx_b (= -dE/dx_a)
    M3 hess;      ///< d²E/dx_b² (= d²E/dx_a² = -d²E/dx_a dx_b)
  };

  static Stretch Of(const Real* s, const SectionProps* p, int j) {
    return {0.5 * (p[j].ea + p[j + 1].ea), s[j + 1] - s[j]};
  }
  Real EnergyAtLength(Real le) const {
    const Real d = le - l;
    return 0.5 * ea / l * d * d;
  }
  Real Energy(const Vec3& a, const Vec3& b) const { return EnergyAtLength(Distance(b, a)); }
  /// dE/d|e| (unit: N), > 0 in tension.
  Real Tension(Real le) const { return ea / l * (le - l); }
  Vec3 GradientB(const Vec3& a, const Vec3& b) const {
    const Vec3 e = b - a;
    const Real le = sim::Length(e);
    return e / le * Tension(le);
  }
  Eval Evaluate(const Vec3& a, const Vec3& b, Geometric mode) const {
    Eval r;
    const Vec3 e = b - a;
    const Real le = sim::Length(e);
    const Vec3 t = e / le;
    const Real f = Tension(le);
    r.energy = EnergyAtLength(le);
    r.grad_b = t * f;
    // EA/l t t^T + f/|e| (I - t t^T)
    r.hess = rodmath::Scale(rodmath::Outer(t, t), ea / l);
    const Real g = mode == Geometric::Clamped ? std::max(f / le, 0.0) : f / le;
    for (int p = 0; p < 3; ++p) r.hess(p, p) += g;
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) r.hess(p, q) -= g * t[p] * t[q];
    return r;
  }
};

// [SECTION] bend

/// Direction n of a vertex's rest turn Phi = (p1, p2) in its material frame, |Phi| = phi > 0.
inline Vec3 RestNormal(const Vec3& m1, const Vec3& m2, Real p1, Real p2, Real phi) { return (m1 * p1 + m2 * p2) / phi; }
/// |kbar| = 2 tan(|Phi| / 2) (capped at 3 rad, short of the pole at pi).
inline Real RestBendScale(Real phi) { return 2.0 * std::tan(0.5 * std::min(phi, 3.0)); }

/// Vertex i (nodes i-1, i, i+1; i+1 may be the ghost behind the sheath):
/// E = 1/2 EI / lbar |kb - kbar|^2 (Bergou 2008 eq. 4), kbar the lagged rest binormal.
struct Bend {
  Real ei = 0, lbar = 0;
  Vec3 kbar;

  Real Stiffness() const { return ei / lbar; }
  Real EnergyOf(const Vec3& kb) const {
    const Vec3 r = kb - kbar;
    return 0.5 * ei / lbar * Dot(r, r);
  }
  Real Energy(const Vec3& xm, const Vec3& x0, const Vec3& xp) const {
    return EnergyOf(rodmath::Curvature(xm, x0, xp, false).kb);
  }
  /// B (kb - kbar): the gradient of node u is J_u^T times this.
  Vec3 Residual(const Curv& c) const { return (c.kb - kbar) * Stiffness(); }
  /// dE/dx_{i-1}, dE/dx_i, dE/dx_{i+1} from curvature c (with Jacobians).
  void Gradient(const Curv& c, Vec3 g[3]) const {
    const Vec3 r = Residual(c);
    g[0] = rodmath::MulT(c.jm, r);
    g[1] = rodmath::MulT(c.j0, r);
    g[2] = rodmath::MulT(c.jp, r);
  }
  /// Gauss-Newton Hessian J^T B J (SPD; exact where kb = kbar). With j0 = -(jm + jp), three
  /// products give all six blocks.
  void GaussNewton(const Curv& c, StencilHessian& h) const {
    const Real bk = Stiffness();
    rodmath::AtB(c.jm, c.jm, bk, h.mm);
    rodmath::AtB(c.jp, c.jp, bk, h.pp);
    rodmath::AtB(c.jp, c.jm, bk, h.pm);
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) {
        const int k = 3 * p + q;
        h.om[k] = -(h.mm[k] + h.pm[k]);  // j0^T jm
        h.po[k] = -(h.pm[k] + h.pp[k]);  // jp^T j0
        h.oo[k] = h.mm[k] + h.pp[k] + h.pm[k] + h.pm[3 * q + p];
      }
  }
  /// Turning the vertex's material frame by beta about its tangent turns kbar = |kbar| t x n with
  /// it: dE/dbeta = B |kbar| kb.n, Gauss-Newton d²E/dbeta² = B |kbar|^2 (kk = |kbar|).
  void MaterialAngle(const Vec3& kb, const Vec3& nrm, Real kk, Real& grad, Real& hess) const {
    const Real b = ei / lbar;
    grad = b * kk * Dot(kb, nrm);
    hess = b * kk * kk;
  }
};

// [SECTION] twist

/// Vertex i: E = 1/2 GJ / lbar m^2, m = theta_i + ref_twist_i - theta_{i-1} (Bergou 2008 eq. 5,
/// zero rest twist); dE/dtheta_i = k m = -dE/dtheta_{i-1}, Hessian k [1 -1; -1 1].
struct Twist {
  Real gj = 0, lbar = 0;
  static Real Of(Real theta_prev, Real theta, Real ref) { return theta + ref - theta_prev; }
  Real Stiffness() const { return gj / lbar; }
  Real Energy(Real m) const { return 0.5 * gj / lbar * m * m; }
};

/// A vertex's twist in the position solve, linearised in the positions xl at the solve start
/// (Bergou 2008 §7: the reference twist moves with the centreline; dm/dx of the three nodes are
/// a, -(a + c), c times dir = kb, with a = -1/(2|e_{i-1}|), c = 1/(2|e_i|), 0 for the ghost).
/// So the positions feel the twist they make: without it the staggered position and twist solves
/// feed each other where a section stiff in torsion has a rest curve (a braided catheter's).
struct LinearTwist {
  Real m0 = 0;  ///< the twist at xl
  Vec3 dir;
  Real a = 0, c = 0;

  Real At(const Vec3* x, const Vec3* xl, int i, int n) const {
    Vec3 d = (x[i - 1] - xl[i - 1]) * a - (x[i] - xl[i]) * (a + c);
    if (i + 1 < n) d += (x[i + 1] - xl[i + 1]) * c;
    return m0 + Dot(dir, d);
  }
  /// Adds the gradient of 1/2 k m^2 at twist m to nodes i-1, i, i+1 (< n).
  void AddGradient(Real k, Real m, Vec3* grad, int i, int n) const {
    const Real b = -(a + c);
    const Vec3 g = dir * (k * m);
    grad[i - 1] += g * a;
    grad[i] += g * b;
    if (i + 1 < n) grad[i + 1] += g * c;
  }
  /// Adds its Hessian k dm dm^T (exact: m is linear in x) to the stencil's blocks.
  void AddHessian(Real k, StencilHessian& h) const {
    const Real b = -(a + c);
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) {
        const int i = 3 * p + q;
        const Real kk = k * dir[p] * dir[q];
        h.mm[i] += a * a * kk;
        h.oo[i] += b * b * kk;
        h.om[i] += b * a * kk;
        h.pp[i] += c * c * kk;
        h.pm[i] += c * a * kk;
        h.po[i] += c * b * kk;
      }
  }
};

// [SECTION] inertia, drag and load

/// Node i in the backward-Euler step: E = m/(2h^2) |x - x~|^2 + c/(2h) |x - x0|^2, m and c the
/// mass and blood drag of its Voronoi length, x~ = x0 + h v0 the inertial prediction.
struct Inertia {
  Real m = 0, c = 0, h = 0;
  Real Energy(const Vec3& x, const Vec3& xt, const Vec3& x0) const {
    return 0.5 * m / (h * h) * LengthSq(x - xt) + 0.5 * c / h * LengthSq(x - x0);
  }
  Vec3 Gradient(const Vec3& x, const Vec3& xt, const Vec3& x0) const {
    return (x - xt) * (m / (h * h)) + (x - x0) * (c / h);
  }
  Real Hessian() const { return m / (h * h) + c / h; }  ///< times the identity
};

/// A dead load f on a node (external force plus its weight): E = -f.x, gradient -f, no Hessian.
inline Real LoadEnergy(const Vec3& f, const Vec3& x) { return -Dot(f, x); }

// [SECTION] wall

/// A node this close to the wall (this fraction of its radius) touches it: the Newton matrix
/// carries the wall's stiffness.
inline constexpr Real kTouch = 1e-3;

/// A node's wall contact, g = gap + n.(x - x0) (< 0: into the wall):
///   E_n = 1/2 k1 g^2 for g < 0, plus 1/2 k2 (g + y)^2 past the yield y (RodParams::contact_yield);
///   E_f = 1/2 kf |P_t (x - x0 + slip h)|^2, the lagged regularised Coulomb friction (Li et al.
///         2020 "IPC" §5), kf = mu N / (h max(|v_t|, v_eps)) set once per solve.
struct Wall {
  Real k1 = 0, k2 = 0, y = 0, kf = 0;

  static Real Gap(Real gap, const Vec3& normal, const Vec3& dx) { return gap + Dot(normal, dx); }
  /// Tangential slip of the touching surface this step: the node's displacement dx plus what the
  /// surface moves relative to it (RodContact::surface_slip), without the normal part.
  static Vec3 TangentSlip(const Vec3& normal, const Vec3& surface_slip, const Vec3& dx, Real h) {
    const Vec3 d = dx + surface_slip * h;
    return d - normal * Dot(normal, d);
  }
  /// Normal force -dE_n/dg (>= 0).
  Real NormalForce(Real g) const {
    if (!(g < 0)) return 0;
    return -k1 * g + (g < -y ? -k2 * (g + y) : 0.0);
  }
  Real NormalEnergy(Real g) const {
    if (!(g < 0)) return 0;
    return 0.5 * k1 * g * g + (g < -y ? 0.5 * k2 * (g + y) * (g + y) : 0.0);
  }
  Real FrictionEnergy(const Vec3& slip) const { return 0.5 * kf * LengthSq(slip); }
  /// d²E/dx²: each stage of the wall the node is in or within `touch` of (a Newton step from just
  /// outside then feels the wall), plus the friction's kf (I - n n^T).
  M3 Hessian(const Vec3& normal, Real g, Real touch) const {
    M3 hc;
    Real kn = g < touch ? k1 : 0.0;
    if (g < touch - y) kn += k2;
    if (kn > 0) hc = rodmath::Scale(rodmath::Outer(normal, normal), kn);
    if (kf > 0)
      for (int p = 0; p < 3; ++p) {
        hc(p, p) += kf;
        for (int q = 0; q < 3; ++q) hc(p, q) -= kf * normal[p] * normal[q];
      }
    return hc;
  }
};

}  // namespace sim::rodterm
