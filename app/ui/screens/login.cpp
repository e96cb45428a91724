// Login: name and password. The argon2id check runs on a worker while a spinner turns (the
// window never freezes); a wrong password and a locked account say so (the store's words: for
// how long); the role read from the store decides which home opens.
#include <imgui.h>

#include "session/shipped.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

static void LogIn(AppState& app) {
  if (!app.store) {
    app.Dialog("No database", app.store_problem.empty() ? "the trainee database is not open" : app.store_problem);
    return;
  }
  if (app.name.empty()) {
    app.message = "Enter your name.";
    return;
  }
  app.message.clear();
  const std::string name = app.name, pw = app.password;
  const int64_t now = app.NowMs();
  AppState* a = &app;
  app.Start("Checking the password ...", [a, name, pw, now]() -> std::function<void(AppState&, Router&)> {
    auto actor = a->store->Login(name, pw, now);
    if (!actor) {
      const std::string why = actor.error().message;
      return [why](AppState& s, Router&) {
        s.password.clear();
        s.message = why;
      };
    }
    // an admin or director keeps the shipped curricula registered (new versions, new rules)
    if (actor->role == assess::Role::Admin || actor->role == assess::Role::Director) (void)RegisterShipped(*a->store, *actor);
    const assess::Actor who = *actor;
    return [who](AppState& s, Router& go) {
      s.password.clear();
      s.message.clear();
      GoHome(s, go, who);
    };
  });
}

void DrawLogin(AppState& app, Router& go) {
  BeginScreen("login");
  ImGui::SetCursorPos(ImVec2(60, 50));
  ImGui::BeginGroup();
  ImGui::SetWindowFontScale(1.6f);
  ImGui::TextUnformatted("IR Trainer");
  ImGui::SetWindowFontScale(1.0f);
  ui::ColoredText(ui::kMuted, "Coronary and neurovascular interventions on a simulator: log in to your curriculum.");
  ImGui::Spacing();
  ui::InputText("Name", app.name);
  const bool enter = ui::InputText("Password", app.password, true);
  ImGui::Spacing();
  if (ui::Button("Log in", !app.task) || (enter && !app.task)) LogIn(app);
  if (app.task) {
    ImGui::SameLine();
    ui::Spinner(8);
  }
  if (!app.message.empty()) ui::ColoredText(ui::kRed, "%s", app.message.c_str());
  ImGui::Spacing();
  ImGui::Separator();
  ui::ColoredText(ui::kMuted, "Database: %s", app.options.db_path.c_str());
  ui::ColoredText(ui::kMuted, "Without an account:");
  if (ui::Button("Free practice")) go.Push({Screen::Practice});
  ImGui::SameLine();
  if (ui::Button("Atlas")) go.Push({Screen::Atlas});
  ImGui::EndGroup();
  EndScreen();
}

}  // namespace app
