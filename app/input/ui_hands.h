// The UI thread's side of the hands: Dear ImGui's keyboard and mouse state (ImGui 1.86: io.KeysDown
// indexed by GLFW key codes, as the GLFW backend and the tests' input queue fill it) and GLFW's
// gamepad API, into a HandState for HandDriver; and the on-screen help drawn from kBindings.
#pragma once

#include "input/bindings.h"

namespace app::input {

/// Keys per kBindings, the wheel and the right-button drag (totals accumulate in `h`). Keys are
/// not read while a text field has the keyboard; the wheel and drag only over no ImGui window
/// (`over_view`: the mouse is over the monitor or the 3D view, which take them).
void ReadImGuiHands(HandState& h, bool over_view);
/// The first connected GLFW gamepad with a mapping (h.pad false when none or GLFW is not running).
void ReadGlfwGamepad(HandState& h);
/// True once for each press of the action's key (pause, help: the UI acts on them itself).
bool ImGuiPressed(Action a);
/// The help window: every binding, keyboard and gamepad.
void DrawBindingsHelp(bool* open);

}  // namespace app::input
