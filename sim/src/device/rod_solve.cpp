// Rod model: discrete elastic rod, implicit (backward Euler) Newton step with a banded matrix.
// This file: the step (boundary, rollback, velocities) and its Newton solve of the positions.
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
// Files: the energy terms in rod_energy.h (each term's energy, gradient and Hessian), their sums
// over the rod in rod_energy.cpp, frames and the twist solve in rod_twist.cpp, the layout in
// rod_layout.cpp, the section sources in rod_section.cpp, the banded factor in band_ldlt.h.
//
// [SECTION] step   [SECTION] position solve
#include <algorithm>
#include <cmath>

#include "device/rod.h"

namespace sim {

using rodmath::FrameView;
using rodmath::OrthoUnit;
using rodmath::Transport;
using rodterm::Wall;

// [SECTION] step

// A bad boundary is refused before any state changes: the last good one is kept.
bool Rod::AcceptBoundary() {
  const RodBoundary& b = boundary_;
  const bool good = IsFinite(b.position) && IsFinite(b.direction) && LengthSq(b.direction) > 1e-24 &&
                    std::isfinite(b.roll) && std::isfinite(b.insertion);
  if (good) last_good_boundary_ = boundary_;
  else boundary_ = last_good_boundary_;
  return good;
}

// Backup for rollback, start-of-step positions and tangents (time-parallel transport), the
// driven proximal node and sheath frame, and the inertial prediction.
void Rod::BeginStep() {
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
  const Vec3 new_dir = Normalized(boundary_.direction);
  boundary_.direction = new_dir;
  if (boundary_.mode != ProximalMode::Free) x_[n_ - 1] = boundary_.position;
  ghost_d1_ = OrthoUnit(Transport(ghost_d1_, old_dir * -1.0, new_dir * -1.0), new_dir * -1.0);
  d1_[n_ - 1] = ghost_d1_;
  ghost_dir_ = new_dir;
  if (boundary_.mode == ProximalMode::Clamped) theta_[n_ - 1] = -boundary_.roll;
  // x~ = x0 + h v0 (the inertia term's prediction). The first iterate is the step-start state
  // with the driven node moved, not x~: the line search only lowers the step potential, so a step
  // that the Newton iterations leave unconverged damps instead of carrying its error into the
  // next step's velocity.
  const Real h = params_.dt;
  for (int i = 0; i + 1 < n_; ++i) xtilde_[i] = x0_[i] + v_[i] * h;
  xtilde_[n_ - 1] = x_[n_ - 1];
  if (boundary_.mode == ProximalMode::Free) xtilde_[n_ - 1] = x0_[n_ - 1] + v_[n_ - 1] * h;
}

void Rod::RollBack() {
  for (int i = 0; i < n_; ++i) {
    x_[i] = x_start_[i];
    v_[i] = v_start_[i];
    d1_[i] = d1_start_[i];
    theta_[i] = theta_start_[i];
    twist_ref_[i] = twist_ref_start_[i];
  }
}

RodStepReport Rod::Step(const SectionSource& src, const RodContact* contacts, int contact_count) {
  RodStepReport rep;
  if (n_ < 2) return rep;
  rep.bad_input = !AcceptBoundary();
  UpdateProximal(src, rep);  // insertion adds / removes nodes behind the sheath node
  BeginStep();
  RodStepReport s = Solve(contacts, contact_count, true, params_.newton_iterations, params_.newton_tolerance);
  s.nodes_added = rep.nodes_added;
  s.nodes_removed = rep.nodes_removed;
  s.bad_input = rep.bad_input;
  // diverged: roll back, report, never throw
  bool finite = true;
  for (int i = 0; i < n_; ++i) finite = finite && IsFinite(x_[i]);
  if (!finite) {
    RollBack();
    s.ok = false;
    return s;
  }
  // velocities, frames transported in time along the new tangents, then twist
  const Real h = params_.dt;
  for (int i = 0; i < n_; ++i) v_[i] = (x_[i] - x0_[i]) / h;
  TransportFrames();
  for (int k = 0; k < params_.twist_iterations; ++k) SolveTwist();
  ReportProximal(s);
  return s;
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

// [SECTION] position solve

RodStepReport Rod::Solve(const RodContact* contacts, int count, bool dynamic, int max_iterations, Real tol) {
  RodStepReport rep;
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const int nf = boundary_.mode == ProximalMode::Free ? n_ : n_ - 1;  // free nodes 0..nf-1
  count = std::min(count, params_.max_contacts);
  LagRestCurvature(clamped);
  PrepareContacts(contacts, count, nf, dynamic);
  // the linearised twist's expansion point (its coefficients are set in the first assembly)
  for (int i = 0; i < n_; ++i) x_lin_[i] = x_[i];
  for (int it = 0; it < max_iterations; ++it) {
    const Real e0 = Assemble(contacts, count, nf, it == 0, dynamic);
    Real res = 0;
    for (int i = 0; i < nf; ++i) res = std::max({res, std::fabs(grad_[i].x), std::fabs(grad_[i].y), std::fabs(grad_[i].z)});
    rep.residual = res;
    if (tol > 0 && res < tol) break;
    const Real dmax = Regularise(3 * nf, dynamic);
    NewtonDirection(contacts, count, nf, dmax);
    Real slope = 0;
    for (int i = 0; i < nf; ++i) slope += Dot(dx_[i], grad_[i]);
    ++rep.iterations;
    if (!(slope < 0)) break;  // no descent (converged to round-off)
    if (!LineSearch(contacts, count, nf, dynamic, e0, slope, rep)) break;
  }
  rep.active_contacts = ContactForces(contacts, count, dynamic);
  return rep;
}

// Lagged rest-curvature binormals kbar_i = 2 tan(|Phi|/2) t x n from the material frames at the
// solve start (the reference twist is brought up to date on the way).
void Rod::LagRestCurvature(bool clamped) {
  const FrameView fv{x_.data(), d1_.data(), theta_.data(), n_, Ghost()};
  const int last_vertex = LastVertex();
  for (int i = 1; i <= last_vertex; ++i) {
    const Real p1 = rest_turn1_[i], p2 = rest_turn2_[i];
    const Real phi = std::hypot(p1, p2);
    if (phi < 1e-14) {
      kbar_[i] = Vec3{};
      continue;
    }
    Vec3 tv, m1, m2;
    Real rt;
    rodmath::VertexFrame(fv, i, twist_ref_[i], tv, m1, m2, rt);
    twist_ref_[i] = rt;
    kbar_[i] = Cross(tv, rodterm::RestNormal(m1, m2, p1, p2, phi)) * rodterm::RestBendScale(phi);
  }
  kbar_[0] = Vec3{};
  if (!clamped) kbar_[n_ - 1] = Vec3{};
}

// Per contact: on unless its node is driven; the wall's stiffness (auto: EA / lbar of the node)
// and yield; the lagged friction stiffness from the normal force and slip at the first iterate,
// kept through the iterations so that each one minimises the same potential.
void Rod::PrepareContacts(const RodContact* contacts, int count, int nf, bool dynamic) {
  const Real h = params_.dt;
  for (int k = 0; k < count; ++k) {
    const RodContact& ct = contacts[k];
    const int i = ct.node;
    contact_stage_[k] = (i >= 0 && i < nf) ? ContactStage::On : ContactStage::Off;
    Wall& w = wall_[k];
    w = Wall{};
    if (contact_stage_[k] == ContactStage::Off) continue;
    w.y = params_.contact_yield * props_[i].radius;
    const Real rigid = props_[i].ea / std::max(Voronoi(i), 1e-6);
    w.k1 = params_.contact_stiffness > 0 ? params_.contact_stiffness : rigid;
    if (params_.contact_stiffness > 0 && params_.contact_yield > 0) w.k2 = rigid;
    const Vec3 dx = x_[i] - x0_[i];
    const Real nforce = w.NormalForce(Wall::Gap(ct.gap, ct.normal, dx));
    const Real mu = ct.mu >= 0 ? ct.mu : props_[i].mu;
    const Vec3 dt = Wall::TangentSlip(ct.normal, ct.surface_slip, dx, h);
    // slip speed: the first iterate's (in a dynamic step the start state, so only the surface's
    // own slip), or the node's tangential speed over the wall at the step start when larger: a
    // friction stiffness from zero slip would hold a sliding node with far more than mu N
    const Vec3 v0 = v_start_[i] + ct.surface_slip;
    const Real v0t = sim::Length(v0 - ct.normal * Dot(ct.normal, v0));
    const Real vt = std::max({sim::Length(dt) / h, v0t, slip_floor_});
    w.kf = dynamic ? mu * nforce / (h * std::max(vt, params_.friction_velocity)) : 0;
  }
}

// The largest diagonal of the assembled Hessian; static solves of under-constrained setups
// (pinned, free) get a tiny proximal-point term on the diagonal.
Real Rod::Regularise(int ndof, bool dynamic) {
  Real* a = band_.data();
  Real dmax = 0;
  for (int r = 0; r < ndof; ++r) dmax = std::max(dmax, a[r * band::kW]);
  const Real lambda = dynamic ? 0 : 1e-10 * dmax;
  for (int r = 0; r < ndof; ++r) a[r * band::kW] += lambda;
  return dmax;
}

// Newton direction dx_ = -H^-1 grad, solved again with the wall stages that it closes.
void Rod::NewtonDirection(const RodContact* contacts, int count, int nf, Real dmax) {
  Real* a = band_.data();
  const int ndof = 3 * nf;
  for (int i = 0; i < nf; ++i)
    for (int p = 0; p < 3; ++p) rhs_[3 * i + p] = -grad_[i][p];
  if (count > 0) std::copy(a, a + ndof * band::kW, band_copy_.data());
  band::Factor(a, ndof, 1e-12 * std::max(dmax, 1e-30), inv_d_.data());
  band::Solve(a, inv_d_.data(), ndof, rhs_.data());
  for (int i = 0; i < nf; ++i) dx_[i] = {rhs_[3 * i], rhs_[3 * i + 1], rhs_[3 * i + 2]};
  if (FlagClosingContacts(contacts, count) > 0) ResolveWithClosing(contacts, count, nf, dmax);
}

// Contacts that the direction closes: a node outside the wall (beyond kTouch of its radius) that
// it takes into the wall, or one in the soft stage that it takes past the yield. Returns how many.
int Rod::FlagClosingContacts(const RodContact* contacts, int count) {
  int closing = 0;
  for (int k = 0; k < count; ++k) {
    if (contact_stage_[k] == ContactStage::Off) continue;
    const RodContact& ct = contacts[k];
    const Real g = ContactGap(ct);
    const Real g1 = g + Dot(ct.normal, dx_[ct.node]);
    const Real touch = rodterm::kTouch * props_[ct.node].radius, y = wall_[k].y;
    if (g >= touch && g1 < 0) contact_stage_[k] = ContactStage::ClosingSoft;
    else if (g < touch && wall_[k].k2 > 0 && g >= touch - y && g1 < -y) contact_stage_[k] = ContactStage::ClosingRigid;
    else continue;
    ++closing;
  }
  return closing;
}

// The direction was computed without the stages it closes, which would have pressed back: solve
// again with each one active as the spring k (g + n.dx - g_s)^2 / 2 about the stage's surface g_s
// (0 or -yield; gradient k (g - g_s) n, Hessian k n n^T), so the node lands on it pressed by what
// pushes it and the rod around it bends as it would. Carrying a stage in the Hessian of nodes
// still short of it instead stalls them (f / k per iteration), and leaving it out lets one node's
// overshoot into a stiff wall halve the whole rod's step in the line search. A node outside the
// wall gets the soft stage first, the rigid one when the next iteration takes it past the yield.
// The new direction is kept if it descends.
void Rod::ResolveWithClosing(const RodContact* contacts, int count, int nf, Real dmax) {
  Real* a = band_.data();
  const int ndof = 3 * nf;
  std::copy(band_copy_.data(), band_copy_.data() + ndof * band::kW, a);
  for (int i = 0; i < nf; ++i)
    for (int p = 0; p < 3; ++p) rhs_[3 * i + p] = -grad_[i][p];
  for (int k = 0; k < count; ++k) {
    const ContactStage stage = contact_stage_[k];
    if (stage != ContactStage::ClosingSoft && stage != ContactStage::ClosingRigid) continue;
    const bool rigid = stage == ContactStage::ClosingRigid;
    contact_stage_[k] = ContactStage::On;
    const RodContact& ct = contacts[k];
    const Real g = ContactGap(ct);
    const Real ks = rigid ? wall_[k].k2 : wall_[k].k1;
    const Real gs = rigid ? -wall_[k].y : 0.0;
    const rodmath::M3 hc = rodmath::Scale(rodmath::Outer(ct.normal, ct.normal), ks);
    band::AddBlock(a, ct.node, ct.node, hc.m);
    for (int p = 0; p < 3; ++p) rhs_[3 * ct.node + p] -= ks * (g - gs) * ct.normal[p];
  }
  band::Factor(a, ndof, 1e-12 * std::max(dmax, 1e-30), inv_d_.data());
  band::Solve(a, inv_d_.data(), ndof, rhs_.data());
  Real slope = 0;
  for (int i = 0; i < nf; ++i) slope += rhs_[3 * i] * grad_[i].x + rhs_[3 * i + 1] * grad_[i].y + rhs_[3 * i + 2] * grad_[i].z;
  if (slope < 0)
    for (int i = 0; i < nf; ++i) dx_[i] = {rhs_[3 * i], rhs_[3 * i + 1], rhs_[3 * i + 2]};
}

// Backtracking (Armijo) on the step potential from e0 at x_ along dx_; moves x_ and returns true
// when a step length is accepted.
bool Rod::LineSearch(const RodContact* contacts, int count, int nf, bool dynamic, Real e0, Real slope,
                     RodStepReport& rep) {
  Real alpha = 1.0;
  for (int ls = 0; ls < 12; ++ls) {
    for (int i = 0; i < n_; ++i) xtrial_[i] = i < nf ? x_[i] + dx_[i] * alpha : x_[i];
    const Real e1 = Potential(xtrial_.data(), contacts, count, dynamic);
    ++rep.line_search_trials;
    if (std::isfinite(e1) && e1 <= e0 + 1e-4 * alpha * slope) {
      for (int i = 0; i < nf; ++i) x_[i] = xtrial_[i];
      return true;
    }
    alpha *= 0.5;
  }
  return false;
}

// Contact forces on the final state (normal + friction) and the rolling resistance mu N r that
// the twist solve applies; returns the number of contacts pressing.
int Rod::ContactForces(const RodContact* contacts, int count, bool dynamic) {
  for (int i = 0; i < n_; ++i) {
    fcontact_[i] = Vec3{};
    roll_friction_[i] = 0;
  }
  int active = 0;
  ForEachContactOn(contacts, count, [&](const RodContact& ct, const Wall& w, const Vec3& dx, Real g) {
    if (g < 0) {
      const Real fn = w.NormalForce(g);
      fcontact_[ct.node] += ct.normal * fn;
      const Real mu = ct.mu >= 0 ? ct.mu : props_[ct.node].mu;
      if (dynamic) roll_friction_[ct.node] += mu * fn * props_[ct.node].radius;
      ++active;
    }
    const Vec3 dt = Wall::TangentSlip(ct.normal, ct.surface_slip, dx, params_.dt);
    fcontact_[ct.node] -= dt * w.kf;
  });
  return active;
}

}  // namespace sim
