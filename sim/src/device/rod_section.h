// Section properties of the rod along its material arc length: one catalog device, or up to three
// coaxial ones on one centreline (the composite, seed 001). The rod reads them when nodes are
// created or refreshed (rod_layout.cpp); the implementations are in rod_section.cpp.
#pragma once

#include "sim/device.h"
#include "sim/types.h"

namespace sim {

// [SECTION] section properties

/// Cross-section properties at one material station s (SI).
struct SectionProps {
  Real ei = 0;               ///< bending stiffness (unit: N·m²)
  Real gj = 0;               ///< torsional stiffness (unit: N·m²)
  Real ea = 0;               ///< axial stiffness (unit: N)
  Real mass_per_length = 0;  ///< unit: kg/m
  Real radius = 0;           ///< outer radius (unit: m), for contact and rolling friction
  Real kappa1 = 0;           ///< rest curvature toward m1 (unit: 1/m)
  Real kappa2 = 0;           ///< rest curvature toward m2 (unit: 1/m)
  Real mu = 0.1;             ///< wall friction coefficient
};

/// Maps material arc length s (from the leading tip, unit: m) to section properties. Must be a
/// pure function (no allocation): the rod calls it when nodes are created or refreshed.
class SectionSource {
 public:
  virtual ~SectionSource() = default;
  virtual SectionProps At(Real s) const = 0;
  /// Integrated rest curvature over [a, b] (unit: rad, material-frame components). The default
  /// samples At at 8 midpoints; sources with piecewise-constant curvature integrate exactly.
  virtual void RestTurn(Real a, Real b, Real& turn1, Real& turn2) const;
};

/// One catalog device as a SectionSource; `offset` shifts s (s_device = s + offset).
class DeviceSectionSource final : public SectionSource {
 public:
  explicit DeviceSectionSource(const DeviceDesc& d, Real offset = 0) : d_(&d), offset_(offset) {}
  SectionProps At(Real s) const override;
  void RestTurn(Real a, Real b, Real& turn1, Real& turn2) const override;

 private:
  const DeviceDesc* d_;
  Real offset_;
};

// [SECTION] composite (coaxial instruments sharing one centreline, seed 001)

/// One coaxial instrument on the shared centreline.
struct CoaxialLayer {
  const DeviceDesc* device = nullptr;
  Real tip_u = 0;    ///< shared arc length u (from the leading tip) of this device's distal tip (unit: m), >= 0
  Real end_u = 1e9;  ///< u where this device leaves the rod (the sheath / hub), unit: m
  Real roll = 0;     ///< roll of this device's material frame about the shared one (unit: rad)
};

/// Up to kMaxLayers coaxial devices as one SectionSource in the shared coordinate u.
/// Choice: SUMMED stiffness (EI, GJ, EA, mass): coaxial tubes with small clearance share the
/// centreline curvature, so they act as parallel springs; Halpin-Tsai (seed 001) needs an empirical
/// xi per pair and tends to the same sum for the thin-walled case. Rest curvature: the EI-weighted
/// mean of the layers' rest curvatures (in the shared frame, after each layer's roll), which is
/// the exact minimiser of sum_k EI_k |kappa - kappa_k|^2 — a stiff straight wire straightens a
/// soft curved catheter, a soft wire does not. Radius and friction: the outermost layer present.
class CompositeSectionSource final : public SectionSource {
 public:
  static constexpr int kMaxLayers = 3;
  CompositeSectionSource() = default;
  /// Copies up to kMaxLayers layers (extra ones are ignored).
  CompositeSectionSource(const CoaxialLayer* layers, int count);
  SectionProps At(Real u) const override;
  void RestTurn(Real a, Real b, Real& turn1, Real& turn2) const override;
  /// Index of the outermost layer present at u (largest outer diameter), -1 if none.
  int Outermost(Real u) const;
  /// Index of the layer whose tip is most distal (smallest tip_u), -1 if none.
  int Leading() const;
  int count() const { return count_; }
  const CoaxialLayer& layer(int i) const { return layers_[i]; }

 private:
  CoaxialLayer layers_[kMaxLayers];
  Real cos_roll_[kMaxLayers] = {};  // of each layer's roll, once per source
  Real sin_roll_[kMaxLayers] = {};
  int count_ = 0;
};

}  // namespace sim
