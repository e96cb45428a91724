#include "ui/live_screen.h"

#include <imgui.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>

#include "input/ui_hands.h"
#include "platform/backend.h"

namespace app {

LiveScreen::LiveScreen(rt::LiveSession& session) : session_(session), panel_(session.anatomy().tree) {
  auto w = sim::World::Create(session.world_desc(), session.anatomy().anatomy, &session.catalog());
  if (w) shadow_ = std::move(w.value());
  // the loop's snapshot slots hold its World as it was made (instruments inserted): start from that
  if (shadow_ && session.loop().snapshot_enabled()) (void)shadow_->Restore(session.loop().snapshot());
}

void LiveScreen::UpdateShadow(const rt::LiveFrame& f) {
  if (!shadow_) return;
  rt::SimLoop& loop = session_.loop();
  if (loop.UpdateSnapshot()) (void)shadow_->Restore(loop.snapshot());
  // what fits changes with what is in: try each catalog device in each free slot
  // (the shadow's instruments: the ones the trials below nest with)
  (void)f;
  std::string key;
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    const sim::InstrumentState& in = shadow_->instrument(k);
    key += (in.present && in.device ? in.device->id : "-") + ",";
  }
  if (key == fit_key_) return;
  fit_key_ = key;
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    fits_[k].clear();
    choice_[k] = 0;
    if (shadow_->instrument(k).present) continue;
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

// [SECTION] the monitors

// The monitor's image source: one pulse of the render thread's World into the live monitor.
void LiveScreen::ExposeMonitor(int64_t pulse) {
  FrameRenderer& r = *renderer_;
  FillXrayFrame(*shadow_, r.anatomy(), r.frame());
  const XrayView view = WorldView(*shadow_, std::nullopt, kMonitor, kMonitor);
  const sim::Imaging& im = shadow_->procedure().imaging();
  const sim::ImagingState& st = im.state();
  XrayChain chain;
  chain.seed = 1;
  chain.frame = static_cast<uint32_t>(pulse);
  const double kerma = st.cine_on ? im.FrameKerma(st.carm) : im.PulseKerma(st.carm, st.pulse_rate);
  chain.quanta = QuantaPerPixel(kerma, im.desc().source_to_isocentre - im.desc().reference_point_offset, view);
  chain.binning = st.cine_on ? 1 : 2;  // fluoroscopy is read out 2 x 2 as flat panels do; cine at full resolution
  chain.roadmap = roadmap_;
  r.xray().Expose(r.frame(), view, chain);
  ++exposures_;
  have_image_ = true;
}

void LiveScreen::UpdateMonitor() {
  if (!shadow_) return;
  if (!renderer_tried_) {
    renderer_tried_ = true;
    auto r = FrameRenderer::Create(*session_.anatomy().anatomy, 1);
    if (r) renderer_ = std::move(r.value());
    else monitor_status_ = "no fluoroscopy monitor: " + r.error().message;
  }
  if (!renderer_) return;
  const sim::ImagingState& st = shadow_->procedure().imaging().state();
  const bool beam = st.fluoro_on || st.cine_on;
  const int64_t pulse = st.fluoro_pulses + st.cine_frames;
  // a new pulse or frame since the last exposure: expose it (the pedal up: the last image holds)
  if (beam && pulse != last_pulse_) ExposeMonitor(pulse);
  last_pulse_ = pulse;
  // the pedal comes up: the last image goes to the reference monitor
  if (beam_was_on_ && !beam && have_image_) {
    const std::vector<uint8_t> grey = renderer_->xray().ReadGrey();
    reference_tex_ = UploadGreyTexture(grey, renderer_->xray().width(), renderer_->xray().height(), reference_tex_);
    char label[96];
    std::snprintf(label, sizeof label, "stored at %.1f s (%s)", shadow_->time(), st.cine_runs ? "last image hold" : "fluoro");
    reference_label_ = label;
  }
  beam_was_on_ = beam;
  if (show3d_) {
    FillXrayFrame(*shadow_, renderer_->anatomy(), renderer_->frame());
    renderer_->view3d().Render(renderer_->frame(), WorldView(*shadow_, std::nullopt, kMonitor, kMonitor), camera_, 640, 480);
  }
}

void LiveScreen::DrawMonitors(float width, float height) {
  const float live = std::min(width * 0.62f, height);
  ImGui::BeginChild("live monitor", ImVec2(live, live), true, ImGuiWindowFlags_NoScrollbar);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float side = std::min(avail.x, avail.y);
  if (renderer_ && have_image_)
    // the renderer's texture has GL's rows, bottom first
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(renderer_->xray().texture())), ImVec2(side, side),
                 ImVec2(0, 1), ImVec2(1, 0));
  else
    ImGui::TextWrapped("%s", !monitor_status_.empty() ? monitor_status_.c_str()
                                                     : "LIVE: press the fluoroscopy pedal (F, right trigger) to see");
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("reference", ImVec2(0, live), true, ImGuiWindowFlags_NoScrollbar);
  const float ref = std::min(ImGui::GetContentRegionAvail().x, live * 0.5f);
  ImGui::Text("REFERENCE: %s", reference_label_.c_str());
  if (reference_tex_) ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(reference_tex_)), ImVec2(ref, ref));
  ImGui::Checkbox("roadmap on the live image", &roadmap_);
  ImGui::SameLine();
  if (ImGui::SmallButton("store roadmap") && renderer_) renderer_->xray().StoreRoadmap();
  ImGui::Checkbox("3D view (V)", &show3d_);
  if (show3d_ && renderer_) {
    const float w3 = ImGui::GetContentRegionAvail().x;
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(renderer_->view3d().texture())), ImVec2(w3, w3 * 0.75f),
                 ImVec2(0, 1), ImVec2(1, 0));
    ImGui::SliderFloat("azimuth", &az_, -180, 180);
    camera_.azimuth_deg = az_;
  }
  ImGui::EndChild();
}

void LiveScreen::PostProcedure(const sim::ProcedureCommand& c) {
  rt::LoopCommand cmd = rt::SimLoop::Command(rt::LoopCommand::Procedure);
  cmd.procedure = c;
  session_.loop().Post(cmd);
}

void LiveScreen::DrawControls(const rt::LiveFrame& f) {
  const sim::ProcedureSummary& p = f.out.procedure;
  // the C-arm: presets and free angles
  ImGui::TextUnformatted("C-arm");
  for (int i = 0; i < sim::kCarmPresetCount; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::SmallButton(sim::kCarmPresets[i].name)) {
      sim::ProcedureCommand c;
      c.carm = true;
      c.lao_deg = sim::kCarmPresets[i].lao_deg;
      c.cra_deg = sim::kCarmPresets[i].cra_deg;
      PostProcedure(c);
    }
  }
  ImGui::SetNextItemWidth(160);
  ImGui::SliderFloat("LAO+/RAO-", &lao_, -120, 120, "%.0f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(160);
  ImGui::SliderFloat("CRA+/CAU-", &cra_, -50, 50, "%.0f deg");
  ImGui::SameLine();
  if (ImGui::SmallButton("move")) {
    sim::ProcedureCommand c;
    c.carm = true;
    c.lao_deg = lao_;
    c.cra_deg = cra_;
    PostProcedure(c);
  }
  // the injector and the pedals
  ImGui::SetNextItemWidth(140);
  ImGui::SliderFloat("mL", &inject_mL_, 1, 20, "%.0f mL");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(140);
  ImGui::SliderFloat("mL/s", &inject_rate_, 0.5f, 10, "%.1f mL/s");
  ImGui::SameLine();
  if (ImGui::SmallButton("inject")) {
    int slot = -1;
    double widest = 0;
    for (int k = 0; k < sim::kMaxInstruments; ++k) {
      const sim::InstrumentState& s = f.out.instrument[k];
      if (s.present && s.depth > 0 && s.device && s.device->outer_diameter_mm > widest) slot = k, widest = s.device->outer_diameter_mm;
    }
    if (slot >= 0) {
      sim::ProcedureCommand c;
      c.inject = true;
      c.inject_slot = slot;
      c.inject_mL = inject_mL_;
      c.inject_rate_mL_s = inject_rate_;
      PostProcedure(c);
    }
  }
  static const float kPulses[] = {3.75f, 7.5f, 15, 30};
  static const char* kPulseNames[] = {"3.75 pps", "7.5 pps", "15 pps", "30 pps"};
  ImGui::SetNextItemWidth(110);
  ImGui::Combo("pulse rate", &pulse_index_, kPulseNames, 4);
  ImGui::SameLine();
  if (ImGui::SmallButton(p.fluoro_on ? "fluoro pedal up" : "fluoro pedal down")) {
    sim::ProcedureCommand c;
    c.fluoro = p.fluoro_on ? sim::ProcedureCommand::Pedal::Off : sim::ProcedureCommand::Pedal::On;
    c.pulse_rate = kPulses[pulse_index_];
    PostProcedure(c);
  }
  ImGui::SameLine();
  if (ImGui::SmallButton(p.cine_on ? "stop cine" : "cine 4 s")) {
    sim::ProcedureCommand c;
    (p.cine_on ? c.stop_cine : c.cine) = true;
    c.cine_s = 4;
    PostProcedure(c);
  }
  // balloons and stents: what the instruments carry (B / N / U act through the hands' driver)
  if (shadow_) {
    ImGui::Separator();
    input::HandDriver* hands = session_.hands();
    balloon_slot_ = panel_.DrawTherapy(f, *shadow_, hands ? hands->selected() : -1, target_atm_,
                                       hands ? hands->therapy_note() : "");
    if (!hands && balloon_slot_ >= 0) ImGui::TextDisabled("(the run's source drives the balloon: the target is for B held)");
  }
}

void LiveScreen::Frame() {
  rt::SimLoop& loop = session_.loop();
  input::ReadGlfwGamepad(hands_);
  if (input::HandDriver* driver = session_.hands()) {
    input::ReadImGuiHands(hands_, !ImGui::GetIO().WantCaptureMouse);
    hands_.inflate_atm = balloon_slot_ >= 0 ? target_atm_ : 0;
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
  if (input::ImGuiPressed(input::Action::View3d)) show3d_ = !show3d_;
  UpdateMonitor();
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
  ImGui::SameLine();
  if (ImGui::SmallButton("Atlas")) atlas_ = true;
  panel_.DrawBanner(f);
  ImGui::Separator();
  const ImVec2 area = ImGui::GetContentRegionAvail();
  DrawMonitors(area.x, area.y * 0.62f);
  ImGui::BeginChild("instruments", ImVec2(area.x * 0.55f, 0), true);
  panel_.DrawInstruments(f, session_.hands() ? session_.hands()->selected() : -1);
  DrawCatalog(f);
  ImGui::Separator();
  panel_.DrawReadouts(f);
  panel_.DrawStatus(f);
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("controls", ImVec2(0, 0), true);
  DrawControls(f);
  ImGui::Separator();
  panel_.DrawEvents(f);
  ImGui::EndChild();
  ImGui::End();
  input::DrawBindingsHelp(&help_);
}

}  // namespace app
