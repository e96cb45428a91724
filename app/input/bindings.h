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

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace app::input {

enum class Action : uint8_t {
  Push, Pull, RollCw, RollCcw, Slow, SelectNext, Select1, Select2, Select3, Fluoro, Cine, Inject, Inflate, Deflate,
  Unsheathe, Carm1, Carm2, Carm3, Carm4, Carm5, Carm6, Pause, Help, View3d, Count
};
constexpr int kActionCount = static_cast<int>(Action::Count);

/// GLFW gamepad layout indices (GLFW_GAMEPAD_AXIS_*, GLFW_GAMEPAD_BUTTON_*).
enum PadAxis { kLeftX = 0, kLeftY = 1, kRightX = 2, kRightY = 3, kLeftTrigger = 4, kRightTrigger = 5 };
enum PadButton { kA = 0, kB = 1, kX = 2, kY = 3, kLeftBumper = 4, kRightBumper = 5, kBack = 6, kStart = 7,
                 kDpadUp = 11, kDpadRight = 12, kDpadDown = 13, kDpadLeft = 14, kNoButton = -1 };

struct Binding {
  Action action;
  int key, key2;        ///< GLFW key codes (ImGui 1.86's io.KeysDown index), -1: none
  int pad_button;       ///< PadButton, -1: none
  const char* keys;     ///< keyboard / mouse, for people
  const char* gamepad;  ///< GLFW gamepad (Xbox names), for people
  const char* what;
};

inline constexpr Binding kBindings[] = {
    {Action::Push, GLFW_KEY_UP, GLFW_KEY_W, kNoButton, "Up / W, mouse wheel up (1 mm a notch)", "left stick up", "advance the selected instrument"},
    {Action::Pull, GLFW_KEY_DOWN, GLFW_KEY_S, kNoButton, "Down / S, mouse wheel down", "left stick down", "pull the selected instrument back"},
    {Action::RollCw, GLFW_KEY_RIGHT, GLFW_KEY_D, kNoButton, "Right / D, right-button drag right", "right stick right", "roll it clockwise (seen from the operator)"},
    {Action::RollCcw, GLFW_KEY_LEFT, GLFW_KEY_A, kNoButton, "Left / A, right-button drag left", "right stick left", "roll it counter-clockwise"},
    {Action::Slow, GLFW_KEY_LEFT_SHIFT, GLFW_KEY_RIGHT_SHIFT, kNoButton, "Shift (held)", "left trigger (held)", "slow motion: speeds x 0.2 (settings: keyboard.slow_factor)"},
    {Action::SelectNext, GLFW_KEY_TAB, -1, kRightBumper, "Tab", "right bumper", "select the next instrument"},
    {Action::Select1, GLFW_KEY_1, -1, kNoButton, "1", "", "select slot 1 (the first inserted, e.g. the guide)"},
    {Action::Select2, GLFW_KEY_2, -1, kNoButton, "2", "", "select slot 2"},
    {Action::Select3, GLFW_KEY_3, -1, kNoButton, "3", "", "select slot 3"},
    {Action::Fluoro, GLFW_KEY_F, -1, kNoButton, "F (held)", "right trigger (held)", "fluoroscopy pedal"},
    {Action::Cine, GLFW_KEY_C, -1, kX, "C (held)", "X (held)", "cine pedal"},
    {Action::Inject, GLFW_KEY_I, -1, kA, "I", "A", "inject contrast (the injector's volume and rate) through the guide"},
    {Action::Inflate, GLFW_KEY_B, -1, kDpadUp, "B (held)", "D-pad up (held)", "inflate the balloon (held: +2 atm/s up to the panel's target; released: the pressure holds; settings: therapy.inflate_atm_s)"},
    {Action::Deflate, GLFW_KEY_N, -1, kDpadDown, "N", "D-pad down", "deflate the balloon (over 3 s; settings: therapy.deflate_s)"},
    {Action::Unsheathe, GLFW_KEY_U, -1, kDpadLeft, "U (held)", "D-pad left (held)", "unsheathe a self-expanding stent or flow diverter (held: 3 mm/s; settings: therapy.unsheathe_mm_s)"},
    {Action::Carm1, GLFW_KEY_F1, -1, kNoButton, "F1", "Y cycles the presets", "C-arm AP"},
    {Action::Carm2, GLFW_KEY_F2, -1, kNoButton, "F2", "", "C-arm LAO 30"},
    {Action::Carm3, GLFW_KEY_F3, -1, kNoButton, "F3", "", "C-arm RAO 30"},
    {Action::Carm4, GLFW_KEY_F4, -1, kNoButton, "F4", "", "C-arm LAO 45 CRA 20"},
    {Action::Carm5, GLFW_KEY_F5, -1, kNoButton, "F5", "", "C-arm RAO 30 CAU 20"},
    {Action::Carm6, GLFW_KEY_F6, -1, kNoButton, "F6", "", "C-arm lateral"},
    {Action::Pause, GLFW_KEY_SPACE, -1, kStart, "Space", "Start", "pause / resume"},
    {Action::Help, GLFW_KEY_H, -1, kBack, "H", "Back", "show / hide this help"},
    {Action::View3d, GLFW_KEY_V, -1, kNoButton, "V", "", "show / hide the 3D view"},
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
