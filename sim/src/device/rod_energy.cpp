// The rod's energy summed over its elements, from the terms of rod_energy.h and nowhere else: the
// step potential (the line search's merit), its gradient and banded Hessian (the Newton
// assembly), the elastic and kinetic energy, the force and torque on the driver, and the tangent
// stiffness of the straight rod under axial load (the buckling bench).
#include <algorithm>
#include <cmath>
#include <vector>

#include "device/rod.h"

namespace sim {

using rodmath::Curv;
using rodmath::Curvature;
using rodterm::Inertia;
using rodterm::LoadEnergy;
using rodterm::Stretch;
using rodterm::StencilHessian;
using rodterm::Twist;
using rodterm::Wall;

Vec3 Rod::GhostOf(const Vec3* x) const {
  const Real lg = n_ >= 2 ? std::max(s_[n_ - 1] - s_[n_ - 2], params_.spacing_tip) : params_.spacing_tip;
  return x[n_ - 1] - boundary_.direction * lg;
}

// [SECTION] step potential

// Total potential of the step at positions x (the line-search merit function): the same terms,
// in the same order, as Assemble.
Real Rod::Potential(const Vec3* x, const RodContact* contacts, int count, bool dynamic) const {
  const int n = n_;
  const Vec3 ghost = GhostOf(x);
  Real e = 0;
  for (int j = 0; j + 1 < n; ++j) e += StretchOf(j).Energy(x[j], x[j + 1]);
  const int last_vertex = LastVertex();
  for (int i = 1; i <= last_vertex; ++i) {
    const Vec3 xp = i + 1 < n ? x[i + 1] : ghost;
    e += BendOf(i).Energy(x[i - 1], x[i], xp);
    const Twist tw = TwistOf(i);
    if (tw.gj > 0) e += tw.Energy(twist_lin_[i].At(x, x_lin_.data(), i, n));
  }
  const Real h = params_.dt;
  for (int i = 0; i < n; ++i) {
    const Real lbar = Voronoi(i);
    const Real m = props_[i].mass_per_length * lbar;
    if (dynamic) e += Inertia{m, params_.drag_per_length * lbar, h}.Energy(x[i], xtilde_[i], x0_[i]);
    e += LoadEnergy(fext_[i] + params_.gravity * m, x[i]);
  }
  // every contact (an off one has a zero wall and adds zero)
  for (int k = 0; k < count; ++k) {
    const RodContact& ct = contacts[k];
    const Vec3 dx = x[ct.node] - x0_[ct.node];
    e += wall_[k].NormalEnergy(Wall::Gap(ct.gap, ct.normal, dx));
    e += wall_[k].FrictionEnergy(Wall::TangentSlip(ct.normal, ct.surface_slip, dx, h));
  }
  return e;
}

// Gradient (grad_) and banded Hessian (band_, free nodes' rows) of the step potential at x_;
// returns the potential. `first`: the first iteration, which linearises the twist at x_.
Real Rod::Assemble(const RodContact* contacts, int count, int nf, bool first, bool dynamic) {
  Real* a = band_.data();
  std::fill(band_.begin(), band_.begin() + 3 * nf * band::kW, 0.0);
  for (int i = 0; i < n_; ++i) grad_[i] = Vec3{};
  Real e = 0;
  AssembleStretch(a, nf, e);
  AssembleBendTwist(a, nf, first, e);
  AssembleNodes(a, nf, dynamic, e);
  AssembleContacts(a, contacts, count, e);
  return e;
}

void Rod::AssembleStretch(Real* a, int nf, Real& e) {
  for (int j = 0; j + 1 < n_; ++j) {
    const Stretch::Eval st = StretchOf(j).Evaluate(x_[j], x_[j + 1], Stretch::Geometric::Clamped);
    e += st.energy;
    grad_[j + 1] += st.grad_b;
    grad_[j] -= st.grad_b;
    rodterm::AddEdgeHessian(a, j, nf, st.hess);
  }
}

// Bending (Gauss-Newton) and the linearised twist, which share each vertex's stencil.
void Rod::AssembleBendTwist(Real* a, int nf, bool first, Real& e) {
  const int n = n_;
  const Vec3 ghost = Ghost();
  const int last_vertex = LastVertex();
  for (int i = 1; i <= last_vertex; ++i) {
    const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
    const rodterm::Bend bend = BendOf(i);
    const Curv c = Curvature(x_[i - 1], x_[i], xp, true);
    rodterm::LinearTwist& lt = twist_lin_[i];
    if (first) {
      // d m / d x_{i-1} = -kb / (2 |e_{i-1}|), d m / d x_{i+1} = kb / (2 |e_i|) (0 for the ghost,
      // which moves with the driven node), d m / d x_i = minus their sum
      const Real l0 = std::max(Distance(x_[i], x_[i - 1]), 1e-12), l1 = std::max(Distance(xp, x_[i]), 1e-12);
      lt.m0 = Twist::Of(theta_[i - 1], theta_[i], twist_ref_[i]);
      lt.dir = c.kb;
      lt.a = -0.5 / l0;
      lt.c = i + 1 < n ? 0.5 / l1 : 0.0;
    }
    e += bend.EnergyOf(c.kb);
    Vec3 g[3];
    bend.Gradient(c, g);
    for (int u = 0; u < 3; ++u)
      if (i - 1 + u < n) grad_[i - 1 + u] += g[u];
    StencilHessian hs;
    bend.GaussNewton(c, hs);
    const Twist tw = TwistOf(i);
    const Real kt = tw.Stiffness();
    if (kt > 0) {
      const Real m = lt.At(x_.data(), x_lin_.data(), i, n);
      e += tw.Energy(m);
      lt.AddGradient(kt, m, grad_.data(), i, n);
      lt.AddHessian(kt, hs);
    }
    rodterm::AddStencilHessian(a, i, nf, hs);
  }
}

// Inertia and drag (dynamic steps), external force and gravity.
void Rod::AssembleNodes(Real* a, int nf, bool dynamic, Real& e) {
  const Real h = params_.dt;
  for (int i = 0; i < n_; ++i) {
    const Real lbar = Voronoi(i);
    const Real m = props_[i].mass_per_length * lbar;
    const Inertia in{m, params_.drag_per_length * lbar, h};
    const Vec3 load = fext_[i] + params_.gravity * m;
    if (dynamic) e += in.Energy(x_[i], xtilde_[i], x0_[i]);
    e += LoadEnergy(load, x_[i]);
    grad_[i] -= load;
    if (dynamic) {
      grad_[i] += in.Gradient(x_[i], xtilde_[i], x0_[i]);
      if (i < nf) {
        const Real dg = in.Hessian();
        for (int p = 0; p < 3; ++p) band::AddEntry(a, 3 * i + p, 3 * i + p, dg);
      }
    }
  }
}

// The wall (stiff penalty) and lagged friction of each contact that is on.
void Rod::AssembleContacts(Real* a, const RodContact* contacts, int count, Real& e) {
  ForEachContactOn(contacts, count, [&](const RodContact& ct, const Wall& w, const Vec3& dx, Real g) {
    if (g < 0) {
      e += w.NormalEnergy(g);
      grad_[ct.node] -= ct.normal * w.NormalForce(g);
    }
    // each stage of the wall the node is in or within kTouch of its radius; a direction that
    // would take it into a stage it is not in is solved again with it (ResolveWithClosing)
    const rodmath::M3 hc = w.Hessian(ct.normal, g, rodterm::kTouch * props_[ct.node].radius);
    if (w.kf > 0) {
      const Vec3 dt = Wall::TangentSlip(ct.normal, ct.surface_slip, dx, params_.dt);
      e += w.FrictionEnergy(dt);
      grad_[ct.node] += dt * w.kf;
    }
    band::AddBlock(a, ct.node, ct.node, hc.m);
  });
}

// [SECTION] queries

void Rod::ReportProximal(RodStepReport& rep) const {
  // driver force = dE/dx of the proximal node and the ghost it carries (elastic terms only)
  const int n = n_;
  if (boundary_.mode == ProximalMode::Free || n < 2) return;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const Vec3 ghost = Ghost();
  Vec3 f{};
  f += StretchOf(n - 2).GradientB(x_[n - 2], x_[n - 1]);
  for (int i = std::max(1, n - 2); i <= LastVertex(); ++i) {
    const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
    const Curv c = Curvature(x_[i - 1], x_[i], xp, true);
    const Vec3 r = BendOf(i).Residual(c);
    // the proximal node and the ghost move together with the driver
    if (i + 1 == n) f += rodmath::MulT(c.j0, r) + rodmath::MulT(c.jp, r);
    else f += rodmath::MulT(c.jp, r);
  }
  rep.proximal_force = f;
  rep.axial_force = Dot(f, boundary_.direction);
  if (clamped) {
    const int i = n - 1;
    // dE/dtheta_ghost is the torque about the proximal tangent; report it about `direction`
    rep.torque = -TwistOf(i).Stiffness() * Twist::Of(theta_[i - 1], theta_[i], twist_ref_[i]);
  }
}

// Buckling: inertia count of the tangent stiffness of the straight clamped rod along the axial
// load (exact geometric stiffness; bending Gauss-Newton is exact on the straight rod, kb = 0).
Real Rod::CriticalAxialLoad(Real p_max) const {
  const int n = n_;
  if (n < 3 || boundary_.mode != ProximalMode::Clamped) return 0;
  const int nf = n - 1, ndof = 3 * nf;
  std::vector<Real> a(static_cast<size_t>(ndof) * band::kW);
  std::vector<Real> inv_d(ndof);
  std::vector<Vec3> x(n);
  const Vec3 axis = Normalized(x_[0] - x_[n - 1]);  // distal direction of the straight rod
  auto unstable = [&](Real p) {
    // straight equilibrium under compression p: each edge shortened by p / EA
    x[n - 1] = x_[n - 1];
    for (int j = n - 2; j >= 0; --j) {
      const Stretch st = StretchOf(j);
      x[j] = x[j + 1] + axis * (st.l * (1 - p / st.ea));
    }
    const Vec3 ghost = x[n - 1] - axis * std::max(s_[n - 1] - s_[n - 2], params_.spacing_tip);
    std::fill(a.begin(), a.end(), 0.0);
    for (int j = 0; j + 1 < n; ++j)
      rodterm::AddEdgeHessian(a.data(), j, nf, StretchOf(j).Evaluate(x[j], x[j + 1], Stretch::Geometric::Exact).hess);
    for (int i = 1; i <= n - 1; ++i) {
      const Vec3 xp = i + 1 < n ? x[i + 1] : ghost;
      StencilHessian hs;
      BendOf(i).GaussNewton(Curvature(x[i - 1], x[i], xp, true), hs);
      rodterm::AddStencilHessian(a.data(), i, nf, hs);
    }
    Real dmax = 0;
    for (int r = 0; r < ndof; ++r) dmax = std::max(dmax, a[r * band::kW]);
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

Real Rod::ElasticEnergy() const {
  const int n = n_;
  const Vec3 ghost = Ghost();
  Real e = 0;
  for (int j = 0; j + 1 < n; ++j) e += StretchOf(j).Energy(x_[j], x_[j + 1]);
  for (int i = 1; i <= LastVertex(); ++i) {
    const Vec3 xp = i + 1 < n ? x_[i + 1] : ghost;
    e += BendOf(i).Energy(x_[i - 1], x_[i], xp);
    e += TwistOf(i).Energy(Twist::Of(theta_[i - 1], theta_[i], twist_ref_[i]));
  }
  return e;
}

Real Rod::KineticEnergy() const {
  Real e = 0;
  for (int i = 0; i < n_; ++i) e += 0.5 * props_[i].mass_per_length * Voronoi(i) * LengthSq(v_[i]);
  return e;
}

Real Rod::Length() const {
  Real l = 0;
  for (int i = 0; i + 1 < n_; ++i) l += Distance(x_[i], x_[i + 1]);
  return l;
}

}  // namespace sim
