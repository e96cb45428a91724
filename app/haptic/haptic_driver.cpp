#include "haptic/haptic_driver.h"

#include <cstdio>

namespace app::haptic {

HapticDriver::HapticDriver(HapticBridge& bridge, const sim::MappingDesc& mapping,
                           const sim::TrackerCalibration& calibration)
    : bridge_(bridge), mapping_(mapping), calibration_(calibration) {}

rt::DriverStatus HapticDriver::Waiting(int64_t now_ns) {
  if (bridge_.state() == HapticBridge::State::NoDevice) {
    std::snprintf(message_, sizeof message_, "waiting for an instrument tracker on UDP port %u", bridge_.port());
  } else {
    std::snprintf(message_, sizeof message_,
                  "device '%s' at %s silent for %.0f ms: paused, resumes when it sends again", bridge_.hello().name,
                  bridge_.device().ToString().c_str(), 1e-6 * static_cast<double>(now_ns - bridge_.last_sensor_ns()));
  }
  return {rt::DriverStatus::Hold, message_};
}

void HapticDriver::Home(const sim::World& world, int k) {
  const sim::InstrumentState& s = world.instrument(k);
  home_depth_[k] = s.depth;
  home_roll_[k] = s.roll;
  home_axial_[k] = bridge_.axial_counts(k);
  home_roll_counts_[k] = bridge_.roll_counts(k);
}

rt::DriverStatus HapticDriver::Prepare(sim::World& world, int64_t now_ns, sim::StepInput& in) {
  bridge_.Poll(now_ns);
  if (!bridge_.live(now_ns)) return Waiting(now_ns);
  const bool rehome = bridge_.TakeRehome();
  const Sensor& s = bridge_.sensor();
  const uint8_t caps_all = static_cast<uint8_t>(kAxialEncoder | kRollEncoder);
  sim::InstrumentState now[sim::kMaxInstruments];
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    now[k] = world.instrument(k);
    if (rehome || now[k].present != present_[k]) Home(world, k);
    present_[k] = now[k].present;
    sim::InstrumentAxes& a = device_.instrument[k];
    const uint8_t caps = k < bridge_.hello().channels ? bridge_.hello().channel[k].caps : 0;
    a.active = (s.active >> k) & 1 && (caps & caps_all);
    // a channel without an encoder holds its axis where it is
    a.axial_mode = a.roll_mode = sim::AxisMode::Position;
    const sim::AxisCalibration& ca = calibration_.axial[k];
    const sim::AxisCalibration& cr = calibration_.roll[k];
    a.axial = caps & kAxialEncoder
                  ? home_depth_[k] + ca.direction * ca.per_count * static_cast<double>(bridge_.axial_counts(k) - home_axial_[k])
                  : now[k].depth;
    a.roll = caps & kRollEncoder
                 ? home_roll_[k] + cr.direction * cr.per_count * static_cast<double>(bridge_.roll_counts(k) - home_roll_counts_[k])
                 : now[k].roll;
    target_depth_[k] = a.axial;
    target_roll_[k] = a.roll;
  }
  device_.panel.held = s.held;
  device_.panel.select = s.select == 0xFF ? -1 : s.select;
  device_.panel.carm_preset = s.carm_preset == 0xFF ? -1 : s.carm_preset;
  sim::MapDeviceInput(mapping_, device_, world, mapper_, in);  // the World's overload: balloon and stent buttons act
  return {};
}

void HapticDriver::Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t now_ns) {
  sim::ForceFeedback fb;
  sim::FeedbackFrom(in, out, mapper_, fb);
  bridge_.SendForces(fb, LinkState::Running, static_cast<uint64_t>(out.time * 1e6), now_ns);
}

rt::DriverStatus HapticDriver::Idle(sim::World& world, int64_t now_ns) {
  bridge_.Poll(now_ns);
  bridge_.SendForces({}, LinkState::Paused, static_cast<uint64_t>(world.time() * 1e6), now_ns);
  if (!bridge_.live(now_ns)) return Waiting(now_ns);
  return {};
}

void HapticDriver::Stop(int64_t now_ns) { bridge_.Close(now_ns); }

}  // namespace app::haptic
