// What the admin's screens (users.cpp, audit.cpp) show and the forms they hold: read from the
// store when a screen opens and after each change, never per frame (the store is busy on a
// worker while a change or an import runs, and the screen keeps drawing from here).
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "assess/store.h"
#include "ui/screens/app_state.h"

namespace app {

struct AdminView {
  // the users screen: the store's list, or its refusal
  std::vector<assess::UserInfo> users;
  std::vector<assess::CohortInfo> cohorts;
  std::string users_problem;
  std::string selected;                       ///< the user the right-hand panel acts on
  std::string pick_role, pick_cohort, temporary_password;
  bool confirm_deactivate = false;
  std::string new_name, new_role = "trainee", new_cohort, new_password;
  std::string cohort_name, cohort_instructor;
  std::string csv_path, passwords_path;
  bool create_cohorts = false;
  std::vector<assess::UserImportProblem> import_problems;
  std::string import_file;                    ///< the CSV the problems are of
  std::string message;                        ///< what the last change did (or why not)
  bool message_ok = true;
  // a running import: users hashed of total, and the Cancel button's request
  std::atomic<int> import_done{0}, import_total{0};
  std::atomic<bool> import_cancel{false};

  // the audit screen: the filter as typed, the rows it selected, or the refusal
  std::string f_actor, f_action, f_target, f_from, f_to;
  std::vector<assess::AuditRow> audit;
  std::string audit_problem;
  std::string audit_filter_problem;           ///< a date that does not parse
};

/// The admin view of `app`, made on first use.
AdminView& Admin(AppState& app);

}  // namespace app
