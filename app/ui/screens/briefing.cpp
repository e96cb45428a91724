// The briefing: the clinical case, where it starts (the instruments in place), the patient (weight,
// creatinine and the contrast maximum that follows), the objectives in order, the devices on the
// tray, the limits, how it is scored (the rubric's metrics with target and limit in plain words),
// and Start.
#include <imgui.h>

#include <cstdio>

#include "assess/metrics.h"
#include "sim/procedure.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

/// A metric's plain words ("fluoroscopy time"); objective times read "time to engage_lm".
std::string MetricWords(const std::string& metric) {
  if (const assess::MetricInfo* m = assess::FindMetric(metric)) return m->words;
  if (metric.starts_with("time_to_") && metric.ends_with("_s")) return "time to " + metric.substr(8, metric.size() - 10);
  return metric;
}

/// A metric's unit ("s", "mL", ...), "" when it has none.
std::string MetricUnit(const std::string& metric) {
  if (const assess::MetricInfo* m = assess::FindMetric(metric)) return m->unit;
  if (metric.starts_with("time_to_")) return "s";
  return "";
}

static std::string Segments(const std::vector<std::string>& s, const char* last) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) out += (i ? (i + 1 == s.size() ? last : ", ") : "") + s[i];
  return out;
}

// what must not have happened yet when an image objective's shot starts (its `before`: another
// objective of the exercise), as the trainee says it: "the wire's tip reaches the LAD proximal"
static std::string EventWords(const assess::ObjectiveDesc& o) {
  std::string w = "the ";
  switch (o.kind) {
    case assess::ObjectiveKind::Reach:
      w.append(o.instrument.empty() ? "instrument" : o.instrument).append("'s tip reaches the ").append(Segments(o.segments, " or "));
      break;
    case assess::ObjectiveKind::Engage: w.append(Segments(o.segments, " or ")).append(" is engaged"); break;
    case assess::ObjectiveKind::Image: w.append("shot of the ").append(Segments(o.segments, " and ")); break;
    case assess::ObjectiveKind::Cross: w.append("wire crosses the lesion ").append(o.lesion); break;
    case assess::ObjectiveKind::Flap: w.append("dissection flap is covered"); break;
    case assess::ObjectiveKind::Stent: w = "a stent is deployed on " + o.lesion; break;
  }
  return w;
}

static std::string ObjectiveWords(const assess::Exercise& x, const assess::ObjectiveDesc& o) {
  const std::string segs = Segments(o.segments, " and ");
  char b[512];
  switch (o.kind) {
    case assess::ObjectiveKind::Reach:
      std::snprintf(b, sizeof b, "bring the %s's tip to the %s", o.instrument.empty() ? "instrument" : o.instrument.c_str(), segs.c_str());
      break;
    case assess::ObjectiveKind::Engage:
      std::snprintf(b, sizeof b, "engage the %s with the %s and hold it %.0f s", segs.c_str(),
                    o.instrument.empty() ? "catheter" : o.instrument.c_str(), o.hold_s);
      break;
    case assess::ObjectiveKind::Image: {
      // a `before` makes the shot a roadmap: it must start before that other objective is met
      std::string before;
      for (const assess::ObjectiveDesc& other : x.objectives)
        if (!o.before.empty() && other.id == o.before) before = ", before " + EventWords(other) + " (a roadmap)";
      std::snprintf(b, sizeof b, "image the %s in %s (within %.0f deg)%s%s%s", segs.c_str(), o.view.c_str(), o.tolerance_deg,
                    o.from.empty() ? "" : (", injected from the " + Segments(o.from, " or ")).c_str(),
                    o.when == assess::ObjectiveDesc::When::BeforeTherapy ? ", before the first inflation"
                    : o.when == assess::ObjectiveDesc::When::AfterStent  ? ", after the stent is deployed"
                                                                          : "",
                    before.c_str());
      break;
    }
    case assess::ObjectiveKind::Cross:
      std::snprintf(b, sizeof b, "cross the lesion %s with the wire", o.lesion.c_str());
      break;
    case assess::ObjectiveKind::Flap:
      std::snprintf(b, sizeof b, "cover the dissection flap with a stent, both its ends");
      break;
    case assess::ObjectiveKind::Stent:
      std::snprintf(b, sizeof b, "deploy a stent on %s covering %.0f %% of it", o.lesion.c_str(), o.coverage_pct);
      break;
  }
  return b;
}

namespace {

// the left column: the case, where it starts, the patient, the objectives, the tray
void DrawCaseColumn(const assess::Exercise& x, float col) {
  ImGui::BeginChild("case", ImVec2(col - 8, -88), false);
  ImGui::TextUnformatted("The case");
  ImGui::PushTextWrapPos(col - 24);
  ImGui::TextWrapped("%s", x.briefing.c_str());
  ImGui::PopTextWrapPos();
  ImGui::Spacing();
  // the start state every attempt begins from (the exercise file's $.start)
  ImGui::TextUnformatted("Where it starts");
  if (x.start.empty()) ImGui::BulletText("nothing inserted: every instrument enters at the access sheath");
  for (const assess::StartInstrument& s : x.start)
    ImGui::BulletText("%s: %s, its tip %.0f mm into the %s", s.name.c_str(), s.device.c_str(), s.depth_mm, s.segment.c_str());
  for (const assess::StartFlap& f : x.start_flaps)
    ImGui::BulletText("a type %s dissection flap in the %s, %.0f mm long", f.type_c ? "C" : "B", f.segment.c_str(), f.length_mm);
  ImGui::Spacing();
  ImGui::TextUnformatted("The patient");
  ImGui::PushTextWrapPos(col - 24);
  ImGui::BulletText("weight %.0f kg, creatinine %.1f mg/dL", x.patient_weight_kg, x.creatinine_mg_dL);
  auto macd = sim::MacdLimit_mL(x.patient_weight_kg, x.creatinine_mg_dL);
  if (macd) {
    const double limit = x.limits.contrast_mL > 0 && (!x.limits.macd || x.limits.contrast_mL < *macd) ? x.limits.contrast_mL : *macd;
    ImGui::Bullet();
    ImGui::TextWrapped("contrast maximum %.0f mL (the patient's MACD, 5 mL x %.0f kg / %.1f mg/dL capped at 300, is %.0f mL%s)",
                       limit, x.patient_weight_kg, x.creatinine_mg_dL, *macd, limit < *macd ? "; this exercise allows less" : "");
  } else if (x.limits.contrast_mL > 0) {
    ImGui::BulletText("contrast maximum %.0f mL", x.limits.contrast_mL);
  }
  ImGui::PopTextWrapPos();
  ImGui::Spacing();
  ImGui::TextUnformatted("Objectives, in order");
  ImGui::PushTextWrapPos(col - 24);  // wrapped to the column: a roadmap's conditions are never cut off
  ImGui::Indent();  // a wrapped objective's lines under its number, not at the column's edge
  for (size_t i = 0; i < x.objectives.size(); ++i)
    ImGui::TextWrapped("%zu. %s%s", i + 1, ObjectiveWords(x, x.objectives[i]).c_str(), x.objectives[i].required ? "" : " (optional)");
  ImGui::Unindent();
  ImGui::PopTextWrapPos();
  ImGui::Spacing();
  ImGui::TextUnformatted("Devices on the tray");
  for (const std::string& d : x.devices) ImGui::BulletText("%s", d.c_str());
  ImGui::EndChild();
}

// the right column: limits, how it is scored, critical errors, the hints' costs
void DrawScoringColumn(const assess::Exercise& x) {
  ImGui::BeginChild("scoring", ImVec2(0, -88), true);
  ImGui::TextUnformatted("Limits");
  if (x.limits.injections) ImGui::BulletText("at most %d injections", x.limits.injections);
  if (x.limits.fluoro_s) ImGui::BulletText("fluoroscopy at most %.0f s", x.limits.fluoro_s);
  if (x.limits.procedure_s) ImGui::BulletText("the procedure ends at %.0f s", x.limits.procedure_s);
  ImGui::Spacing();
  ImGui::Text("How it is scored: pass at %.0f of 100, every required objective met, no critical error", x.rubric.pass_mark);
  double total = 0;
  for (const auto& m : x.rubric.metrics) total += m.weight;
  for (const auto& m : x.rubric.metrics) {
    const std::string u = MetricUnit(m.metric).empty() ? "" : " " + MetricUnit(m.metric);
    ImGui::Bullet();  // wrapped in the column: a metric's critical clause is never cut off
    ImGui::TextWrapped("%s: full %.0f points at %g%s or less, none at %g%s or more%s", MetricWords(m.metric).c_str(),
                      total > 0 ? 100 * m.weight / total : 0, m.target, u.c_str(), m.limit, u.c_str(),
                      m.critical.empty() ? "" : (" (past it: " + m.critical + ", a fail)").c_str());
  }
  ImGui::Spacing();
  ImGui::TextUnformatted("Critical errors (any one fails the attempt)");
  std::string crit;
  for (const auto& c : x.rubric.critical) crit += (crit.empty() ? "" : ", ") + c;
  ImGui::TextWrapped("%s", crit.c_str());
  if (!x.hints.empty()) {
    ImGui::Spacing();
    std::string costs;
    for (const assess::Hint& h : x.hints) {
      char b[32];
      std::snprintf(b, sizeof b, "%s%g", costs.empty() ? "" : ", ", h.cost_points);
      costs += b;
    }
    ImGui::TextWrapped("Hints: %zu, shown on request during the exercise; each taken costs its points off the score (%s)",
                       x.hints.size(), costs.c_str());
  }
  ImGui::EndChild();
}

// the bar under the columns: what drives the attempt, Start (or practice, or locked), Back
void DrawStartBar(AppState& app, Router& go, const assess::Exercise& x) {
  // the unlock rules (the store enforces them for every path; the screen says so first): a
  // trainee's locked exercise cannot start, a staff member's starts as practice
  std::string locked;
  if (app.progress && go.actor && app.progress->trainee == go.actor->name) locked = assess::LockedRule(*app.progress, x.id);
  const bool trainee = go.actor && go.actor->role == assess::Role::Trainee;
  // what drives the attempt (stored with it): the hands at the keyboard, mouse and gamepad, or the
  // instrument tracker over UDP
  ImGui::AlignTextToFramePadding();
  ImGui::TextUnformatted("Drive with:");
  ImGui::SameLine();
  ImGui::PushStyleColor(ImGuiCol_Button, !app.use_tracker ? ImVec4(0.2f, 0.45f, 0.75f, 1) : ImGui::GetStyleColorVec4(ImGuiCol_Button));
  if (ui::Button("Keyboard, mouse, gamepad")) app.use_tracker = false;
  ImGui::PopStyleColor();
  ImGui::SameLine();
  ImGui::PushStyleColor(ImGuiCol_Button, app.use_tracker ? ImVec4(0.2f, 0.45f, 0.75f, 1) : ImGui::GetStyleColorVec4(ImGuiCol_Button));
  if (ui::Button("Instrument tracker")) app.use_tracker = true;
  ImGui::PopStyleColor();
  ImGui::SameLine();
  if (app.use_tracker)
    ui::ColoredText(ui::kMuted, "the tracker moves the instruments (UDP port %d; the simulation waits until it connects)",
                    app.options.tracker_port);
  else
    ui::ColoredText(ui::kMuted, "the keys move the selected instrument (H shows them); a gamepad is used once it moves");
  if (ui::Button(locked.empty() || trainee ? "Start" : "Start as practice", locked.empty() || !trainee, ImVec2(160, 36))) {
    go.open_exercise = x.id;
    go.Push({Screen::Exercise, x.id});
  }
  ImGui::SameLine();
  if (ui::Button("Back to home", true, ImVec2(160, 36))) go.Pop();
  if (!locked.empty()) {
    ImGui::SameLine();
    ui::ColoredText(ui::kAmber, trainee ? "%s" : "%s (your attempt is stored as practice, never counted)", locked.c_str());
  }
}

}  // namespace

void DrawBriefing(AppState& app, Router& go) {
  const ExerciseCard* card = app.Card(go.top().exercise);
  BeginScreen("briefing");
  if (!card || !card->entry) {
    ui::ColoredText(ui::kRed, "The exercise '%s' is unavailable: %s", go.top().exercise.c_str(),
                    card ? card->problem.c_str() : "no exercise file has this id");
    if (ui::Button("Back to home")) go.Pop();
    EndScreen();
    return;
  }
  const assess::Exercise& x = card->entry->exercise;
  ImGui::SetWindowFontScale(1.5f);
  ImGui::TextUnformatted(x.title.c_str());
  ImGui::SetWindowFontScale(1.0f);
  ui::ColoredText(ui::kMuted, "%s, version %d, anatomy %s%s%s", x.id.c_str(), x.version, x.anatomy.c_str(),
                  x.preset.empty() ? "" : ", lesion ", x.preset.c_str());
  ImGui::Separator();
  const float col = ImGui::GetContentRegionAvail().x * 0.5f;
  DrawCaseColumn(x, col);
  ImGui::SameLine();
  DrawScoringColumn(x);
  DrawStartBar(app, go, x);
  EndScreen();
}

}  // namespace app
