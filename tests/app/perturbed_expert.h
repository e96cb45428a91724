// Perturbed experts (issue 21, "Tests"): an exercise's expert script transformed by
// sim::PerturbScript (sim/script_perturb.h) and run as an attempt. Shared by the CI's one run per
// kind per exercise (perturbed_expert_test.cpp) and the full grid (label validation).
#pragma once

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli/exercise_run.h"

namespace perturbed {

/// The attempt of `id`'s expert perturbed by `kind` (`site`: the pull-back site, -1 the last);
/// fails the test (and returns an error) when the script cannot be made or run.
inline sim::Result<app::ExerciseRunResult> Run(const std::string& id, sim::PerturbKind kind, int site = -1) {
  auto entry = app::FindExercise(id);
  if (!entry) return entry.error();
  auto text = app::PerturbedExpert(entry.value(), kind, site);
  if (!text) return text.error();
  const std::string path = ::testing::TempDir() + "/" + id + ".perturbed-" + sim::PerturbKindName(kind) +
                           (site >= 0 ? "-" + std::to_string(site) : "") + ".txt";
  std::ofstream(path) << text.value();
  app::ExerciseRunOptions o;
  o.record = false;
  auto run = app::RunExercise(entry.value().exercise, path, o);
  std::remove(path.c_str());
  return run;
}

/// The debrief as one text, for failure messages.
inline std::string Debrief(const app::ExerciseRunResult& r) {
  std::string d;
  for (const auto& l : r.debrief) d += l + "\n";
  return d;
}

}  // namespace perturbed
