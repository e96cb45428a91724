// The device interface (issue 14): what every input device (keyboard and mouse, gamepad, the UDP
// instrument tracker, a script) says about the instruments and the pedals, mapped purely to a
// StepInput, and the force feedback each instrument's brake or motor gets back from StepOutput.
//
// Reference hardware (seed 002, the CIS platform): per instrument one encoder for translation and
// one for rotation, each with a motor that resists; sensors at 100 Hz over UDP, the force servo at
// 950 Hz. A tracker reports encoder positions, so its instruments are driven in Position mode
// (the World follows the hand's depth and roll at most at its speed limits); keyboard, mouse and
// gamepad give rates (Velocity mode). Seed 003: catheter and guidewire are driven separately, one
// channel per World slot.
//
// Force feedback. The World reports one axial resistance and one torque at the sheath for the
// whole coaxial rod; the hand that feels them is the one moving. So the axial force goes to the
// instrument pushed or pulled fastest this step (the last one moved, when nothing moves: a
// position device held against a block keeps feeling it) and the torque likewise to the one
// rolled fastest; the others get zero (no model of the friction between coaxial layers yet).
//
// Pedals and buttons are levels (held or not); the mapping acts on their edges: fluoroscopy and
// cine are pedals (down starts, up stops), inject is a button (press: one injection of the
// injector's volume at its rate out of the widest instrument in the body, the guide), C-arm
// presets are selected by index.
//
// Balloons and stents (issue 12's ProcedureCommand on `therapy_slot`), an indeflator in the hand:
// inflate held raises the balloon's pressure at a set rate (2 atm/s) toward the target set on the
// panel (PanelState::inflate_atm; the chart's nominal pressure when unset), and on release the
// pressure holds where it got to (the indeflator's lock); a deflate press empties it over a few
// seconds (3 s); unsheathe held pulls a self-expanding stent's sheath back at a set speed (3 mm/s)
// and stops when released. They act on the selected instrument when it has a balloon (a stent),
// else on the first in the body that has. The mapping reads the World's balloon state
// (TherapyState) to know the pressure reached; the World overload also drops a command the World
// would refuse (still in the guide, burst, does not fit), noting why, so the step is never
// refused for it. Without a TherapyState the buttons are only counted (MapperState::unsupported).
//
// Calibration (per device, from a settings JSON, LoadInputSettings): counts to SI per axis
// (mm and degrees per count, direction), a dead zone in counts (a backlash band: the output
// follows only once the count has moved more than the band), stick dead zones and full-scale
// rates for the gamepad, rates and the slow-motion factor for the keyboard.
#pragma once

#include <cstdint>
#include <string>

#include "sim/status.h"
#include "sim/step_io.h"
#include "sim/types.h"

namespace sim {

struct TherapyState;
class World;

enum class AxisMode : uint8_t {
  Velocity,  ///< the value is a rate: push m/s, roll rad/s
  Position,  ///< the value is where the hand holds it: depth m, roll rad
};

/// One instrument as the device reports it.
struct InstrumentAxes {
  bool active = false;  ///< the device drives this slot now (false: hands off, it does not move)
  AxisMode axial_mode = AxisMode::Velocity;
  Real axial = 0;       ///< Velocity: push (unit: m/s, + advances); Position: depth (unit: m)
  AxisMode roll_mode = AxisMode::Velocity;
  Real roll = 0;        ///< Velocity: unit: rad/s (+ clockwise from the operator); Position: unit: rad
};

/// Pedal and button bits of PanelState::held.
enum PanelBit : uint32_t {
  kFluoroPedal = 1u << 0,
  kCinePedal = 1u << 1,
  kInjectButton = 1u << 2,
  kInflateButton = 1u << 3,
  kDeflateButton = 1u << 4,
  kUnsheatheButton = 1u << 5,
};
constexpr uint32_t kAllPanelBits = (1u << 6) - 1;

struct PanelState {
  uint32_t held = 0;    ///< PanelBit levels
  int select = -1;      ///< slot the device selects (-1: no change)
  int carm_preset = -1; ///< index into kCarmPresets the device asks for (-1: none); acted on when it changes
  Real inflate_atm = 0; ///< the indeflator's target (unit: atm; 0: the balloon's nominal pressure)
};

struct DeviceInput {
  InstrumentAxes instrument[kMaxInstruments];  ///< by World slot
  PanelState panel;
};

/// The C-arm presets of the lab (LAO +, CRA +; unit: deg).
struct CarmPreset {
  const char* name;
  Real lao_deg, cra_deg;
};
inline constexpr CarmPreset kCarmPresets[] = {
    {"AP", 0, 0},   {"LAO 30", 30, 0},  {"RAO 30", -30, 0}, {"LAO 45 CRA 20", 45, 20},
    {"RAO 30 CAU 20", -30, -20}, {"lateral", 90, 0},
};
constexpr int kCarmPresetCount = static_cast<int>(sizeof kCarmPresets / sizeof kCarmPresets[0]);

/// What the mapping needs of the World and the injector.
struct MappingDesc {
  Real dt = 1e-3;                ///< the World's step (unit: s)
  Real max_push_speed = 0.2;     ///< WorldDesc::max_push_speed (unit: m/s)
  Real max_roll_rate = 8 * kPi;  ///< WorldDesc::max_roll_rate (unit: rad/s)
  Real inject_mL = 8;            ///< one press of inject (unit: mL)
  Real inject_rate_mL_s = 4;     ///< unit: mL/s
  Real pulse_rate = 15;          ///< fluoroscopy pulses/s
  Real cine_fps = 15;            ///< cine frames/s
  Real inflate_rate_atm_s = 2;   ///< pressure rise while inflate is held (unit: atm/s)
  Real deflate_s = 3;            ///< a deflate press empties the balloon over this (unit: s)
  Real unsheathe_speed = 3e-3;   ///< sheath pull-back while unsheathe is held (unit: m/s)
};

/// What the mapping remembers between steps (edges, selection, who felt the force last).
struct MapperState {
  uint32_t held = 0;      ///< panel levels of the previous step
  int carm_preset = -1;   ///< preset of the previous step
  int selected = 0;       ///< the selected slot (keyboard and gamepad drive it)
  int axial_driver = -1;  ///< slot that last felt the axial force
  int roll_driver = -1;   ///< slot that last felt the torque
  int64_t unsupported = 0;  ///< inflate, deflate, unsheathe presses mapped without a TherapyState
  int64_t inject_refused = 0;  ///< inject presses with no instrument in the body
  int therapy_slot = -1;       ///< the balloon the held inflate drives (-1: none)
  bool inflating = false;      ///< inflate held and its ramp commanded
  bool inflate_blocked = false;  ///< a deflate came while inflate was held: wait for its release
  Real inflate_target = 0;     ///< where that ramp goes (unit: atm)
  int64_t therapy_refused = 0; ///< balloon / stent presses with nothing to act on, or that the World refused
  const char* therapy_note = "";  ///< why the last one was refused (static text)
};

/// Sets `in` (every slot's command and the procedure's one-shot commands) from the device's
/// report, given the instruments after the previous step (`now`, by slot). Position axes become
/// the rate that reaches the target in one step, clipped to the World's limits (and a depth below
/// 0 to 0); inactive or absent slots get zero. Pure apart from `state`; allocation-free.
void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
                    MapperState& state, StepInput& in);
/// The same with the balloons and stents acted on (see the top of the file), given the World's
/// TherapyState after the previous step. Pure apart from `state`; allocation-free.
void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const InstrumentState (&now)[kMaxInstruments],
                    const TherapyState& therapy, MapperState& state, StepInput& in);
/// The same from the World's instruments and therapy; a balloon or stent command the World would
/// refuse (World::CheckProcedure) is dropped, its reason in state.therapy_note. Allocation-free.
void MapDeviceInput(const MappingDesc& desc, const DeviceInput& device, const World& world, MapperState& state,
                    StepInput& in);

/// Force feedback per instrument (StepOutput's sheath force and torque, see the top of the file).
struct ForceFeedback {
  Real axial_N[kMaxInstruments] = {};     ///< + resists insertion (unit: N)
  Real torque_Nmm[kMaxInstruments] = {};  ///< about the instrument's axis (unit: N*mm)
};
/// The feedback for the step that `in` commanded and `out` reports.
void FeedbackFrom(const StepInput& in, const StepOutput& out, MapperState& state, ForceFeedback& fb);

// [SECTION] calibration

/// One encoder axis: counts to SI.
struct AxisCalibration {
  Real per_count = 1e-5;     ///< unit: m (axial) or rad (roll) per count
  int direction = 1;         ///< +1 or -1
  int64_t dead_zone = 0;     ///< counts of backlash band
};

/// The held count of an axis after its dead zone: follows `count` once it leaves the band
/// [held - dead_zone, held + dead_zone] (stays at the band's edge). First call: held = count.
struct AxisFilter {
  bool primed = false;
  int64_t held = 0;
  int64_t Apply(int64_t count, int64_t dead_zone);
};

/// Per-slot calibration of the UDP instrument tracker.
struct TrackerCalibration {
  AxisCalibration axial[kMaxInstruments];  ///< default 0.01 mm per count
  AxisCalibration roll[kMaxInstruments];   ///< default 0.1 deg per count
  TrackerCalibration();
};

struct GamepadSettings {
  Real dead_zone = 0.15;       ///< stick and trigger dead zone, fraction of full travel [0, 0.9]
  Real push_speed = 0.02;      ///< full stick (unit: m/s; authored mm/s)
  Real roll_rate = kPi;        ///< full stick (unit: rad/s; authored deg/s)
  int push_direction = 1;      ///< +1: stick up pushes
  int roll_direction = 1;      ///< +1: stick right rolls clockwise
};
/// A stick value in [-1, 1] after the dead zone, rescaled so the output is continuous at its edge.
Real StickDeadZone(Real value, Real dead_zone);

struct KeyboardSettings {
  Real push_speed = 0.02;      ///< key held (unit: m/s; authored mm/s)
  Real roll_rate = kPi / 2;    ///< key held (unit: rad/s; authored deg/s)
  Real slow_factor = 0.2;      ///< with the slow-motion modifier held, (0, 1]
  Real wheel_step = 1e-3;      ///< mouse wheel: depth per notch (unit: m; authored mm)
  Real drag_roll = kPi / 180;  ///< mouse drag: roll per pixel (unit: rad; authored deg)
};

/// Everything of a settings file (every part optional; absent parts keep these defaults).
struct InputSettings {
  TrackerCalibration tracker;
  GamepadSettings gamepad;
  KeyboardSettings keyboard;
  Real inject_mL = 8, inject_rate_mL_s = 4;  ///< the injector (unit: mL, mL/s)
  Real pulse_rate = 15, cine_fps = 15;
  /// "therapy": {"inflate_atm_s", "deflate_s", "unsheathe_mm_s"} (MappingDesc's indeflator and sheath)
  Real inflate_rate_atm_s = 2, deflate_s = 3, unsheathe_speed = 3e-3;
  std::string file;  ///< where it was read from ("" for the defaults)
};

/// Parses a settings JSON; `where` names it in messages ("file: $.path: reason").
Result<InputSettings> ParseInputSettings(const std::string& text, const std::string& where);
/// Reads and parses a settings file (ReadContentFile's refusals: missing, unreadable, too large).
Result<InputSettings> LoadInputSettings(const std::string& path);
/// The mapping's desc from settings and the World's limits.
MappingDesc MakeMappingDesc(const InputSettings& settings, Real dt, Real max_push_speed, Real max_roll_rate);

}  // namespace sim
