// Every shipped exercise with every one of its scripts: the expert passes with at least 80, each
// novice fails for the reason its file name gives (ID.novice-REASON.txt), and an expert run costs
// no more CPU time than it simulates (irsim run is faster than real time).
#include <gtest/gtest.h>

#include "cli/exercise_run.h"

namespace {

app::ExerciseRunOptions NoRecord() {
  app::ExerciseRunOptions o;
  o.record = false;
  return o;
}

class ShippedExercise : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedExercise, ExpertPassesNovicesFailForTheirReason) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  const auto scripts = curricula::ScriptsOf(entry.value().path, ex.id);
  ASSERT_FALSE(scripts.expert.empty());
  auto expert = app::RunExercise(ex, scripts.expert, NoRecord());
  ASSERT_TRUE(expert.ok()) << expert.error().message;
  std::string debrief;
  for (const auto& l : expert.value().debrief) debrief += l + "\n";
  EXPECT_TRUE(expert.value().score.pass) << debrief;
  EXPECT_GE(expert.value().score.score, 80) << debrief;
  // CPU time, not wall time: the bound is on what the run costs, not on what else the machine runs
  EXPECT_LE(expert.value().cpu_time_s, expert.value().summary.end_time) << "slower than real time";
  ASSERT_GE(scripts.novices.size(), 2u);
  for (size_t i = 0; i < scripts.novices.size(); ++i) {
    auto run = app::RunExercise(ex, scripts.novices[i], NoRecord());
    ASSERT_TRUE(run.ok()) << run.error().message;
    std::string d;
    for (const auto& l : run.value().debrief) d += l + "\n";
    EXPECT_FALSE(run.value().score.pass) << scripts.novices[i] << "\n" << d;
    EXPECT_EQ(run.value().score.fail_reason, scripts.reasons[i]) << scripts.novices[i] << "\n" << d;
  }
}

std::vector<std::string> Ids() {
  std::vector<std::string> ids;
  auto all = app::LoadExercises();
  if (all.ok())
    for (const auto& e : all.value()) ids.push_back(e.exercise.id);
  return ids;
}

std::string Name(const ::testing::TestParamInfo<std::string>& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Exercises, ShippedExercise, ::testing::ValuesIn(Ids()), Name);

}  // namespace
