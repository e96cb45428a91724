// Perturbed experts in CI (issue 21, "Tests"; issue 28, "CI time"): for every exercise, one attempt
// with one kind of perturbation that applies to its expert (speed, hold, roll, pull-back after its
// last push), chosen by cigate::GatedKind (ci_gate.h), its own ctest case so ctest -j2 spreads
// them; the full grid, every kind both ways and a pull-back after every push, runs under the label
// validation (tests/validation/perturbed_grid_test.cpp). Each must pass.
#include <gtest/gtest.h>

#include "ci_gate.h"
#include "perturbed_expert.h"

namespace {

struct Case {
  std::string exercise;
  sim::PerturbKind kind;
};

// one kind per exercise, cigate::GatedKind's of the kinds that apply to its expert
std::vector<Case> Cases() {
  std::vector<Case> cases;
  auto all = app::LoadExercises();
  if (!all) return cases;
  for (const auto& e : all.value()) {
    const std::vector<sim::PerturbKind> kinds = cigate::PerturbKinds(e);
    // a kind that begins as the expert does runs from the expert's run (ShippedExpert, cigate::FromExpert)
    if (kinds.empty()) continue;
    const sim::PerturbKind k = cigate::GatedKind(e.exercise, kinds);
    auto text = app::PerturbedExpert(e, k);
    if (text && cigate::FromExpert(e.path, e.exercise, cigate::ParseTextFor(e.exercise, text.value()))) continue;
    cases.push_back({e.exercise.id, k});
  }
  return cases;
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.exercise << " " << sim::PerturbKindName(c.kind); }

class PerturbedExpert : public ::testing::TestWithParam<Case> {};

TEST_P(PerturbedExpert, Passes) {
  auto run = perturbed::Run(GetParam().exercise, GetParam().kind);
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_TRUE(run.value().score.pass) << perturbed::Debrief(run.value());
  RecordProperty("score", std::to_string(run.value().score.score));
  RecordProperty("cpu_s", std::to_string(run.value().cpu_time_s));
}

std::string Name(const ::testing::TestParamInfo<Case>& p) {
  std::string n = p.param.exercise + "_" + sim::PerturbKindName(p.param.kind);
  for (char& c : n)
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Exercises, PerturbedExpert, ::testing::ValuesIn(Cases()), Name);

}  // namespace
