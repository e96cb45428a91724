// First run: no database yet (or one without users). The first admin's name and password; the
// database is created where the trainer looks for it (or --db), the shipped exercises and
// curricula are registered, and the screen says where it is.
#include <imgui.h>

#include "session/shipped.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

static void Create(AppState& app) {
  if (app.name.empty()) {
    app.message = "Enter the admin's name.";
    return;
  }
  if (app.password.size() < 8) {
    app.message = "The password needs at least 8 characters.";
    return;
  }
  if (app.password != app.password2) {
    app.message = "The two passwords differ.";
    return;
  }
  app.message.clear();
  const std::string name = app.name, pw = app.password;
  const int64_t now = app.NowMs();
  AppState* a = &app;
  app.Start("Creating the database and hashing the password (argon2id) ...",
            [a, name, pw, now]() -> std::function<void(AppState&, Router&)> {
              if (!a->store && !a->OpenStore(true))
                return [](AppState& s, Router&) { s.Dialog("The database could not be created", s.store_problem); };
              auto admin = a->store->SetupAdmin(name, pw, now);
              if (!admin) {
                const std::string why = admin.error().message;
                return [why](AppState& s, Router&) { s.Dialog("The first admin could not be created", why); };
              }
              const Registered r = RegisterShipped(*a->store, *admin);
              const assess::Actor actor = *admin;
              return [actor, r](AppState& s, Router& go) {
                s.password.clear();
                s.password2.clear();
                s.message = "Created " + s.options.db_path + " with the admin " + actor.name + "; " +
                            std::to_string(r.exercises) + " exercises and " + std::to_string(r.curricula) +
                            " curricula registered.";
                if (!r.problems.empty()) s.Dialog("Some shipped content did not register", r.problems.front());
                s.needs_setup = false;
                GoHome(s, go, actor);
              };
            });
}

void DrawFirstRun(AppState& app, Router& go) {
  (void)go;
  BeginScreen("first-run");
  ImGui::SetCursorPos(ImVec2(60, 50));
  ImGui::BeginGroup();
  ImGui::SetWindowFontScale(1.6f);
  ImGui::TextUnformatted("IR Trainer: first run");
  ImGui::SetWindowFontScale(1.0f);
  ImGui::Spacing();
  ImGui::TextWrapped("%s", app.store ? ("The trainee database at " + app.options.db_path + " has no users yet.").c_str()
                                     : ("There is no trainee database yet. It will be created at " + app.options.db_path +
                                        " (start with --db FILE for another place).").c_str());
  ImGui::TextUnformatted("Create the first administrator: they add trainees, instructors and cohorts.");
  ImGui::Spacing();
  ui::InputText("Admin name", app.name);
  ui::InputText("Password##first", app.password, true);
  const bool enter = ui::InputText("Repeat password##first", app.password2, true);
  ImGui::Spacing();
  if ((ui::Button("Create the database", !app.task) || (enter && !app.task))) Create(app);
  if (!app.message.empty()) ui::ColoredText(ui::kAmber, "%s", app.message.c_str());
  ImGui::EndGroup();
  EndScreen();
}

}  // namespace app
