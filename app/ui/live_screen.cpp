#include "ui/live_screen.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "input/ui_hands.h"

namespace app {

LiveScreen::LiveScreen(rt::LiveSession& session) : session_(session), panel_(session.anatomy().tree) {
  auto w = sim::World::Create(session.world_desc(), session.anatomy().anatomy, &session.catalog());
  if (w) shadow_ = std::move(w.value());
}

void LiveScreen::UpdateShadow(const rt::LiveFrame& f) {
  if (!shadow_) return;
  rt::SimLoop& loop = session_.loop();
  if (loop.UpdateSnapshot()) (void)shadow_->Restore(loop.snapshot());
  // what fits changes with what is in: try each catalog device in each free slot
  std::string key;
  for (int k = 0; k < sim::kMaxInstruments; ++k)
    key += (f.out.instrument[k].present && f.out.instrument[k].device ? f.out.instrument[k].device->id : "-") + ",";
  if (key == fit_key_) return;
  fit_key_ = key;
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    fits_[k].clear();
    choice_[k] = 0;
    if (f.out.instrument[k].present) continue;
    for (const sim::DeviceDesc& d : session_.catalog().devices)
      if (shadow_->Insert(k, d.id)) {
        fits_[k].push_back(d.id);
        (void)shadow_->Remove(k);
      }
  }
}

void LiveScreen::DrawCatalog(const rt::LiveFrame& f) {
  rt::SimLoop& loop = session_.loop();
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    ImGui::PushID(k);
    const sim::InstrumentState& s = f.out.instrument[k];
    if (s.present) {
      if (s.depth <= 0) {
        ImGui::Text("slot %d: %s at the sheath", k + 1, s.device ? s.device->id.c_str() : "?");
        ImGui::SameLine();
        if (ImGui::SmallButton("Remove")) {
          rt::LoopCommand c = rt::SimLoop::Command(rt::LoopCommand::Remove);
          c.slot = k;
          loop.Post(c);
        }
      }
    } else if (!fits_[k].empty()) {
      ImGui::Text("slot %d:", k + 1);
      ImGui::SameLine();
      ImGui::SetNextItemWidth(220);
      const int n = static_cast<int>(fits_[k].size());
      choice_[k] = std::min(choice_[k], n - 1);
      if (ImGui::BeginCombo("##fit", fits_[k][choice_[k]].c_str())) {
        for (int i = 0; i < n; ++i)
          if (ImGui::Selectable(fits_[k][i].c_str(), i == choice_[k])) choice_[k] = i;
        ImGui::EndCombo();
      }
      ImGui::SameLine();
      if (ImGui::SmallButton("Insert")) {
        rt::LoopCommand c = rt::SimLoop::Command(rt::LoopCommand::Insert);
        c.slot = k;
        std::snprintf(c.device, sizeof c.device, "%s", fits_[k][choice_[k]].c_str());
        loop.Post(c);
      }
    }
    ImGui::PopID();
  }
  ImGui::TextDisabled("(an instrument is removed at the sheath: pull it back to depth 0 first)");
}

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
  UpdateShadow(f);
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
  DrawCatalog(f);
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
