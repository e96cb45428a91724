// Every shipped exercise with every one of its scripts: the expert passes with at least 80, each
// novice fails for the reason its file name gives (ID.novice-REASON.txt), and an expert run costs
// no more CPU time than it simulates (irsim run is faster than real time).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "cli/exercise_run.h"
#include "content/content.h"
#include "sim/anatomy.h"

namespace {

app::ExerciseRunOptions NoRecord() {
  app::ExerciseRunOptions o;
  o.record = false;
  return o;
}

// an exercise on an imported anatomy whose wall is in the shared data folder, on a machine
// without it (its refusal is tested in real_exercises_test.cpp)
bool NeedsAbsentSharedData(const assess::Exercise& ex) {
  auto tree = app::LoadAnatomyByName(ex.anatomy);
  return tree.ok() && sim::NeedsSharedData(tree.value()) && !sim::ResolveAnatomyRelative(tree->wall, tree->wall.file).ok();
}

class ShippedExercise : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedExercise, ExpertPassesNovicesFailForTheirReason) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  if (NeedsAbsentSharedData(ex)) GTEST_SKIP() << ex.id << " needs the shared real data (docs/real_anatomy.md)";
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
    EXPECT_LE(run.value().score.score, assess::kFailedScoreCap) << scripts.novices[i];
    RecordProperty("novice_" + scripts.reasons[i], std::to_string(run.value().score.score));
  }
  RecordProperty("expert", std::to_string(expert.value().score.score));
}

// issue 21: every attempt at the credit without the skill fails, with at most 60 (the figures go
// in docs/exercises.md as this test's properties)
TEST_P(ShippedExercise, GamingScriptsFail) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  if (NeedsAbsentSharedData(ex)) GTEST_SKIP() << ex.id << " needs the shared real data (docs/real_anatomy.md)";
  const auto scripts = curricula::ScriptsOf(entry.value().path, ex.id);
  ASSERT_FALSE(scripts.gaming.empty()) << ex.id << ": no gaming scripts";
  for (size_t i = 0; i < scripts.gaming.size(); ++i) {
    auto run = app::RunExercise(ex, scripts.gaming[i], NoRecord());
    ASSERT_TRUE(run.ok()) << run.error().message;
    std::string d;
    for (const auto& l : run.value().debrief) d += l + "\n";
    EXPECT_FALSE(run.value().score.pass) << scripts.gaming[i] << "\n" << d;
    EXPECT_LE(run.value().score.score, assess::kFailedScoreCap) << scripts.gaming[i] << "\n" << d;
    if (scripts.gaming_kinds[i] == "blind-deployment") EXPECT_EQ(run.value().score.fail_reason, "blind-deployment") << d;
    // fluoroscopy the briefing demands, left out (no-fluoro) or kept only for the deployment
    if (scripts.gaming_kinds[i] == "no-fluoro" || scripts.gaming_kinds[i] == "blind-positioning")
      EXPECT_EQ(run.value().score.fail_reason, "minimum-fluoro_time_s") << d;
    // a catheter forced deep: warned of, then a dissection that fails the attempt (or, where the
    // catheter jumps out of the ostium instead of going deep, the shots it then takes are not
    // selective and an objective fails)
    if (scripts.gaming_kinds[i] == "force-deep") {
      const std::string& why = run.value().score.fail_reason;
      bool warned = false;
      for (const auto& e : run.value().summary.timeline) warned = warned || e.kind == "DeepIntubation";
      if (warned) {
        EXPECT_EQ(why, "dissection") << d;
      } else {
        EXPECT_EQ(why.rfind("objective-", 0), 0u) << d;
      }
    }
    // a root or arch shot meets no image objective: the shot was not selective
    if (scripts.gaming_kinds[i].ends_with("-shot"))
      for (size_t k = 0; k < ex.objectives.size(); ++k)
        if (ex.objectives[k].kind == assess::ObjectiveKind::Image)
          EXPECT_FALSE(run.value().summary.objectives[k].met) << scripts.gaming[i] << ": " << ex.objectives[k].id;
    RecordProperty("gaming_" + scripts.gaming_kinds[i],
                   std::to_string(run.value().score.score) + " " + run.value().score.fail_reason);
  }
}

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
