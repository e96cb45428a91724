#include "input/ui_hands.h"

#include <imgui.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace app::input {

namespace {
const Binding* Find(Action a) {
  for (const Binding& b : kBindings)
    if (b.action == a) return &b;
  return nullptr;
}
// the GLFW key code of a bound key: ImGui 1.86's io.KeysDown index, as its GLFW backend fills it
int GlfwKey(Key k) {
  switch (k) {
    case Key::None: return -1;
    case Key::Up: return GLFW_KEY_UP;
    case Key::Down: return GLFW_KEY_DOWN;
    case Key::Left: return GLFW_KEY_LEFT;
    case Key::Right: return GLFW_KEY_RIGHT;
    case Key::W: return GLFW_KEY_W;
    case Key::A: return GLFW_KEY_A;
    case Key::S: return GLFW_KEY_S;
    case Key::D: return GLFW_KEY_D;
    case Key::LeftShift: return GLFW_KEY_LEFT_SHIFT;
    case Key::RightShift: return GLFW_KEY_RIGHT_SHIFT;
    case Key::Tab: return GLFW_KEY_TAB;
    case Key::Num1: return GLFW_KEY_1;
    case Key::Num2: return GLFW_KEY_2;
    case Key::Num3: return GLFW_KEY_3;
    case Key::F: return GLFW_KEY_F;
    case Key::C: return GLFW_KEY_C;
    case Key::I: return GLFW_KEY_I;
    case Key::B: return GLFW_KEY_B;
    case Key::N: return GLFW_KEY_N;
    case Key::U: return GLFW_KEY_U;
    case Key::F1: return GLFW_KEY_F1;
    case Key::F2: return GLFW_KEY_F2;
    case Key::F3: return GLFW_KEY_F3;
    case Key::F4: return GLFW_KEY_F4;
    case Key::F5: return GLFW_KEY_F5;
    case Key::F6: return GLFW_KEY_F6;
    case Key::Space: return GLFW_KEY_SPACE;
    case Key::H: return GLFW_KEY_H;
    case Key::V: return GLFW_KEY_V;
  }
  return -1;
}
bool Down(Key k) {
  const int key = GlfwKey(k);
  return key >= 0 && key < 512 && ImGui::GetIO().KeysDown[key];
}
bool Pressed(Key k) {
  const int key = GlfwKey(k);
  return key >= 0 && ImGui::IsKeyPressed(key, false);
}
}  // namespace

void ReadImGuiHands(HandState& h, bool over_view) {
  const ImGuiIO& io = ImGui::GetIO();
  for (int i = 0; i < kActionCount; ++i) h.held[i] = false;
  if (!io.WantTextInput)
    for (const Binding& b : kBindings) h.held[static_cast<int>(b.action)] = Down(b.key) || Down(b.key2);
  if (over_view) {
    h.wheel_notches += io.MouseWheel;
    if (io.MouseDown[1]) h.drag_px += io.MouseDelta.x;
  }
}

void ReadGlfwGamepad(HandState& h) {
  h.pad = false;
  for (int jid = GLFW_JOYSTICK_1; jid <= GLFW_JOYSTICK_LAST; ++jid) {
    GLFWgamepadstate st;
    if (!glfwJoystickIsGamepad(jid) || !glfwGetGamepadState(jid, &st)) continue;
    h.pad = true;
    for (int a = 0; a < 6; ++a) h.axes[a] = st.axes[a];
    for (int b = 0; b < 15; ++b) h.buttons[b] = st.buttons[b] == GLFW_PRESS;
    return;
  }
}

bool ImGuiPressed(Action a) {
  const Binding* b = Find(a);
  if (!b || ImGui::GetIO().WantTextInput) return false;
  return Pressed(b->key) || Pressed(b->key2);
}

void DrawBindingsHelp(bool* open) {
  if (!*open) return;
  ImGui::SetNextWindowSize(ImVec2(760, 0), ImGuiCond_FirstUseEver);
  if (ImGui::Begin("Bindings (H)", open)) {
    if (ImGui::BeginTable("bindings", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
      ImGui::TableSetupColumn("action");
      ImGui::TableSetupColumn("keyboard / mouse");
      ImGui::TableSetupColumn("gamepad");
      ImGui::TableHeadersRow();
      for (const Binding& b : kBindings) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(b.what);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(b.keys);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(b.gamepad);
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

}  // namespace app::input
