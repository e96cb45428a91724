// The full grids (label validation, not gated by CI; figures in docs/exercises.md):
// - perturbed experts: every exercise's expert with every kind of perturbation that applies, both
//   ways, and a pull-back after every push that allows one; at least 80 % of them pass, per
//   exercise (issue 21, "Tests");
// - engagement over a range of hands (finding 7): the engaging catheter's turns changed by -20..+20
//   deg in 10 deg steps, each with no nudge, a 5 mm push or a 5 mm pull (issue 21's "small push or
//   pull"), from the expert's approach.
// Each cell's figure is a test property (ctest --output-junit, or --gtest_output=xml).
#include <gtest/gtest.h>

#include "engagement_grid.h"
#include "perturbed_expert.h"

namespace {

std::vector<std::string> Ids() {
  std::vector<std::string> ids;
  auto all = app::LoadExercises();
  if (all)
    for (const auto& e : all.value()) ids.push_back(e.exercise.id);
  return ids;
}

std::string Name(const ::testing::TestParamInfo<std::string>& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class PerturbedGrid : public ::testing::TestWithParam<std::string> {};

TEST_P(PerturbedGrid, AtLeast80PercentPass) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  int runs = 0, passed = 0;
  std::string failed;
  auto one = [&](sim::PerturbKind k, int site) {
    auto run = perturbed::Run(GetParam(), k, site);
    ASSERT_TRUE(run.ok()) << run.error().message;
    const std::string name = std::string(sim::PerturbKindName(k)) + (site >= 0 ? "@" + std::to_string(site) : "");
    ++runs;
    passed += run.value().score.pass;
    if (!run.value().score.pass) failed += " " + name + " (" + run.value().score.fail_reason + ")";
    char v[96];
    std::snprintf(v, sizeof v, "%.1f %s", run.value().score.score, run.value().score.fail_reason.c_str());
    RecordProperty(name, v);
    std::printf("%s %s: %s\n", GetParam().c_str(), name.c_str(), v);
  };
  for (sim::PerturbKind k : sim::AllPerturbKinds())
    if (k != sim::PerturbKind::Pullback && app::PerturbedExpert(entry.value(), k).ok()) one(k, -1);
  for (int s = 0; s < app::ExpertPullbackSites(entry.value()); ++s) one(sim::PerturbKind::Pullback, s);
  RecordProperty("passed", std::to_string(passed) + " of " + std::to_string(runs));
  std::printf("%s: %d of %d perturbed experts pass;%s\n", GetParam().c_str(), passed, runs, failed.c_str());
  EXPECT_GE(passed * 5, runs * 4) << passed << " of " << runs << " pass; failed:" << failed;
}

INSTANTIATE_TEST_SUITE_P(Exercises, PerturbedGrid, ::testing::ValuesIn(Ids()), Name);

class EngagementFullGrid : public ::testing::TestWithParam<std::string> {};

TEST_P(EngagementFullGrid, EngagesOverARangeOfHands) {
  const enggrid::Grid g = enggrid::Run(GetParam(), {-20, -10, 0, 10, 20}, {0, 5, -5});
  ASSERT_TRUE(g.error.empty()) << g.error;
  std::string missed;
  for (const enggrid::Cell& c : g.cells) {
    RecordProperty(enggrid::Describe(c), c.engaged ? "engaged" : "not engaged, in " + c.last_segment);
    if (!c.engaged) missed += "\n  " + enggrid::Describe(c) + ": longest " + std::to_string(c.longest_s) + " s, in " + c.last_segment;
  }
  std::printf("%s: %d of %zu cells engage%s\n", GetParam().c_str(), g.Engaged(), g.cells.size(), missed.c_str());
  RecordProperty("engaged", std::to_string(g.Engaged()) + " of " + std::to_string(g.cells.size()));
  EXPECT_GE(g.Engaged() * 5, static_cast<int>(g.cells.size()) * 4) << missed;
}

INSTANTIATE_TEST_SUITE_P(Catheters, EngagementFullGrid,
                         ::testing::Values("pci-diagnostic-right", "pci-diagnostic-left", "neuro-diagnostic-carotid"), Name);

}  // namespace
