#include "haptic/force_safety.h"

#include <algorithm>
#include <cmath>

namespace app::haptic {

namespace {
float Bound(float v, float ceiling) { return std::isfinite(v) ? std::clamp(v, 0.0f, ceiling) : 0.0f; }

// one axis: clamp to max, then rise at most rate * dt from the last value (a fall is immediate)
double Shape1(double want, double last, double max, double rate, double dt) {
  if (!std::isfinite(want)) want = 0;
  want = std::clamp(want, -max, max);
  const bool falling = (want >= 0 && last >= 0 && want <= last) || (want <= 0 && last <= 0 && want >= last);
  if (falling) return want;
  // a rise, or a change of sign: through zero at once, then up at the rate
  const double from = (want > 0) == (last > 0) ? last : 0;
  const double step = rate * dt;
  return want > from ? std::min(want, from + step) : std::max(want, from - step);
}
}  // namespace

ForceLimits LimitsFrom(const Hello& hello) {
  ForceLimits l;
  for (int k = 0; k < kChannels && k < hello.channels; ++k) {
    const ChannelInfo& c = hello.channel[k];
    if (c.caps & kAxialMotor) {
      l.max_axial_N[k] = Bound(c.max_axial_N, kCeilingAxialN);
      l.axial_rate_N_s[k] = Bound(c.max_axial_rate_N_s, kCeilingAxialRate);
    }
    if (c.caps & kRollMotor) {
      l.max_torque_Nmm[k] = Bound(c.max_torque_Nmm, kCeilingTorqueNmm);
      l.torque_rate_Nmm_s[k] = Bound(c.max_torque_rate_Nmm_s, kCeilingTorqueRate);
    }
  }
  return l;
}

sim::ForceFeedback ForceShaper::Shape(const sim::ForceFeedback& want, bool live, double dt) {
  sim::ForceFeedback out;
  if (live && std::isfinite(dt) && dt > 0) {
    dt = std::min(dt, 0.1);
    for (int k = 0; k < kChannels; ++k) {
      out.axial_N[k] = Shape1(want.axial_N[k], last_.axial_N[k], limits_.max_axial_N[k], limits_.axial_rate_N_s[k], dt);
      out.torque_Nmm[k] =
          Shape1(want.torque_Nmm[k], last_.torque_Nmm[k], limits_.max_torque_Nmm[k], limits_.torque_rate_Nmm_s[k], dt);
    }
  }
  last_ = out;
  return out;
}

}  // namespace app::haptic
