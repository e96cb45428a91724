// Demo and benchmark databases: plausible cohorts of trainees working through the PCI and neuro
// curricula, with learning curves that improve with practice and some trainees who plateau.
// Exercises that ship with scripts (curricula/exercises) take their attempts from real scored runs
// of those scripts (DemoOptions::real): an attempt early on the learning curve is one of the
// novice runs, one the trainee's curve puts past the pass mark the expert's; the others stay
// synthetic. Everything is drawn from a seeded sim::Rng, so the same options (and runs) give the
// same database.
#pragma once

#include <cstdint>
#include <vector>

#include "assess/store.h"

namespace assess {

/// A shipped exercise and the real scored runs of its scripts.
struct RealExercise {
  ExerciseDesc desc;             ///< with the expert benchmark of its real expert run
  std::string replaces;          ///< the synthetic demo exercise whose place in the curriculum it takes
  std::vector<AttemptResult> runs;  ///< runs[0] the expert's, then the novices'
  std::vector<double> durations_s;  ///< simulated length of each run
};

struct DemoOptions {
  int trainees = 24;            ///< trainees in all, split into cohorts of `cohort_size`
  int attempts = 40;            ///< attempts per trainee
  uint64_t seed = 1;
  int cohort_size = 8;          ///< 0 = one cohort of everyone
  int64_t start_ms = 1782864000000;  ///< first day of the academic year (2026-07-01 UTC)
  std::vector<RealExercise> real;    ///< exercises with real runs (each run's record stored once)
};

/// The stages and exercises of the demo curricula (PCI and neuro tracks), with benchmarks.
std::vector<ExerciseDesc> DemoCurriculum();

/// Fills `store` (an admin's session) with the demo curricula, a director, one instructor per
/// cohort, the trainees (accounts without passwords until an admin sets them) and their attempts.
Status FillDemo(Store& store, const Actor& admin, const DemoOptions& options);

}  // namespace assess
