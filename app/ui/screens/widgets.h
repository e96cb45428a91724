// The few widgets the screens draw through, so `irsim ui-drive` can find what a user sees: every
// button and text field drawn here is recorded with its label (the part before "##") and its
// rectangle for the frame, and while a capture is on, the text of the frame is read back from
// what ImGui drew (Registry::ReadText), so `expect "TEXT"` checks the screen, not its data.
#pragma once

#include <imgui.h>

#include <map>
#include <string>
#include <vector>

namespace app::ui {

struct Item {
  std::string label;  ///< what the user reads ("Log in"), without the "##id" part
  ImVec2 min, max;    ///< screen rectangle
  bool enabled = true;
  bool input = false; ///< a text field (click it, then type)
};

/// The items drawn in the current frame, and those of the last finished one.
class Registry {
 public:
  static Registry& Get();
  /// Starts a frame (after ImGui::NewFrame): the items so far become the last frame's; with
  /// `capture`, ImGui's text is logged until EndFrame.
  void BeginFrame(bool capture);
  /// Ends a frame (before ImGui::Render).
  void EndFrame();
  /// After ImGui::Render: with capture on, the frame's text (every glyph drawn) becomes last_text().
  void ReadText(const ImDrawData* data);
  void Add(Item item) { items_.push_back(std::move(item)); }
  const std::vector<Item>& last_items() const { return last_items_; }
  const std::string& last_text() const { return last_text_; }
  /// The last frame's item whose label is `label` (nullptr if none).
  const Item* Find(const std::string& label) const;

 private:
  std::vector<Item> items_, last_items_;
  std::string last_text_;
  bool capturing_ = false;
  std::map<std::pair<float, float>, int> glyph_of_;  // font atlas UV of a glyph's corner -> glyph
};

/// A button, recorded; disabled ones are drawn dim and never return true.
bool Button(const char* label, bool enabled = true, ImVec2 size = ImVec2(0, 0));
/// A small button (ImGui::SmallButton), recorded.
bool SmallButton(const char* label);
/// A single-line text field over a std::string, recorded; true when Enter was pressed in it.
bool InputText(const char* label, std::string& value, bool password = false, float width = 320);
/// A spinner (long work in progress): a rotating arc of radius r.
void Spinner(float radius = 9);
/// Text in a colour.
void ColoredText(ImVec4 colour, const char* fmt, ...) IM_FMTARGS(2);

inline const ImVec4 kGreen{0.45f, 0.85f, 0.45f, 1}, kAmber{0.95f, 0.75f, 0.3f, 1}, kRed{0.95f, 0.4f, 0.35f, 1},
                 kMuted{0.62f, 0.63f, 0.66f, 1}, kBlue{0.5f, 0.72f, 0.98f, 1};

}  // namespace app::ui
