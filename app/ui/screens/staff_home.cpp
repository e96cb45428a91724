// The home of an instructor, a program director or an admin: what they can do today. Their
// own screens (cohorts, trainee pages, the replay player, reports, users, audit) come with part
// 2 of the application; until then this lists their cohorts and the commands that do the rest.
#include <imgui.h>

#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

void DrawStaffHome(AppState& app, Router& go) {
  BeginScreen("staff-home");
  const assess::Actor& a = *go.actor;
  if (!DrawHomeHeader(app, go, assess::RoleName(a.role))) return;
  if (!app.message.empty()) ui::ColoredText(ui::kGreen, "%s", app.message.c_str());
  ImGui::TextUnformatted("What you can do today:");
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
  if (a.role == assess::Role::Admin || a.role == assess::Role::Director)
    line("Create a cohort with its instructor", "irsim cohort add NAME --instructor NAME" + as);
  line("See the attempts of your trainees", "irsim attempts list" + as);
  line("A trainee's progress through the curriculum", "irsim progress --trainee NAME" + as);
  line("A cohort's report (PDF or CSV)", "irsim report --cohort NAME --format pdf --out report.pdf" + as);
  ImGui::Spacing();
  ui::ColoredText(ui::kMuted, "The cohort, trainee, replay and report screens come with part 2 of the application.");
  ImGui::Spacing();
  DrawRecentReplays(app, go);
  ImGui::Spacing();
  auto cohorts = app.task ? sim::Result<std::vector<assess::CohortInfo>>(std::vector<assess::CohortInfo>{})
                          : app.store->ListCohorts(a);
  ImGui::TextUnformatted(a.role == assess::Role::Instructor ? "Cohorts you teach:" : "Cohorts:");
  if (!cohorts) ui::ColoredText(ui::kRed, "%s", cohorts.error().message.c_str());
  else if (cohorts->empty()) ui::ColoredText(ui::kMuted, "none yet");
  else
    for (const assess::CohortInfo& c : *cohorts)
      ImGui::BulletText("%s: %d trainees, %d attempts", c.name.c_str(), c.trainees, c.attempts);
  EndScreen();
}

}  // namespace app
