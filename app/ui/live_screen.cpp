#include "ui/live_screen.h"

#include <imgui.h>

#include "input/ui_hands.h"

namespace app {

LiveScreen::LiveScreen(rt::LiveSession& session) : session_(session), panel_(session.anatomy().tree) {}

void LiveScreen::Frame() {
  rt::SimLoop& loop = session_.loop();
  input::ReadGlfwGamepad(hands_);
  if (input::HandDriver* driver = session_.hands()) {
    input::ReadImGuiHands(hands_, !ImGui::GetIO().WantCaptureMouse);
    driver->hands().back() = hands_;
    driver->hands().Publish();
  }
  const bool start = hands_.pad && hands_.buttons[input::kStart], back = hands_.pad && hands_.buttons[input::kBack];
  if (input::ImGuiPressed(input::Action::Pause) || (start && !pad_start_)) {
    paused_ = !paused_;
    paused_ ? loop.Pause() : loop.Resume();
  }
  if (input::ImGuiPressed(input::Action::Help) || (back && !pad_back_)) help_ = !help_;
  pad_start_ = start;
  pad_back_ = back;

  loop.Update();
  const rt::LiveFrame& f = loop.frame();
  const rt::LiveDesc& desc = session_.desc();
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(vp->Pos);
  ImGui::SetNextWindowSize(vp->Size);
  ImGui::Begin("IR Trainer live", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::Text("IR Trainer  |  live on %s  |  %s  |  H: help, Space: pause", desc.anatomy.c_str(),
              desc.source == rt::LiveDesc::Source::Script   ? desc.script_path.c_str()
              : desc.source == rt::LiveDesc::Source::Haptic ? "instrument tracker"
                                                            : "keyboard / mouse / gamepad");
  panel_.DrawBanner(f);
  ImGui::Separator();
  panel_.DrawInstruments(f, session_.hands() ? session_.hands()->selected() : -1);
  ImGui::Separator();
  panel_.DrawReadouts(f);
  ImGui::Separator();
  ImGui::BeginChild("events", ImVec2(0, -4 * ImGui::GetTextLineHeightWithSpacing()), true);
  panel_.DrawEvents(f);
  ImGui::EndChild();
  panel_.DrawStatus(f);
  ImGui::End();
  input::DrawBindingsHelp(&help_);
}

}  // namespace app
