// Every shipped exercise, one ctest case per run (tests/app/ci_gate.h says what CI gates): the
// expert passes with at least 80, faster than real time and within the economy rule; each novice
// fails for the reason its file name gives (ID.novice-REASON.txt); one gaming script fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "docs_table.h"
#include "ci_gate.h"
#include "cli/exercise_run.h"

namespace {

app::ExerciseRunOptions NoRecord() {
  app::ExerciseRunOptions o;
  o.record = false;
  return o;
}

// one case per exercise: its expert passes, faster than real time, and within the economy
// issue 28 asks for: at most 60 % of the exercise's contrast and fluoroscopy limits, so economy
// matters to the score and a limit is not a formality (the figures are test properties)
class ShippedExpert : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedExpert, PassesWithinItsEconomy) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  const auto scripts = curricula::ScriptsOf(entry.value().path, ex.id);
  ASSERT_FALSE(scripts.expert.empty());
  ASSERT_GE(scripts.novices.size(), 2u) << ex.id << ": at least two novices, failing for different reasons";
  ASSERT_FALSE(scripts.gaming.empty()) << ex.id << ": no gaming scripts";
  auto expert = app::RunExercise(ex, scripts.expert, NoRecord());
  ASSERT_TRUE(expert.ok()) << expert.error().message;
  const std::string debrief = cigate::Debrief(expert.value());
  EXPECT_TRUE(expert.value().score.pass) << debrief;
  EXPECT_GE(expert.value().score.score, 80) << debrief;
  // CPU time, not wall time: the bound is on what the run costs, not on what else the machine runs
  EXPECT_LE(expert.value().cpu_time_s, expert.value().summary.end_time) << "slower than real time";
  const assess::MetricValue* contrast = assess::FindValue(expert.value().summary, "contrast_mL");
  const assess::MetricValue* fluoro = assess::FindValue(expert.value().summary, "fluoro_time_s");
  ASSERT_TRUE(contrast && fluoro);
  if (ex.limits.contrast_mL > 0)
    EXPECT_LE(contrast->value, 0.6 * ex.limits.contrast_mL + 1e-9)
        << ex.id << ": the expert uses " << contrast->value << " mL of the " << ex.limits.contrast_mL << " mL limit";
  if (ex.limits.fluoro_s > 0)
    EXPECT_LE(fluoro->value, 0.6 * ex.limits.fluoro_s + 1e-9)
        << ex.id << ": the expert uses " << fluoro->value << " s of the " << ex.limits.fluoro_s << " s fluoroscopy limit";
  RecordProperty("expert", std::to_string(expert.value().score.score));
  RecordProperty("contrast_mL", std::to_string(contrast->value) + " of " + std::to_string(ex.limits.contrast_mL));
  RecordProperty("fluoro_s", std::to_string(fluoro->value) + " of " + std::to_string(ex.limits.fluoro_s));
  RecordProperty("cpu_s", std::to_string(expert.value().cpu_time_s));
  docstable::ExpectExpertFigure(ex.id, expert.value().score.score);  // issue 28: the docs' table is its run's
  std::printf("%s expert: %.1f, contrast %.1f of %.0f mL, fluoroscopy %.1f of %.0f s (%.1f s CPU)\n", ex.id.c_str(),
              expert.value().score.score, contrast->value, ex.limits.contrast_mL, fluoro->value, ex.limits.fluoro_s,
              expert.value().cpu_time_s);
}

// one case per novice script: it fails for the reason its file name
// gives (ID.novice-REASON.txt), with at most 60; the run stops at its first critical error
class ShippedNovice : public ::testing::TestWithParam<cigate::Script> {};

TEST_P(ShippedNovice, FailsForItsReason) { cigate::CheckNovice(GetParam()); }

// issue 21: an attempt at the credit without the skill fails, with at most 60. CI gates one
// gaming script per exercise (cigate::GatedIndex); every one runs under the label validation
// (tests/validation/shipped_gaming_test.cpp, whose figures go in docs/exercises.md)
class GatedGaming : public ::testing::TestWithParam<cigate::Script> {};

TEST_P(GatedGaming, Fails) { cigate::CheckGaming(GetParam(), true); }

std::string WriteScript(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// the start state is the exercise's: a script's own place line is refused on its line, with the
// reason, whether it names a new instrument or one the start already holds
TEST(ExerciseStart, PlaceInAScriptIsRefused) {
  for (const char* id : {"pci-diagnostic-left", "pci-lad-stent"}) {
    auto entry = app::FindExercise(id);
    ASSERT_TRUE(entry.ok()) << entry.error().message;
    const std::string path = WriteScript("irsim_place_refused.txt",
                                         "# the stent straight onto the lesion\n"
                                         "0 place stent stent-30x18 to \"LAD proximal\" 33 mm\n+ hold 0.5 s\n");
    auto run = app::RunExercise(entry.value().exercise, path, NoRecord());
    ASSERT_FALSE(run.ok()) << id;
    EXPECT_NE(run.error().message.find(path + ":2: place is not allowed in an exercise run: every attempt starts from the "
                                       "exercise's start state ("),
              std::string::npos)
        << run.error().message;
    std::remove(path.c_str());
  }
  auto entry = app::FindExercise("pci-lad-stent");
  ASSERT_TRUE(entry.ok());
  const std::string path = WriteScript("irsim_place_start.txt", "0 place balloon stent-30x18 to \"LAD proximal\" 33 mm\n");
  auto run = app::RunExercise(entry.value().exercise, path, NoRecord());
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find(path + ":1: place is not allowed: 'balloon' is already in place in the start state"),
            std::string::npos)
      << run.error().message;
  std::remove(path.c_str());
}

// every attempt starts from $.start: a script that only waits finds the guide, wire and balloon where
// the file puts them (the balloon on the lesion, so the stent is not), and an insert of a device
// the exercise does not allow is still refused on its line
TEST(ExerciseStart, EveryAttemptStartsFromTheExercisesStart) {
  auto entry = app::FindExercise("pci-lad-stent");
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  ASSERT_EQ(ex.start.size(), 3u);
  const std::string wait = WriteScript("irsim_wait.txt", "+ hold 1 s\n");
  auto run = app::RunExercise(ex, wait, NoRecord());
  ASSERT_TRUE(run.ok()) << run.error().message;
  // the wire crosses the lesion in the start, but nothing is stented
  const auto& objectives = run.value().summary.objectives;
  ASSERT_EQ(objectives.size(), ex.objectives.size());
  for (const auto& o : objectives)
    if (o.id == "stent_lesion") EXPECT_FALSE(o.met);
  EXPECT_FALSE(run.value().score.pass);
  const std::string bad = WriteScript("irsim_bad_device.txt", "+ hold 0.5 s\n+ insert cath cath-5f-jl4\n");
  auto refused = app::RunExercise(ex, bad, NoRecord());
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find(bad + ":2: device 'cath-5f-jl4' is not one the exercise allows ("),
            std::string::npos)
      << refused.error().message;
  std::remove(wait.c_str());
  std::remove(bad.c_str());
}

// a start the World cannot lay (a depth past the segment's path) is refused naming the file's entry
TEST(ExerciseStart, UnplaceableStartIsRefused) {
  auto entry = app::FindExercise("pci-lad-stent");
  ASSERT_TRUE(entry.ok());
  assess::Exercise ex = entry.value().exercise;
  ex.start[1].depth_mm = 900;  // the wire far past the LAD's end
  const std::string wait = WriteScript("irsim_wait2.txt", "+ hold 0.1 s\n");
  auto run = app::RunExercise(ex, wait, NoRecord());
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find("$.start.instruments[1]: cannot place wire (wire-014-workhorse): "), std::string::npos)
      << run.error().message;
  std::remove(wait.c_str());
}

std::vector<std::string> Ids() {
  std::vector<std::string> ids;
  auto all = app::LoadExercises();
  if (all.ok())
    for (const auto& e : all.value())
      if (cigate::Runnable(e.exercise)) ids.push_back(e.exercise.id);
  return ids;
}

std::string Name(const ::testing::TestParamInfo<std::string>& p) { return cigate::TestName(p.param, ""); }
std::string ScriptName(const ::testing::TestParamInfo<cigate::Script>& p) {
  return cigate::TestName(p.param.exercise, p.param.name);
}

INSTANTIATE_TEST_SUITE_P(Exercises, ShippedExpert, ::testing::ValuesIn(Ids()), Name);
INSTANTIATE_TEST_SUITE_P(Exercises, ShippedNovice, ::testing::ValuesIn(cigate::Novices()), ScriptName);
INSTANTIATE_TEST_SUITE_P(Exercises, GatedGaming, ::testing::ValuesIn(cigate::Gaming(true)), ScriptName);

}  // namespace
