#include "ui/live_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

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

void LivePanel::DrawInstruments(const rt::LiveFrame& f, int selected) {
  if (!ImGui::BeginTable("instruments", 7, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) return;
  ImGui::TableSetupColumn("slot");
  ImGui::TableSetupColumn("device");
  ImGui::TableSetupColumn("depth mm");
  ImGui::TableSetupColumn("roll deg");
  ImGui::TableSetupColumn("tip in");
  ImGui::TableSetupColumn("tip force N");
  ImGui::TableSetupColumn("feedback N / N*mm");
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
    ImGui::TableNextColumn();
    ImGui::Text("%+.3f  %+.2f", f.feedback.axial_N[k], f.feedback.torque_Nmm[k]);
  }
  ImGui::EndTable();
}

void LivePanel::DrawReadouts(const rt::LiveFrame& f) {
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
  ImGui::Text("air kerma %.2f mGy   DAP %.3f Gy*cm2   C-arm %s %.0f  %s %.0f", p.air_kerma_mGy, p.dap_Gy_cm2,
              p.lao_deg >= 0 ? "LAO" : "RAO", std::fabs(p.lao_deg), p.cra_deg >= 0 ? "CRA" : "CAU", std::fabs(p.cra_deg));
  ImGui::Text("nodes %d   contacts %d   largest wall force %.3f N", f.out.nodes, f.out.contacts, f.out.max_wall_force);
}

void LivePanel::DrawEvents(const rt::LiveFrame& f) {
  const int64_t n = std::min<int64_t>(f.event_total, rt::LiveFrame::kEventRing);
  if (n == 0) ImGui::TextDisabled("no events yet");
  for (int64_t i = f.event_total - 1; i >= f.event_total - n; --i) {
    const sim::Event& e = f.events[i % rt::LiveFrame::kEventRing];
    const bool red = e.kind == sim::EventKind::Rupture || e.kind == sim::EventKind::ContrastLimit;
    const bool amber = e.kind == sim::EventKind::WallForceWarning || e.kind == sim::EventKind::ContrastWarning ||
                       e.kind == sim::EventKind::InjectionRefused || e.kind == sim::EventKind::ImagingRefused;
    const ImVec4 c = red ? kRed : amber ? kAmber : kGrey;
    ImGui::TextColored(c, "%7.2f s  %s  slot %d  %s  %.3f N%s%s", e.time, sim::EventKindName(e.kind), e.instrument + 1,
                       Segment(e.segment), e.force, *e.detail ? "  " : "", e.detail);
  }
}

void LivePanel::DrawStatus(const rt::LiveFrame& f) {
  const rt::LoopStats& s = f.stats;
  ImGui::Text("loop: step %lld, wall %.1f s, late wakes %lld, dropped %lld, max step %.2f ms%s", (long long)f.step, f.wall_s,
              (long long)s.late_wakes, (long long)s.dropped, 1e-6 * s.max_step_ns, s.fifo ? ", SCHED_FIFO" : "");
  if (f.link[0]) ImGui::TextWrapped("%s", f.link);
}

}  // namespace app
