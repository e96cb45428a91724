// Every shipped exercise with every one of its scripts: the expert passes with at least 80, each
// novice fails for the reason its file name gives (ID.novice-REASON.txt), and an expert run costs
// no more CPU time than it simulates (irsim run is faster than real time).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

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

// a start state's place lines name devices too: one the exercise does not allow is refused on its line
TEST(ExerciseStart, PlaceOfADeviceNotAllowedIsRefused) {
  auto entry = app::FindExercise("pci-diagnostic-left");
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const std::string path = ::testing::TempDir() + "/irsim_place_refused.txt";
  {
    std::ofstream f(path);
    f << "# a guide the exercise does not list\n0 place guide guide-6f-jl4 to \"left main\" 7 mm\n+ hold 1 s\n";
  }
  auto run = app::RunExercise(entry.value().exercise, path, NoRecord());
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find(path + ":2: device 'guide-6f-jl4' is not one the exercise allows ("), std::string::npos)
      << run.error().message;
  EXPECT_NE(run.error().message.find("$.devices)"), std::string::npos) << run.error().message;
  std::remove(path.c_str());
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
