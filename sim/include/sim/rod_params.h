// Creation parameters and numerical settings of the elastic rod (sim/src/device/rod.h), the part
// of the rod that clients set: WorldDesc and BenchDesc embed it. The rod itself and its solver are
// private to sim/src.
#pragma once

#include "sim/types.h"

namespace sim {

/// Creation parameters and numerical settings (defaults are physical, not per-exercise).
struct RodParams {
  int max_nodes = 1024;             ///< capacity reserved at creation; steps never allocate
  int max_contacts = 512;           ///< contacts per step beyond this are ignored
  Real dt = 1e-3;                   ///< time step (unit: s)
  /// Drag per length of blood on the rod (unit: N·s/m²): slender-body drag 4 pi mu / (ln(L/d) + 0.5)
  /// with blood viscosity mu = 3.5 mPa·s and L/d ~ 100..1000 gives 0.006..0.009. Drag dominates
  /// inertia by orders of magnitude (overdamped, near quasi-static motion).
  Real drag_per_length = 0.01;
  Vec3 gravity{0, 0, 0};            ///< unit: m/s² (off by default: the rod is near neutrally buoyant in blood)
  int newton_iterations = 2;        ///< Newton iterations per step (positions), at most
  Real newton_tolerance = 1e-7;     ///< stop when the force residual is below this (unit: N)
  int twist_iterations = 1;         ///< Newton iterations per step (twist, tridiagonal)
  Real contact_stiffness = 0;       ///< penalty (unit: N/m); 0 = auto, EA / l at the node
  /// With contact_stiffness set: the wall yields by this fraction of the node's radius and beyond
  /// it is as stiff as the rod (EA / l) as well, so a soft wall still stops what does not fit
  /// (a vessel is not stretched open by a catheter much wider than it); 0 = one stage.
  Real contact_yield = 0;
  Real friction_velocity = 1e-3;    ///< Coulomb regularisation velocity (unit: m/s)
  // adaptive layout (seed 002): spacing grows from the tip, shrinks where the rod is curved
  Real spacing_tip = 1.0e-3;        ///< node spacing at the distal tip (unit: m)
  Real spacing_max = 5.0e-3;        ///< spacing in the straight proximal body (unit: m)
  Real spacing_growth = 0.02;       ///< spacing increase per metre from the tip (unit: m/m)
  Real max_turn_per_edge = 6.0 * kDeg;  ///< curvature refinement: spacing <= this / kappa (unit: rad)
};

}  // namespace sim
