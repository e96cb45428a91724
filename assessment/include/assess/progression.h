// Progression through a curriculum: which stages are open, each exercise's state, streaks toward
// the unlock rules, passed and proficient. One function over the store (Progress), used by the
// home screen, `irsim progress` and the cohort reports (report.cpp), so they cannot disagree.
//
// The definitions, once:
// - An attempt counts when it is complete and its driver counts (AttemptRow::counts: a script's,
//   ui-drive's and a practice attempt neither count nor break a streak, nor do aborted and
//   incomplete ones). Every version of an exercise counts toward it.
// - A pass in a streak is a complete, counted pass at the score with no critical error: a
//   critical error ends the streak whatever the score.
// - A stage is judged by the strictest unlock rule of the stages that wait for it (the most
//   passes in a row, the highest score), or by its own rule when none waits for it.
// - An exercise is *passed* when it has had that many complete passes in a row at that score
//   or more (one passing attempt alone does not pass it when the rule asks for two).
// - A stage's unlock rule (StageRule: after, passes_in_a_row, min_score) is met when every
//   exercise of every `after` stage has had `passes_in_a_row` complete passes in a row at
//   `min_score` or more. Once met it stays met: a later bad attempt does not lock a stage again.
//   A stage with no `after` is open from the start. A rule with "sign_off" also needs each of
//   its `after` stages signed off for the trainee by an instructor (Store::SignOffStage); until
//   then the stage stays locked, waiting for it.
// - A stage is *passed* when it is open and every exercise in it is passed.
// - Proficiency is proficiency-based progression's (Gallagher et al., Ann Surg 2005;
//   Angelo et al., Am J Surg 2015): the expert benchmark reached on consecutive trials. An
//   attempt *reaches the benchmark* when it is a counted pass with no critical error and, on every
//   metric its exercise version registered an expert value for (ExerciseDesc::expert_metrics:
//   the expert script's real run, lower is better), it is at most kBenchmarkMultiple times the
//   expert's value (the cohort screens' green band of "multiples of the expert"). An exercise
//   with no expert metric registered is judged on the score: at or above its expert_score. An
//   exercise is *proficient* when it is passed and has had its stage's streak_needed such attempts
//   in a row (counted complete attempts that do not reach it break the run). A stage is
//   proficient when every exercise in it is, a track when every stage is; nothing else defines
//   proficient.
#pragma once

#include <string>
#include <vector>

#include "assess/store.h"

namespace assess {

enum class ProgressState { Locked, Open, Passed, Proficient };

/// How far past the expert's value of a metric an attempt may be and still reach the benchmark.
constexpr double kBenchmarkMultiple = 1.25;
/// "locked", "open", "passed", "proficient".
const char* ProgressStateName(ProgressState s);

struct ExerciseProgress {
  std::string exercise_id, title;
  ProgressState state = ProgressState::Locked;
  int attempts = 0;          ///< every attempt (any status)
  int complete = 0;          ///< complete attempts
  bool has_score = false;    ///< complete > 0
  double best = 0, last = 0; ///< best and last complete score
  int64_t last_attempt = 0;  ///< id of the newest attempt (0: none)
  bool passed = false;
  /// Passes in a row, newest last, at the score this stage is judged by (streak_score).
  int streak = 0;
  int best_streak = 0;       ///< the longest such run so far
  /// Attempts stored that do not count (a script's, ui-drive's, practice): shown, never counted.
  int uncounted = 0;
  /// The expert benchmark: reached so many times in a row now (and at best), of streak_needed.
  int benchmark_streak = 0, best_benchmark_streak = 0;
  bool proficient = false;
  /// What the benchmark is, in words: "fluoro_time_s <= 1.25 x 28.4 s, ..." or "score >= 95".
  std::string benchmark;
};

struct StageProgress {
  std::string stage_id, title;
  ProgressState state = ProgressState::Locked;
  std::vector<std::string> after;  ///< titles of the stages it waits for
  int passes_in_a_row = 0;
  double min_score = 0;
  /// "open from the start", or "pass Diagnostic coronary angiography twice in a row at 80 or more".
  std::string rule;
  /// What passes this stage: passes in a row in each exercise at streak_score or more.
  int streak_needed = 1;
  double streak_score = 0;
  std::vector<ExerciseProgress> exercises;
  /// Its unlock rule asks for the `after` stages' sign-off.
  bool needs_sign_off = false;
  /// Locked only for the sign-off: the passes are there.
  bool waiting_sign_off = false;
  /// A stage after it waits for its sign-off (so an instructor may give one) ...
  bool sign_off_asked = false;
  /// ... and this trainee has it: by whom ("" none).
  std::string signed_off_by;
  int64_t signed_off_ms = 0;
};

struct TrackProgress {
  std::string curriculum, track_id, title;
  std::vector<StageProgress> stages;
  int stages_passed = 0;
  bool proficient = false;
  /// The first exercise not yet passed in an open stage ("" once every stage is passed).
  std::string current;
};

struct Progress {
  std::string trainee;
  std::vector<TrackProgress> tracks;
  /// Attempts of exercises no registered curriculum names (counted nowhere else).
  int unplaced_attempts = 0;
};

/// The pure function: progress through `curricula` given the trainee's attempts (any order; ids
/// break ties of start time; with their metrics for the benchmark) and the registered exercise
/// versions (`exercises`: the benchmarks; an exercise none of them names has none and cannot be
/// proficient).
Progress ComputeProgress(const std::vector<CurriculumRules>& curricula, const std::vector<AttemptRow>& attempts,
                         const std::vector<SignOff>& sign_offs = {}, const std::vector<ExerciseDesc>& exercises = {});

/// Whether `attempt` reaches the expert benchmark of `exercise` (the version it was of).
bool ReachesBenchmark(const AttemptRow& attempt, const ExerciseDesc& exercise);

/// "" when `exercise_id` is open to the trainee in some stage of `p` (or no stage names it); else
/// why not, for the refusal: "locked: pass Diagnostic coronary angiography twice in a row at 80 or
/// more" or "locked: waiting for an instructor's sign-off of Diagnostic carotid angiography".
std::string LockedRule(const Progress& p, const std::string& exercise_id);

/// The trainee's progress through every curriculum the store has registered (the actor must be
/// allowed to see the trainee's attempts).
Result<Progress> ReadProgress(Store& store, const Actor& actor, const std::string& trainee);

/// The stage rules implied by registered exercises alone (for databases whose curricula were
/// never registered, e.g. made before schema 3): per curriculum name, stages by number, each
/// after the one before it, at its predecessor's passes_to_advance and pass mark.
std::vector<CurriculumRules> RulesFromExercises(const std::vector<ExerciseDesc>& exercises);

/// What an attempt did to progression, in a sentence for the debrief: e.g. "2 of 2 passes at 80
/// or more: Coronary intervention: balloon and stent is now open", or "1 of 2 passes at 80 or
/// more toward Coronary intervention". `before` is the progress without the attempt.
std::string ProgressChange(const Progress& before, const Progress& after, const std::string& exercise_id);

/// Progress as JSON (`irsim progress --json`).
std::string ProgressJson(const Progress& p);

}  // namespace assess
