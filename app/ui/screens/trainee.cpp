// One trainee's page for their instructor (or a director): where they are in the curriculum, every
// attempt (exercise, date, score, pass, the debrief's reason, fluoroscopy and contrast; each opens
// the debrief screen), and per exercise the learning curve (score against attempt number, the pass
// mark, the expert benchmark, the running mean) beside fluoroscopy time and contrast per attempt
// against the expert's. Store::ListAttempts applies the access rules: another instructor's
// trainee is refused there, and the refusal is the page.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "assess/report.h"
#include "ui/screens/plots.h"
#include "ui/screens/screens.h"
#include "ui/screens/staff.h"
#include "ui/screens/widgets.h"

namespace app {
namespace {

void Load(AppState& app, const assess::Actor& actor, const std::string& trainee) {
  assess::Store* store = &*app.store;
  app.Start("Reading " + trainee + "'s attempts", [store, actor, trainee]() -> std::function<void(AppState&, Router&)> {
    TraineeView v;
    v.trainee = trainee;
    v.loaded = true;
    if (auto st = store->MayReview(actor); !st) v.problem = st.error().message;
    assess::AttemptFilter f;
    f.trainee = trainee;
    auto rows = v.problem.empty() ? store->ListAttempts(actor, f) : sim::Result<std::vector<assess::AttemptRow>>(std::vector<assess::AttemptRow>{});
    if (!rows) v.problem = rows.error().message;
    auto ex = v.problem.empty() ? store->ListExercises(actor) : sim::Result<std::vector<assess::ExerciseDesc>>(std::vector<assess::ExerciseDesc>{});
    if (!ex) v.problem = ex.error().message;
    if (v.problem.empty()) {
      auto p = assess::ReadProgress(*store, actor, trainee);
      if (!p) v.problem = p.error().message;
      else v.progress = std::move(*p);
      v.attempts = std::move(*rows);
      v.curves = assess::TraineeCurves(v.attempts, *ex);
      auto jig = store->ListJigsawResults(actor, trainee);
      if (!jig) v.problem = jig.error().message;
      else v.jigsaw = assess::BestJigsawResults(*jig);
    }
    return [v = std::move(v)](AppState& app, Router&) mutable { Staff(app).trainee = std::move(v); };
  });
}

void DrawStanding(const TraineeView& v) {
  if (!v.progress) return;
  for (const assess::TrackProgress& t : v.progress->tracks) {
    int attempts = 0;
    for (const auto& s : t.stages)
      for (const auto& e : s.exercises) attempts += e.attempts;
    if (attempts == 0) continue;
    ImGui::Text("%s:", t.title.c_str());
    ImGui::SameLine();
    if (t.proficient) ui::ColoredText(ui::kAmber, "proficient");
    else ImGui::Text("%d of %zu stages passed%s%s", t.stages_passed, t.stages.size(), t.current.empty() ? "" : "; now at ",
                     t.current.c_str());
  }
  // the anatomy jigsaw (the trainee's home shows the same)
  if (v.jigsaw.empty()) {
    ui::ColoredText(ui::kMuted, "Anatomy jigsaw: no games yet.");
    return;
  }
  ImGui::TextUnformatted("Anatomy jigsaw:");
  for (const assess::JigsawBest& b : v.jigsaw) {
    ImGui::SameLine();
    ImGui::Text("%s %s: best %.0f (level %d, %d wrong, %d hints), %d %s;", b.region.c_str(), b.mode.c_str(), b.best.score,
                b.best.level, b.best.wrong, b.best.hints, b.games, b.games == 1 ? "game" : "games");
  }
}

void DrawAttempts(AppState& app, Router& go, const TraineeView& v) {
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH | ImGuiTableFlags_SizingFixedFit |
                                ImGuiTableFlags_ScrollY;
  if (!ImGui::BeginTable("attempts", 9, flags, ImVec2(0, ImGui::GetContentRegionAvail().y))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  for (const char* h : {"", "exercise", "date", "driven by", "score", "result", "fluoro (s)", "contrast (mL)", "reason"})
    ImGui::TableSetupColumn(h, h[0] == 'r' && h[1] == 'e' && h[2] == 'a' ? ImGuiTableColumnFlags_WidthStretch : 0);
  ImGui::TableHeadersRow();
  for (auto it = v.attempts.rbegin(); it != v.attempts.rend(); ++it) {  // newest first
    const assess::AttemptRow& a = *it;
    ImGui::PushID(static_cast<int>(a.id));
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    if (ui::SmallButton(("attempt " + std::to_string(a.id)).c_str())) GoDebrief(app, go, a.id);
    ImGui::SameLine();
    if (ui::SmallButton(("replay##" + std::to_string(a.id)).c_str())) OpenPlayer(app, go, a.id);
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(a.exercise_id.c_str());
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(assess::FormatDate(a.start_ms).c_str());
    ImGui::TableNextColumn();
    // how it was driven; a script's, ui-drive's or practice attempt is shown, never counted
    if (a.counts()) ImGui::TextUnformatted(assess::AttemptDriverName(a.driver));
    else ui::ColoredText(ui::kAmber, "%s%s (not counted)", assess::AttemptDriverName(a.driver), a.practice ? ", practice" : "");
    ImGui::TableNextColumn();
    const bool complete = a.status == assess::AttemptStatus::Complete;
    if (complete) ImGui::Text("%.0f", a.score);
    else ui::ColoredText(ui::kMuted, "-");
    ImGui::TableNextColumn();
    if (!complete) ui::ColoredText(ui::kMuted, "%s", assess::AttemptStatusName(a.status));
    else ui::ColoredText(a.pass ? ui::kGreen : ui::kRed, a.pass ? "pass" : "fail");
    ImGui::TableNextColumn();
    if (a.fluoro_s >= 0) ImGui::Text("%.0f", a.fluoro_s);
    ImGui::TableNextColumn();
    if (a.contrast_mL >= 0) ImGui::Text("%.0f", a.contrast_mL);
    ImGui::TableNextColumn();
    if (a.critical > 0) ui::ColoredText(ui::kRed, "%d critical error%s. ", a.critical, a.critical > 1 ? "s" : "");
    if (a.critical > 0 && !a.reason.empty()) ImGui::SameLine(0, 0);
    if (!a.reason.empty()) ImGui::TextUnformatted(a.reason.c_str());
    else if (complete) {
      double mark = -1;
      for (const assess::ExerciseCurve& c : v.curves)
        if (c.exercise_id == a.exercise_id) mark = c.pass_score;
      if (a.pass) ui::ColoredText(ui::kMuted, "passed");
      else if (mark >= 0) ui::ColoredText(ui::kMuted, "below the pass mark %.0f", mark);
      else ui::ColoredText(ui::kMuted, "below the pass mark");
    } else {
      ui::ColoredText(ui::kMuted, "does not count");
    }
    ImGui::PopID();
  }
  ImGui::EndTable();
}

std::vector<double> Numbers(size_t n) {
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<double>(i + 1);
  return x;
}

// a metric per attempt with the expert's value as a line
void MetricPlot(const assess::ExerciseCurve& c, const std::vector<double>& values, double expert, const char* title,
                const char* y_label, ImU32 colour, float w) {
  const std::vector<double> x = Numbers(values.size());
  double top = expert > 0 ? expert * 1.5 : 1;
  for (double v : values) top = std::max(top, v * 1.1);
  ui::Plot p(title, "attempt number at this exercise", y_label, 0.5, values.size() + 0.5, 0, top, ImVec2(w, 210));
  if (expert > 0) p.HLine(expert, ui::Rgb(120, 200, 120), "expert", true);
  p.Line(x, values, colour);
  p.Dots(x, values, colour);
}

void DrawCurves(const TraineeView& v) {
  const float w = (ImGui::GetContentRegionAvail().x - 20) / 3;
  for (const assess::ExerciseCurve& c : v.curves) {
    ImGui::PushID(c.exercise_id.c_str());
    ImGui::Spacing();
    ImGui::Text("%s", c.title.c_str());
    ImGui::SameLine();
    ui::ColoredText(ui::kMuted, "(%s): %zu complete attempts", c.exercise_id.c_str(), c.score.size());
    const std::vector<double> x = Numbers(c.score.size());
    {
      ui::Plot p("Learning curve", "attempt number at this exercise", "score (points of 100)", 0.5, c.score.size() + 0.5, 0,
                 100, ImVec2(w, 210));
      p.Legend("score", ui::Rgb(90, 160, 240));
      p.Legend("running mean of " + std::to_string(assess::kRunningMean), ui::Rgb(230, 230, 230));
      p.HLine(c.pass_score, ui::Rgb(240, 150, 60), "pass mark " + std::to_string(static_cast<int>(c.pass_score)), true);
      p.HLine(c.expert_score, ui::Rgb(120, 200, 120), "expert " + std::to_string(static_cast<int>(c.expert_score)), true);
      p.Line(x, c.running_mean, ui::Rgb(230, 230, 230), 2.0f);
      p.Dots(x, c.score, ui::Rgb(90, 160, 240), 3.0f);
    }
    ImGui::SameLine();
    MetricPlot(c, c.fluoro_s, c.expert_fluoro_s, "Fluoroscopy time", "fluoroscopy (s)", ui::Rgb(90, 160, 240), w);
    ImGui::SameLine();
    MetricPlot(c, c.contrast_mL, c.expert_contrast_mL, "Contrast", "contrast (mL)", ui::Rgb(210, 110, 200), w);
    ImGui::PopID();
  }
}

}  // namespace

void OpenTrainee(AppState& app, Router& go, const std::string& trainee) {
  Staff(app).trainee = TraineeView{};
  Staff(app).trainee.trainee = trainee;
  Router::Entry e{Screen::Trainee};
  e.trainee = trainee;
  go.Push(e);
  Load(app, *go.actor, trainee);
}

void DrawTrainee(AppState& app, Router& go) {
  const std::string title = "Trainee " + go.top().trainee;
  if (!StaffHeader(app, go, title.c_str())) return;
  const TraineeView& v = Staff(app).trainee;
  if (!StaffShowing(v.loaded, v.problem, "Reading the attempts ...")) return;
  DrawStanding(v);
  if (v.attempts.empty()) {
    ui::ColoredText(ui::kMuted, "%s has no attempts yet.", v.trainee.c_str());
    EndScreen();
    return;
  }
  // two views of the attempts: the plots per exercise, or the list (each opens its debrief)
  TraineeView& m = Staff(app).trainee;
  if (ui::Button("Learning curves")) m.tab = 0;
  ImGui::SameLine();
  if (ui::Button("Attempts")) m.tab = 1;
  ImGui::Separator();
  if (m.tab == 0) {
    ImGui::BeginChild("curves");
    DrawCurves(v);
    ImGui::EndChild();
  } else {
    DrawAttempts(app, go, v);
  }
  EndScreen();
}

}  // namespace app
