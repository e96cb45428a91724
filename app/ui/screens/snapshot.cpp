#include "ui/screens/snapshot.h"

#include <imgui.h>

#include <cstdlib>

#include "ui/jigsaw_screen.h"
#include "ui/screens/driver.h"
#include "ui/screens/screens.h"
#include "ui/screens/staff.h"

namespace app {

namespace {
struct ImGuiScope {
  ImGuiScope() {
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
  }
  ~ImGuiScope() { ImGui::DestroyContext(); }
};
sim::Error Fail(const std::string& m) { return sim::MakeError(sim::ErrorCode::Invalid, m); }
}  // namespace

sim::Status SnapshotScreen(const SnapshotRequest& q, std::string* summary) {
  ImGuiScope imgui;
  std::string error;
  auto backend = CreateOffscreenBackend(q.width, q.height, &error);
  if (!backend) return Fail(error);
  AppOptions o;
  o.db_path = q.db;
  o.realtime = false;
  AppState app(o);
  Router go;
  OpenFirstScreen(app, go);
  UiDriver d(*backend, app, go);
  if (!app.dialog_title.empty()) return Fail(app.dialog_title + ": " + app.dialog_text);
  const Screen s = q.screen;
  const bool needs_actor = s == Screen::Home || s == Screen::StaffHome || s == Screen::Debrief || s == Screen::Player ||
                           s == Screen::Cohorts || s == Screen::Trainee || s == Screen::Dashboard || s == Screen::Export ||
                           s == Screen::Users || s == Screen::Audit || s == Screen::ChangePassword;
  if (s == Screen::Trainee && q.trainee.empty()) return Fail("--screen trainee needs --trainee NAME");
  if (!q.as.empty()) {
    if (!app.store) return Fail("no database at " + q.db);
    auto a = app.store->Login(q.as, q.password, app.NowMs());
    if (!a) return a.error();
    GoHome(app, go, *a);
    if (s == Screen::Home && a->role != assess::Role::Trainee && !a->must_change_password) go.Reset({Screen::StaffHome});
  } else if (needs_actor) {
    return Fail(std::string("--screen ") + ScreenName(s) + " needs --as NAME (the password on standard input)");
  }
  switch (s) {
    case Screen::FirstRun:
      if (go.top().screen != Screen::FirstRun) return Fail(q.db + " already has users: first-run shows only for a new database");
      break;
    case Screen::Login:
      go.actor.reset();
      go.Reset({Screen::Login});
      break;
    case Screen::Briefing:
    case Screen::Exercise:
      go.Push({Screen::Briefing, q.exercise});
      if (s == Screen::Exercise) go.Push({Screen::Exercise, q.exercise});
      break;
    case Screen::Player:
    case Screen::Debrief: {
      int64_t n = q.attempt;
      if (n == 0) {
        assess::AttemptFilter f;
        if (go.actor->role == assess::Role::Trainee) f.trainee = go.actor->name;
        auto rows = app.store->ListAttempts(*go.actor, f);
        if (!rows) return rows.error();
        if (rows->empty()) return Fail(q.as + " has no attempt to " + (s == Screen::Player ? "replay" : "debrief") + " (--attempt N)");
        n = rows->back().id;
      }
      if (s == Screen::Player) OpenPlayer(app, go, n, q.at_s);
      else GoDebrief(app, go, n);
      if (!app.dialog_title.empty()) return Fail(app.dialog_title + ": " + app.dialog_text);
      break;
    }
    case Screen::Cohorts: OpenCohorts(app, go); break;
    case Screen::Trainee: OpenTrainee(app, go, q.trainee); break;
    case Screen::Dashboard: OpenDashboard(app, go); break;
    case Screen::Export: OpenExport(app, go); break;
    case Screen::Users:
    case Screen::Audit:
      if (go.top().screen == Screen::ChangePassword) break;  // a one-time password: that screen first
      if (s == Screen::Users) OpenUsers(app, go);
      else OpenAudit(app, go);
      break;
    case Screen::ChangePassword:
      if (go.top().screen != Screen::ChangePassword) return Fail(q.as + " has no one-time password: nothing to change");
      break;
    case Screen::Practice: go.Push({Screen::Practice}); break;
    case Screen::Atlas: go.Push({Screen::Atlas}); break;
    case Screen::Jigsaw: {
      go.Push({Screen::Jigsaw});
      if (q.jigsaw.empty()) break;
      // REGION:MODE[:LEVEL]
      const size_t a = q.jigsaw.find(':'), b = q.jigsaw.find(':', a == std::string::npos ? a : a + 1);
      auto region = sim::ParseJigsawRegion(q.jigsaw.substr(0, a));
      if (!region) return region.error();
      auto mode = sim::ParseJigsawMode(a == std::string::npos ? "" : q.jigsaw.substr(a + 1, b == std::string::npos ? b : b - a - 1));
      if (!mode) return mode.error();
      const int level = b == std::string::npos ? sim::JigsawLevels(*region) : std::atoi(q.jigsaw.c_str() + b + 1);
      if (level < 1 || level > sim::JigsawLevels(*region)) return Fail("--jigsaw: no level " + q.jigsaw.substr(b + 1));
      app.jigsaw = std::make_unique<JigsawScreen>();
      app.jigsaw->Start(*region, *mode, level, 1);
      break;
    }
    default: break;
  }
  // long work (the atlas's mesh, an exercise's World) done before the picture is taken
  if (auto st = d.Settle(600); !st) return st;
  for (int i = 0; i < q.hints; ++i)  // the exercise's next hint, as the trainee asks for it
    if (auto st = d.ClickHint(); !st) return Fail("--hints " + std::to_string(q.hints) + ": " + st.error().message);
  for (int i = 0; i < 4; ++i) d.Frame();
  if (auto st = d.Snapshot(q.out); !st) return st;
  if (summary)
    *summary = "wrote " + q.out + " (" + std::to_string(q.width) + "x" + std::to_string(q.height) + "): the " +
               ScreenName(go.top().screen) + " screen" + (app.dialog_title.empty() ? "" : ", with the dialog: " + app.dialog_text);
  return sim::Ok{};
}

}  // namespace app
