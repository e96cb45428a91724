// Internals of the contrast model shared with its tests: the stenosis pressure-flow solve.
#pragma once

#include "sim/procedure.h"

namespace sim::contrast {

/// Flow past a lesion: antegrade through it, and collateral into the bed beyond it (unit: m^3/s).
struct LesionFlow {
  Real through = 0;
  Real collateral = 0;
};

/// Young-Tsai pressure drop across a stenosis at flow q (unit: Pa): viscous + expansion loss,
/// dP = Kv mu / (D0 A0) q + Kt rho / (2 A0^2) (A0/As - 1)^2 q^2,
/// Kv = 32 (0.83 Ls + 1.64 Ds) / D0 (A0/As)^2 (Young & Tsai 1973; Seeley & Young 1976).
Real StenosisPressureDrop(Real q, Real d0, Real percent_diameter, Real length, const ContrastDesc& desc);

/// The flow a bed of resting flow q_rest receives past a lesion of `percent_diameter` (0..100)
/// over `length` in a vessel of reference diameter d0 (unit: m). See contrast.cpp's header.
LesionFlow SolveLesionFlow(Real q_rest, Real d0, Real percent_diameter, Real length, const ContrastDesc& desc);

}  // namespace sim::contrast
