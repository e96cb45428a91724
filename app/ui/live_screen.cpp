#include "ui/live_screen.h"

#include <imgui.h>

#include <cmath>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>

#include "input/ui_hands.h"
#include "platform/backend.h"
#include "ui/screens/widgets.h"

namespace app {

LiveScreen::LiveScreen(rt::LiveSession& session) : session_(session), panel_(session.tree()) {
  auto w = session.content().MakeWorld(session.world_desc());
  if (w) shadow_ = std::move(w.value());
  // the loop's snapshot slots hold its World as it was made (instruments inserted): start from that
  if (shadow_ && session.loop().snapshot_enabled()) (void)shadow_->Restore(session.loop().snapshot());
}

void LiveScreen::UpdateShadow(const rt::LiveFrame& f) {
  if (!shadow_) return;
  rt::SimLoop& loop = session_.loop();
  if (loop.UpdateSnapshot()) (void)shadow_->Restore(loop.snapshot());
  (void)f;
  // what fits changes with what is in: the World answers for each tray device in each free slot
  std::string key;
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    const sim::InstrumentState& in = shadow_->instrument(k);
    key += (in.present && in.device ? in.device->id : "-") + ",";
  }
  if (key == fit_key_) return;
  fit_key_ = key;
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    fits_[k].clear();
    choice_[k] = -1;  // an empty slot offers no device until one is chosen
    if (shadow_->instrument(k).present) continue;
    for (const std::string& id : Tray())
      if (shadow_->CheckInsert(k, id)) fits_[k].push_back(id);
  }
}

std::vector<std::string> LiveScreen::Tray() const {
  if (!tray_.empty()) return tray_;
  std::vector<std::string> all;
  for (const sim::DeviceDesc& d : session_.catalog().devices) all.push_back(d.id);
  return all;
}

bool LiveScreen::Choose(int slot, const std::string& device) {
  if (slot < 0 || slot >= sim::kMaxInstruments) return false;
  for (size_t i = 0; i < fits_[slot].size(); ++i)
    if (fits_[slot][i] == device) return choice_[slot] = static_cast<int>(i), true;
  return false;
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
    } else if (!fits_[k].empty() && !tray_.empty()) {
      // an exercise's tray: a button for each of its devices that fits this slot (none chosen for you)
      ImGui::Text("slot %d%s%s:", k + 1, slot_names_[k].empty() ? "" : " ", slot_names_[k].c_str());
      for (const std::string& id : fits_[k]) {
        ImGui::SameLine();
        if (ui::Button(("Insert " + id).c_str())) {
          rt::LoopCommand c = rt::SimLoop::Command(rt::LoopCommand::Insert);
          c.slot = k;
          std::snprintf(c.device, sizeof c.device, "%s", id.c_str());
          loop.Post(c);
        }
      }
    } else if (!fits_[k].empty()) {
      ImGui::Text("slot %d%s%s:", k + 1, slot_names_[k].empty() ? "" : " ", slot_names_[k].c_str());
      ImGui::SameLine();
      // as wide as the longest device name, so none is cut off
      float widest = ImGui::CalcTextSize("(choose a device)").x;
      for (const std::string& id : fits_[k]) widest = std::max(widest, ImGui::CalcTextSize(id.c_str()).x);
      ImGui::SetNextItemWidth(widest + ImGui::GetFrameHeight() + 2 * ImGui::GetStyle().FramePadding.x);
      const int n = static_cast<int>(fits_[k].size());
      choice_[k] = std::min(choice_[k], n - 1);
      if (ImGui::BeginCombo("##fit", choice_[k] >= 0 ? fits_[k][choice_[k]].c_str() : "(choose a device)")) {
        for (int i = 0; i < n; ++i)
          if (ImGui::Selectable(fits_[k][i].c_str(), i == choice_[k])) choice_[k] = i;
        ImGui::EndCombo();
      }
      ImGui::SameLine();
      ImGui::BeginDisabled(choice_[k] < 0);
      const bool insert = ImGui::SmallButton("Insert");
      ImGui::EndDisabled();
      if (insert && choice_[k] >= 0) {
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
  chain.technique = PulseTechnique(im, st.carm, st.cine_on, kerma);
  chain.detector_gy = DetectorDose(im, st.carm, ViewKind::Fluoro, st.cine_on, st.pulse_rate);
  chain.binning = st.cine_on ? 1 : 2;  // fluoroscopy is read out 2 x 2 as flat panels do; cine at full resolution
  chain.roadmap = roadmap_;
  chain.recursive_k = kMonitorRecursiveK;  // the monitor's temporal noise filter (render/xray_renderer.h)
  r.UpdatePatient(view, wait_patient_);
  r.xray().Expose(r.frame(), view, chain);
  ++exposures_;
  have_image_ = true;
}

void LiveScreen::UpdateMonitor() {
  if (!shadow_) return;
  if (!renderer_tried_) {
    renderer_tried_ = true;
    auto r = FrameRenderer::Create(*session_.content().anatomy(), 1, session_.desc().ct);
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

namespace {
// a square image centred in the space left in the current child, as large as fits (keeps its aspect)
void SquareImage(unsigned tex, bool flip) {
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float side = std::max(1.0f, std::min(avail.x, avail.y));
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + 0.5f * (avail.x - side));
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(tex)), ImVec2(side, side), ImVec2(0, flip ? 1.f : 0.f),
               ImVec2(1, flip ? 0.f : 1.f));
}
}  // namespace

// the live monitor: the largest thing on the screen, square
void LiveScreen::DrawLiveMonitor(float side) {
  ImGui::BeginChild("live monitor", ImVec2(side, side), true, ImGuiWindowFlags_NoScrollbar);
  if (renderer_ && have_image_) {
    SquareImage(renderer_->xray().texture(), true);  // the renderer's texture has GL's rows, bottom first
    // the AEC's technique of the pulse shown, as the lab's monitor prints it
    const sim::xray::Technique& t = renderer_->xray().beam().tech;
    char tech[64];
    std::snprintf(tech, sizeof tech, "%.0f kV  %.0f mA  %.0f ms", t.kvp, t.ma, t.pulse_ms);
    const ImVec2 at = ImGui::GetItemRectMin();
    ImGui::GetWindowDrawList()->AddText(ImVec2(at.x + 6, at.y + 4), IM_COL32(230, 230, 230, 255), tech);
  } else
    ImGui::TextWrapped("%s", !monitor_status_.empty() ? monitor_status_.c_str()
                                                     : "LIVE: press the fluoroscopy pedal (F, right trigger) to see");
  ImGui::EndChild();
}

// the reference monitor (at most as large as the live one) with the roadmap and 3D toggles
void LiveScreen::DrawReferenceMonitor(float side) {
  ImGui::BeginChild("reference", ImVec2(side, side), true, ImGuiWindowFlags_NoScrollbar);
  ImGui::TextWrapped("REFERENCE: %s", reference_label_.c_str());
  ImGui::Checkbox("roadmap on live", &roadmap_);
  ImGui::SameLine();
  if (ImGui::SmallButton("store roadmap") && renderer_) renderer_->xray().StoreRoadmap();
  ImGui::SameLine();
  ImGui::Checkbox("3D (V)", &show3d_);
  if (show3d_ && renderer_) {
    ImGui::SetNextItemWidth(-1);
    ImGui::SliderFloat("##azimuth", &az_, -180, 180, "azimuth %.0f deg");
    camera_.azimuth_deg = az_;
    const float w3 = ImGui::GetContentRegionAvail().x;
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(renderer_->view3d().texture())),
                 ImVec2(w3, std::min(ImGui::GetContentRegionAvail().y, w3 * 0.75f)), ImVec2(0, 1), ImVec2(1, 0));
  } else if (reference_tex_) {
    SquareImage(reference_tex_, false);
  }
  ImGui::EndChild();
}

void LiveScreen::PostProcedure(const sim::ProcedureCommand& c) {
  rt::LoopCommand cmd = rt::SimLoop::Command(rt::LoopCommand::Procedure);
  cmd.procedure = c;
  session_.loop().Post(cmd);
}

void LiveScreen::SetViews(const std::vector<View>& views) {
  views_.clear();
  for (const View& v : views) {
    bool known = false;
    for (const sim::CarmPreset& p : sim::kCarmPresets)
      known |= v.name == p.name && v.lao_deg == p.lao_deg && v.cra_deg == p.cra_deg;
    for (const View& w : views_) known |= v.name == w.name;
    if (!known) views_.push_back(v);
  }
}

void LiveScreen::DrawControls(const rt::LiveFrame& f) {
  const sim::ProcedureSummary& p = f.out.procedure;
  // the C-arm: presets and free angles; the sliders show the pose in force until they are moved
  ImGui::Text("C-arm: %s %.0f  %s %.0f", p.lao_deg >= 0 ? "LAO" : "RAO", std::fabs(p.lao_deg), p.cra_deg >= 0 ? "CRA" : "CAU",
              std::fabs(p.cra_deg));
  // the lab's presets, then the exercise's views; they flow onto the next line rather than past the panel's edge
  const int npresets = sim::kCarmPresetCount + static_cast<int>(views_.size());
  for (int i = 0; i < npresets; ++i) {
    const bool lab = i < sim::kCarmPresetCount;
    const char* name = lab ? sim::kCarmPresets[i].name : views_[i - sim::kCarmPresetCount].name.c_str();
    const float w = ImGui::CalcTextSize(name).x + 2 * ImGui::GetStyle().FramePadding.x;
    if (i && ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x + w <= ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x)
      ImGui::SameLine();
    if (ui::SmallButton(name)) {  // recorded: ui-drive clicks a view by its name
      sim::ProcedureCommand c;
      c.carm = true;
      c.lao_deg = lab ? sim::kCarmPresets[i].lao_deg : views_[i - sim::kCarmPresetCount].lao_deg;
      c.cra_deg = lab ? sim::kCarmPresets[i].cra_deg : views_[i - sim::kCarmPresetCount].cra_deg;
      PostProcedure(c);
      carm_edit_ = false;
    }
  }
  if (!carm_edit_) lao_ = static_cast<float>(p.lao_deg), cra_ = static_cast<float>(p.cra_deg);
  const float slider = std::max(110.0f, 0.5f * (ImGui::GetContentRegionAvail().x - 160));
  ImGui::SetNextItemWidth(slider);
  carm_edit_ |= ImGui::SliderFloat("##lao", &lao_, -120, 120, "");
  ImGui::SameLine();
  ImGui::Text("%s %.0f", lao_ >= 0 ? "LAO" : "RAO", std::fabs(lao_));
  ImGui::SetNextItemWidth(slider);
  carm_edit_ |= ImGui::SliderFloat("##cra", &cra_, -50, 50, "");
  ImGui::SameLine();
  ImGui::Text("%s %.0f", cra_ >= 0 ? "CRA" : "CAU", std::fabs(cra_));
  ImGui::SameLine();
  if (ImGui::SmallButton("move")) {
    sim::ProcedureCommand c;
    c.carm = true;
    c.lao_deg = lao_;
    c.cra_deg = cra_;
    PostProcedure(c);
    carm_edit_ = false;
  }
  // the injector and the pedals (values beside the sliders, never under their handles)
  ImGui::SetNextItemWidth(slider);
  ImGui::SliderFloat("##mL", &inject_mL_, 1, 20, "");
  ImGui::SameLine();
  ImGui::Text("%.0f mL", inject_mL_);
  ImGui::SetNextItemWidth(slider);
  ImGui::SliderFloat("##rate", &inject_rate_, 0.5f, 10, "");
  ImGui::SameLine();
  ImGui::Text("%.1f mL/s", inject_rate_);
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
  ImGui::SetNextItemWidth(ImGui::CalcTextSize("3.75 pps").x + ImGui::GetFrameHeight() + 12);
  ImGui::Combo("##pulse rate", &pulse_index_, kPulseNames, 4);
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

// the cath lab's layout: the live monitor the largest thing on the screen (square, as tall as the
// body allows, at most half the width), the reference monitor beside it at most as large with the
// exercise's panel (or the readouts) next to it, and below them the instruments and the controls
void LiveScreen::DrawLayout(const rt::LiveFrame& f) {
  const rt::LiveDesc& desc = session_.desc();
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(vp->Pos);
  ImGui::SetNextWindowSize(vp->Size);
  ImGui::Begin("IR Trainer live", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::Text("IR Trainer  |  %s on %s  |  %s  |  H: help, Space: pause", session_.external() ? "exercise" : "free practice",
              desc.anatomy.c_str(),
              desc.source == rt::LiveDesc::Source::Script   ? desc.script_path.c_str()
              : desc.source == rt::LiveDesc::Source::Haptic ? "instrument tracker"
                                                            : "keyboard / mouse / gamepad");
  // the atlas from free practice pauses the simulation while it is open (Frame resumes it);
  // an exercise's clock is not stopped for it, so it has no atlas button
  if (!session_.external()) {
    ImGui::SameLine();
    if (ui::Button("Atlas")) {
      atlas_ = true;
      if (!paused_) session_.loop().Pause(), atlas_paused_ = true;
    }
  }
  ImGui::SameLine();
  ImGui::Checkbox("developer", &developer_);
  panel_.DrawBanner(f);
  if (banner_) banner_(f);
  const ImVec2 area = ImGui::GetContentRegionAvail();
  const float gap = ImGui::GetStyle().ItemSpacing.x;
  const float live = std::floor(std::min(area.y, 0.55f * area.x));
  DrawLiveMonitor(live);
  ImGui::SameLine();
  ImGui::BeginGroup();
  const float right = area.x - live - gap;
  const float ref = std::floor(std::min({live, 0.5f * right, 0.5f * area.y}));
  DrawReferenceMonitor(ref);
  ImGui::SameLine();
  ImGui::BeginChild("panel", ImVec2(0, ref), true);
  if (exercise_panel_) exercise_panel_(f);
  else panel_.DrawReadouts(f, developer_);
  ImGui::EndChild();
  ImGui::BeginChild("instruments", ImVec2(right, 0.45f * (area.y - ref)), true);
  panel_.DrawInstruments(f, session_.hands() ? session_.hands()->selected() : -1, developer_);
  DrawCatalog(f);
  if (exercise_panel_) panel_.DrawReadouts(f, developer_);
  if (developer_) panel_.DrawStatus(f);
  ImGui::EndChild();
  ImGui::BeginChild("controls", ImVec2(0.58f * right, 0), true);
  DrawControls(f);
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("events", ImVec2(0, 0), true);
  panel_.DrawEvents(f);
  ImGui::EndChild();
  ImGui::EndGroup();
  ImGui::End();
}

void LiveScreen::Frame() {
  rt::SimLoop& loop = session_.loop();
  if (atlas_paused_) loop.Resume(), atlas_paused_ = false;  // drawn again: the atlas is closed
  input::ReadGlfwGamepad(hands_);
  if (hands_.pad && !gamepad_used_) {
    // a stick past a quarter of its travel or a button: the gamepad drove (the attempt's driver)
    for (int i = 0; i < 4; ++i) gamepad_used_ = gamepad_used_ || std::fabs(hands_.axes[i]) > 0.25f;
    for (bool b : hands_.buttons) gamepad_used_ = gamepad_used_ || b;
  }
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
  DrawLayout(f);
  input::DrawBindingsHelp(&help_);
}

}  // namespace app
