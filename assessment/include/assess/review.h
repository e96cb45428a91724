// What instructors and program directors review, as pure functions over what the store returns:
// the cohort table (one row per trainee, with the flags), a trainee's learning curves per exercise,
// and the program dashboard's figures per cohort. The screens (app/ui/screens/cohorts.cpp,
// trainee.cpp, dashboard.cpp) draw these and compute nothing; the definitions are shared with the
// cohort report: the current stage and proficiency are the progression function's
// (assess/progression.h, through Summarize), the plateau is the report's rule (OnPlateau), the
// cohorts' learning curves the PDF's (CohortLearningCurve).
//
// The flags, once:
// - struggling: the trainee's last three complete attempts (at the filtered exercise, or any) failed;
// - plateau: OnPlateau over the scores at the filtered exercise, or at the trainee's current one;
// - critical: an attempt with a critical error started in the seven days before `now_ms`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "assess/report.h"
#include "assess/store.h"

namespace assess {

/// Fails in a row that make a trainee "struggling", and the window of the critical-error flag.
constexpr int kStrugglingFails = 3;
constexpr int64_t kCriticalWindowMs = 7 * 86400000LL;

/// Every cohort the actor may review (an instructor: those they teach; a director, an admin: all),
/// read for `what` (audited as a view) in [from_ms, to_ms). A trainee is refused (Store::MayReview);
/// an actor with no cohort gets an error saying so, not an empty list.
Result<std::vector<CohortData>> ReadReviewCohorts(Store& store, const Actor& actor, int64_t from_ms, int64_t to_ms,
                                                  const std::string& what);

/// One trainee of a cohort as the instructor's table shows them.
struct TraineeReviewRow {
  std::string name;
  int stage = 0;             ///< current stage number (ExerciseDesc::stage); 0 not started, stages + 1 proficient
  std::string stage_title;   ///< "Coronary engagement", "proficient", "not started"
  int attempts = 0;          ///< attempts (any status) in the filter
  int uncounted = 0;         ///< of them, a script's, ui-drive's or practice (not counted, not in the scores)
  int complete = 0;
  bool has_score = false;    ///< complete > 0
  double last = 0, best = 0; ///< last and best complete score
  double pass_rate = 0;      ///< passes / complete (0..1)
  /// mean over complete attempts of fluoroscopy time (contrast volume) divided by the expert's for
  /// the same exercise: 1 = the expert benchmark; NaN when not measured
  double fluoro_x = 0, contrast_x = 0;
  bool struggling = false, plateau = false, critical = false;
};

struct CohortReview {
  std::string cohort;
  std::vector<std::string> instructors;
  std::vector<TraineeReviewRow> rows;        ///< by name
  std::vector<std::string> exercises;        ///< exercise ids with attempts (the filter's choices)
};

/// The cohort table over `data` (ReadCohort already applied the date range), counting only
/// attempts at `exercise_id` ("" = every exercise).
CohortReview ReviewCohort(const CohortData& data, const std::string& exercise_id, int64_t now_ms);

/// One exercise of a trainee: score, fluoroscopy and contrast against attempt number.
struct ExerciseCurve {
  std::string exercise_id, title;
  double pass_score = 0, expert_score = 0;
  double expert_fluoro_s = -1, expert_contrast_mL = -1;  ///< -1: no benchmark
  std::vector<int64_t> attempt;       ///< attempt ids of the complete attempts, in order
  std::vector<double> score, fluoro_s, contrast_mL;  ///< per complete attempt; -1 where not measured
  std::vector<double> running_mean;   ///< mean of the last kRunningMean scores
};
constexpr int kRunningMean = 5;

/// Every exercise a trainee attempted, in curriculum order (`exercises` as ListExercises gives
/// them; `attempts` as ListAttempts, oldest first).
std::vector<ExerciseCurve> TraineeCurves(const std::vector<AttemptRow>& attempts, const std::vector<ExerciseDesc>& exercises);

/// One cohort on the program dashboard.
struct CohortOverview {
  std::string cohort, curriculum;            ///< the curriculum most of its attempts are in
  std::vector<std::string> instructors;
  int trainees = 0, attempts = 0;
  std::vector<std::string> stage_titles;     ///< the curriculum's stages, 1..S
  /// trainees per place: index 0 not started, k at stage k, S + 1 proficient
  std::vector<int> stage_counts;
  std::vector<double> stage_pass_rate;       ///< per stage 1..S: passes / complete attempts (0..1)
  std::vector<int> stage_complete;           ///< complete attempts per stage
  int proficient = 0;
  /// median attempts (every status, every exercise) a proficient trainee took to become proficient;
  /// 0 when none is
  double median_to_proficiency = 0;
  std::vector<CurvePoint> curve;             ///< CohortLearningCurve
};
CohortOverview OverviewCohort(const CohortData& data);

}  // namespace assess
