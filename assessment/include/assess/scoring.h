// Rubric scoring and the debrief: pure functions of a recorded run (RunSummary) and a rubric,
// so a new rubric can score an old run without re-simulating it (irsim rescore) and a replay's
// score can be checked (irsim replay verify).
//
// Points per metric: weight at or below the target, 0 at or above the limit, linear between (a
// proficiency benchmark is a target set from experts' mean performance, Gallagher 2005, DOMAIN.md
// §8). The score is 100 x points / total weight. Pass: every required objective met, no critical
// error the rubric names, and the score at least the pass mark. Each hint the trainee took costs
// its points (the run's hint_points metric) off the metrics' score, never below 0: a hint can
// only lower a score. A failed attempt's score is capped
// at kFailedScoreCap (below any pass mark the shipped exercises use), so no stored score of a
// failed attempt reads as a pass; the points as earned are kept in ScoreResult::points_score.
#pragma once

#include <string>
#include <vector>

#include "assess/exercise.h"
#include "assess/metrics.h"

namespace assess {

struct ScoredMetric {
  std::string metric;
  double value = 0;
  bool present = false;  ///< false: the run has no such metric (0 points)
  double target = 0, limit = 0, weight = 0;
  double points = 0;
};

/// The highest score a failed attempt (a critical error or a required objective not met) records.
constexpr double kFailedScoreCap = 60;

struct ScoreResult {
  double score = 0;   ///< 0..100; at most kFailedScoreCap when a critical error or objective fails it
  double points_score = 0;  ///< the metrics' points as earned less the hints' cost, before the cap
  int hints = 0;            ///< hints taken
  double hint_points = 0;   ///< what they cost (subtracted from the score)
  bool pass = false;
  /// Why it failed, first reason: a critical error's kind ("perforation"), "objective-ID" for a
  /// required objective not met, or "score" below the pass mark; "" when it passed.
  std::string fail_reason;
  std::vector<ScoredMetric> items;
  std::vector<CriticalEvent> critical;  ///< the run's critical errors the rubric fails on
};

/// The critical errors of a run under a rubric: the run's own (the engine's) that the rubric
/// names, and every metric over its limit that the rubric marks critical.
std::vector<CriticalEvent> CriticalErrors(const RunSummary& run, const Rubric& rubric);
ScoreResult Score(const RunSummary& run, const Rubric& rubric);
/// Plain-word lines for the trainee: the result, each metric with value, target, limit and
/// points, the objectives met and when, the critical errors with time and place.
std::vector<std::string> Debrief(const Exercise& exercise, const RunSummary& run, const ScoreResult& score);

}  // namespace assess
