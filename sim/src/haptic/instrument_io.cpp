// The device interface's mapping and its settings file (sim/instrument_io.h has the model).
#include "sim/instrument_io.h"

#include <algorithm>
#include <cmath>

#include "sim/device.h"
#include "sim/json_reader.h"
#include "sim/procedure.h"
#include "sim/world.h"

namespace sim {

// [SECTION] mapping

namespace {

Real Clip(Real v, Real limit) { return std::clamp(v, -limit, limit); }

// the instrument contrast goes through: the widest one in the body with a lumen (the guide catheter)
int InjectSlot(const InstrumentState (&now)[kMaxInstruments]) {
  int best = -1;
  Real widest = 0;
  for (int k = 0; k < kMaxInstruments; ++k) {
    const InstrumentState& s = now[k];
    // contrast goes down a lumen: a guidewire (no inner diameter in the catalog) cannot inject
    if (!s.present || s.depth <= 0 || !s.device || !(s.device->inner_diameter_mm > 0)) continue;
    if (best < 0 || s.device->outer_diameter_mm > widest) {
      best = k;
      widest = s.device->outer_diameter_mm;
    }
  }
  return best;
}

bool InBody(const InstrumentState& s) { return s.present && s.device && s.depth > 0; }
bool HasBalloon(const InstrumentState& s) { return InBody(s) && s.device->balloon_diameter_mm > 0; }
bool Sheathed(const InstrumentState& s, const TherapyState& t, int k) {
  return InBody(s) && !t.released[k] &&
         (s.device->stent_type == StentType::SelfExpanding || s.device->stent_type == StentType::FlowDiverter);
}

// the instrument a balloon or stent button acts on: the selected one when it qualifies, else the first that does
template <class Pred>
int TherapySlot(int selected, Pred ok) {
  if (selected >= 0 && selected < kMaxInstruments && ok(selected)) return selected;
  for (int k = 0; k < kMaxInstruments; ++k)
    if (ok(k)) return k;
  return -1;
}

void Refuse(MapperState& state, const char* why) {
  ++state.therapy_refused;
  state.therapy_note = why;
}

// the indeflator and the sheath (see the header): at most one therapy command a step, deflate first
void MapTherapy(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
                const TherapyState& t, uint32_t held, uint32_t down, MapperState& state, ProcedureCommand& p) {
  const Real dt = desc.dt > 0 ? desc.dt : 1e-3;
  const int sel = device.panel.select >= 0 && device.panel.select < kMaxInstruments ? device.panel.select : state.selected;
  bool cmd = false;
  if (down & kDeflateButton) {
    const int k = TherapySlot(sel, [&](int j) { return HasBalloon(now[j]) && t.balloon[j].active && !t.balloon[j].deflating; });
    if (k < 0) {
      Refuse(state, "no balloon is inflated");
    } else {
      p.therapy_slot = k;
      p.deflate = true;
      p.deflate_s = desc.deflate_s;
      cmd = true;
      state.inflating = false;
      state.inflate_blocked = (held & kInflateButton) != 0;
    }
  }
  if (!(held & kInflateButton)) {
    state.inflate_blocked = false;
    // released during the ramp: the pressure holds where it got to
    const int k = state.therapy_slot;
    if (state.inflating && !cmd && k >= 0 && HasBalloon(now[k])) {
      const BalloonState& b = t.balloon[k];
      if (b.active && !b.deflating && !b.burst && b.rate_atm_s > 0 && b.pressure_atm > 0) {
        p.therapy_slot = k;
        p.inflate = true;
        p.inflate_atm = b.pressure_atm;
        p.inflate_s = 0;
        cmd = true;
      }
    }
    state.inflating = false;
  } else if (!cmd && !state.inflate_blocked) {
    const bool press = (down & kInflateButton) != 0;
    const int k = press ? TherapySlot(sel, [&](int j) { return HasBalloon(now[j]); }) : state.therapy_slot;
    if (k >= 0 && HasBalloon(now[k])) {
      const DeviceDesc& d = *now[k].device;
      const BalloonState& b = t.balloon[k];
      const Real asked = device.panel.inflate_atm;
      const Real target = std::isfinite(asked) && asked > 0 ? std::min<Real>(asked, 40) : d.nominal_atm;
      const Real at = b.active ? b.pressure_atm : 0;
      if (press || (state.inflating && target != state.inflate_target)) {
        if (b.burst) {
          if (press) Refuse(state, "the balloon has burst");
          state.inflating = false;
        } else if (target > at) {
          const Real rate = desc.inflate_rate_atm_s > 0 ? desc.inflate_rate_atm_s : 2;
          p.therapy_slot = k;
          p.inflate = true;
          p.inflate_atm = target;
          p.inflate_s = std::min<Real>((target - at) / rate, 600);
          cmd = true;
          state.inflating = true;
          state.inflate_target = target;
          state.therapy_slot = k;
        } else if (state.inflating && b.active && !b.deflating && b.rate_atm_s > 0 && at > 0) {
          // the target turned down below the pressure during the ramp: hold where it is
          p.therapy_slot = k;
          p.inflate = true;
          p.inflate_atm = at;
          p.inflate_s = 0;
          cmd = true;
          state.inflating = false;
        } else if (press) {
          Refuse(state, "the balloon is at or above the target pressure (deflate first)");
        }
      }
    } else if (press) {
      Refuse(state, "no balloon in the body");
    }
  }
  if ((held & kUnsheatheButton) && !cmd) {
    const int k = TherapySlot(sel, [&](int j) { return Sheathed(now[j], t, j); });
    if (k >= 0) {
      const Real v = std::clamp<Real>(desc.unsheathe_speed, 1e-6, 0.05);
      p.therapy_slot = k;
      p.unsheathe = true;
      p.unsheathe_m = v * dt;  // one step's pull: it stops the step the button comes up
      p.unsheathe_speed = v;
    } else if (down & kUnsheatheButton) {
      Refuse(state, "no self-expanding stent or flow diverter to unsheathe");
    }
  }
}

void MapAll(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
            const TherapyState* therapy, MapperState& state, StepInput& in);

}  // namespace

void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
                    MapperState& state, StepInput& in) {
  MapAll(desc, device, now, nullptr, state, in);
}

void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
                    const TherapyState& therapy, MapperState& state, StepInput& in) {
  MapAll(desc, device, now, &therapy, state, in);
}

void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const World& world, MapperState& state,
                    StepInput& in) {
  InstrumentState now[kMaxInstruments];
  for (int k = 0; k < kMaxInstruments; ++k) now[k] = world.instrument(k);
  MapAll(desc, device, now, &world.procedure().therapy(), state, in);
  ProcedureCommand& p = in.procedure;
  if (p.inflate || p.deflate || p.unsheathe) {
    if (const char* why = world.CheckProcedure(p)) {
      // a refused command would refuse the whole step: drop it, say why (once a press)
      if (state.therapy_note != why || p.inflate || p.deflate) Refuse(state, why);
      if (p.inflate) state.inflating = false;
      p.inflate = p.deflate = p.unsheathe = false;
      p.therapy_slot = -1;
    }
  }
}

namespace {

void MapAll(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
            const TherapyState* therapy, MapperState& state, StepInput& in) {
  const Real dt = desc.dt > 0 ? desc.dt : 1e-3;
  for (int k = 0; k < kMaxInstruments; ++k) {
    InstrumentCommand& c = in.instrument[k];
    c = InstrumentCommand{};
    const InstrumentAxes& a = device.instrument[k];
    if (!a.active || !now[k].present || !std::isfinite(a.axial) || !std::isfinite(a.roll)) continue;
    // position: the rate that reaches the hand's depth / roll in this step, within the limits
    const Real push = a.axial_mode == AxisMode::Position ? (std::max<Real>(a.axial, 0) - now[k].depth) / dt : a.axial;
    const Real roll = a.roll_mode == AxisMode::Position ? (a.roll - now[k].roll) / dt : a.roll;
    c.push_velocity = Clip(push, desc.max_push_speed);
    c.roll_rate = Clip(roll, desc.max_roll_rate);
    // no pull past the sheath: at depth 0 a withdrawal ends
    if (now[k].depth <= 0 && c.push_velocity < 0) c.push_velocity = 0;
  }

  // the panel: edges of the levels
  ProcedureCommand& p = in.procedure;
  p = ProcedureCommand{};
  const uint32_t held = device.panel.held & kAllPanelBits;
  const uint32_t down = held & ~state.held, up = state.held & ~held;
  if (down & kFluoroPedal) {
    p.fluoro = ProcedureCommand::Pedal::On;
    p.pulse_rate = desc.pulse_rate;
  } else if (up & kFluoroPedal) {
    p.fluoro = ProcedureCommand::Pedal::Off;
  }
  if (down & kCinePedal) {
    p.cine = true;
    p.cine_fps = desc.cine_fps;
    p.cine_s = 0;  // until the pedal comes up
  } else if (up & kCinePedal) {
    p.stop_cine = true;
  }
  if (down & kInjectButton) {
    const int slot = InjectSlot(now);
    if (slot >= 0) {
      p.inject = true;
      p.inject_slot = slot;
      p.inject_mL = desc.inject_mL;
      p.inject_rate_mL_s = desc.inject_rate_mL_s;
    } else {
      ++state.inject_refused;
    }
  }
  if (therapy) {
    MapTherapy(desc, device, now, *therapy, held, down, state, p);
  } else if (down & (kInflateButton | kDeflateButton | kUnsheatheButton)) {
    ++state.unsupported;
  }
  const int preset = device.panel.carm_preset;
  if (preset != state.carm_preset && preset >= 0 && preset < kCarmPresetCount) {
    p.carm = true;
    p.lao_deg = kCarmPresets[preset].lao_deg;
    p.cra_deg = kCarmPresets[preset].cra_deg;
  }
  state.carm_preset = preset;
  if (device.panel.select >= 0 && device.panel.select < kMaxInstruments) state.selected = device.panel.select;
  state.held = held;
}

}  // namespace

void FeedbackFrom(const StepInput& in, const StepOutput& out, MapperState& state, ForceFeedback& fb) {
  fb = ForceFeedback{};
  // the hand moving fastest feels the sheath's resistance
  Real fastest_push = 0, fastest_roll = 0;
  int pusher = -1, roller = -1;
  for (int k = 0; k < kMaxInstruments; ++k) {
    if (!out.instrument[k].present) continue;
    const Real v = std::fabs(in.instrument[k].push_velocity), w = std::fabs(in.instrument[k].roll_rate);
    if (v > fastest_push) fastest_push = v, pusher = k;
    if (w > fastest_roll) fastest_roll = w, roller = k;
  }
  if (pusher >= 0) state.axial_driver = pusher;
  if (roller >= 0) state.roll_driver = roller;
  const int a = state.axial_driver, r = state.roll_driver;
  if (a >= 0 && a < kMaxInstruments && out.instrument[a].present && std::isfinite(out.sheath_force))
    fb.axial_N[a] = out.sheath_force;
  if (r >= 0 && r < kMaxInstruments && out.instrument[r].present && std::isfinite(out.sheath_torque))
    fb.torque_Nmm[r] = out.sheath_torque * 1e3;
}

// [SECTION] calibration

int64_t AxisFilter::Apply(int64_t count, int64_t dead_zone) {
  if (!primed) {
    primed = true;
    held = count;
  } else if (count > held + dead_zone) {
    held = count - dead_zone;
  } else if (count < held - dead_zone) {
    held = count + dead_zone;
  }
  return held;
}

TrackerCalibration::TrackerCalibration() {
  for (int k = 0; k < kMaxInstruments; ++k) {
    axial[k].per_count = 0.01e-3;
    roll[k].per_count = 0.1 * kDeg;
  }
}

Real StickDeadZone(Real value, Real dead_zone) {
  if (!std::isfinite(value)) return 0;
  value = std::clamp<Real>(value, -1, 1);
  const Real m = std::fabs(value);
  if (m <= dead_zone || dead_zone >= 1) return 0;
  return std::copysign((m - dead_zone) / (1 - dead_zone), value);
}

namespace {

constexpr NumberSpec kMmPerCount{.what = "mm per count", .unit = "mm", .min = 0, .max = 10, .min_open = true, .scale = 1e-3};
constexpr NumberSpec kDegPerCount{.what = "degrees per count", .unit = "deg", .min = 0, .max = 90, .min_open = true, .scale = kDeg};
constexpr IntegerSpec kDirection{.what = "direction", .min = -1, .max = 1};
constexpr IntegerSpec kDeadCounts{.what = "dead zone", .min = 0, .max = 100000};
constexpr NumberSpec kStickDead{.what = "dead zone", .unit = "", .min = 0, .max = 0.9};
constexpr NumberSpec kPushMmS{.what = "push speed", .unit = "mm/s", .min = 0, .max = 200, .min_open = true, .scale = 1e-3};
constexpr NumberSpec kRollDegS{.what = "roll rate", .unit = "deg/s", .min = 0, .max = 1440, .min_open = true, .scale = kDeg};
constexpr NumberSpec kSlow{.what = "slow-motion factor", .unit = "", .min = 0, .max = 1, .min_open = true};
constexpr NumberSpec kWheelMm{.what = "wheel step", .unit = "mm", .min = 0, .max = 50, .min_open = true, .scale = 1e-3};
constexpr NumberSpec kDragDeg{.what = "drag roll", .unit = "deg", .min = 0, .max = 45, .min_open = true, .scale = kDeg};
constexpr NumberSpec kInjectMl{.what = "injection volume", .unit = "mL", .min = 0, .max = 100, .min_open = true};
constexpr NumberSpec kInjectRate{.what = "injection rate", .unit = "mL/s", .min = 0, .max = 30, .min_open = true};
constexpr NumberSpec kInflateRate{.what = "inflation rate", .unit = "atm/s", .min = 0, .max = 10, .min_open = true};
constexpr NumberSpec kDeflateS{.what = "deflation time", .unit = "s", .min = 0, .max = 30};
constexpr NumberSpec kUnsheatheMmS{.what = "unsheathing speed", .unit = "mm/s", .min = 0, .max = 50, .min_open = true, .scale = 1e-3};
constexpr NumberSpec kAnyRate{.what = "rate", .unit = "1/s", .min = 0, .max = 100};

bool Direction(const JsonNode& n, const char* key, int& out) {
  std::int64_t d = out;
  if (!n.Integer(key, kDirection, d, Need::Optional)) return false;
  if (d == 0) return n.Fail(key, "direction must be 1 or -1, not 0");
  out = static_cast<int>(d);
  return true;
}

bool ReadChannel(const JsonNode& n, AxisCalibration& axial, AxisCalibration& roll) {
  if (!n.ExpectObject()) return false;
  std::int64_t ad = axial.dead_zone, rd = roll.dead_zone;
  const bool ok = n.OnlyKeys({"axial_mm_per_count", "roll_deg_per_count", "axial_direction", "roll_direction",
                              "axial_dead_zone_counts", "roll_dead_zone_counts"}) &&
                  n.Number("axial_mm_per_count", kMmPerCount, axial.per_count, Need::Optional) &&
                  n.Number("roll_deg_per_count", kDegPerCount, roll.per_count, Need::Optional) &&
                  Direction(n, "axial_direction", axial.direction) && Direction(n, "roll_direction", roll.direction) &&
                  n.Integer("axial_dead_zone_counts", kDeadCounts, ad, Need::Optional) &&
                  n.Integer("roll_dead_zone_counts", kDeadCounts, rd, Need::Optional);
  axial.dead_zone = ad;
  roll.dead_zone = rd;
  return ok;
}

// one of the rates the World offers
bool OfferedRate(const JsonNode& n, const char* key, std::initializer_list<Real> offered, Real& out) {
  Real v = out;
  if (!n.Number(key, kAnyRate, v, Need::Optional)) return false;
  for (Real o : offered)
    if (v == o) return out = v, true;
  std::string list;
  for (Real o : offered) list += (list.empty() ? "" : ", ") + FormatNumber(o);
  return n.Fail(key, FormatNumber(v) + " is not offered (offered: " + list + ")");
}

bool ReadSettings(const JsonNode& root, InputSettings& s) {
  if (!root.ExpectObject()) return false;
  if (!root.OnlyKeys({"version", "tracker", "gamepad", "keyboard", "injector", "therapy", "fluoro_pps", "cine_fps"})) return false;
  std::int64_t version = 1;
  if (!root.Integer("version", {.what = "settings version", .min = 1, .max = 1}, version, Need::Optional)) return false;
  JsonNode tracker, gamepad, keyboard, injector, therapy, list;
  if (!root.Object("tracker", tracker, Need::Optional)) return false;
  if (tracker.present()) {
    if (!tracker.OnlyKeys({"instruments"}) || !tracker.Array("instruments", list, Need::Required, 1, kMaxInstruments))
      return false;
    for (std::size_t k = 0; k < list.size(); ++k)
      if (!ReadChannel(list.At(k), s.tracker.axial[k], s.tracker.roll[k])) return false;
  }
  if (!root.Object("gamepad", gamepad, Need::Optional)) return false;
  if (gamepad.present()) {
    GamepadSettings& g = s.gamepad;
    if (!gamepad.OnlyKeys({"dead_zone", "push_mm_s", "roll_deg_s", "push_direction", "roll_direction"}) ||
        !gamepad.Number("dead_zone", kStickDead, g.dead_zone, Need::Optional) ||
        !gamepad.Number("push_mm_s", kPushMmS, g.push_speed, Need::Optional) ||
        !gamepad.Number("roll_deg_s", kRollDegS, g.roll_rate, Need::Optional) ||
        !Direction(gamepad, "push_direction", g.push_direction) || !Direction(gamepad, "roll_direction", g.roll_direction))
      return false;
  }
  if (!root.Object("keyboard", keyboard, Need::Optional)) return false;
  if (keyboard.present()) {
    KeyboardSettings& k = s.keyboard;
    if (!keyboard.OnlyKeys({"push_mm_s", "roll_deg_s", "slow_factor", "wheel_mm_per_notch", "drag_deg_per_pixel"}) ||
        !keyboard.Number("push_mm_s", kPushMmS, k.push_speed, Need::Optional) ||
        !keyboard.Number("roll_deg_s", kRollDegS, k.roll_rate, Need::Optional) ||
        !keyboard.Number("slow_factor", kSlow, k.slow_factor, Need::Optional) ||
        !keyboard.Number("wheel_mm_per_notch", kWheelMm, k.wheel_step, Need::Optional) ||
        !keyboard.Number("drag_deg_per_pixel", kDragDeg, k.drag_roll, Need::Optional))
      return false;
  }
  if (!root.Object("injector", injector, Need::Optional)) return false;
  if (injector.present() &&
      (!injector.OnlyKeys({"volume_mL", "rate_mL_s"}) ||
       !injector.Number("volume_mL", kInjectMl, s.inject_mL, Need::Optional) ||
       !injector.Number("rate_mL_s", kInjectRate, s.inject_rate_mL_s, Need::Optional)))
    return false;
  if (!root.Object("therapy", therapy, Need::Optional)) return false;
  if (therapy.present() &&
      (!therapy.OnlyKeys({"inflate_atm_s", "deflate_s", "unsheathe_mm_s"}) ||
       !therapy.Number("inflate_atm_s", kInflateRate, s.inflate_rate_atm_s, Need::Optional) ||
       !therapy.Number("deflate_s", kDeflateS, s.deflate_s, Need::Optional) ||
       !therapy.Number("unsheathe_mm_s", kUnsheatheMmS, s.unsheathe_speed, Need::Optional)))
    return false;
  return OfferedRate(root, "fluoro_pps", {3.75, 7.5, 15, 30}, s.pulse_rate) &&
         OfferedRate(root, "cine_fps", {15, 30}, s.cine_fps);
}

}  // namespace

Result<InputSettings> ParseInputSettings(const std::string& text, const std::string& where) {
  auto reader = JsonReader::Parse(text, where);
  if (!reader) return reader.error();
  InputSettings s;
  s.file = where;
  if (!ReadSettings(reader->Root(), s)) return reader->error();
  return s;
}

Result<InputSettings> LoadInputSettings(const std::string& path) {
  auto text = ReadContentFile(path, std::size_t{1} << 20);
  if (!text) return text.error();
  return ParseInputSettings(text.value(), path);
}

MappingDesc MakeMappingDesc(const InputSettings& s, Real dt, Real max_push_speed, Real max_roll_rate) {
  MappingDesc d;
  d.dt = dt;
  d.max_push_speed = max_push_speed;
  d.max_roll_rate = max_roll_rate;
  d.inject_mL = s.inject_mL;
  d.inject_rate_mL_s = s.inject_rate_mL_s;
  d.pulse_rate = s.pulse_rate;
  d.cine_fps = s.cine_fps;
  d.inflate_rate_atm_s = s.inflate_rate_atm_s;
  d.deflate_s = s.deflate_s;
  d.unsheathe_speed = s.unsheathe_speed;
  return d;
}

}  // namespace sim
