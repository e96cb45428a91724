// Keyboard, mouse and gamepad as one device: the UI thread publishes a HandState each frame
// (TripleBuffer, never blocking), the simulation thread maps the newest one before each step
// (MapHands, pure) to the device interface (sim/instrument_io.h) and on to a StepInput. Keys
// and sticks give rates for the selected instrument; wheel notches and drag pixels give distances,
// paid out over the following steps at up to 50 mm/s and 360 deg/s so nothing jumps.
#pragma once

#include <atomic>

#include "input/bindings.h"
#include "realtime/sim_loop.h"
#include "realtime/triple_buffer.h"
#include "sim/instrument_io.h"

namespace app::input {

struct HandMapState {
  bool held[kActionCount] = {};  ///< the previous state, for edges
  bool buttons[15] = {};
  double wheel_seen = 0, drag_seen = 0;
  double pending_depth[sim::kMaxInstruments] = {};  ///< wheel distance still to move (unit: m)
  double pending_roll[sim::kMaxInstruments] = {};   ///< drag angle still to turn (unit: rad)
  int selected = 0;
  int carm = -1;
  bool primed = false;
};

/// The hands' state to the device interface for one step of dt (unit: s): Velocity axes on the
/// selected slot, the panel from keys and buttons, the selection and the C-arm preset.
void MapHands(const sim::InputSettings& settings, const HandState& hands, double dt, HandMapState& state,
              sim::DeviceInput& out);

class HandDriver : public rt::StepDriver {
 public:
  HandDriver(const sim::InputSettings& settings, const sim::MappingDesc& mapping);
  /// The UI thread's side: fill back(), then Publish().
  rt::TripleBuffer<HandState>& hands() { return hands_; }
  rt::DriverStatus Prepare(sim::World& world, int64_t now_ns, sim::StepInput& in) override;
  void Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t now_ns) override;
  rt::DriverStatus Idle(sim::World&, int64_t) override;
  void Stop(int64_t) override {}
  sim::ForceFeedback LastFeedback() const override { return feedback_; }
  /// The selected slot (written on the sim thread; the UI reads it for display only).
  int selected() const { return selected_.load(std::memory_order_relaxed); }
  /// Why the last balloon or stent press was refused (static text, "" none) and how many were.
  const char* therapy_note() const { return therapy_note_.load(std::memory_order_relaxed); }
  int64_t therapy_refused() const { return therapy_refused_.load(std::memory_order_relaxed); }

 private:
  sim::InputSettings settings_;
  sim::MappingDesc mapping_;
  rt::TripleBuffer<HandState> hands_;
  HandMapState state_;
  sim::MapperState mapper_;
  sim::DeviceInput device_;
  sim::ForceFeedback feedback_;
  std::atomic<int> selected_{0};
  std::atomic<const char*> therapy_note_{""};
  std::atomic<int64_t> therapy_refused_{0};
};

}  // namespace app::input
