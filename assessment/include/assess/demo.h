// Demo and benchmark databases: plausible cohorts of trainees working through the shipped
// curricula, with learning curves that improve with practice and some trainees who plateau.
// Everything the demo holds of a curriculum comes from the caller (irsim demo-db and the
// headless run read the shipped files: app/session/shipped.h ShippedDemo): the curricula's stages
// and unlock rules, the exercises with their pass marks, and the benchmarks of their expert
// scripts' real runs. The learning curves are built around those runs: an attempt early on a
// trainee's curve is one of the novice scripts' real runs, one the curve puts past the pass mark
// the expert's; the curve's first scores sit near the novices' and its ceiling near the
// expert's; the attempts between are synthetic, their metrics multiples of the expert's. Each
// trainee takes the exercise the progression function says they are on, so nobody is ever at a
// locked exercise. Everything is drawn from a seeded sim::Rng: the same options (and runs) give
// the same database.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "assess/store.h"

namespace assess {

/// A shipped exercise and the real scored runs of its scripts (none with --synthetic-only).
struct DemoExercise {
  ExerciseDesc desc;                ///< registered as given (the benchmark of its expert run, if run)
  std::vector<AttemptResult> runs;  ///< runs[0] the expert's, then the novices' (may be empty)
  std::vector<double> durations_s;  ///< simulated length of each run
  /// The metrics the synthetic attempts are multiples of: the expert run's, else the rubric's targets.
  std::vector<Metric> scale;
};

struct DemoOptions {
  int trainees = 24;            ///< trainees in all, split into cohorts of `cohort_size`
  int attempts = 40;            ///< attempts per trainee
  uint64_t seed = 1;
  int cohort_size = 8;          ///< 0 = one cohort of everyone
  int64_t start_ms = 1782864000000;  ///< first day of the academic year (2026-07-01 UTC)
  std::vector<CurriculumRules> curricula;  ///< the shipped curricula (their tracks make the cohorts)
  std::vector<DemoExercise> exercises;     ///< every exercise the curricula name
  /// Every account but the admin gets it ("" none: a benchmark's database; argon2id costs about
  /// 0.1 s an account).
  std::string password;
};

/// Fills `store` (an admin's session) with the curricula and exercises of `options`, a director,
/// one instructor per cohort, the trainees and their attempts (stored as demo attempts, which
/// count). Refused without curricula or exercises.
Status FillDemo(Store& store, const Actor& admin, const DemoOptions& options);

}  // namespace assess
