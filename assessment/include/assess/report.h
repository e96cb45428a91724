// Cohort reports for instructors and program directors: CSV (one row per attempt) and a PDF
// dashboard drawn with cairo (summary, progress through the stages, learning curves against
// the expert benchmark, proficiency status, the exercises where the cohort struggles most).
// Both read a CohortData (Store::ReadCohort), so the access rules and the audit apply.
#pragma once

#include <string>
#include <vector>

#include "assess/store.h"

namespace assess {

/// "2026-07-01" (UTC) to Unix ms at 00:00; an error names the text and the expected form.
Result<int64_t> ParseDate(const std::string& text);
/// Unix ms to "2026-07-01" (UTC).
std::string FormatDate(int64_t ms);

/// One trainee's standing, as the PDF shows it.
struct TraineeProgress {
  std::string name;
  std::string track;            ///< the curriculum they attempt most
  int attempts = 0, passes = 0;
  int stages_total = 0, stages_done = 0;
  std::string current;          ///< exercise id they are on ("" once proficient)
  std::string status;           ///< "Proficient", "Progressing", "Plateau", "Not started"
  double recent_mean = 0;       ///< mean score of the last 5 complete attempts
};

struct ExerciseStruggle {
  int exercise = 0;             ///< index into CohortData::exercises
  int attempts = 0;
  double pass_rate = 0;         ///< passes / complete attempts
  double attempts_to_advance = 0;  ///< mean over trainees who advanced
  int stuck = 0;                ///< trainees currently on it with a plateau
};

struct CohortSummary {
  std::vector<TraineeProgress> trainees;
  std::vector<ExerciseStruggle> struggles;  ///< worst first
  int attempts = 0, complete = 0, passes = 0, aborted = 0, incomplete = 0;
  int proficient = 0, plateau = 0;
};

/// The summary the PDF draws (pure function of the data).
CohortSummary Summarize(const CohortData& data);

/// Whether a report may be written to `path`: it is written to PATH.part and renamed over PATH,
/// which would replace a device, a folder's link, a pipe or a symbolic link with a regular file,
/// so either must be absent or a regular file. Refused with the reason; nothing is touched.
Status CheckReportDestination(const std::string& path);

/// One row per attempt: trainee, exercise, version, curriculum, stage, date, start, duration,
/// status, score, pass, then one column per metric.
Status WriteCohortCsv(const CohortData& data, const std::string& path);
/// The PDF dashboard (A4 landscape).
Status WriteCohortPdf(const CohortData& data, const std::string& path);

}  // namespace assess
