// The trainee's home: the curriculum map (tracks, their stages in order, each stage's exercises
// with their state, best and last score and the streak toward the rule), the recent attempts
// (each opens its debrief; one that does not count says how it was driven), the instructor's feedback, the jigsaw's best results, free practice
// and the atlas. It reads the progression function's answer (assess/progression.h) and never
// computes it.
#include <imgui.h>

#include <cctype>
#include <cstdio>
#include <ctime>

#include "assess/report.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {
namespace {

ImVec4 StateColour(assess::ProgressState s) {
  switch (s) {
    case assess::ProgressState::Locked: return ui::kMuted;
    case assess::ProgressState::Open: return ui::kBlue;
    case assess::ProgressState::Passed: return ui::kGreen;
    case assess::ProgressState::Proficient: return ui::kAmber;
  }
  return ui::kMuted;
}

// one exercise: its title (the button that opens its briefing), state, scores, streak
void DrawExerciseRow(AppState& app, Router& go, const assess::StageProgress& stage, const assess::ExerciseProgress& e) {
  ImGui::PushID(e.exercise_id.c_str());
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  const ExerciseCard* card = app.Card(e.exercise_id);
  const bool available = card && card->entry;
  if (!available || e.state == assess::ProgressState::Locked) {
    ImGui::AlignTextToFramePadding();
    ui::ColoredText(ui::kMuted, "  %s", e.title.c_str());
  } else if (ui::Button((e.title + "##" + e.exercise_id).c_str())) {
    go.Push({Screen::Briefing, e.exercise_id});
  }
  ImGui::TableNextColumn();
  ImGui::AlignTextToFramePadding();
  if (!available) ui::ColoredText(ui::kRed, "unavailable");
  else ui::ColoredText(StateColour(e.state), "%s", assess::ProgressStateName(e.state));
  ImGui::TableNextColumn();
  // counted attempts give the scores; a script's, ui-drive's or practice attempt is said apart below
  const int unfinished = e.attempts - e.complete - e.uncounted;
  if (e.has_score) ImGui::Text("best %.0f, last %.0f", e.best, e.last);
  else if (unfinished > 0) ui::ColoredText(ui::kMuted, "%d unfinished", unfinished);
  else ui::ColoredText(ui::kMuted, e.attempts ? "none counted" : "not tried yet");
  ImGui::TableNextColumn();
  if (e.state != assess::ProgressState::Locked)
    ImGui::Text("%d of %d in a row at %.0f+", std::min(e.streak, stage.streak_needed), stage.streak_needed, stage.streak_score);
  if (e.uncounted > 0) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ui::ColoredText(ui::kAmber, "    %d not counted (scripted or practice)", e.uncounted);
  }
  if (!available) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::PushTextWrapPos(ImGui::GetContentRegionMax().x);
    ui::ColoredText(ui::kRed, "    unavailable: %s", card ? card->problem.c_str() : "no exercise file with this id in the curricula folder");
    ImGui::PopTextWrapPos();
  }
  ImGui::PopID();
}

void DrawMap(AppState& app, Router& go) {
  const assess::Progress& p = *app.progress;
  if (p.tracks.empty()) ui::ColoredText(ui::kAmber, "No curriculum is registered in this database yet: ask your admin.");
  for (const assess::TrackProgress& t : p.tracks) {
    ImGui::Spacing();
    ImGui::SetWindowFontScale(1.25f);
    ImGui::Text("%s", t.title.c_str());
    ImGui::SetWindowFontScale(1.0f);
    ImGui::SameLine();
    if (t.proficient) ui::ColoredText(ui::kAmber, "  proficient");
    else ui::ColoredText(ui::kMuted, "  %d of %zu stages passed", t.stages_passed, t.stages.size());
    for (size_t i = 0; i < t.stages.size(); ++i) {
      const assess::StageProgress& s = t.stages[i];
      ImGui::Text("Stage %zu: %s", i + 1, s.title.c_str());
      ImGui::SameLine();
      ui::ColoredText(StateColour(s.state), " %s", assess::ProgressStateName(s.state));
      if (s.state == assess::ProgressState::Locked) {
        ImGui::Indent(16);
        if (s.waiting_sign_off) ui::ColoredText(ui::kAmber, "Locked: the passes are there; waiting for an instructor's sign-off");
        else ui::ColoredText(ui::kMuted, "Locked: %s", s.rule.c_str());
        ImGui::Unindent(16);
      }
      if (ImGui::BeginTable(s.stage_id.c_str(), 4, ImGuiTableFlags_SizingFixedFit)) {
        ImGui::TableSetupColumn("exercise", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableSetupColumn("state", ImGuiTableColumnFlags_WidthFixed, 90);
        ImGui::TableSetupColumn("scores", ImGuiTableColumnFlags_WidthFixed, 170);
        ImGui::TableSetupColumn("streak", ImGuiTableColumnFlags_WidthFixed, 180);
        for (const assess::ExerciseProgress& e : s.exercises) DrawExerciseRow(app, go, s, e);
        ImGui::EndTable();
      }
    }
    ImGui::Separator();
  }
}

std::string When(int64_t ms) {
  const time_t t = static_cast<time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M", &tm);
  return b;
}

void DrawRecent(AppState& app, Router& go) {
  ImGui::SetWindowFontScale(1.25f);
  ImGui::TextUnformatted("Recent attempts");
  ImGui::SetWindowFontScale(1.0f);
  if (app.recent.empty()) ui::ColoredText(ui::kMuted, "None yet: open a briefing and start.");
  for (const assess::AttemptRow& r : app.recent) {
    ImGui::PushID(static_cast<int>(r.id));
    ImGui::AlignTextToFramePadding();
    ImGui::Text("%s  %s", When(r.start_ms).c_str(), r.exercise_id.c_str());
    ImGui::SameLine(340);
    if (r.status == assess::AttemptStatus::Complete) {
      ui::ColoredText(r.pass ? ui::kGreen : ui::kRed, "%.0f %s", r.score, r.pass ? "pass" : "fail");
    } else {
      ui::ColoredText(ui::kMuted, "%s", assess::AttemptStatusName(r.status));
    }
    ImGui::SameLine(410);
    if (ui::Button(("Attempt " + std::to_string(r.id)).c_str())) GoDebrief(app, go, r.id);
    // a script's, ui-drive's or practice attempt is shown as such: it counts for nothing
    if (!r.counts())
      ui::ColoredText(ui::kAmber, "    driven by %s%s: not counted", assess::AttemptDriverName(r.driver), r.practice ? ", practice" : "");
    ImGui::PopID();
  }
  ImGui::Spacing();
  ImGui::Separator();
  ImGui::SetWindowFontScale(1.25f);
  ImGui::TextUnformatted("Feedback from your instructors");
  ImGui::SetWindowFontScale(1.0f);
  // offline: what follows is this trainer's copy, not the server's (assess::CachedReviewsNote)
  if (app.store && app.store->offline() && go.actor) {
    ImGui::PushTextWrapPos(ImGui::GetContentRegionMax().x);
    std::string note = assess::CachedReviewsNote(go.actor->name, app.reviews_cached_ms);
    note[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(note[0])));
    ui::ColoredText(ui::kAmber, "%s.", note.c_str());
    ImGui::PopTextWrapPos();
  }
  if (app.feedback.empty()) ui::ColoredText(ui::kMuted, "No feedback yet.");
  for (const assess::AttemptFeedback& f : app.feedback) {
    ImGui::PushID(&f);
    ui::ColoredText(ui::kMuted, "%s on attempt %lld (%s), %s:", f.feedback.author.c_str(), static_cast<long long>(f.attempt),
                    f.exercise_id.c_str(), assess::FormatDate(f.feedback.at_ms).c_str());
    if (f.feedback.replay_s >= 0) {
      char at[48];
      std::snprintf(at, sizeof at, "at %.1f s of the replay", f.feedback.replay_s);
      if (ui::Button(at)) OpenPlayer(app, go, f.attempt, f.feedback.replay_s);
      ImGui::SameLine();
    }
    ImGui::TextWrapped("%s", f.feedback.text.c_str());
    ImGui::PopID();
  }
  // the instructors' stage sign-offs (a stage rule with "sign_off" waits for one)
  bool any = false;
  for (const assess::TrackProgress& t : app.progress->tracks)
    for (const assess::StageProgress& s : t.stages)
      if (!s.signed_off_by.empty()) {
        if (!any) ImGui::Spacing(), ImGui::TextUnformatted("Sign-offs");
        any = true;
        ui::ColoredText(ui::kGreen, "%s signed off by %s, %s", s.title.c_str(), s.signed_off_by.c_str(),
                        assess::FormatDate(s.signed_off_ms).c_str());
      }
  // the anatomy jigsaw: best result per region and mode (assess::BestJigsawResults)
  ImGui::Spacing();
  ImGui::Separator();
  ImGui::SetWindowFontScale(1.25f);
  ImGui::TextUnformatted("Anatomy jigsaw");
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine();
  if (ui::Button("Jigsaw")) go.Push({Screen::Jigsaw});
  if (app.jigsaw_best.empty()) ui::ColoredText(ui::kMuted, "No games yet.");
  for (const assess::JigsawBest& b : app.jigsaw_best)
    ImGui::Text("%s %s: best %.0f (level %d, %.0f s), %d %s", b.region.c_str(), b.mode.c_str(), b.best.score, b.best.level,
                b.best.duration_s, b.games, b.games == 1 ? "game" : "games");
}

}  // namespace

void DrawHome(AppState& app, Router& go) {
  BeginScreen("home");
  if (!DrawHomeHeader(app, go, nullptr)) return;
  if (!app.progress) {
    ui::ColoredText(ui::kMuted, "Your progress is not loaded.");
    EndScreen();
    return;
  }
  const float right = 520;
  ImGui::BeginChild("map", ImVec2(ImGui::GetContentRegionAvail().x - right - 12, 0), false);
  ImGui::SetWindowFontScale(1.25f);
  ImGui::TextUnformatted("Your curriculum");
  ImGui::SetWindowFontScale(1.0f);
  if (!app.cards() && app.options.realtime) {
    ui::Spinner(7);
    ImGui::SameLine();
    ui::ColoredText(ui::kMuted, "checking the exercise files ...");
  }
  DrawMap(app, go);
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("recent", ImVec2(right, 0), true);
  DrawRecent(app, go);
  ImGui::EndChild();
  EndScreen();
}

}  // namespace app
