// Keyboard, mouse and gamepad bindings: one table (kBindings) that the mapping, the on-screen help
// and the README all read, so they cannot disagree. The hands' state (HandState: keys held, the
// mouse wheel and drag totals, the gamepad's axes and buttons) is filled on the UI thread (from
// Dear ImGui's key state and GLFW's gamepad API) and read by HandDriver on the simulation thread.
// Keys drive the selected instrument at the keyboard's speeds (a modifier for slow motion); the
// mouse wheel advances it by a step per notch and a drag with the right button rolls it; the
// gamepad's left stick pushes and its right stick rolls, proportionally past the dead zone.
#pragma once

#include <cstdint>
#include <string>

namespace app::input {

enum class Action : uint8_t {
  Push, Pull, RollCw, RollCcw, Slow, SelectNext, Select1, Select2, Select3, Fluoro, Cine, Inject, Inflate, Deflate,
  Unsheathe, Carm1, Carm2, Carm3, Carm4, Carm5, Carm6, Pause, Help, View3d, Count
};
constexpr int kActionCount = static_cast<int>(Action::Count);

/// The keys the bindings use, by name; the UI side (ui_hands.cpp) maps them to the platform's
/// key codes, so the table does not depend on the window library.
enum class Key : int8_t {
  None = -1, Up, Down, Left, Right, W, A, S, D, LeftShift, RightShift, Tab, Num1, Num2, Num3, F, C, I, B, N, U,
  F1, F2, F3, F4, F5, F6, Space, H, V
};

/// GLFW gamepad layout indices (GLFW_GAMEPAD_AXIS_*, GLFW_GAMEPAD_BUTTON_*).
enum PadAxis { kLeftX = 0, kLeftY = 1, kRightX = 2, kRightY = 3, kLeftTrigger = 4, kRightTrigger = 5 };
enum PadButton { kA = 0, kB = 1, kX = 2, kY = 3, kLeftBumper = 4, kRightBumper = 5, kBack = 6, kStart = 7,
                 kDpadUp = 11, kDpadRight = 12, kDpadDown = 13, kDpadLeft = 14, kNoButton = -1 };

struct Binding {
  Action action;
  Key key, key2;        ///< Key::None: none
  int pad_button;       ///< PadButton, -1: none
  const char* keys;     ///< keyboard / mouse, for people
  const char* gamepad;  ///< GLFW gamepad (Xbox names), for people
  const char* what;
};

inline constexpr Binding kBindings[] = {
    {Action::Push, Key::Up, Key::W, kNoButton, "Up / W, mouse wheel up (1 mm a notch)", "left stick up", "advance the selected instrument"},
    {Action::Pull, Key::Down, Key::S, kNoButton, "Down / S, mouse wheel down", "left stick down", "pull the selected instrument back"},
    {Action::RollCw, Key::Right, Key::D, kNoButton, "Right / D, right-button drag right", "right stick right", "roll it clockwise (seen from the operator)"},
    {Action::RollCcw, Key::Left, Key::A, kNoButton, "Left / A, right-button drag left", "right stick left", "roll it counter-clockwise"},
    {Action::Slow, Key::LeftShift, Key::RightShift, kNoButton, "Shift (held)", "left trigger (held)", "slow motion: speeds x 0.2 (settings: keyboard.slow_factor)"},
    {Action::SelectNext, Key::Tab, Key::None, kRightBumper, "Tab", "right bumper", "select the next instrument"},
    {Action::Select1, Key::Num1, Key::None, kNoButton, "1", "", "select slot 1 (the first inserted, e.g. the guide)"},
    {Action::Select2, Key::Num2, Key::None, kNoButton, "2", "", "select slot 2"},
    {Action::Select3, Key::Num3, Key::None, kNoButton, "3", "", "select slot 3"},
    {Action::Fluoro, Key::F, Key::None, kNoButton, "F (held)", "right trigger (held)", "fluoroscopy pedal"},
    {Action::Cine, Key::C, Key::None, kX, "C (held)", "X (held)", "cine pedal"},
    {Action::Inject, Key::I, Key::None, kA, "I", "A", "inject contrast (the injector's volume and rate) through the guide"},
    {Action::Inflate, Key::B, Key::None, kDpadUp, "B (held)", "D-pad up (held)", "inflate the balloon (held: +2 atm/s up to the panel's target; released: the pressure holds; settings: therapy.inflate_atm_s)"},
    {Action::Deflate, Key::N, Key::None, kDpadDown, "N", "D-pad down", "deflate the balloon (over 3 s; settings: therapy.deflate_s)"},
    {Action::Unsheathe, Key::U, Key::None, kDpadLeft, "U (held)", "D-pad left (held)", "unsheathe a self-expanding stent or flow diverter (held: 3 mm/s; settings: therapy.unsheathe_mm_s)"},
    {Action::Carm1, Key::F1, Key::None, kNoButton, "F1", "Y cycles the presets", "C-arm AP"},
    {Action::Carm2, Key::F2, Key::None, kNoButton, "F2", "", "C-arm LAO 30"},
    {Action::Carm3, Key::F3, Key::None, kNoButton, "F3", "", "C-arm RAO 30"},
    {Action::Carm4, Key::F4, Key::None, kNoButton, "F4", "", "C-arm LAO 45 CRA 20"},
    {Action::Carm5, Key::F5, Key::None, kNoButton, "F5", "", "C-arm RAO 30 CAU 20"},
    {Action::Carm6, Key::F6, Key::None, kNoButton, "F6", "", "C-arm lateral"},
    {Action::Pause, Key::Space, Key::None, kStart, "Space", "Start", "pause / resume"},
    {Action::Help, Key::H, Key::None, kBack, "H", "Back", "show / hide this help"},
    {Action::View3d, Key::V, Key::None, kNoButton, "V", "", "show / hide the 3D view"},
};

/// The table as Markdown (the README's and `irsim live --bindings`' text).
std::string BindingsText();

/// What the hands do, as the UI thread sees them in one frame.
struct HandState {
  bool held[kActionCount] = {};   ///< keys (and mouse) per action
  double wheel_notches = 0;       ///< total since the start (+ advances)
  double drag_px = 0;             ///< total right-button drag since the start (+ clockwise)
  bool pad = false;               ///< a gamepad is connected
  float axes[6] = {};             ///< GLFW: sticks -1..1 (y down +), triggers -1 (released) .. 1
  bool buttons[15] = {};
  double inflate_atm = 0;         ///< the indeflator's target set on the balloon panel (unit: atm; 0: nominal)
};

}  // namespace app::input
