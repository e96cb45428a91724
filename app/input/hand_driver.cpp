#include "input/hand_driver.h"

#include <algorithm>
#include <cmath>

namespace app::input {

namespace {
constexpr double kPayoutSpeed = 0.05;           // wheel distance paid out at (unit: m/s)
constexpr double kPayoutRoll = 2 * sim::kPi;     // drag angle paid out at (unit: rad/s)

bool Held(const HandState& h, Action a) { return h.held[static_cast<int>(a)]; }
bool Pressed(const HandState& h, const HandMapState& st, Action a) {
  return h.held[static_cast<int>(a)] && !st.held[static_cast<int>(a)];
}
bool Trigger(const HandState& h, int axis) { return h.pad && h.axes[axis] > 0; }  // -1 released .. 1 full
bool Button(const HandState& h, int b) { return h.pad && b >= 0 && b < 15 && h.buttons[b]; }
bool ButtonPressed(const HandState& h, const HandMapState& st, int b) { return Button(h, b) && !st.buttons[b]; }
}  // namespace

void MapHands(const sim::InputSettings& settings, const HandState& h, double dt, HandMapState& st, sim::DeviceInput& out) {
  if (!st.primed) {  // totals count from the first frame seen
    st.wheel_seen = h.wheel_notches;
    st.drag_seen = h.drag_px;
    st.primed = true;
  }
  // selection: 1, 2, 3 or next (Tab, right bumper)
  if (Pressed(h, st, Action::Select1)) st.selected = 0;
  if (Pressed(h, st, Action::Select2)) st.selected = 1;
  if (Pressed(h, st, Action::Select3)) st.selected = 2;
  if (Pressed(h, st, Action::SelectNext) || ButtonPressed(h, st, kRightBumper))
    st.selected = (st.selected + 1) % sim::kMaxInstruments;
  // C-arm: F1..F6, Y cycles
  for (int i = 0; i < 6; ++i)
    if (Pressed(h, st, static_cast<Action>(static_cast<int>(Action::Carm1) + i))) st.carm = i;
  if (ButtonPressed(h, st, kY)) st.carm = (st.carm + 1) % sim::kCarmPresetCount;

  const sim::KeyboardSettings& k = settings.keyboard;
  const sim::GamepadSettings& g = settings.gamepad;
  const bool slow = Held(h, Action::Slow) || Trigger(h, kLeftTrigger);
  const double f = slow ? k.slow_factor : 1.0;
  double push = (Held(h, Action::Push) - Held(h, Action::Pull)) * k.push_speed;
  double roll = (Held(h, Action::RollCw) - Held(h, Action::RollCcw)) * k.roll_rate;
  if (h.pad) {
    // GLFW's stick y is + down: up pushes
    push += -sim::StickDeadZone(h.axes[kLeftY], g.dead_zone) * g.push_speed * g.push_direction;
    roll += sim::StickDeadZone(h.axes[kRightX], g.dead_zone) * g.roll_rate * g.roll_direction;
  }
  push *= f;
  roll *= f;
  // wheel notches and drag pixels: distances, paid out over the next steps
  const int s = st.selected;
  st.pending_depth[s] += (h.wheel_notches - st.wheel_seen) * k.wheel_step * f;
  st.pending_roll[s] += (h.drag_px - st.drag_seen) * k.drag_roll * f;
  st.wheel_seen = h.wheel_notches;
  st.drag_seen = h.drag_px;
  const double dd = std::clamp(st.pending_depth[s], -kPayoutSpeed * dt, kPayoutSpeed * dt);
  const double dr = std::clamp(st.pending_roll[s], -kPayoutRoll * dt, kPayoutRoll * dt);
  st.pending_depth[s] -= dd;
  st.pending_roll[s] -= dr;
  if (dt > 0) push += dd / dt, roll += dr / dt;

  out = sim::DeviceInput{};
  sim::InstrumentAxes& a = out.instrument[s];
  a.active = true;
  a.axial_mode = a.roll_mode = sim::AxisMode::Velocity;
  a.axial = push;
  a.roll = roll;
  uint32_t held = 0;
  if (Held(h, Action::Fluoro) || Trigger(h, kRightTrigger)) held |= sim::kFluoroPedal;
  if (Held(h, Action::Cine) || Button(h, kX)) held |= sim::kCinePedal;
  if (Held(h, Action::Inject) || Button(h, kA)) held |= sim::kInjectButton;
  if (Held(h, Action::Inflate) || Button(h, kDpadUp)) held |= sim::kInflateButton;
  if (Held(h, Action::Deflate) || Button(h, kDpadDown)) held |= sim::kDeflateButton;
  if (Held(h, Action::Unsheathe) || Button(h, kDpadLeft)) held |= sim::kUnsheatheButton;
  out.panel.held = held;
  out.panel.select = s;
  out.panel.carm_preset = st.carm;
  out.panel.inflate_atm = h.inflate_atm;
  std::copy(std::begin(h.held), std::end(h.held), std::begin(st.held));
  for (int b = 0; b < 15; ++b) st.buttons[b] = Button(h, b);
}

HandDriver::HandDriver(const sim::InputSettings& settings, const sim::MappingDesc& mapping)
    : settings_(settings), mapping_(mapping) {}

rt::DriverStatus HandDriver::Prepare(sim::World& world, int64_t, sim::StepInput& in) {
  hands_.Update();
  MapHands(settings_, hands_.front(), mapping_.dt, state_, device_);
  selected_.store(state_.selected, std::memory_order_relaxed);
  sim::MapDeviceInput(mapping_, device_, world, mapper_, in);
  therapy_note_.store(mapper_.therapy_note, std::memory_order_relaxed);
  therapy_refused_.store(mapper_.therapy_refused, std::memory_order_relaxed);
  return {};
}

void HandDriver::Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t) {
  sim::FeedbackFrom(in, out, mapper_, feedback_);
}

rt::DriverStatus HandDriver::Idle(sim::World&, int64_t) {
  // keep the edges current so a key pressed while paused does not act on resume
  hands_.Update();
  const HandState& h = hands_.front();
  std::copy(std::begin(h.held), std::end(h.held), std::begin(state_.held));
  state_.wheel_seen = h.wheel_notches;
  state_.drag_seen = h.drag_px;
  return {};
}

}  // namespace app::input
