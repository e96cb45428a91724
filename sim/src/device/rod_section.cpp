// Section sources: what the rod reads at a material station. One device reads its catalog entry
// (stiffness profile, rest curvature of its tip arcs, integrated exactly); the composite sums up
// to three coaxial devices (parallel springs) with the EI-weighted rest curvature (rod_section.h).
#include "device/rod_section.h"

#include <algorithm>
#include <cmath>

namespace sim {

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

}  // namespace sim
