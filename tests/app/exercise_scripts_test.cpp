// Every shipped exercise, one ctest case per run (tests/app/ci_gate.h says what CI gates): the
// expert passes with at least 80, faster than real time and within the economy rule; each novice
// fails for the reason its file name gives (ID.novice-REASON.txt); one gaming script fails. The
// gated scripts that begin as the expert does run from the expert's run, in its case.
#include <gtest/gtest.h>

#include <cstdio>
#include <unistd.h>
#include <fstream>

#include "docs_table.h"
#include "ci_gate.h"
#include "cli/exercise_run.h"
#include "shared_prefix.h"

namespace {

std::string WriteScript(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

app::ExerciseRunOptions NoRecord() {
  app::ExerciseRunOptions o;
  o.record = false;
  return o;
}

// one case per exercise: its expert passes, faster than real time, and within the economy
// issue 28 asks for: at most 60 % of the exercise's contrast and fluoroscopy limits, so economy
// matters to the score and a limit is not a formality (the figures are test properties)
// the expert's checks on its run
void CheckExpert(const assess::Exercise& ex, const app::ExerciseRunResult& run) {
  const std::string debrief = cigate::Debrief(run);
  EXPECT_TRUE(run.score.pass) << debrief;
  EXPECT_GE(run.score.score, 80) << debrief;
  // CPU time, not wall time: the bound is on what the run costs, not on what else the machine runs
  EXPECT_LE(run.cpu_time_s, run.summary.end_time) << "slower than real time";
  const assess::MetricValue* contrast = assess::FindValue(run.summary, "contrast_mL");
  const assess::MetricValue* fluoro = assess::FindValue(run.summary, "fluoro_time_s");
  ASSERT_TRUE(contrast && fluoro);
  if (ex.limits.contrast_mL > 0)
    EXPECT_LE(contrast->value, 0.6 * ex.limits.contrast_mL + 1e-9)
        << ex.id << ": the expert uses " << contrast->value << " mL of the " << ex.limits.contrast_mL << " mL limit";
  if (ex.limits.fluoro_s > 0)
    EXPECT_LE(fluoro->value, 0.6 * ex.limits.fluoro_s + 1e-9)
        << ex.id << ": the expert uses " << fluoro->value << " s of the " << ex.limits.fluoro_s << " s fluoroscopy limit";
  ::testing::Test::RecordProperty("expert", std::to_string(run.score.score));
  ::testing::Test::RecordProperty("contrast_mL", std::to_string(contrast->value) + " of " + std::to_string(ex.limits.contrast_mL));
  ::testing::Test::RecordProperty("fluoro_s", std::to_string(fluoro->value) + " of " + std::to_string(ex.limits.fluoro_s));
  ::testing::Test::RecordProperty("cpu_s", std::to_string(run.cpu_time_s));
  docstable::ExpectExpertFigure(ex.id, run.score.score);  // issue 28: the docs' table is its run's
  std::printf("%s expert: %.1f, contrast %.1f of %.0f mL, fluoroscopy %.1f of %.0f s (%.1f s CPU)\n", ex.id.c_str(),
              run.score.score, contrast->value, ex.limits.contrast_mL, fluoro->value, ex.limits.fluoro_s, run.cpu_time_s);
}

// the exercise has an expert, two novices at least and a gaming script
void CheckScriptsOf(const assess::Exercise& ex, const curricula::ExerciseScripts& scripts) {
  ASSERT_FALSE(scripts.expert.empty());
  ASSERT_GE(scripts.novices.size(), 2u) << ex.id << ": at least two novices, failing for different reasons";
  ASSERT_FALSE(scripts.gaming.empty()) << ex.id << ": no gaming scripts";
}

// one case per exercise: its expert passes, faster than real time, and within the economy issue
// 28 asks for (at most 60 % of the exercise's contrast and fluoroscopy limits, so economy matters to
// the score and a limit is not a formality); and from its run, each gated script that begins as it
// does (its novices, its gated gaming script and perturbed expert: cigate::FromExpert) goes on where
// its own lines begin, checked as its own case would check it (tests/app/shared_prefix.h). Where
// ProvesTheFork, each branch is also run on its own and must give the same state hashes, score and
// end, bit for bit.
class ShippedExpert : public ::testing::TestWithParam<std::string> {};

// SimulatePhysics.MicrowireRolled210TakesTheAca's claim, on the same hands under fluoroscopy (that
// case runs under the label validation): rolled 210 deg at the terminus, the microwire's first
// wrong branch after the microcatheter is parked there is the ACA; nothing ruptured
void CheckTheWireTakesTheAca(const app::ExerciseRunResult& r) {
  double parked = -1;
  for (const assess::ObjectiveResult& o : r.summary.objectives)
    if (o.id == "mc_at_terminus" && o.met) parked = o.t;
  ASSERT_GE(parked, 0) << "the microcatheter did not reach the terminus";
  const assess::TimelineEvent* first = nullptr;
  for (const assess::TimelineEvent& e : r.summary.timeline) {
    EXPECT_NE(e.kind, "Rupture") << e.instrument << " in " << e.segment << " at " << e.t << " s";
    if (!first && e.kind == "WrongBranch" && e.instrument == "wire" && e.t >= parked) first = &e;
  }
  ASSERT_NE(first, nullptr) << "the microwire took no wrong branch at the terminus";
  EXPECT_TRUE(first->segment == "left A1" || first->segment == "left A2") << "it took " << first->segment << " at " << first->t << " s";
  std::printf("the microwire rolled 210 deg at the terminus took %s at %.1f s\n", first->segment.c_str(), first->t);
}

TEST_P(ShippedExpert, PassesWithinItsEconomy) {
  auto entry = app::FindExercise(GetParam());
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  const auto scripts = curricula::ScriptsOf(entry.value().path, ex.id);
  ASSERT_NO_FATAL_FAILURE(CheckScriptsOf(ex, scripts));
  const bool prove = cigate::ProvesTheFork(ex);
  app::ExerciseRunOptions o = NoRecord();
  o.record = prove;  // the record's state hashes, one a second
  // a branch's own run, held to the forked one
  auto same_as_own_run = [&ex, o](const std::string& path, bool stop, const app::ExerciseRunResult& forked) {
    app::ExerciseRunOptions own_o = o;
    own_o.stop_when_failed = stop;
    auto own = app::RunExercise(ex, path, own_o);
    ASSERT_TRUE(own.ok()) << own.error().message;
    EXPECT_EQ(forked.record.hashes.size(), own.value().record.hashes.size()) << path;
    EXPECT_GT(own.value().record.hashes.size(), 1u);
    for (size_t k = 0; k < std::min(forked.record.hashes.size(), own.value().record.hashes.size()); ++k) {
      EXPECT_EQ(forked.record.hashes[k].step, own.value().record.hashes[k].step);
      ASSERT_EQ(forked.record.hashes[k].hash, own.value().record.hashes[k].hash) << path << ": at step " << forked.record.hashes[k].step;
    }
    EXPECT_EQ(forked.score.score, own.value().score.score) << path;
    EXPECT_EQ(forked.score.fail_reason, own.value().score.fail_reason) << path;
    EXPECT_EQ(forked.summary.end_time, own.value().summary.end_time) << path;
    EXPECT_EQ(forked.steps, own.value().steps) << path;
    std::printf("%s: the same %zu state hashes as its own run\n", path.c_str(), own.value().record.hashes.size());
  };
  std::vector<shared::Branch> branches;
  for (size_t i = 0; i < scripts.novices.size(); ++i) {
    const cigate::Script n{ex.id, scripts.reasons[i], scripts.novices[i]};
    if (!cigate::FromExpert(entry.value().path, ex, n.path)) continue;  // its own case (ShippedNovice)
    branches.push_back({"novice " + n.name, n.path, true, [=](const app::ExerciseRunResult& r) {
                          cigate::CheckNoviceRun(n, r);
                          if (n.exercise == "neuro-microcatheter-mca" && n.name == "wrong-branch") CheckTheWireTakesTheAca(r);
                          if (prove) same_as_own_run(n.path, true, r);
                        }});
  }
  const size_t pick = cigate::GatedGamingIndex(ex, scripts.gaming_kinds);
  const cigate::Script g{ex.id, scripts.gaming_kinds[pick], scripts.gaming[pick]};
  if (cigate::FromExpert(entry.value().path, ex, g.path)) {
    const bool stop = cigate::GamingStops(g, true);
    branches.push_back({"gaming " + g.name, g.path, stop, [=](const app::ExerciseRunResult& r) {
                          cigate::CheckGamingRun(g, ex, r);
                          if (prove) same_as_own_run(g.path, stop, r);
                        }});
  }
  // the gated perturbed expert (cigate::GatedKind), if it begins as the expert does (else
  // PerturbedExpert's own case)
  const std::vector<sim::PerturbKind> kinds = cigate::PerturbKinds(entry.value());
  std::string perturbed;
  if (!kinds.empty()) {
    const sim::PerturbKind k = cigate::GatedKind(ex, kinds);
    auto text = app::PerturbedExpert(entry.value(), k);
    ASSERT_TRUE(text.ok()) << text.error().message;
    if (cigate::FromExpert(entry.value().path, ex, cigate::ParseTextFor(ex, text.value())))
      // this process's own file: the validation's prove.* case of the exercise may run beside it
    perturbed = WriteScript(ex.id + "." + std::to_string(getpid()) + ".perturbed-" + sim::PerturbKindName(k) + ".txt", text.value());
  }
  if (!perturbed.empty()) {
    const std::string kind = perturbed.substr(perturbed.rfind(".perturbed-") + 11);
    branches.push_back({"perturbed " + kind.substr(0, kind.size() - 4), perturbed, false, [=](const app::ExerciseRunResult& r) {
                          EXPECT_TRUE(r.score.pass) << cigate::Debrief(r);
                          std::printf("%s perturbed: %.1f (%.1f s CPU)\n", ex.id.c_str(), r.score.score, r.cpu_time_s);
                          if (prove) same_as_own_run(perturbed, false, r);
                        }});
  }
  shared::Run(ex, scripts.expert, o, [&](const app::ExerciseRunResult& r) { CheckExpert(ex, r); }, branches);
  for (const shared::Branch& b : branches) {
    if (b.forked) std::printf("%s: branched at %.1f s, %.1f s CPU after it\n", b.name.c_str(), b.at_s, b.cpu_s);
    else std::printf("%s: ran on its own, %.1f s CPU\n", b.name.c_str(), b.cpu_s);
    RecordProperty(cigate::TestName(b.name, "") + "_cpu_s", std::to_string(b.cpu_s));
  }
  if (!perturbed.empty()) std::remove(perturbed.c_str());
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
