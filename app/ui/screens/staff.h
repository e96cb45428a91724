// What the staff's screens show (cohorts.cpp, trainee.cpp, dashboard.cpp, export.cpp), read from
// the store when a screen opens, on a worker (AppState::Start), never per frame. Each view keeps
// the store's refusal as its `problem`: a role that may not see something gets that message,
// never an empty table. The export runs on a thread of its own with a progress bar and Cancel.
#pragma once

#include <atomic>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "assess/jigsaw_results.h"
#include "assess/progression.h"
#include "assess/review.h"
#include "assess/store.h"
#include "ui/screens/app_state.h"

namespace app {

struct CohortsView {
  std::string problem;                          ///< why nothing is shown ("" = shown)
  bool loaded = false;
  std::vector<assess::CohortData> data;         ///< one per cohort the actor may review, in the date range
  std::vector<assess::CohortReview> reviews;    ///< the table of each, for `exercise`
  std::string exercise;                         ///< filter ("" = every exercise)
  std::string from, to;                         ///< date filter as typed (YYYY-MM-DD, "" = open)
  std::string filter_problem;                   ///< a malformed date, named
  int sort_column = 0;                          ///< TableColumn order; ImGui's sort specs set it
  bool ascending = true;
};

struct TraineeView {
  std::string trainee, problem;
  bool loaded = false;
  std::vector<assess::AttemptRow> attempts;     ///< oldest first
  std::vector<assess::ExerciseCurve> curves;
  std::optional<assess::Progress> progress;
  std::vector<assess::JigsawBest> jigsaw;       ///< the anatomy jigsaw's best per region and mode
  int tab = 0;                                  ///< 0 learning curves, 1 the attempts
};

struct DashboardView {
  std::string problem;
  bool loaded = false;
  std::vector<assess::CohortOverview> cohorts;
};

/// A cohort report written on a thread of its own: the same functions as `irsim report`.
class ExportJob {
 public:
  /// Starts reading `cohort` (as `actor`, audited as an export) and writing it to `path`.
  ExportJob(assess::Store& store, const assess::Actor& actor, std::string cohort, assess::DateRange range,
            std::string format, std::string path);
  ~ExportJob();
  bool running();                       ///< not finished yet
  double fraction() const { return fraction_.load(); }
  void Cancel() { cancel_ = true; }
  /// Once finished: "" when written, else why not (a cancel says so).
  const std::string& problem();
  const std::string& path() const { return path_; }
  size_t attempts() const { return attempts_; }

 private:
  std::string path_, problem_;
  size_t attempts_ = 0;
  std::atomic<double> fraction_{0};
  std::atomic<bool> cancel_{false};
  std::future<std::string> done_;
  bool finished_ = false;
};

struct ExportForm {
  std::string problem;                          ///< the store's refusal for this role
  std::vector<assess::CohortInfo> cohorts;      ///< those the actor may report on
  int cohort = 0;
  std::string format = "pdf";
  std::string from, to, path;
  bool path_edited = false;                     ///< the user typed a path: keep it when the cohort changes
  std::string message;                          ///< the last export's result, or a refused form
  bool message_ok = false;
  std::unique_ptr<ExportJob> job;
};

struct StaffViews {
  CohortsView cohorts;
  TraineeView trainee;
  DashboardView dashboard;
  ExportForm export_form;
  bool busy() { return export_form.job && export_form.job->running(); }
};

/// The staff views (made on first use).
StaffViews& Staff(AppState& app);
/// The first lines of a staff screen: its title, and Back (to the screen before). False when the
/// user went back (the screen is ended: return at once).
bool StaffHeader(AppState& app, Router& go, const char* title);
/// Draws "reading ..." while a view is read, or the store's refusal; false then (the screen is
/// ended: return at once), true when the view can be drawn.
bool StaffShowing(bool loaded, const std::string& problem, const char* reading);
/// The cohort's name as a file name stem ("PCI 2026 A" -> "PCI_2026_A").
std::string FileStem(const std::string& name);

}  // namespace app
