#include "ui/screens/driver.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "render/projection.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

bool AppFrame(Backend& backend, AppState& app, Router& go, bool capture_text, bool present) {
  if (!backend.NewFrame()) return false;
  ui::Registry::Get().BeginFrame(capture_text);
  DrawApp(app, go);
  ui::Registry::Get().EndFrame();
  if (present) backend.Present();
  else ImGui::Render();
  ui::Registry::Get().ReadText(ImGui::GetDrawData());
  return true;
}

namespace {

int KeyCode(const std::string& n) {
  if (n.size() == 1) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(n[0])));
    if ((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return c;  // GLFW uses ASCII for these
    switch (c) {
      case '[': return GLFW_KEY_LEFT_BRACKET;
      case ']': return GLFW_KEY_RIGHT_BRACKET;
      case '-': return GLFW_KEY_MINUS;
      case '=': return GLFW_KEY_EQUAL;
      case ',': return GLFW_KEY_COMMA;
      case '.': return GLFW_KEY_PERIOD;
      case '/': return GLFW_KEY_SLASH;
      case ';': return GLFW_KEY_SEMICOLON;
    }
  }
  static const std::pair<const char*, int> kNames[] = {
      {"Up", GLFW_KEY_UP}, {"Down", GLFW_KEY_DOWN}, {"Left", GLFW_KEY_LEFT}, {"Right", GLFW_KEY_RIGHT},
      {"Enter", GLFW_KEY_ENTER}, {"Tab", GLFW_KEY_TAB}, {"Space", GLFW_KEY_SPACE}, {"Escape", GLFW_KEY_ESCAPE},
      {"Backspace", GLFW_KEY_BACKSPACE}, {"Delete", GLFW_KEY_DELETE}, {"Shift", GLFW_KEY_LEFT_SHIFT},
      {"Ctrl", GLFW_KEY_LEFT_CONTROL}, {"PageUp", GLFW_KEY_PAGE_UP}, {"PageDown", GLFW_KEY_PAGE_DOWN},
      {"Home", GLFW_KEY_HOME}, {"End", GLFW_KEY_END}};
  for (const auto& [name, code] : kNames)
    if (n == name) return code;
  if (n.size() >= 2 && n[0] == 'F') {
    const int f = std::atoi(n.c_str() + 1);
    if (f >= 1 && f <= 12) return GLFW_KEY_F1 + f - 1;
  }
  return -1;
}

void SetModifiers(ImGuiIO& io) {
  io.KeyShift = io.KeysDown[GLFW_KEY_LEFT_SHIFT];
  io.KeyCtrl = io.KeysDown[GLFW_KEY_LEFT_CONTROL];
}

}  // namespace

UiDriver::UiDriver(Backend& backend, AppState& app, Router& go) : backend_(backend), app_(app), go_(go) {
  // the key map the GLFW backend sets (text fields read Enter, Backspace, arrows through it)
  ImGuiIO& io = ImGui::GetIO();
  const std::pair<ImGuiKey, int> map[] = {
      {ImGuiKey_Tab, GLFW_KEY_TAB}, {ImGuiKey_LeftArrow, GLFW_KEY_LEFT}, {ImGuiKey_RightArrow, GLFW_KEY_RIGHT},
      {ImGuiKey_UpArrow, GLFW_KEY_UP}, {ImGuiKey_DownArrow, GLFW_KEY_DOWN}, {ImGuiKey_PageUp, GLFW_KEY_PAGE_UP},
      {ImGuiKey_PageDown, GLFW_KEY_PAGE_DOWN}, {ImGuiKey_Home, GLFW_KEY_HOME}, {ImGuiKey_End, GLFW_KEY_END},
      {ImGuiKey_Delete, GLFW_KEY_DELETE}, {ImGuiKey_Backspace, GLFW_KEY_BACKSPACE}, {ImGuiKey_Space, GLFW_KEY_SPACE},
      {ImGuiKey_Enter, GLFW_KEY_ENTER}, {ImGuiKey_Escape, GLFW_KEY_ESCAPE}, {ImGuiKey_A, GLFW_KEY_A},
      {ImGuiKey_C, GLFW_KEY_C}, {ImGuiKey_V, GLFW_KEY_V}, {ImGuiKey_X, GLFW_KEY_X}, {ImGuiKey_Y, GLFW_KEY_Y},
      {ImGuiKey_Z, GLFW_KEY_Z}};
  for (const auto& [k, code] : map) io.KeyMap[k] = code;
}

void UiDriver::Frame(bool present) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(mouse_x_, mouse_y_);
  io.MouseDown[0] = mouse_down_;
  SetModifiers(io);
  AppFrame(backend_, app_, go_, true, present);
  app_.AdvanceFrame();
}

sim::Status UiDriver::Settle(double max_s) {
  const auto t0 = std::chrono::steady_clock::now();
  ImGuiIO& io = ImGui::GetIO();
  while (app_.busy()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_s)
      return sim::MakeError(sim::ErrorCode::Io, "the application was still busy after " + std::to_string(max_s) + " s (" +
                                                    (app_.task ? app_.task->label : std::string("loading the exercise files")) + ")");
    // a frame without advancing the clock: the wait is the machine's, not the user's; not rasterized,
    // so a loaded machine's cores go to the background work waited for, not to software GL
    io.MousePos = ImVec2(mouse_x_, mouse_y_);
    AppFrame(backend_, app_, go_, true, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Frame();
  Frame();
  return sim::Ok{};
}

sim::Status UiDriver::Click(const std::string& label) {
  if (auto s = Settle(); !s) return s;
  const ui::Item* item = ui::Registry::Get().Find(label);
  if (!item) {
    std::string seen;
    for (const ui::Item& i : ui::Registry::Get().last_items()) seen += (seen.empty() ? "\"" : ", \"") + i.label + "\"";
    return sim::MakeError(sim::ErrorCode::NotFound, "no button or field \"" + label + "\" on screen (there are: " + seen + ")");
  }
  if (!item->enabled) return sim::MakeError(sim::ErrorCode::Invalid, "\"" + label + "\" is on screen but disabled");
  mouse_x_ = std::floor((item->min.x + item->max.x) * 0.5f);
  mouse_y_ = std::floor((item->min.y + item->max.y) * 0.5f);
  Frame();  // hover (the window under the mouse is found from the frame before)
  // a screen whose layout moved since (a banner came or went) has the item elsewhere: follow it
  const auto follow = [&] {
    const ui::Item* now = ui::Registry::Get().Find(label);
    if (!now) return false;
    const float x = std::floor((now->min.x + now->max.x) * 0.5f), y = std::floor((now->min.y + now->max.y) * 0.5f);
    const bool moved = x != mouse_x_ || y != mouse_y_;
    mouse_x_ = x, mouse_y_ = y;
    return moved;
  };
  for (int i = 0; i < 3 && follow(); ++i) Frame();
  Frame();
  // and while it is pressed: a live screen's layout moves under the mouse (a tracker's link line that
  // comes and goes above the button), and a button fires only when released over it
  follow();
  mouse_down_ = true;
  Frame();
  follow();
  Frame();
  follow();
  mouse_down_ = false;
  Frame();  // a button fires on release
  return Settle();
}

sim::Status UiDriver::ClickHint() {
  if (auto s = Settle(); !s) return s;
  std::string label;
  for (const ui::Item& i : ui::Registry::Get().last_items())
    if (i.label.rfind("Hint (-", 0) == 0) label = i.label;
  if (label.empty())
    return sim::MakeError(sim::ErrorCode::NotFound, "hint: no \"Hint (-N points)\" button on screen (no exercise open, the "
                                                    "exercise has no hints, or every hint was taken)");
  return Click(label);
}

sim::Status UiDriver::Drag(float x0, float y0, float x1, float y1, int steps) {
  if (auto s = Settle(); !s) return s;
  mouse_x_ = x0;
  mouse_y_ = y0;
  Frame();  // hover first, as a hand would
  Frame();
  mouse_down_ = true;
  Frame();
  for (int i = 1; i <= steps; ++i) {
    mouse_x_ = x0 + (x1 - x0) * float(i) / float(steps);
    mouse_y_ = y0 + (y1 - y0) * float(i) / float(steps);
    Frame(i == steps);
  }
  mouse_down_ = false;
  Frame();
  return Settle();
}

sim::Status UiDriver::Type(const std::string& text) {
  ImGuiIO& io = ImGui::GetIO();
  io.AddInputCharactersUTF8(text.c_str());
  Frame();
  return sim::Ok{};
}

sim::Status UiDriver::Key(const std::string& name, double seconds) {
  // a chord ("Shift+Up", "F+Up") holds its keys together; "+" alone is the key itself
  std::vector<int> codes;
  for (size_t at = 0;;) {
    const size_t plus = name.size() > 1 ? name.find('+', at) : std::string::npos;
    const std::string part = name.substr(at, plus == std::string::npos ? std::string::npos : plus - at);
    const int code = KeyCode(part);
    if (code < 0) return sim::MakeError(sim::ErrorCode::InvalidArgument, "unknown key '" + part + "' in '" + name + "'");
    codes.push_back(code);
    if (plus == std::string::npos) break;
    at = plus + 1;
  }
  ImGuiIO& io = ImGui::GetIO();
  for (int code : codes) io.KeysDown[code] = true;
  const int frames = std::max(1, static_cast<int>(std::llround(seconds / app_.options.frame_s)));
  // a hold's frames are drawn but only its last rasterized (software GL is most of a long hold's cost)
  for (int i = 0; i < frames; ++i) Frame(i + 1 == frames);
  for (int code : codes) io.KeysDown[code] = false;
  Frame();
  return sim::Ok{};
}

void UiDriver::Wait(double seconds) {
  const int frames = static_cast<int>(std::llround(seconds / app_.options.frame_s));
  for (int i = 0; i < frames; ++i) Frame(i + 1 == frames);
}

const std::string& UiDriver::screen_text() const { return ui::Registry::Get().last_text(); }

bool UiDriver::Expect(const std::string& text, std::string* screen) {
  if (!Settle()) {}
  for (int i = 0; i < 30; ++i) {
    if (screen_text().find(text) != std::string::npos) return true;
    Frame();
  }
  if (screen) *screen = screen_text();
  return false;
}

sim::Status UiDriver::Snapshot(const std::string& path) {
  if (auto s = Settle(); !s) return s;
  const std::vector<uint8_t> rgba = backend_.ReadPixels();
  if (!WritePngRgba(path, backend_.width(), backend_.height(), rgba))
    return sim::MakeError(sim::ErrorCode::Io, path + ": cannot write the picture");
  return sim::Ok{};
}

}  // namespace app
