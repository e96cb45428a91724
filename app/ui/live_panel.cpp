#include "ui/live_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace app {

namespace {
const ImVec4 kAmber(1.0f, 0.72f, 0.2f, 1), kRed(1.0f, 0.3f, 0.25f, 1), kGrey(0.65f, 0.65f, 0.65f, 1);
}

const char* LivePanel::Segment(int i) const {
  return i >= 0 && i < static_cast<int>(tree_.segments.size()) ? tree_.segments[i].name.c_str() : "-";
}

void LivePanel::DrawBanner(const rt::LiveFrame& f) {
  if (f.failed) ImGui::TextColored(kRed, "STOPPED: %s", f.message);
  else if (f.held) ImGui::TextColored(kAmber, "HELD: %s", f.message);
  else if (f.paused) ImGui::TextColored(kAmber, "PAUSED (Space resumes)");
}

void LivePanel::DrawInstruments(const rt::LiveFrame& f, int selected, bool developer) {
  // columns as wide as their widest entry (no device or segment name cut off), scrolled when narrow
  const int columns = developer ? 7 : 6;
  if (!ImGui::BeginTable("instruments", columns, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                                                     ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollX,
                         ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 4.6f)))
    return;
  ImGui::TableSetupColumn("slot");
  ImGui::TableSetupColumn("device");
  ImGui::TableSetupColumn("depth mm");
  ImGui::TableSetupColumn("roll deg");
  ImGui::TableSetupColumn("tip in");
  ImGui::TableSetupColumn("tip force N");
  if (developer) ImGui::TableSetupColumn("feedback N / N*mm");
  ImGui::TableHeadersRow();
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    const sim::InstrumentState& s = f.out.instrument[k];
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::Text("%s%d", k == selected ? "> " : "  ", k + 1);
    ImGui::TableNextColumn();
    if (!s.present) {
      ImGui::TextDisabled("(empty)");
      continue;
    }
    ImGui::TextUnformatted(s.device ? s.device->id.c_str() : "?");
    ImGui::TableNextColumn();
    ImGui::Text("%.1f", s.depth * 1e3);
    ImGui::TableNextColumn();
    ImGui::Text("%.0f", s.roll / sim::kDeg);
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(s.depth > 0 ? Segment(s.tip_segment) : "at the sheath");
    ImGui::TableNextColumn();
    const double warn = s.tip_segment >= 0 && s.tip_segment < static_cast<int>(tree_.segments.size())
                            ? tree_.segments[s.tip_segment].warning_force_N
                            : 0;
    if (warn > 0 && s.tip_wall_force >= warn) ImGui::TextColored(kAmber, "%.3f / %.2f", s.tip_wall_force, warn);
    else ImGui::Text("%.3f / %.2f", s.tip_wall_force, warn);
    if (!developer) continue;
    ImGui::TableNextColumn();
    ImGui::Text("%+.3f  %+.2f", f.feedback.axial_N[k], f.feedback.torque_Nmm[k]);
  }
  ImGui::EndTable();
}

void LivePanel::DrawReadouts(const rt::LiveFrame& f, bool developer) {
  const sim::ProcedureSummary& p = f.out.procedure;
  ImGui::Text("time %.1f s   fluoroscopy %.1f s%s   cine runs %d", f.out.time, p.fluoro_s, p.fluoro_on ? " (ON)" : "",
              p.cine_runs);
  if (p.contrast_limit_mL > 0) {
    const bool near = p.contrast_mL >= 0.8 * p.contrast_limit_mL;
    ImGui::TextColored(near ? kAmber : ImGui::GetStyleColorVec4(ImGuiCol_Text), "contrast %.1f / %.0f mL%s", p.contrast_mL,
                       p.contrast_limit_mL, p.injecting ? " (injecting)" : "");
  } else {
    ImGui::Text("contrast %.1f mL (no limit)%s", p.contrast_mL, p.injecting ? " (injecting)" : "");
  }
  ImGui::Text("dose: air kerma %.2f mGy   DAP %.3f Gy*cm2", p.air_kerma_mGy, p.dap_Gy_cm2);
  ImGui::Text("C-arm %s %.0f  %s %.0f", p.lao_deg >= 0 ? "LAO" : "RAO", std::fabs(p.lao_deg), p.cra_deg >= 0 ? "CRA" : "CAU",
              std::fabs(p.cra_deg));
  if (developer)
    ImGui::Text("nodes %d   contacts %d   largest wall force %.3f N", f.out.nodes, f.out.contacts, f.out.max_wall_force);
}

void LivePanel::DrawEvents(const rt::LiveFrame& f) {
  const int64_t n = std::min<int64_t>(f.event_total, rt::LiveFrame::kEventRing);
  if (n == 0) ImGui::TextDisabled("no events yet");
  for (int64_t i = f.event_total - 1; i >= f.event_total - n; --i) {
    const sim::Event& e = f.events[i % rt::LiveFrame::kEventRing];
    const bool red = e.kind == sim::EventKind::Rupture || e.kind == sim::EventKind::ContrastLimit ||
                     e.kind == sim::EventKind::Dissection;
    const bool amber = e.kind == sim::EventKind::WallForceWarning || e.kind == sim::EventKind::DeepIntubation ||
                       e.kind == sim::EventKind::ContrastWarning ||
                       e.kind == sim::EventKind::InjectionRefused || e.kind == sim::EventKind::ImagingRefused;
    const ImVec4 c = red ? kRed : amber ? kAmber : kGrey;
    // wrapped to the panel, so nothing of what happened is cut off
    char where[96] = "", force[32] = "";
    if (e.instrument >= 0) std::snprintf(where, sizeof where, "  slot %d", e.instrument + 1);
    if (e.segment >= 0) std::snprintf(where + std::strlen(where), sizeof where - std::strlen(where), "  %s", Segment(e.segment));
    if (e.force > 0) std::snprintf(force, sizeof force, "  %.3f N", e.force);
    ImGui::PushStyleColor(ImGuiCol_Text, c);
    ImGui::TextWrapped("%.2f s  %s%s%s%s%s", e.time, sim::EventKindName(e.kind), where, force, *e.detail ? "  " : "", e.detail);
    ImGui::PopStyleColor();
  }
}

void LivePanel::DrawStatus(const rt::LiveFrame& f) {
  const rt::LoopStats& s = f.stats;
  ImGui::Text("loop: step %lld, wall %.1f s, late wakes %lld, dropped %lld, max step %.2f ms%s", (long long)f.step, f.wall_s,
              (long long)s.late_wakes, (long long)s.dropped, 1e-6 * s.max_step_ns, s.fifo ? ", SCHED_FIFO" : "");
  if (f.link[0]) ImGui::TextWrapped("%s", f.link);
}

// [SECTION] balloons and stents

namespace {
// the instrument a balloon or stent button acts on (sim/instrument_io.h's rule): the selected one, else the first
template <class Pred>
int TherapySlot(int selected, Pred ok) {
  if (selected >= 0 && selected < sim::kMaxInstruments && ok(selected)) return selected;
  for (int k = 0; k < sim::kMaxInstruments; ++k)
    if (ok(k)) return k;
  return -1;
}
// red, wrapped to the panel (what happened can be long)
void RedWrapped(const char* fmt, ...) {
  char buf[320];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  ImGui::PushStyleColor(ImGuiCol_Text, kRed);
  ImGui::TextWrapped("%s", buf);
  ImGui::PopStyleColor();
}
// the newest event of a kind on a slot in the frame's ring (null: none there)
const sim::Event* Newest(const rt::LiveFrame& f, sim::EventKind kind, int slot) {
  const int64_t n = std::min<int64_t>(f.event_total, rt::LiveFrame::kEventRing);
  for (int64_t i = f.event_total - 1; i >= f.event_total - n; --i) {
    const sim::Event& e = f.events[i % rt::LiveFrame::kEventRing];
    if (e.kind == kind && (slot < 0 || e.instrument == slot)) return &e;
  }
  return nullptr;
}
}  // namespace

int LivePanel::DrawTherapy(const rt::LiveFrame& f, const sim::World& world, int selected, float& target_atm,
                           const char* note) {
  const sim::TherapyState& t = world.procedure().therapy();
  const auto has_balloon = [&](int k) {
    const sim::InstrumentState& s = f.out.instrument[k];
    return s.present && s.device && s.device->balloon_diameter_mm > 0;
  };
  const auto sheathed = [&](int k) {
    const sim::InstrumentState& s = f.out.instrument[k];
    return s.present && s.device &&
           (s.device->stent_type == sim::StentType::SelfExpanding || s.device->stent_type == sim::StentType::FlowDiverter);
  };
  const int bk = TherapySlot(selected, has_balloon);
  if (bk >= 0) {
    const sim::DeviceDesc& d = *f.out.instrument[bk].device;
    const sim::BalloonState& b = t.balloon[bk];
    if (target_device_ != &d) {  // a new balloon: its nominal pressure; its events from now on
      target_device_ = &d;
      device_since_ = f.out.time;
      target_atm = static_cast<float>(d.nominal_atm);
    }
    const bool be = d.stent_type == sim::StentType::BalloonExpandable;
    ImGui::Text("%s %s (slot %d): %.2f mm x %.0f mm, nominal %.0f atm, rated burst %.0f atm", be ? "stent balloon" : "balloon",
                d.id.c_str(), bk + 1, d.balloon_diameter_mm, d.balloon_length_mm, d.nominal_atm, d.rated_burst_atm);
    // the target slider with the chart's marks: nominal (green) and rated burst (red)
    // while a command inflates it, the target shows the pressure being applied (a script's or the
    // hands'); once it holds (B released mid-way, the indeflator locked) the panel keeps its own
    if (b.active && !b.deflating && b.rate_atm_s > 0 && b.target_atm > 0) target_atm = static_cast<float>(b.target_atm);
    const float hi = static_cast<float>(std::min(40.0, std::ceil(1.3 * d.rated_burst_atm)));
    const float frame_w = ImGui::GetContentRegionAvail().x - 90;  // the slider's frame (its item rect has the label too)
    ImGui::SetNextItemWidth(frame_w);
    ImGui::SliderFloat("target", &target_atm, 1, hi, "%.1f atm");
    target_atm = std::clamp(target_atm, 1.0f, hi);
    const ImVec2 a = ImGui::GetItemRectMin(), z(a.x + frame_w, ImGui::GetItemRectMax().y);
    const float grab = ImGui::GetStyle().GrabMinSize * 0.5f + 2;  // ImGui 1.86's slider: 2 px padding, then the grab
    const auto x_at = [&](double atm) { return a.x + grab + float((atm - 1) / (hi - 1)) * (z.x - a.x - 2 * grab); };
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddLine(ImVec2(x_at(d.nominal_atm), a.y), ImVec2(x_at(d.nominal_atm), z.y), IM_COL32(80, 220, 80, 255), 2);
    dl->AddLine(ImVec2(x_at(d.rated_burst_atm), a.y), ImVec2(x_at(d.rated_burst_atm), z.y), IM_COL32(255, 70, 60, 255), 2);
    ImGui::TextColored(ImVec4(0.4f, 0.9f, 0.4f, 1), "| nominal %.0f", d.nominal_atm);
    ImGui::SameLine();
    ImGui::TextColored(kRed, "| rated burst %.0f atm", d.rated_burst_atm);
    if (target_atm > d.rated_burst_atm) {
      ImGui::SameLine();
      ImGui::TextColored(kAmber, "target above the rated burst pressure");
    }
    // the pressure now and the diameter reached
    const double p = b.active ? b.pressure_atm : 0;
    char over[96];
    std::snprintf(over, sizeof over, "%.1f atm%s", p, b.deflating ? " (deflating)" : b.rate_atm_s > 0 ? " (rising)" : "");
    ImGui::ProgressBar(static_cast<float>(p / hi), ImVec2(-90, 0), over);
    ImGui::SameLine();
    ImGui::TextUnformatted("pressure");
    const int mid = b.points / 2;
    if (b.points > 0 && (!b.active || b.chart_diameter <= 0)) {
      // deflated: folded on its shaft (no chart diameter to show), what it left behind
      ImGui::Text("deflated   reached at its centre %.2f mm   vessel there %.2f mm", b.reach_d[mid] * 1e3, 2e3 * b.ref_r[mid]);
    } else if (b.points > 0) {
      ImGui::Text("chart diameter %.2f mm   reached at its centre %.2f mm   vessel there %.2f mm", b.chart_diameter * 1e3,
                  b.reach_d[mid] * 1e3, 2e3 * b.ref_r[mid]);
    } else if (!b.burst) {
      ImGui::TextDisabled("not inflated yet (B held inflates at the settings' rate, N deflates)");
    }
    if (const sim::Event* e = Newest(f, sim::EventKind::BalloonInflated, bk); e && e->time >= device_since_)
      ImGui::Text("inflated at %.1f s: %.2f mm", e->time, e->value);
    if (b.burst) {
      const sim::Event* e = Newest(f, sim::EventKind::BalloonBurst, bk);
      RedWrapped("BALLOON BURST%s%.1f atm: above %.2f x its rated burst pressure (%.0f atm); it cannot be inflated again",
                         e ? " at " : " ", e ? e->value : 0.0, world.procedure().therapy_desc().burst_factor, d.rated_burst_atm);
    }
    if (const sim::Event* e = Newest(f, sim::EventKind::Dissection, -1))
      RedWrapped("DISSECTION at %.1f s (NHLBI type %c) in %s: the balloon oversized the vessel (chart : reference %.2f)",
                         e->time, e->value >= 2 ? 'C' : 'B', Segment(e->segment), b.max_ratio);
    if (const sim::Event* e = Newest(f, sim::EventKind::Perforation, -1))
      RedWrapped("PERFORATION at %.1f s in %s: chart : reference %.2f, contrast leaks there", e->time,
                         Segment(e->segment), e->value);
    if (f.out.procedure.dissections > 0)
      ImGui::TextColored(kRed, "dissections in this run: %d", f.out.procedure.dissections);
  } else {
    target_device_ = nullptr;
  }
  const int sk = TherapySlot(selected, sheathed);
  if (sk >= 0) {
    const sim::DeviceDesc& d = *f.out.instrument[sk].device;
    const double len = d.stent_length_mm;
    ImGui::Text("%s %s (slot %d): %.1f x %.0f mm", d.stent_type == sim::StentType::FlowDiverter ? "flow diverter" : "self-expanding stent",
                d.id.c_str(), sk + 1, d.stent_diameter_mm, len);
    char over[64];
    std::snprintf(over, sizeof over, "%.1f / %.0f mm unsheathed%s", t.unsheathed[sk] * 1e3, len, t.released[sk] ? ": out" : "");
    ImGui::ProgressBar(static_cast<float>(std::min(1.0, t.unsheathed[sk] * 1e3 / len)), ImVec2(-90, 0), over);
    ImGui::SameLine();
    ImGui::TextUnformatted(t.unsheathe_speed[sk] > 0 ? "sheath moving" : "sheath (U)");
  }
  if (note && *note) ImGui::TextColored(kAmber, "refused: %s", note);
  // the stents on the wall (and a balloon-expandable one on its inflated balloon)
  const auto stents = world.procedure().stents();
  if (!stents.empty() && ImGui::BeginTable("stents", 9, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                                                           ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollX,
                                           ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * (1.6f + stents.size())))) {
    for (const char* h : {"stent", "state", "diam mm", "length mm", "coverage", "prox margin mm", "dist margin mm",
                          "residual", "stent : artery"})
      ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const sim::StentRecord& s : stents) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(s.device ? s.device->id.c_str() : "?");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(s.deployed ? "deployed" : "expanding");
      ImGui::TableNextColumn();
      double dia = s.diameter;
      if (!s.deployed && s.points > 0) {  // on its balloon: as far as it has opened
        dia = 0;
        for (int i = 0; i < s.points; ++i) dia += 2 * s.r[i] / s.points;
      }
      ImGui::Text("%.2f", dia * 1e3);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f", s.length * 1e3);
      if (s.lesion < 0 || !s.deployed) {
        ImGui::TableNextColumn();
        ImGui::TextDisabled(s.lesion < 0 ? "no lesion" : "-");
        continue;
      }
      ImGui::TableNextColumn();
      ImGui::TextColored(s.coverage < 0.999 ? kRed : ImGui::GetStyleColorVec4(ImGuiCol_Text), "%.0f %%", 100 * s.coverage);
      ImGui::TableNextColumn();
      ImGui::TextColored(s.proximal_margin < 0 ? kRed : ImGui::GetStyleColorVec4(ImGuiCol_Text), "%.1f", s.proximal_margin * 1e3);
      ImGui::TableNextColumn();
      ImGui::TextColored(s.distal_margin < 0 ? kRed : ImGui::GetStyleColorVec4(ImGuiCol_Text), "%.1f", s.distal_margin * 1e3);
      ImGui::TableNextColumn();
      ImGui::TextColored(s.residual_stenosis > 20 ? kAmber : ImGui::GetStyleColorVec4(ImGuiCol_Text), "%.0f %%", s.residual_stenosis);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f%s", s.stent_artery_ratio, s.malapposed > 0 ? " malapposed" : "");
    }
    ImGui::EndTable();
  }
  return bk;
}

}  // namespace app
