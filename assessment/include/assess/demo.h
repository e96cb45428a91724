// Demo and benchmark databases: plausible cohorts of trainees working through the PCI and neuro
// curricula, with learning curves that improve with practice and some trainees who plateau.
// The attempts are synthetic (no exercise files exist yet to run: issue 15); they are drawn from
// a seeded sim::Rng, so the same options give the same database.
#pragma once

#include <cstdint>
#include <vector>

#include "assess/store.h"

namespace assess {

struct DemoOptions {
  int trainees = 24;            ///< trainees in all, split into cohorts of `cohort_size`
  int attempts = 40;            ///< attempts per trainee
  uint64_t seed = 1;
  int cohort_size = 8;          ///< 0 = one cohort of everyone
  int64_t start_ms = 1782864000000;  ///< first day of the academic year (2026-07-01 UTC)
};

/// The stages and exercises of the demo curricula (PCI and neuro tracks), with benchmarks.
std::vector<ExerciseDesc> DemoCurriculum();

/// Fills `store` (an admin's session) with the demo curricula, a director, one instructor per
/// cohort, the trainees (accounts without passwords until an admin sets them) and their attempts.
Status FillDemo(Store& store, const Actor& admin, const DemoOptions& options);

}  // namespace assess
