#include "ui/screens/widgets.h"

#include <imgui_internal.h>

#include <cmath>
#include <cstdarg>
#include <cstring>
#include <algorithm>

namespace app::ui {

Registry& Registry::Get() {
  static Registry r;
  return r;
}

void Registry::BeginFrame(bool capture) {
  last_items_.swap(items_);
  items_.clear();
  capturing_ = capture;
}

void Registry::EndFrame() {}

// The text on screen, read back from the frame's draw lists: every glyph quad AddText emitted
// (found by its texture coordinates in the font atlas), joined into lines by position. ImGui's
// own log hooks stop at the end of each window, and the test engine's hooks are not compiled
// into Debian's libimgui; this sees every window, popup and tooltip as drawn, clipped as drawn.
void Registry::ReadText(const ImDrawData* data) {
  if (!capturing_ || !data) return;
  const ImFont* font = ImGui::GetIO().Fonts->Fonts[0];
  if (glyph_of_.empty())
    for (int i = 0; i < font->Glyphs.Size; ++i) {
      const ImFontGlyph& g = font->Glyphs[i];
      if (g.Visible) glyph_of_[{g.U0, g.V0}] = i;
    }
  std::string text;
  for (int l = 0; l < data->CmdListsCount; ++l) {
    const ImDrawList* dl = data->CmdLists[l];
    const ImDrawVert* v = dl->VtxBuffer.Data;
    const int n = dl->VtxBuffer.Size;
    float pen_prev = 0, base_prev = -1e9f, advance_prev = 0;
    for (int i = 0; i + 3 < n; ++i) {
      auto it = glyph_of_.find({v[i].uv.x, v[i].uv.y});
      if (it == glyph_of_.end()) continue;
      const ImFontGlyph& g = font->Glyphs[it->second];
      if (v[i + 1].uv.x != g.U1 || v[i + 2].uv.y != g.V1 || v[i + 3].uv.x != g.U0) continue;
      const float w = g.X1 - g.X0;
      const float scale = w > 0 ? (v[i + 1].pos.x - v[i].pos.x) / w : 1;
      const float pen = v[i].pos.x - g.X0 * scale, base = v[i].pos.y - g.Y0 * scale;
      const float advance = g.AdvanceX * scale;
      if (std::fabs(base - base_prev) > 0.5f || pen < pen_prev) {
        text += '\n';
      } else {
        const int gaps = static_cast<int>(std::lround((pen - pen_prev) / std::max(advance_prev, 1.0f))) - 1;
        text.append(static_cast<size_t>(std::clamp(gaps, 0, 4)), ' ');
      }
      char utf8[5] = {};
      ImTextCharToUtf8(utf8, g.Codepoint);
      text += utf8;
      pen_prev = pen;
      base_prev = base;
      advance_prev = advance;
      i += 3;
    }
  }
  last_text_ = std::move(text);
}

const Item* Registry::Find(const std::string& label) const {
  for (const Item& i : last_items_)
    if (i.label == label) return &i;
  return nullptr;
}

static std::string Visible(const char* label) {
  const char* hash = std::strstr(label, "##");
  return hash ? std::string(label, hash) : std::string(label);
}

bool Button(const char* label, bool enabled, ImVec2 size) {
  if (!enabled) ImGui::PushStyleVar(ImGuiStyleVar_Alpha, ImGui::GetStyle().Alpha * 0.45f);
  const bool pressed = ImGui::Button(label, size);
  if (!enabled) ImGui::PopStyleVar();
  Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), enabled, false});
  return pressed && enabled;
}

bool SmallButton(const char* label) {
  const bool pressed = ImGui::SmallButton(label);
  Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  return pressed;
}

static int Resize(ImGuiInputTextCallbackData* d) {
  if (d->EventFlag == ImGuiInputTextFlags_CallbackResize) {
    auto* s = static_cast<std::string*>(d->UserData);
    s->resize(static_cast<size_t>(d->BufTextLen));
    d->Buf = s->data();
  }
  return 0;
}

bool InputText(const char* label, std::string& value, bool password, float width) {
  ImGui::SetNextItemWidth(width);
  ImGuiInputTextFlags f = ImGuiInputTextFlags_CallbackResize | ImGuiInputTextFlags_EnterReturnsTrue;
  if (password) f |= ImGuiInputTextFlags_Password;
  if (value.capacity() < 64) value.reserve(64);
  const bool enter = ImGui::InputText(label, value.data(), value.capacity() + 1, f, Resize, &value);
  Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, true});
  return enter;
}

void Spinner(float r) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const ImVec2 c(p.x + r, p.y + r);
  const float t = static_cast<float>(ImGui::GetTime()) * 6.0f;
  dl->PathClear();
  for (int i = 0; i <= 24; ++i) {
    const float a = t + static_cast<float>(i) / 24.0f * 4.5f;
    dl->PathLineTo(ImVec2(c.x + std::cos(a) * r, c.y + std::sin(a) * r));
  }
  dl->PathStroke(ImGui::GetColorU32(ImGuiCol_ButtonActive), 0, 3.0f);
  ImGui::Dummy(ImVec2(2 * r, 2 * r));
}

void ColoredText(ImVec4 colour, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  ImGui::TextColoredV(colour, fmt, ap);
  va_end(ap);
}

}  // namespace app::ui
