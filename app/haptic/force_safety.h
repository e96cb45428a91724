// Output safety for a force-feedback device: what the bridge sends is clamped to the device's
// declared maxima (and to the bridge's own hard ceiling, whatever a device declares), its rise is
// rate limited (a step in commanded force is a jolt in the trainee's hand), and it is zero at once
// when the link is not live (device silent past the watchdog, paused, stopping). Falling toward
// zero is never limited: releasing is always safe, holding a stale force is not.
#pragma once

#include "haptic/protocol.h"
#include "sim/instrument_io.h"

namespace app::haptic {

/// The bridge's ceiling on any device's declaration (unit: N, N*mm, N/s, N*mm/s).
inline constexpr float kCeilingAxialN = 20, kCeilingTorqueNmm = 200, kCeilingAxialRate = 2000,
                       kCeilingTorqueRate = 20000;

struct ForceLimits {
  float max_axial_N[kChannels] = {};
  float max_torque_Nmm[kChannels] = {};
  float axial_rate_N_s[kChannels] = {};
  float torque_rate_Nmm_s[kChannels] = {};
};
/// A device's limits from its hello: a channel without a motor gets 0; every value at most the ceiling.
ForceLimits LimitsFrom(const Hello& hello);

class ForceShaper {
 public:
  void SetLimits(const ForceLimits& l) { limits_ = l; }
  const ForceLimits& limits() const { return limits_; }
  /// The force to send after `dt` (unit: s) since the last call: `want` clamped, its rise limited;
  /// all zero when !live.
  sim::ForceFeedback Shape(const sim::ForceFeedback& want, bool live, double dt);
  const sim::ForceFeedback& last() const { return last_; }
  void Reset() { last_ = {}; }

 private:
  ForceLimits limits_;
  sim::ForceFeedback last_;
};

}  // namespace app::haptic
