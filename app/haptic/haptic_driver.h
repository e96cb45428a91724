// The loop's driver for the instrument tracker: each step polls the bridge once, turns the newest
// encoder counts into depths and rolls (Position mode: the World follows the hand), steps, and
// sends the force feedback once. Encoders are incremental, so positions are relative to a home
// taken when a session starts, when a lost device comes back and when an instrument enters a
// slot: home = the instrument's depth and roll in the World then, so nothing jumps.
// A silent device holds the loop (its message says since when); it resumes when packets return.
#pragma once

#include <cstdint>

#include "haptic/bridge.h"
#include "realtime/sim_loop.h"
#include "sim/instrument_io.h"

namespace app::haptic {

class HapticDriver : public rt::StepDriver {
 public:
  HapticDriver(HapticBridge& bridge, const sim::MappingDesc& mapping, const sim::TrackerCalibration& calibration);
  rt::DriverStatus Prepare(sim::World& world, int64_t now_ns, sim::StepInput& in) override;
  void Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t now_ns) override;
  rt::DriverStatus Idle(sim::World& world, int64_t now_ns) override;
  void Stop(int64_t now_ns) override;
  sim::ForceFeedback LastFeedback() const override { return bridge_.last_sent(); }
  void Describe(char* buf, size_t n) const override { bridge_.Summary(buf, n); }
  void HandTargets(double (&depth)[sim::kMaxInstruments], double (&roll)[sim::kMaxInstruments]) const override {
    for (int k = 0; k < sim::kMaxInstruments; ++k) depth[k] = target_depth_[k], roll[k] = target_roll_[k];
  }
  const sim::MapperState& mapper() const { return mapper_; }
  /// The hand's depth and roll targets of the last step (unit: m, rad).
  double target_depth(int k) const { return target_depth_[k]; }
  double target_roll(int k) const { return target_roll_[k]; }

 private:
  rt::DriverStatus Waiting(int64_t now_ns);
  void Home(const sim::World& world, int k);

  HapticBridge& bridge_;
  sim::MappingDesc mapping_;
  sim::TrackerCalibration calibration_;
  sim::MapperState mapper_;
  sim::DeviceInput device_;
  bool present_[sim::kMaxInstruments] = {};
  double home_depth_[sim::kMaxInstruments] = {}, home_roll_[sim::kMaxInstruments] = {};
  int64_t home_axial_[sim::kMaxInstruments] = {}, home_roll_counts_[sim::kMaxInstruments] = {};
  double target_depth_[sim::kMaxInstruments] = {}, target_roll_[sim::kMaxInstruments] = {};
  char message_[200] = {};
};

}  // namespace app::haptic
