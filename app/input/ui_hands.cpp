#include "input/ui_hands.h"

#include <imgui.h>

namespace app::input {

namespace {
const Binding* Find(Action a) {
  for (const Binding& b : kBindings)
    if (b.action == a) return &b;
  return nullptr;
}
bool Down(int key) { return key >= 0 && key < 512 && ImGui::GetIO().KeysDown[key]; }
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
  return (b->key >= 0 && ImGui::IsKeyPressed(b->key, false)) || (b->key2 >= 0 && ImGui::IsKeyPressed(b->key2, false));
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
