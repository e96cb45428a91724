// Elastic rod model of a guidewire / catheter / coaxial stack: one centreline of nodes, nearly
// inextensible, with bending, twist, stiffness varying along the length and a rest shape given as
// rest curvature in the material frame. Heavily damped backward-Euler step solved by Newton with a
// banded (5-node wide) symmetric matrix, O(n) per step; twist per edge solved as a tridiagonal
// system coupled to the bending energy through the rest-curvature direction.
// Method and equations: rod_solve.cpp (Bergou et al. 2008, "Discrete Elastic Rods"). Private to
// sim/src: clients set RodParams (sim/rod_params.h) and see the World's step outputs.
// Sources by concept: rod_section.{h,cpp} section properties and the coaxial composite;
// rod_layout.cpp creation, building, insertion and resampling; rod_energy.{h,cpp} the energy terms
// and the energy / driver-force / buckling queries; rod_solve.cpp the step and its Newton solve;
// rod_twist.cpp frames and the twist solve; rod_geometry.h transport, curvature binormal and
// vertex frame; band_ldlt.h the banded factor.
//
// Conventions
// - Node 0 is the DISTAL TIP; node n-1 is the proximal node at the sheath (driven boundary).
//   New nodes appear and old ones disappear at the proximal end, so existing indices stay put.
// - s = material arc length from the distal tip of the leading device (unit: m); node i keeps
//   its s while it exists. The proximal node's s is the inserted length (RodBoundary::insertion).
// - Edges e_j = x_{j+1} - x_j point proximally. Each edge carries a material frame (m1, m2).
//
// [SECTION] contacts   [SECTION] Rod
#pragma once

#include <cstdint>
#include <vector>

#include "device/rod_energy.h"
#include "device/rod_section.h"
#include "sim/rod_params.h"
#include "sim/status.h"
#include "sim/types.h"

namespace sim {

// [SECTION] contacts (filled by the caller each step: wall contact lives in sim/contact)

/// A unilateral contact on a node, found at the start of the step. The solver enforces
/// gap + normal·(x_node - x_node_at_step_start) >= 0 with a stiff penalty inside the implicit
/// solve and regularised Coulomb friction (coefficient mu) against the node's motion.
struct RodContact {
  int node = 0;          ///< node index
  Vec3 normal;           ///< unit outward wall normal, pointing into the lumen (toward the rod)
  Real gap = 0;          ///< signed distance of the rod surface from the wall (unit: m), < 0 = penetration
  Real mu = -1;          ///< friction coefficient; < 0 = the node's section friction
  /// Velocity of the touching surface relative to the node (unit: m/s): where the layer against
  /// the wall is not the one whose material the nodes are (a catheter parked while the wire
  /// slides through it), friction acts on the node's velocity plus this.
  Vec3 surface_slip;
};

// [SECTION] Rod

enum class ProximalMode {
  Clamped,  ///< position, direction and roll driven (the sheath / a bench clamp)
  Pinned,   ///< position driven, direction and roll free (three-point bench)
  Free,     ///< nothing driven
};

/// The driven proximal boundary, set before each step.
struct RodBoundary {
  ProximalMode mode = ProximalMode::Clamped;
  Vec3 position;              ///< proximal node position (unit: m)
  Vec3 direction{1, 0, 0};    ///< unit insertion direction, pointing distally into the body
  Real roll = 0;              ///< roll of the material frame about `direction` (unit: rad)
  Real insertion = 0;         ///< material coordinate s of the proximal node = inserted length (unit: m)
};

/// What a step did.
struct RodStepReport {
  bool ok = true;               ///< false: non-finite state; the rod was restored to the step start
  bool bad_input = false;       ///< the boundary was not finite (or had no direction): the last good one was kept
  int iterations = 0;           ///< Newton iterations used
  int line_search_trials = 0;   ///< potential evaluations in the line searches (1 per iteration = full steps)
  Real residual = 0;            ///< max |force residual| over free nodes at the end (unit: N)
  int active_contacts = 0;      ///< contacts pressing at the end of the step
  Vec3 proximal_force;          ///< force the driver applies to the proximal node (unit: N)
  Real axial_force = 0;         ///< proximal_force · direction: > 0 the rod resists insertion (unit: N)
  Real torque = 0;              ///< torque the driver applies about direction (unit: N·m)
  int nodes_added = 0;          ///< proximal nodes inserted this step
  int nodes_removed = 0;        ///< proximal nodes removed this step
};

/// The rod: state (positions, velocities, twist, frames) plus per-node section data. Copyable
/// (a snapshot is a copy; copies into a rod of the same capacity do not allocate).
class Rod {
 public:
  [[nodiscard]] static Result<Rod> Create(const RodParams& params);

  // layout ----------------------------------------------------------------------------------
  /// Builds the nodes for material range [s_tip, boundary.insertion] in the rest shape of `src`,
  /// proximal node at boundary.position, leaving it along boundary.direction with the given roll.
  /// Spacing follows TargetSpacing. Fails if the node count would exceed max_nodes.
  [[nodiscard]] Status Build(const SectionSource& src, Real s_tip, const RodBoundary& boundary);
  /// Builds nodes at the given material coordinates (ascending, first = tip) and positions.
  /// `m1` (n - 1 vectors, optional): each edge's material frame direction, kept (projected
  /// normal to the edge) and turned by `turn` (unit: rad) about it, instead of a uniform roll, so
  /// a rebuilt rod keeps its twist state.
  [[nodiscard]] Status BuildFromPoints(const SectionSource& src, const Real* s, const Vec3* x, int n,
                                       const RodBoundary& boundary, const Vec3* m1 = nullptr, Real turn = 0);
  /// Re-labels the nodes with the material coordinate of a new leading instrument whose tip is
  /// `shift` (unit: m) ahead of the old one's (< 0: behind it), keeping every position: nodes
  /// beyond the new tip go, new ones are laid ahead along the tip's direction, and each new edge
  /// keeps the material frame of the old edge at its middle turned by `turn` (the new leader's
  /// roll against the old one's; unit: rad), so the composite's twist state survives. Falls back
  /// to Build(src, 0, boundary) when the re-labelled nodes would not make a rod. Allocation-free.
  [[nodiscard]] Status Relabel(const SectionSource& src, Real shift, const RodBoundary& boundary, Real turn);
  /// Spacing wanted at material coordinate s (from the tip) with local curvature kappa (1/m).
  Real TargetSpacing(Real s, Real kappa) const;
  /// Changes the adaptive spacing rule (unit: m, m/m); takes effect at the next Resample / insertion.
  void SetSpacing(Real spacing_tip, Real spacing_max, Real spacing_growth);
  /// Re-reads section properties for every node (after the composite layout changed). O(n).
  void RefreshProperties(const SectionSource& src);
  /// Same for the nodes with s in [s_from, s_to] (and their neighbours' rest turns): per step,
  /// refresh only where a coaxial layer's tip moved; refresh all every so often. O(nodes in range).
  void RefreshProperties(const SectionSource& src, Real s_from, Real s_to);
  /// Adaptive resampling without shape jumps: splits edges longer than 1.5x the target spacing
  /// (new node at the chord midpoint, so no edge is stretched) and merges nodes whose two edges are
  /// both shorter than 0.5x target in straight regions. Existing nodes keep their positions.
  /// Returns the number of nodes changed; never exceeds capacity.
  int Resample(const SectionSource& src);

  // per-step input ----------------------------------------------------------------------------
  /// Sets the driven boundary for the next step. A changed `insertion` moves the proximal node's
  /// material coordinate: nodes are added / removed behind it as needed in Step.
  void SetBoundary(const RodBoundary& b) { boundary_ = b; }
  const RodBoundary& boundary() const { return boundary_; }
  /// External force per node (unit: N), cleared by the caller; size node_count().
  Vec3* external_forces() { return fext_.data(); }
  /// External torque per edge about its tangent (unit: N·m), e.g. from the caller's friction.
  Real* external_torques() { return ext_torque_.data(); }
  void ClearExternal();
  /// Slip speed the friction law assumes at least (unit: m/s), e.g. the operator's push speed:
  /// a node that the hand is sliding along the wall then meets at most mu N of Coulomb friction
  /// in the step's single Newton iteration, instead of being held by the stiffness of static
  /// friction at zero slip. 0 (default) = the regularisation velocity alone.
  void SetSlipFloor(Real v) { slip_floor_ = v; }
  /// The same for rolling (unit: rad/s), e.g. the operator's roll rate.
  void SetRollSlipFloor(Real w) { roll_slip_floor_ = w; }

  // solve ---------------------------------------------------------------------------------------
  /// One backward-Euler step of dt with the given contacts (node indices must be < node_count()).
  RodStepReport Step(const SectionSource& src, const RodContact* contacts, int contact_count);
  /// Static equilibrium (no inertia, no damping) by damped Newton with line search, up to
  /// max_iterations, until the force residual is below tol (unit: N).
  RodStepReport SolveStatic(const RodContact* contacts, int contact_count, int max_iterations, Real tol);
  /// Smallest compressive axial load (unit: N) along the clamped straight rod's axis that makes
  /// the tangent stiffness singular (Euler buckling, by inertia count of the banded LDLt).
  Real CriticalAxialLoad(Real p_max) const;

  // state -----------------------------------------------------------------------------------------
  int node_count() const { return n_; }
  int capacity() const { return params_.max_nodes; }
  const RodParams& params() const { return params_; }
  const Vec3& position(int i) const { return x_[i]; }
  Vec3* positions() { return x_.data(); }
  const Vec3& velocity(int i) const { return v_[i]; }
  Real material_s(int i) const { return s_[i]; }
  /// Contact force on node i from the last step (normal + friction, unit: N). Contacts also resist
  /// rolling: a node pressed with N resists roll with a regularised Coulomb torque mu N r.
  const Vec3& contact_force(int i) const { return fcontact_[i]; }
  /// Material frame m1 of edge j (unit vector ⊥ edge), and twist angle against the reference.
  Vec3 material_m1(int j) const;
  Real twist(int j) const { return theta_[j]; }
  /// Roll of each edge's material frame about the edge against the frame parallel-transported
  /// from the sheath (unit: rad; the driven roll less the elastic twist stored between the edge
  /// and the sheath), edges 0..node_count()-2 into `out`. One pass, O(n).
  void EdgeRolls(Real* out) const;
  /// Tip position and distal-pointing tip direction.
  Vec3 tip() const { return x_[0]; }
  Vec3 tip_direction() const;
  /// Elastic energy (stretch + bend + twist, unit: J) and kinetic energy (unit: J).
  Real ElasticEnergy() const;
  Real KineticEnergy() const;
  /// Current centreline length (unit: m).
  Real Length() const;
  /// Section data of node i (bending, rest curvature, radius, ...).
  const SectionProps& section(int i) const { return props_[i]; }

  /// Calls f(pointer, count) for each part of the dynamic state, the data that carries from one
  /// step to the next: node and edge arrays up to node_count(), the boundary, the ghost edge's
  /// frame, the slip floors. Solver scratch is not visited. What a World's rollback copies
  /// (CopyStateFrom) and its StateHash covers: one list, so the two cannot disagree.
  template <class F>
  void VisitState(F&& f) const { Visit(*this, f); }
  /// Copies the dynamic state of `o`, a rod of the same capacity, into this one: O(node_count),
  /// no allocation. (A full copy, `rod = o`, also copies the scratch.)
  void CopyStateFrom(const Rod& o);

 private:
  /// Stage of a contact in one solve: off (a fixed node's, or beyond max_contacts), on, or on and
  /// closed by the current Newton step into the soft stage of the wall or past its yield (solved
  /// again with that stage active).
  enum class ContactStage : std::uint8_t { Off, On, ClosingSoft, ClosingRigid };

  Rod() = default;
  /// tests/sim/rod_energy_test.cpp: the step potential against its assembled gradient.
  friend struct RodTestAccess;
  // layout (rod_layout.cpp)
  void ComputeRestTurn(const SectionSource& src, int i);
  /// Weight of the rest shape at distance d (unit: m) from the sheath: 0 inside, 1 past the ramp.
  Real SheathRamp(Real d) const;
  void RefreshSheathRamp(const SectionSource& src);
  static constexpr Real kSheathRampTips = 3.0;  ///< ramp length in tip spacings
  void UpdateProximal(const SectionSource& src, RodStepReport& rep);
  void InsertNode(const SectionSource& src, int at, Real s, const Vec3& x);
  void RemoveNode(int at);
  // step and position solve (rod_solve.cpp)
  bool AcceptBoundary();
  void BeginStep();
  void RollBack();
  RodStepReport Solve(const RodContact* contacts, int count, bool dynamic, int max_iterations, Real tol);
  void LagRestCurvature(bool clamped);
  void PrepareContacts(const RodContact* contacts, int count, int nf, bool dynamic);
  Real Assemble(const RodContact* contacts, int count, int nf, bool first, bool dynamic);
  void AssembleStretch(Real* a, int nf, Real& e);
  void AssembleBendTwist(Real* a, int nf, bool first, Real& e);
  void AssembleNodes(Real* a, int nf, bool dynamic, Real& e);
  void AssembleContacts(Real* a, const RodContact* contacts, int count, Real& e);
  Real Regularise(int ndof, bool dynamic);
  void NewtonDirection(const RodContact* contacts, int count, int nf, Real dmax);
  int FlagClosingContacts(const RodContact* contacts, int count);
  void ResolveWithClosing(const RodContact* contacts, int count, int nf, Real dmax);
  bool LineSearch(const RodContact* contacts, int count, int nf, bool dynamic, Real e0, Real slope, RodStepReport& rep);
  int ContactForces(const RodContact* contacts, int count, bool dynamic);
  // energies (rod_energy.cpp)
  Real Potential(const Vec3* x, const RodContact* contacts, int count, bool dynamic) const;
  // a contact's node displacement over the step (dx) and its wall gap now
  Real ContactGap(const RodContact& ct, Vec3& dx) const {
    dx = x_[ct.node] - x0_[ct.node];
    return rodterm::Wall::Gap(ct.gap, ct.normal, dx);
  }
  Real ContactGap(const RodContact& ct) const {
    Vec3 dx;
    return ContactGap(ct, dx);
  }
  // f(contact, wall, dx, gap) for each contact that is on
  template <class F>
  void ForEachContactOn(const RodContact* contacts, int count, F&& f) const {
    for (int k = 0; k < count; ++k) {
      if (contact_stage_[k] == ContactStage::Off) continue;
      const RodContact& ct = contacts[k];
      Vec3 dx;
      const Real g = ContactGap(ct, dx);
      f(ct, wall_[k], dx, g);
    }
  }
  rodterm::Stretch StretchOf(int j) const { return rodterm::Stretch::Of(s_.data(), props_.data(), j); }
  Real Voronoi(int i) const { return rodterm::VoronoiLength(s_.data(), n_, i); }
  rodterm::Bend BendOf(int i) const { return {props_[i].ei, Voronoi(i), kbar_[i]}; }
  rodterm::Twist TwistOf(int i) const { return {props_[i].gj, Voronoi(i)}; }
  /// The last bending vertex: the proximal node bends against the ghost only when clamped.
  int LastVertex() const { return boundary_.mode == ProximalMode::Clamped ? n_ - 1 : n_ - 2; }
  void ReportProximal(RodStepReport& rep) const;
  /// The ghost node behind the sheath (along the driven direction) for positions x.
  Vec3 GhostOf(const Vec3* x) const;
  Vec3 Ghost() const { return GhostOf(x_.data()); }
  // frames and twist (rod_twist.cpp)
  void TransportFrames();
  void SolveTwist();
  void AddRollFriction(Real* g, Real* di, int ne) const;

  RodParams params_;
  RodBoundary boundary_;
  Real slip_floor_ = 0;
  Real roll_slip_floor_ = 0;
  int n_ = 0;
  // per node
  std::vector<Vec3> x_, v_, x0_, xtilde_, fext_, fcontact_, dx_, xtrial_, grad_;
  std::vector<Real> s_;
  std::vector<SectionProps> props_;
  std::vector<Real> rest_turn1_, rest_turn2_;  // rest turning angle at vertex i, material components (rad)
  // per edge (edge n-1 is the ghost edge behind the sheath)
  std::vector<Vec3> d1_, tan_;
  std::vector<Real> theta_, ext_torque_, twist_ref_;
  std::vector<Real> band_;      // banded Hessian / factor (3n x 17)
  std::vector<Real> band_copy_; // the Hessian before factoring, for a second solve with closing contacts
  std::vector<Real> rhs_;       // 3n
  std::vector<Real> inv_d_;     // 3n, 1 / pivots of the factor
  std::vector<Real> tri_a_, tri_b_, tri_c_, tri_r_;  // twist tridiagonal
  std::vector<rodterm::Wall> wall_;           // per contact: the wall's stiffnesses, yield, friction
  std::vector<ContactStage> contact_stage_;
  std::vector<Vec3> kbar_;                    // lagged rest curvature binormal per vertex (world)
  // twist energy in the position solve, linearised at the solve start (Bergou 2008 §7: the
  // reference twist moves with the centreline), per vertex; the positions it is linearised at
  std::vector<rodterm::LinearTwist> twist_lin_;
  std::vector<Vec3> x_lin_;
  std::vector<Real> roll_friction_;           // per node: mu N r of its contacts (unit: N·m), last solve
  std::vector<Vec3> x_start_, v_start_, d1_start_;  // rollback copies
  std::vector<Real> relabel_s_;                     // Relabel's new stations, positions and frames
  std::vector<Vec3> relabel_x_, relabel_m1_;
  std::vector<Real> theta_start_, twist_ref_start_;
  Vec3 ghost_d1_{0, 1, 0};   // reference frame of the ghost edge (sheath)
  Vec3 ghost_dir_{1, 0, 0};  // sheath direction of the last step (for time-parallel transport)
  RodBoundary last_good_boundary_;

  template <class R, class F>
  static void Visit(R& r, F& f) {
    const int n = r.n_;
    f(&r.n_, 1);
    for (auto* b : {&r.boundary_, &r.last_good_boundary_}) {  // field by field: no padding bytes
      f(&b->mode, 1);
      f(&b->position, 1);
      f(&b->direction, 1);
      f(&b->roll, 1);
      f(&b->insertion, 1);
    }
    f(&r.slip_floor_, 1);
    f(&r.roll_slip_floor_, 1);
    f(&r.ghost_d1_, 1);
    f(&r.ghost_dir_, 1);
    f(r.x_.data(), n);
    f(r.v_.data(), n);
    f(r.s_.data(), n);
    f(r.props_.data(), n);
    f(r.rest_turn1_.data(), n);
    f(r.rest_turn2_.data(), n);
    f(r.fext_.data(), n);
    f(r.fcontact_.data(), n);
    f(r.roll_friction_.data(), n);
    f(r.kbar_.data(), n);
    f(r.d1_.data(), n);
    f(r.tan_.data(), n);
    f(r.theta_.data(), n);
    f(r.ext_torque_.data(), n);
    f(r.twist_ref_.data(), n);
  }
};

}  // namespace sim
