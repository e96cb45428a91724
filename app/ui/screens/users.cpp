// Users and cohorts (the admin's screen): every account with its role, cohorts, attempts and
// state (locked, one-time password, deactivated); for the selected one: its role, its cohorts,
// a password reset (one-time: they choose their own at next login), unlock, deactivate; a new
// user, a new cohort, and an import of users from a CSV file.
//
// The store decides who may: the screen asks Store::ListUsers, and anyone but an admin sees its
// refusal instead of a table. Every change runs on a worker (a password is an argon2id hash; an
// import of a hundred users hashes for seconds with a progress bar and Cancel) and the lists are
// read again when it is done.
#include <imgui.h>

#include <algorithm>
#include <cstring>

#include "session/accounts.h"
#include "ui/screens/admin_view.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

AdminView& Admin(AppState& app) {
  if (!app.admin) app.admin = std::make_unique<AdminView>();
  return *app.admin;
}

namespace {

std::string Visible(const char* label) {
  const char* hash = std::strstr(label, "##");
  return hash ? std::string(label, hash) : std::string(label);
}

// a selectable row, recorded for ui-drive like the widgets' buttons; while a combo's list is open
// a click elsewhere only closes it, so only the list's own items are there to click
bool Pick(const char* label, bool selected, ImGuiSelectableFlags flags = 0, bool in_popup = false) {
  const bool pressed = ImGui::Selectable(label, selected, flags);
  if (in_popup || !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId))
    ui::Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  return pressed;
}

// a combo box over `options`, its button and (while open) its items recorded
bool Choose(const char* label, const std::vector<std::string>& options, std::string& value, float width = 200) {
  ImGui::SetNextItemWidth(width);
  bool changed = false;
  const bool open = ImGui::BeginCombo(label, value.empty() ? "(none)" : value.c_str());
  ui::Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  if (open) {
    for (const std::string& o : options)
      if (Pick((o.empty() ? std::string("(none)") : o).c_str(), o == value, 0, true)) {
        value = o;
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}

bool Check(const char* label, bool* value) {
  const bool changed = ImGui::Checkbox(label, value);
  ui::Registry::Get().Add({Visible(label), ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  return changed;
}

void Say(AdminView& v, std::string text, bool ok) {
  v.message = std::move(text);
  v.message_ok = ok;
}

// reads the users and cohorts again (on the UI thread, between tasks)
void Refresh(AppState& app, const assess::Actor& actor) {
  AdminView& v = Admin(app);
  auto users = app.store->ListUsers(actor);
  if (!users) {
    v.users.clear();
    v.users_problem = users.error().message;
    return;
  }
  v.users_problem.clear();
  v.users = std::move(*users);
  auto cohorts = app.store->ListCohorts(actor);
  if (cohorts) v.cohorts = std::move(*cohorts);
  else v.users_problem = cohorts.error().message;
}

const assess::UserInfo* Selected(AdminView& v) {
  for (const auto& u : v.users)
    if (u.name == v.selected) return &u;
  return nullptr;
}

std::string State(const assess::UserInfo& u, int64_t now_ms) {
  std::string s;
  auto add = [&](const std::string& w) { s += (s.empty() ? "" : ", ") + w; };
  if (u.deactivated) add("deactivated");
  if (now_ms < u.locked_until_ms) add("locked (" + std::to_string((u.locked_until_ms - now_ms + 999) / 1000) + " s)");
  if (!u.has_password) add("no password");
  else if (u.must_change_password) add("one-time password");
  if (s.empty()) add("active");
  return s;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// a change on a worker: `fn` returns what to say ("" = the store's error already said it); the
// lists are read again after it
void Act(AppState& app, Router& go, std::string label, std::function<sim::Result<std::string>(assess::Store&, const assess::Actor&)> fn) {
  const assess::Actor actor = *go.actor;
  AppState* a = &app;
  app.Start(std::move(label), [a, actor, fn]() -> std::function<void(AppState&, Router&)> {
    auto r = fn(*a->store, actor);
    const bool ok = r.ok();
    const std::string text = ok ? *r : r.error().message;
    return [ok, text, actor](AppState& s, Router&) {
      Say(Admin(s), text, ok);
      Refresh(s, actor);
    };
  });
}

// [SECTION] the table of users

void DrawUserTable(AppState& app, AdminView& v) {
  ImGui::Text("%zu users", v.users.size());
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY |
                                ImGuiTableFlags_SizingStretchProp;
  if (!ImGui::BeginTable("users", 5, flags, ImVec2(0, ImGui::GetContentRegionAvail().y))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("Name", 0, 2.2f);
  ImGui::TableSetupColumn("Role", 0, 1.0f);
  ImGui::TableSetupColumn("Cohorts", 0, 1.6f);
  ImGui::TableSetupColumn("Attempts", 0, 0.8f);
  ImGui::TableSetupColumn("State", 0, 1.8f);
  ImGui::TableHeadersRow();
  const int64_t now = app.NowMs();
  for (const assess::UserInfo& u : v.users) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    if (Pick((u.name + "##user").c_str(), u.name == v.selected, ImGuiSelectableFlags_SpanAllColumns)) {
      v.selected = u.name;
      v.pick_role = assess::RoleName(u.role);
      v.pick_cohort.clear();
      v.confirm_deactivate = false;
    }
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(assess::RoleName(u.role));
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(u.cohorts.empty() ? "-" : Join(u.cohorts).c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%d", u.attempts);
    ImGui::TableNextColumn();
    const std::string st = State(u, now);
    ui::ColoredText(u.deactivated ? ui::kMuted : st == "active" ? ui::kGreen : ui::kAmber, "%s", st.c_str());
  }
  ImGui::EndTable();
}

// [SECTION] the selected user

void DrawSelected(AppState& app, Router& go, AdminView& v) {
  const assess::UserInfo* u = Selected(v);
  if (!u) {
    ui::ColoredText(ui::kMuted, "Select a user in the table to change their role, cohorts or password.");
    return;
  }
  const bool idle = !app.task;
  const std::string name = u->name;
  ImGui::Text("%s", name.c_str());
  ImGui::SameLine();
  ui::ColoredText(ui::kMuted, "(%s; %s; %d attempts)", assess::RoleName(u->role), State(*u, app.NowMs()).c_str(), u->attempts);
  const std::vector<std::string> roles = {"trainee", "instructor", "director", "admin"};
  Choose("Role##user", roles, v.pick_role, 160);
  ImGui::SameLine();
  if (ui::Button("Set role", idle && v.pick_role != assess::RoleName(u->role))) {
    assess::Role r = assess::Role::Trainee;
    assess::ParseRole(v.pick_role, &r);
    Act(app, go, "Setting the role of " + name + " ...", [name, r](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
      if (auto st = s.SetRole(a, name, r); !st) return st.error();
      return name + " is now " + assess::RoleName(r) + ".";
    });
  }
  // cohorts: only trainees and instructors belong to them
  if (u->role == assess::Role::Trainee || u->role == assess::Role::Instructor) {
    ImGui::TextUnformatted(u->role == assess::Role::Instructor ? "Teaches:" : "In cohorts:");
    if (u->cohorts.empty()) {
      ImGui::SameLine();
      ui::ColoredText(ui::kMuted, "none");
    }
    for (const std::string& c : u->cohorts) {
      ImGui::SameLine();
      ImGui::TextUnformatted(c.c_str());
      ImGui::SameLine();
      if (ui::SmallButton(("Remove from " + c).c_str()) && idle)
        Act(app, go, "Removing " + name + " from " + c + " ...", [name, c](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
          if (auto st = s.RemoveFromCohort(a, c, name); !st) return st.error();
          return name + " left " + c + ".";
        });
    }
    std::vector<std::string> others;
    for (const auto& c : v.cohorts)
      if (std::find(u->cohorts.begin(), u->cohorts.end(), c.name) == u->cohorts.end()) others.push_back(c.name);
    Choose("Cohort##user", others, v.pick_cohort, 220);
    ImGui::SameLine();
    if (ui::Button("Add to cohort", idle && !v.pick_cohort.empty())) {
      const std::string c = v.pick_cohort;
      Act(app, go, "Adding " + name + " to " + c + " ...", [name, c](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
        if (auto st = s.AddToCohort(a, c, name); !st) return st.error();
        return name + " joined " + c + ".";
      });
      v.pick_cohort.clear();
    }
  }
  ui::InputText("Temporary password", v.temporary_password, true, 220);
  ImGui::SameLine();
  if (ui::Button("Reset password", idle && !v.temporary_password.empty())) {
    const std::string pw = v.temporary_password;
    v.temporary_password.clear();
    Act(app, go, "Resetting the password of " + name + " (argon2id) ...", [name, pw](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
      if (auto st = s.SetPassword(a, name, pw, /*must_change=*/name != a.name); !st) return st.error();
      return "The password of " + name + " is reset: " + name + " must choose a new one at next login.";
    });
  }
  const bool locked = app.NowMs() < u->locked_until_ms || u->failed_logins > 0;
  if (ui::Button("Unlock", idle && locked)) {
    const int64_t now = app.NowMs();
    Act(app, go, "Unlocking " + name + " ...", [name, now](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
      auto r = s.UnlockUser(a, name, now);
      if (!r) return r.error();
      return *r ? "Unlocked " + name + ": they can log in again." : name + " was not locked (the failed logins are cleared).";
    });
  }
  ImGui::SameLine();
  if (u->deactivated) {
    if (ui::Button("Reactivate", idle))
      Act(app, go, "Reactivating " + name + " ...", [name](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
        if (auto st = s.SetActive(a, name, true); !st) return st.error();
        return "Reactivated " + name + ".";
      });
  } else if (!v.confirm_deactivate) {
    if (ui::Button("Deactivate", idle)) v.confirm_deactivate = true;
  } else {
    ui::ColoredText(ui::kAmber, "Deactivate %s? They cannot log in; their attempts are kept.", name.c_str());
    if (ui::Button("Yes, deactivate", idle)) {
      v.confirm_deactivate = false;
      Act(app, go, "Deactivating " + name + " ...", [name](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
        if (auto st = s.SetActive(a, name, false); !st) return st.error();
        return "Deactivated " + name + ": they cannot log in; their attempts are kept.";
      });
    }
    ImGui::SameLine();
    if (ui::Button("Cancel##deactivate")) v.confirm_deactivate = false;
  }
}

// [SECTION] new users and cohorts

void DrawAddUser(AppState& app, Router& go, AdminView& v) {
  const bool idle = !app.task;
  ImGui::TextUnformatted("Add a user");
  ui::InputText("Name##new", v.new_name, false, 220);
  ImGui::SameLine();
  Choose("Role##new", {"trainee", "instructor", "director", "admin"}, v.new_role, 130);
  std::vector<std::string> cohorts = {""};
  for (const auto& c : v.cohorts) cohorts.push_back(c.name);
  Choose("Cohort##new", cohorts, v.new_cohort, 220);
  ImGui::SameLine();
  ui::InputText("One-time password##new", v.new_password, true, 160);
  if (ui::Button("Add user", idle && !v.new_name.empty())) {
    const std::string name = v.new_name, cohort = v.new_cohort, pw = v.new_password;
    assess::Role r = assess::Role::Trainee;
    assess::ParseRole(v.new_role, &r);
    v.new_password.clear();
    Act(app, go, "Adding " + name + " (argon2id) ...", [name, cohort, pw, r](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
      if (auto id = s.AddUser(a, name, r, pw, cohort, /*must_change=*/true); !id) return id.error();
      return "Added " + name + " as " + assess::RoleName(r) + (cohort.empty() ? "" : " in " + cohort) +
             (pw.empty() ? ": no password yet (reset one to let them in)." : ": they choose their own password at first login.");
    });
    v.new_name.clear();
  }
  ImGui::Spacing();
  ImGui::TextUnformatted("Add a cohort");
  ui::InputText("Cohort name", v.cohort_name, false, 160);
  ImGui::SameLine();
  std::vector<std::string> instructors = {""};
  for (const auto& u : v.users)
    if (u.role == assess::Role::Instructor && !u.deactivated) instructors.push_back(u.name);
  Choose("Instructor##cohort", instructors, v.cohort_instructor, 150);
  ImGui::SameLine();
  if (ui::Button("Add cohort", idle && !v.cohort_name.empty())) {
    const std::string c = v.cohort_name, i = v.cohort_instructor;
    Act(app, go, "Adding cohort " + c + " ...", [c, i](assess::Store& s, const assess::Actor& a) -> sim::Result<std::string> {
      if (auto id = s.AddCohort(a, c, i); !id) return id.error();
      return "Added cohort " + c + (i.empty() ? "." : ", taught by " + i + ".");
    });
    v.cohort_name.clear();
    v.cohort_instructor.clear();
  }
}

// [SECTION] CSV import

void StartImport(AppState& app, Router& go, AdminView& v) {
  const std::string csv = v.csv_path;
  const std::string out = v.passwords_path.empty() ? DefaultPasswordsPath(csv) : v.passwords_path;
  const bool create = v.create_cohorts;
  const assess::Actor actor = *go.actor;
  v.import_problems.clear();
  v.import_done = 0;
  v.import_total = 0;
  v.import_cancel = false;
  v.message.clear();
  AppState* a = &app;
  AdminView* view = &v;
  app.Start("Importing " + csv + ": hashing one-time passwords (argon2id) ...",
            [a, view, csv, out, create, actor]() -> std::function<void(AppState&, Router&)> {
              auto r = ImportUsersFile(*a->store, actor, csv, out, create, [view](int done, int total) {
                view->import_done = done;
                view->import_total = total;
                return !view->import_cancel.load();
              });
              return [r, csv, out, actor](AppState& s, Router&) {
                AdminView& v = Admin(s);
                v.import_file = csv;
                v.import_total = 0;  // the progress bar is the import's only
                if (!r) return Say(v, r.error().message, false);
                if (r->cancelled) return Say(v, "Import of " + csv + " cancelled: nothing was imported.", false);
                if (!r->problems.empty()) {
                  v.import_problems = r->problems;
                  return Say(v, csv + ": " + std::to_string(r->problems.size()) + " bad row" +
                                    (r->problems.size() == 1 ? "" : "s") + "; nothing was imported.", false);
                }
                Say(v, "Imported " + std::to_string(r->users.size()) + " users from " + csv +
                           (r->cohorts_created.empty() ? "" : " (cohorts created: " + Join(r->cohorts_created) + ")") +
                           "; their one-time passwords are in " + out + " (only you can read it).", true);
                v.csv_path.clear();
                v.passwords_path.clear();
                Refresh(s, actor);
              };
            });
}

void DrawImport(AppState& app, Router& go, AdminView& v) {
  ImGui::TextUnformatted("Import users from a CSV file (name,role,cohort a line)");
  ui::InputText("CSV file", v.csv_path, false, 430);
  ui::InputText("Passwords file", v.passwords_path, false, 430);
  if (v.passwords_path.empty() && !v.csv_path.empty()) {
    ui::ColoredText(ui::kMuted, "  default: %s (a new file only you can read)", DefaultPasswordsPath(v.csv_path).c_str());
  }
  Check("Create missing cohorts", &v.create_cohorts);
  ImGui::SameLine();
  if (ui::Button("Import", !app.task && !v.csv_path.empty())) StartImport(app, go, v);
  if (app.task && v.import_total > 0) {
    const int done = v.import_done, total = v.import_total;
    ImGui::ProgressBar(static_cast<float>(done) / static_cast<float>(total), ImVec2(300, 0),
                       (std::to_string(done) + " of " + std::to_string(total) + " users").c_str());
    ImGui::SameLine();
    if (ui::Button("Cancel##import")) v.import_cancel = true;
  }
  if (!v.import_problems.empty()) {
    ImGui::TextUnformatted("The refused rows (fix them and import again):");
    ImGui::BeginChild("problems", ImVec2(0, std::min(10.0f, 2.0f * static_cast<float>(v.import_problems.size())) * 18 + 12), true);
    ImGui::PushTextWrapPos(0);
    ImGui::PushStyleColor(ImGuiCol_Text, ui::kRed);
    for (const auto& p : v.import_problems) ImGui::TextWrapped("line %d: %s", p.line, p.reason.c_str());
    ImGui::PopStyleColor();
    ImGui::PopTextWrapPos();
    ImGui::EndChild();
  }
}

}  // namespace

void OpenUsers(AppState& app, Router& go) {
  if (!go.actor) return;
  AdminView& v = Admin(app);
  v.message.clear();
  v.import_problems.clear();
  Refresh(app, *go.actor);
  go.Push({Screen::Users});
}

void DrawUsers(AppState& app, Router& go) {
  BeginScreen("users");
  AdminView& v = Admin(app);
  ImGui::SetWindowFontScale(1.5f);
  ImGui::TextUnformatted("Users and cohorts");
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine(ImGui::GetWindowWidth() - 210);
  if (ui::Button("Audit log", !app.task)) OpenAudit(app, go);
  ImGui::SameLine();
  if (ui::Button("Back", !app.task)) go.Pop();
  ImGui::Separator();
  if (!v.users_problem.empty()) {
    // the store's refusal, in its words (a trainee, an instructor, a director)
    ui::ColoredText(ui::kRed, "%s", v.users_problem.c_str());
    ui::ColoredText(ui::kMuted, "Users and cohorts are managed by an admin.");
    EndScreen();
    return;
  }
  if (!v.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, v.message_ok ? ui::kGreen : ui::kRed);
    ImGui::TextWrapped("%s", v.message.c_str());
    ImGui::PopStyleColor();
  }
  const float right = 640;
  ImGui::BeginChild("user-list", ImVec2(ImGui::GetContentRegionAvail().x - right - 10, 0));
  DrawUserTable(app, v);
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("user-edit", ImVec2(right, 0));
  DrawSelected(app, go, v);
  ImGui::Separator();
  DrawAddUser(app, go, v);
  ImGui::Separator();
  DrawImport(app, go, v);
  ImGui::EndChild();
  EndScreen();
}

}  // namespace app
