// The audit log (a director's or an admin's screen): who viewed, replayed or exported what, who
// logged in or failed to, who changed which account, when; filtered by user, action, a part of
// the target and a date range, newest first. The store decides who may read it
// (Store::ReadAudit): anyone else sees its refusal, not an empty table.
#include <imgui.h>

#include <ctime>

#include "session/accounts.h"  // SetAuditDates
#include "ui/screens/admin_view.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

namespace {

std::string Stamp(int64_t ms) {
  const time_t t = static_cast<time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S", &tm);
  return b;
}

// reads the rows the typed filter selects; a date that does not parse is said, nothing read
void Read(AppState& app, const assess::Actor& actor) {
  AdminView& v = Admin(app);
  assess::AuditFilter f;
  f.actor = v.f_actor;
  f.action = v.f_action;
  f.target = v.f_target;
  v.audit_filter_problem.clear();
  if (auto st = SetAuditDates(v.f_from, v.f_to, &f); !st) {
    v.audit_filter_problem = st.error().message;
    return;
  }
  auto rows = app.store->ReadAudit(actor, f);
  if (!rows) {
    v.audit.clear();
    v.audit_problem = rows.error().message;
    return;
  }
  v.audit_problem.clear();
  v.audit = std::move(*rows);
}

void DrawFilter(AppState& app, Router& go, AdminView& v) {
  bool apply = false;
  apply |= ui::InputText("User##audit", v.f_actor, false, 150);
  ImGui::SameLine();
  apply |= ui::InputText("Action##audit", v.f_action, false, 130);
  ImGui::SameLine();
  apply |= ui::InputText("Target contains", v.f_target, false, 170);
  ImGui::SameLine();
  apply |= ui::InputText("From##audit", v.f_from, false, 100);
  ImGui::SameLine();
  apply |= ui::InputText("To##audit", v.f_to, false, 100);
  ImGui::SameLine();
  if ((ui::Button("Apply", !app.task) || apply) && !app.task) Read(app, *go.actor);
  ImGui::SameLine();
  if (ui::Button("Clear", !app.task)) {
    v.f_actor.clear();
    v.f_action.clear();
    v.f_target.clear();
    v.f_from.clear();
    v.f_to.clear();
    Read(app, *go.actor);
  }
  ui::ColoredText(ui::kMuted, "Actions: login, login-failed, login-deactivated, view, replay, export, feedback, add-user, "
                              "import-users, reset-password, change-password, unlock, deactivate, set-role, ... "
                              "Dates YYYY-MM-DD (UTC).");
  if (!v.audit_filter_problem.empty()) ui::ColoredText(ui::kRed, "%s", v.audit_filter_problem.c_str());
}

void DrawRows(const AdminView& v) {
  ImGui::Text("%zu entries, newest first%s", v.audit.size(), v.audit.size() >= 2000 ? " (the newest 2000: narrow the filter)" : "");
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY |
                                ImGuiTableFlags_SizingStretchProp;
  if (!ImGui::BeginTable("audit", 4, flags, ImVec2(0, ImGui::GetContentRegionAvail().y))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("When (UTC)", 0, 1.3f);
  ImGui::TableSetupColumn("Who", 0, 1.4f);
  ImGui::TableSetupColumn("Action", 0, 1.1f);
  ImGui::TableSetupColumn("What", 0, 4.0f);
  ImGui::TableHeadersRow();
  ImGuiListClipper clip;
  clip.Begin(static_cast<int>(v.audit.size()));
  while (clip.Step())
    for (int i = clip.DisplayStart; i < clip.DisplayEnd; ++i) {
      const assess::AuditRow& r = v.audit[static_cast<size_t>(i)];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(Stamp(r.at_ms).c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r.actor.c_str());
      ImGui::TableNextColumn();
      const bool alarm = r.action == "login-failed" || r.action == "login-deactivated";
      ui::ColoredText(alarm ? ui::kAmber : ImGui::GetStyle().Colors[ImGuiCol_Text], "%s", r.action.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r.target.c_str());
    }
  ImGui::EndTable();
}

}  // namespace

void OpenAudit(AppState& app, Router& go) {
  if (!go.actor) return;
  Read(app, *go.actor);
  go.Push({Screen::Audit});
}

void DrawAudit(AppState& app, Router& go) {
  BeginScreen("audit");
  AdminView& v = Admin(app);
  ImGui::SetWindowFontScale(1.5f);
  ImGui::TextUnformatted("Audit log");
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine(ImGui::GetWindowWidth() - 80);
  if (ui::Button("Back", !app.task)) go.Pop();
  ImGui::Separator();
  if (!v.audit_problem.empty()) {
    ui::ColoredText(ui::kRed, "%s", v.audit_problem.c_str());
    ui::ColoredText(ui::kMuted, "The audit log is read by a program director or an admin.");
    EndScreen();
    return;
  }
  DrawFilter(app, go, v);
  DrawRows(v);
  EndScreen();
}

}  // namespace app
