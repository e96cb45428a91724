// The replay player of a stored attempt (issue 24): the fluoroscopy monitor and the 3D view
// re-drawn from the record's display track, play / pause / step / scrub at 0.25x to 8x, the
// timeline with its markers (objectives met, warnings, critical errors, feedback at a time) that
// jump there, the tip force and contrast curves with the cursor, the values at the cursor, the
// verification badge (re-simulated on a worker, cancellable), and for an instructor the feedback
// at the cursor and the stage sign-off. What it shows comes from the record and the store; the
// screen computes nothing the record does not say.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "assess/progression.h"
#include "assess/report.h"
#include "ui/screens/player_view.h"
#include "ui/screens/screens.h"
#include "ui/screens/views.h"
#include "ui/screens/widgets.h"

namespace app {

namespace {

constexpr float kSpeeds[] = {0.25f, 0.5f, 1, 2, 4, 8};

ImVec4 MarkerColour(PlayerMarker::Kind k) {
  switch (k) {
    case PlayerMarker::Kind::Objective: return ui::kGreen;
    case PlayerMarker::Kind::Warning: return ui::kAmber;
    case PlayerMarker::Kind::Critical: return ui::kRed;
    case PlayerMarker::Kind::Feedback: return ui::kBlue;
    case PlayerMarker::Kind::Event: return ui::kMuted;
  }
  return ui::kMuted;
}

std::string Secs(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", t);
  return b;
}

// the header: what attempt, whose, its score; Back
bool DrawHeader(AppState& app, Router& go, PlayerData& d) {
  ImGui::SetWindowFontScale(1.35f);
  ImGui::Text("Replay: %s", d.exercise_title.c_str());
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine();
  const assess::AttemptRow& r = d.detail.row;
  // how it was driven: the record's own word (irsim-replay/3), else the database's
  const std::string driver = d.record.driver != "unrecorded" ? d.record.driver : assess::AttemptDriverName(r.driver);
  ui::ColoredText(ui::kMuted, "  attempt %lld by %s, %s, driven by %s", static_cast<long long>(r.id), r.trainee.c_str(),
                  assess::FormatDate(r.start_ms).c_str(), driver.c_str());
  ImGui::SameLine();
  if (r.status == assess::AttemptStatus::Complete)
    ui::ColoredText(r.pass ? ui::kGreen : ui::kRed, "  score %.0f, %s", r.score, r.pass ? "passed" : "not passed");
  else
    ui::ColoredText(ui::kAmber, "  %s", assess::AttemptStatusName(r.status));
  ImGui::SameLine(ImGui::GetWindowWidth() - 240);
  if (ui::Button("Debrief")) {
    GoDebrief(app, go, r.id);
    return false;
  }
  ImGui::SameLine();
  if (ui::Button("Back")) {
    go.Pop();
    return false;
  }
  return true;
}

// the record's verification: on demand, on a worker, with progress and Cancel
void DrawBadge(PlayerView& v) {
  const PlayerView::Verify st = v.verify_state();
  if (st == PlayerView::Verify::Running) {
    ui::Spinner(7);
    ImGui::SameLine();
    char b[64];
    std::snprintf(b, sizeof b, "re-simulating %.0f %%", 100 * v.verify_fraction());
    ImGui::ProgressBar(static_cast<float>(v.verify_fraction()), ImVec2(260, 0), b);
    ImGui::SameLine();
    if (ui::SmallButton("Cancel verification")) v.CancelVerify();
    return;
  }
  if (ui::SmallButton(st == PlayerView::Verify::NotRun ? "Verify the record" : "Verify again")) v.StartVerify();
  ImGui::SameLine();
  const PlayerData& d = *v.data();
  if (st == PlayerView::Verify::NotRun)
    ui::ColoredText(d.detail.record_ok ? ui::kMuted : ui::kRed, "%s",
                    d.detail.record_ok ? "record intact (checksum and the store's MAC); not re-simulated yet"
                                       : d.detail.record_problem.c_str());
  else {
    ImGui::PushTextWrapPos(ImGui::GetContentRegionMax().x);
    ui::ColoredText(st == PlayerView::Verify::Verified ? ui::kGreen : st == PlayerView::Verify::Cancelled ? ui::kAmber : ui::kRed,
                    "%s", v.verify_text().c_str());
    ImGui::PopTextWrapPos();
  }
}

// a texture as an image of `size`; GL's rows are bottom first
void Texture(unsigned tex, ImVec2 size) {
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(tex)), size, ImVec2(0, 1), ImVec2(1, 0));
}

void DrawMonitors(PlayerView& v, float side) {
  const PlayerData& d = *v.data();
  const assess::DisplayFrame& f = v.playback()->frame();
  ImGui::BeginChild("monitor", ImVec2(side, side + 26), true, ImGuiWindowFlags_NoScrollbar);
  ImGui::Text("FLUORO  %s %.0f  %s %.0f", f.lao_deg >= 0 ? "LAO" : "RAO", std::fabs(f.lao_deg), f.cra_deg >= 0 ? "CRA" : "CAU",
              std::fabs(f.cra_deg));
  ImGui::SameLine();
  ui::ColoredText(f.cine ? ui::kRed : f.fluoro ? ui::kAmber : ui::kMuted, "%s",
                  f.cine ? "cine" : f.fluoro ? "fluoro on" : "pedal up: last image held");
  if (!v.render_problem().empty()) ui::ColoredText(ui::kRed, "%s", v.render_problem().c_str());
  else if (v.monitor_has_image()) Texture(v.monitor_texture(), ImVec2(side - 16, side - 16));
  else ui::ColoredText(ui::kMuted, "no exposure yet at this time");
  ImGui::EndChild();
  ImGui::SameLine();
  const float w3 = side * 0.9f;
  ImGui::BeginChild("3d", ImVec2(w3, w3 * 0.75f + 26), true, ImGuiWindowFlags_NoScrollbar);
  ImGui::TextUnformatted("3D VIEW");
  if (v.view3d_texture()) Texture(v.view3d_texture(), ImVec2(w3 - 16, (w3 - 16) * 0.75f));
  ImGui::EndChild();
  (void)d;
}

// the values at the cursor: what the record says of the run up to there
void DrawValues(PlayerView& v) {
  const assess::PlaybackValues x = v.playback()->ValuesAt(v.playback()->time());
  ImGui::TextUnformatted("At the cursor");
  if (ImGui::BeginTable("values", 2, ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg)) {
    auto row = [](const char* what, const char* fmt, double value) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(what);
      ImGui::TableNextColumn();
      ImGui::Text(fmt, value);
    };
    row("procedure time", "%.1f s", x.t);
    row("fluoroscopy time", "%.1f s", x.fluoro_s);
    row("contrast used", "%.1f mL", x.contrast_mL);
    row("tip force", "%.2f N", x.tip_force_N);
    row("peak tip force so far", "%.2f N", x.peak_tip_force_N);
    row("injections", "%.0f", x.injections);
    row("objectives met", "%.0f", x.objectives_met);
    row("warnings", "%.0f", x.warnings);
    row("critical errors", "%.0f", x.critical);
    ImGui::EndTable();
  }
}

// play, pause, step, speed, the time
void DrawTransport(AppState& app, PlayerView& v) {
  assess::Playback& p = *v.playback();
  const ImGuiIO& io = ImGui::GetIO();
  auto key = [&](ImGuiKey k) { return !io.WantTextInput && ImGui::IsKeyPressed(ImGui::GetKeyIndex(k)); };
  if (ui::Button("Start")) p.Seek(0);
  ImGui::SameLine();
  if (ui::Button("Step back") || key(ImGuiKey_LeftArrow)) p.Pause(), p.Step(-1);
  ImGui::SameLine();
  const bool playing = p.playing();
  if (ui::Button(playing ? "Pause" : "Play", true, ImVec2(70, 0)) || key(ImGuiKey_Space)) {
    if (playing) p.Pause();
    else {
      if (p.time() >= p.duration()) p.Seek(0);
      p.Play(v.speed);
    }
  }
  ImGui::SameLine();
  if (ui::Button("Step") || key(ImGuiKey_RightArrow)) p.Pause(), p.Step(1);
  ImGui::SameLine();
  ImGui::TextUnformatted("  speed");
  for (float s : kSpeeds) {
    ImGui::SameLine();
    char label[16];
    std::snprintf(label, sizeof label, s < 1 ? "%.2gx" : "%.0fx", s);
    const bool on = v.speed == s;
    if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ui::Button(label)) {
      v.speed = s;
      if (p.playing()) p.Play(s);
    }
    if (on) ImGui::PopStyleColor();
  }
  ImGui::SameLine();
  ImGui::Text("   %s of %s", Secs(p.time()).c_str(), Secs(p.duration()).c_str());
  // the clock: the window's, or the stepped one of ui-drive
  p.Advance(app.options.realtime ? io.DeltaTime : app.options.frame_s);
}

// the timeline: a bar the width of the screen, the markers on it (a click there jumps), the cursor
void DrawTimeline(PlayerView& v) {
  assess::Playback& p = *v.playback();
  const PlayerData& d = *v.data();
  const float w = ImGui::GetContentRegionAvail().x, h = 34;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("timeline", ImVec2(w, h));
  const double dur = std::max(p.duration(), 1e-6);
  auto x_of = [&](double t) { return o.x + static_cast<float>(t / dur) * w; };
  if (ImGui::IsItemActive()) {
    p.Pause();
    p.Seek(std::clamp((ImGui::GetIO().MousePos.x - o.x) / w, 0.f, 1.f) * dur);
  }
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(ImVec2(o.x, o.y + 12), ImVec2(o.x + w, o.y + 22), IM_COL32(60, 62, 70, 255), 3);
  dl->AddRectFilled(ImVec2(o.x, o.y + 12), ImVec2(x_of(p.time()), o.y + 22), IM_COL32(90, 120, 170, 255), 3);
  for (const PlayerMarker& m : d.markers) {
    const float x = x_of(m.t);
    const ImU32 c = ImGui::GetColorU32(MarkerColour(m.kind));
    const bool big = m.kind != PlayerMarker::Kind::Event;
    dl->AddLine(ImVec2(x, o.y + (big ? 2.f : 10.f)), ImVec2(x, o.y + (big ? 32.f : 24.f)), c, big ? 2.5f : 1.f);
    if (m.kind == PlayerMarker::Kind::Feedback) dl->AddCircleFilled(ImVec2(x, o.y + 4), 4, c);
  }
  const float xc = x_of(p.time());
  dl->AddTriangleFilled(ImVec2(xc - 6, o.y), ImVec2(xc + 6, o.y), ImVec2(xc, o.y + 10), IM_COL32(255, 255, 255, 255));
  dl->AddLine(ImVec2(xc, o.y), ImVec2(xc, o.y + h), IM_COL32(255, 255, 255, 255), 1.5f);
  // the axis: seconds under the bar
  const int ticks = 10;
  for (int i = 0; i <= ticks; ++i) {
    char b[16];
    std::snprintf(b, sizeof b, "%.0f", dur * i / ticks);
    dl->AddText(ImVec2(o.x + w * i / ticks - (i == ticks ? 24.f : 0.f), o.y + h - 2), ImGui::GetColorU32(ui::kMuted), b);
  }
  ImGui::Dummy(ImVec2(w, 14));
  ImGui::SameLine(w - 90);
  ui::ColoredText(ui::kMuted, "time (s)");
  // the markers as buttons: each jumps there
  ImGui::TextUnformatted("Events:");
  int shown = 0;
  for (size_t i = 0; i < d.markers.size(); ++i) {
    const PlayerMarker& m = d.markers[i];
    if (m.kind == PlayerMarker::Kind::Event) continue;
    if (shown++ >= 14) break;
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, MarkerColour(m.kind));
    const std::string label = Secs(m.t) + " " + (m.kind == PlayerMarker::Kind::Feedback ? "feedback" : m.label) + "##m" +
                              std::to_string(i);
    if (ImGui::GetCursorPosX() + ImGui::CalcTextSize(label.c_str(), nullptr, true).x + 20 > ImGui::GetContentRegionMax().x)
      ImGui::NewLine();
    if (ui::SmallButton(label.c_str())) p.Pause(), p.Seek(m.t);
    ImGui::PopStyleColor();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", m.label.c_str());
  }
  if (shown == 0) {
    ImGui::SameLine();
    ui::ColoredText(ui::kMuted, "no objectives met, warnings or critical errors recorded");
  }
}

// one curve of the record's 10 Hz samples against time, with the cursor; labelled axes
void DrawCurve(const char* title, const char* unit, const PlayerView& v, float (*value)(const assess::CurveSample&),
               ImVec2 size, double cursor) {
  const auto curves = const_cast<PlayerView&>(v).playback()->curves();
  ImGui::BeginGroup();
  ImGui::Text("%s (%s)", title, unit);
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImGui::Dummy(size);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float left = 44, bottom = 18;
  const ImVec2 a(o.x + left, o.y), b(o.x + size.x, o.y + size.y - bottom);
  dl->AddRectFilled(a, b, IM_COL32(28, 30, 36, 255));
  dl->AddRect(a, b, IM_COL32(90, 92, 100, 255));
  double dur = 1e-6, top = 0;
  for (const assess::CurveSample& c : curves) dur = std::max(dur, double(c.t)), top = std::max(top, double(value(c)));
  dur = std::max(dur, const_cast<PlayerView&>(v).playback()->duration());
  top = top > 0 ? top * 1.1 : 1;
  auto P = [&](double t, double y) {
    return ImVec2(a.x + static_cast<float>(t / dur) * (b.x - a.x), b.y - static_cast<float>(y / top) * (b.y - a.y));
  };
  for (size_t i = 1; i < curves.size(); ++i)
    dl->AddLine(P(curves[i - 1].t, value(curves[i - 1])), P(curves[i].t, value(curves[i])), IM_COL32(120, 190, 255, 255), 1.5f);
  const float xc = P(cursor, 0).x;
  dl->AddLine(ImVec2(xc, a.y), ImVec2(xc, b.y), IM_COL32(255, 255, 255, 200), 1.f);
  // axes: the value scale left, time under
  char t[32];
  const ImU32 muted = ImGui::GetColorU32(ui::kMuted);
  std::snprintf(t, sizeof t, "%.3g", top);
  dl->AddText(ImVec2(o.x, a.y), muted, t);
  dl->AddText(ImVec2(o.x + 20, b.y - 14), muted, "0");
  std::snprintf(t, sizeof t, "%.0f s", dur);
  dl->AddText(ImVec2(b.x - 40, b.y + 2), muted, t);
  dl->AddText(ImVec2(a.x, b.y + 2), muted, "0 s");
  dl->AddText(ImVec2(0.5f * (a.x + b.x) - 30, b.y + 2), muted, "time (s)");
  ImGui::EndGroup();
}

// an instructor's comment at the cursor (or on the whole attempt), the stage sign-off
void DrawReview(AppState& app, Router& go, PlayerView& v) {
  PlayerData& d = *v.data();
  const assess::Actor& a = *go.actor;
  const double t = v.playback()->time();
  ImGui::TextUnformatted("Feedback");
  for (const assess::Feedback& f : d.detail.feedback) {
    ImGui::PushID(&f);
    if (f.replay_s >= 0) {
      if (ui::SmallButton(("at " + Secs(f.replay_s)).c_str())) v.playback()->Pause(), v.playback()->Seek(f.replay_s);
      ImGui::SameLine();
    }
    ImGui::TextWrapped("%s: %s", f.author.c_str(), f.text.c_str());
    ImGui::PopID();
  }
  if (d.detail.feedback.empty()) ui::ColoredText(ui::kMuted, "none yet");
  if (a.role == assess::Role::Trainee) return;
  ui::InputText("Comment", v.comment, false, ImGui::GetContentRegionAvail().x - 80);
  const std::string at = "Leave feedback at " + Secs(t);
  auto save = [&](double replay_s) {
    if (auto st = app.store->AddFeedback(a, d.attempt, v.comment, app.NowMs(), replay_s); !st) {
      v.message = st.error().message;
      v.message_ok = false;
      return;
    }
    v.message = replay_s >= 0 ? "feedback saved at " + Secs(replay_s) : "feedback saved on the attempt";
    v.message_ok = true;
    v.comment.clear();
    if (auto fresh = app.store->GetAttempt(a, d.attempt)) v.SetFeedback(fresh->feedback);
  };
  if (ui::Button((at + "##at").c_str())) save(t);
  ImGui::SameLine();
  if (ui::Button("Leave feedback on the attempt")) save(-1);
  if (!v.progress_read) {
    v.progress_read = true;
    if (auto r = assess::ReadProgress(*app.store, a, d.detail.row.trainee)) v.progress = std::move(*r);
  }
  if (DrawStageSignOff(app, go, d.detail.row, v.progress, v.message)) v.message_ok = v.message.find("signed off for") != std::string::npos;
  if (!v.message.empty()) {
    ImGui::PushTextWrapPos(ImGui::GetContentRegionMax().x);
    ui::ColoredText(v.message_ok ? ui::kGreen : ui::kRed, "%s", v.message.c_str());
    ImGui::PopTextWrapPos();
  }
}

}  // namespace

bool DrawStageSignOff(AppState& app, Router& go, const assess::AttemptRow& row, std::optional<assess::Progress>& progress,
                      std::string& message) {
  if (!progress || !go.actor) return false;
  const assess::Actor& a = *go.actor;
  bool acted = false;
  for (const assess::TrackProgress& tr : progress->tracks)
    for (const assess::StageProgress& s : tr.stages) {
      if (!s.sign_off_asked) continue;
      if (std::none_of(s.exercises.begin(), s.exercises.end(),
                       [&](const assess::ExerciseProgress& e) { return e.exercise_id == row.exercise_id; }))
        continue;
      if (!s.signed_off_by.empty()) {
        ui::ColoredText(ui::kGreen, "%s: signed off by %s on %s", s.title.c_str(), s.signed_off_by.c_str(),
                        assess::FormatDate(s.signed_off_ms).c_str());
      } else if (a.role != assess::Role::Instructor) {
        ui::ColoredText(ui::kMuted, "%s: not signed off yet (the next stage waits for an instructor's sign-off)", s.title.c_str());
      } else if (ui::Button(("Sign off " + s.title).c_str())) {
        acted = true;
        if (auto st = app.store->SignOffStage(a, row.id, tr.curriculum, s.stage_id, app.NowMs()); !st) {
          message = st.error().message;
        } else {
          message = s.title + " signed off for " + row.trainee;
          if (auto p = assess::ReadProgress(*app.store, a, row.trainee)) progress = std::move(*p);
          return acted;  // the progress just read replaces what this loop walks
        }
      }
    }
  return acted;
}

void DrawRecentReplays(AppState& app, Router& go, int count) {
  ImGui::TextUnformatted("Latest attempts you may review:");
  if (app.recent.empty()) ui::ColoredText(ui::kMuted, "none yet");
  int shown = 0;
  for (const assess::AttemptRow& r : app.recent) {
    if (shown++ >= count) break;
    ImGui::PushID(static_cast<int>(r.id));
    ImGui::AlignTextToFramePadding();
    ImGui::BulletText("%s  %s  %s", assess::FormatDate(r.start_ms).c_str(), r.trainee.c_str(), r.exercise_id.c_str());
    ImGui::SameLine(520);
    if (r.status == assess::AttemptStatus::Complete) ui::ColoredText(r.pass ? ui::kGreen : ui::kRed, "%.0f", r.score);
    else ui::ColoredText(ui::kMuted, "%s", assess::AttemptStatusName(r.status));
    ImGui::SameLine(580);
    if (ui::Button(("Watch attempt " + std::to_string(r.id)).c_str())) OpenPlayer(app, go, r.id);
    ImGui::SameLine();
    if (ui::Button(("Debrief " + std::to_string(r.id)).c_str())) GoDebrief(app, go, r.id);
    ImGui::PopID();
  }
}

void OpenPlayer(AppState& app, Router& go, int64_t attempt, double at_s) {
  const std::string what = "Cannot open the replay of attempt " + std::to_string(attempt);
  if (!go.actor || !app.store) return app.Dialog(what, "nobody is logged in");
  auto d = app.store->GetAttempt(*go.actor, attempt);
  if (!d) return app.Dialog(what, d.error().message);
  auto bytes = app.store->ReadRecord(*go.actor, attempt);
  if (!bytes) return app.Dialog(what, bytes.error().message);
  const std::string exercise = d->row.exercise_id;
  app.player = std::make_unique<PlayerView>(std::move(*d), std::move(*bytes), app.options.db_path, at_s);
  go.Push({Screen::Player, exercise, attempt, at_s});
}

void DrawPlayer(AppState& app, Router& go) {
  BeginScreen("player");
  PlayerView* v = app.player.get();
  if (!v || v->attempt() != go.top().attempt) {
    ui::ColoredText(ui::kRed, "No replay is open.");
    if (ui::Button("Back")) go.Pop();
    EndScreen();
    return;
  }
  if (v->loading()) {
    EndScreen();
    DrawProgress("Opening the replay of attempt " + std::to_string(v->attempt()) + ": the record, its anatomy, the monitors ...",
                 v->loading_s());
    return;
  }
  if (!v->problem().empty()) {
    ui::ColoredText(ui::kRed, "The replay of attempt %lld cannot be played:", static_cast<long long>(v->attempt()));
    ImGui::TextWrapped("%s", v->problem().c_str());
    if (ui::Button("Back")) go.Pop();
    EndScreen();
    return;
  }
  PlayerData& d = *v->data();
  if (!DrawHeader(app, go, d)) return EndScreen();
  DrawBadge(*v);
  ImGui::Separator();
  v->Render();
  const float side = std::clamp(ImGui::GetContentRegionAvail().y - 300, 240.f, 560.f);
  DrawMonitors(*v, side);
  ImGui::SameLine();
  ImGui::BeginChild("side", ImVec2(0, side + 26), true);
  DrawValues(*v);
  ImGui::Separator();
  DrawReview(app, go, *v);
  ImGui::EndChild();
  DrawTransport(app, *v);
  DrawTimeline(*v);
  const float cw = 0.5f * (ImGui::GetContentRegionAvail().x - 12);
  const double t = v->playback()->time();
  DrawCurve("Tip force", "N", *v, [](const assess::CurveSample& c) { return c.tip_force; }, ImVec2(cw, 130), t);
  ImGui::SameLine();
  DrawCurve("Contrast used", "mL", *v, [](const assess::CurveSample& c) { return c.contrast_mL; }, ImVec2(cw, 130), t);
  EndScreen();
}

}  // namespace app
