// The home of an instructor, a program director or an admin: their screens by role (an instructor's
// cohorts; a director's dashboard, every cohort and the export), their cohorts, and the commands
// for what has no screen yet. Also what the staff screens share (staff.h): their views, header
// and file names.
#include <imgui.h>

#include <cctype>

#include "ui/screens/screens.h"
#include "ui/screens/staff.h"
#include "ui/screens/widgets.h"

namespace app {

StaffViews& Staff(AppState& app) {
  if (!app.staff) app.staff = std::make_unique<StaffViews>();
  return *app.staff;
}

bool StaffHeader(AppState&, Router& go, const char* title) {
  BeginScreen(ScreenName(go.top().screen));
  ImGui::SetWindowFontScale(1.4f);
  ImGui::TextUnformatted(title);
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine(ImGui::GetWindowWidth() - 200);
  ui::ColoredText(ui::kMuted, "%s", go.actor ? go.actor->name.c_str() : "");
  ImGui::SameLine(ImGui::GetWindowWidth() - 90);
  if (ui::Button("Back")) {
    go.Pop();
    EndScreen();
    return false;
  }
  ImGui::Separator();
  return true;
}

bool StaffShowing(bool loaded, const std::string& problem, const char* reading) {
  if (loaded && problem.empty()) return true;
  if (!loaded) ui::ColoredText(ui::kMuted, "%s", reading);
  else ui::ColoredText(ui::kRed, "%s", problem.c_str());
  EndScreen();
  return false;
}

std::string FileStem(const std::string& name) {
  std::string stem = name;
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
  return stem.empty() ? "report" : stem;
}

void DrawStaffHome(AppState& app, Router& go) {
  BeginScreen("staff-home");
  const assess::Actor& a = *go.actor;
  if (!DrawHomeHeader(app, go, assess::RoleName(a.role))) return;
  if (!app.message.empty()) ui::ColoredText(ui::kGreen, "%s", app.message.c_str());
  const bool all = a.role == assess::Role::Director || a.role == assess::Role::Admin;
  // the screens of the role
  if (all && ui::Button("Program dashboard", true, ImVec2(200, 34))) OpenDashboard(app, go);
  if (all) ImGui::SameLine();
  if (ui::Button(all ? "Cohorts" : "Cohorts you teach", true, ImVec2(200, 34))) OpenCohorts(app, go);
  ImGui::SameLine();
  if (ui::Button("Export a report", true, ImVec2(200, 34))) OpenExport(app, go);
  if (a.role == assess::Role::Admin && ui::Button("Users and cohorts", true, ImVec2(200, 34))) OpenUsers(app, go);  // users.cpp
  if (a.role == assess::Role::Admin) ImGui::SameLine();
  if (a.role != assess::Role::Instructor && ui::Button("Audit log", true, ImVec2(200, 34))) OpenAudit(app, go);   // audit.cpp
  ImGui::Spacing();

  auto cohorts = app.task || Staff(app).busy() ? sim::Result<std::vector<assess::CohortInfo>>(std::vector<assess::CohortInfo>{})
                                               : app.store->ListCohorts(a);
  ImGui::TextUnformatted(a.role == assess::Role::Instructor ? "Cohorts you teach:" : "Cohorts:");
  if (!cohorts) ui::ColoredText(ui::kRed, "%s", cohorts.error().message.c_str());
  else if (cohorts->empty()) ui::ColoredText(ui::kMuted, "none yet");
  else
    for (const assess::CohortInfo& c : *cohorts)
      ImGui::BulletText("%s: %d trainees, %d attempts", c.name.c_str(), c.trainees, c.attempts);

  ImGui::Spacing();
  DrawRecentReplays(app, go);  // player.cpp

  // what has no screen yet: the commands
  ImGui::Spacing();
  ImGui::TextUnformatted("From a terminal:");
  const std::string db = " --db " + app.options.db_path;
  auto line = [](const std::string& what, const std::string& cmd) {
    ImGui::Bullet();
    ImGui::TextUnformatted(what.c_str());
    ImGui::Indent(28);
    ui::ColoredText(ui::kMuted, "%s", cmd.c_str());
    ImGui::Unindent(28);
  };
  const std::string as = " --as " + a.name + db;
  if (a.role == assess::Role::Admin) {
    line("Add trainees and instructors (the password on the second line of standard input)",
         "irsim user add NAME --role trainee --cohort COHORT" + as);
    line("List the users", "irsim user list" + as);
  }
  if (all) line("Create a cohort with its instructor", "irsim cohort add NAME --instructor NAME" + as);
  line("A cohort's report (PDF or CSV), for scripts", "irsim report --cohort NAME --format pdf --out report.pdf" + as);
  EndScreen();
}

}  // namespace app
