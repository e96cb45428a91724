// What CI gates of every shipped exercise (issue 28, "CI time"), one ctest case each so ctest -j2
// spreads them: its expert (with the economy rule), each novice, ONE perturbation kind and ONE
// gaming script; every gaming script and the full perturbation grid run under the label
// validation (tests/validation). The gated perturbation and gaming script of an exercise are
// chosen by GatedIndex: FNV-1a of "ID@VERSION" modulo how many there are, so the choice needs no
// list to keep, holds whatever other exercises come and go, and moves on when the exercise
// changes (a new version is gated on another of its scripts); a Costly exercise's are instead
// the cheapest (Costly, below). Shared by app_tests and
// validation_tests (docs/exercises.md, "What CI runs").
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/exercise_run.h"
#include "content/content.h"
#include "sim/anatomy.h"
#include "sim/script.h"
#include "sim/script_perturb.h"
#include "sim/script_player.h"

namespace cigate {

/// Which of `n` candidates CI gates for `ex` (n > 0).
inline size_t GatedIndex(const assess::Exercise& ex, size_t n) {
  const std::string key = ex.id + "@" + std::to_string(ex.version);
  uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
  return n ? static_cast<size_t>(h % n) : 0;
}

/// False for an exercise on an imported anatomy whose wall is in the shared data folder, on a
/// machine without it: it has no cases there (its refusal is tested in real_exercises_test.cpp).
inline bool Runnable(const assess::Exercise& ex) {
  auto tree = app::LoadAnatomyByName(ex.anatomy);
  return !(tree.ok() && sim::NeedsSharedData(tree.value()) && !sim::ResolveAnatomyRelative(tree->wall, tree->wall.file).ok());
}

/// One script of one shipped exercise: a novice (name = its REASON) or a gaming script (its KIND).
struct Script {
  std::string exercise, name, path;
};

inline void PrintTo(const Script& s, std::ostream* os) { *os << s.exercise << " " << s.name; }

/// An exercise whose expert alone costs most of what CI can give one exercise (neuro-four-vessel:
/// four vessels in one attempt, ~127 s simulated, ~27 s of CPU per run). CI gates its
/// expert, its novices, and of its perturbations and gaming scripts not GatedIndex's pick but
/// the cheapest that still tests a skill: the fast perturbation (every push and pull x1.4, the
/// shortest perturbed run) and the gaming script kCostlyGaming names (arch shots: ~50 s
/// simulated, where force-deep rams its last vessel at ~120 s); the rest run under the label
/// validation.
inline bool Costly(const assess::Exercise& ex) { return ex.id == "neuro-four-vessel"; }
inline constexpr sim::PerturbKind kCostlyPerturbation = sim::PerturbKind::Fast;
inline constexpr const char* kCostlyGaming = "arch-shot";

/// The exercise whose ShippedExpert case also runs each branch on its own and holds it to the
/// forked run's state hashes, score and end (cheap: its expert starts at the terminus, ~4 s CPU);
/// every exercise with IRSIM_PROVE_FORK=1 (the label validation's prove.* cases).
inline bool ProvesTheFork(const assess::Exercise& ex) {
  const char* all = std::getenv("IRSIM_PROVE_FORK");
  return ex.id == "neuro-m2-select" || (all && std::string(all) == "1");
}

/// The names of the instruments `ex` starts with (a script refers to them without inserting them).
inline std::vector<std::string> StartNames(const assess::Exercise& ex) {
  std::vector<std::string> start;
  for (const assess::StartInstrument& si : ex.start) start.push_back(si.name);
  return start;
}
/// The script text or file parsed for `ex` (its start's instrument names placed).
inline sim::Result<sim::Script> ParseFor(const assess::Exercise& ex, const std::string& path) {
  return sim::LoadScript(path, StartNames(ex));
}
inline sim::Result<sim::Script> ParseTextFor(const assess::Exercise& ex, const std::string& text) {
  return sim::ParseScript(text, ex.id + " (perturbed)", StartNames(ex));
}

/// True when `other` begins as the expert of the exercise (the file at `exercise_path`) does, its
/// first line at least: ShippedExpert runs it from the expert's run (tests/app/shared_prefix.h),
/// where its own lines begin, instead of in a case of its own.
inline bool FromExpert(const std::string& exercise_path, const assess::Exercise& ex, const sim::Result<sim::Script>& other) {
  auto expert = ParseFor(ex, curricula::ScriptsOf(exercise_path, ex.id).expert);
  return expert && other && sim::ScriptPlayer::FirstDifference(expert.value(), other.value()) > 0;
}
inline bool FromExpert(const std::string& exercise_path, const assess::Exercise& ex, const std::string& path) {
  return FromExpert(exercise_path, ex, ParseFor(ex, path));
}

/// The gaming script CI gates of `kinds` (the exercise's gaming scripts' KINDs): GatedIndex's, or a
/// Costly exercise's kCostlyGaming.
inline size_t GatedGamingIndex(const assess::Exercise& ex, const std::vector<std::string>& kinds) {
  if (Costly(ex))
    for (size_t i = 0; i < kinds.size(); ++i)
      if (kinds[i] == kCostlyGaming) return i;
  return GatedIndex(ex, kinds.size());
}

/// Every novice script of every runnable shipped exercise (`gaming` false: name = its REASON), or
/// every gaming script (its KIND), or (`gated`) the one gaming script GatedIndex picks of each;
/// `gated` leaves out the scripts ShippedExpert runs from the expert's run (FromExpert).
inline std::vector<Script> Collect(bool gaming, bool gated) {
  std::vector<Script> out;
  auto all = app::LoadExercises();
  if (!all) return out;
  for (const auto& e : all.value()) {
    if (!Runnable(e.exercise)) continue;
    const auto s = curricula::ScriptsOf(e.path, e.exercise.id);
    const std::vector<std::string>& paths = gaming ? s.gaming : s.novices;
    const std::vector<std::string>& names = gaming ? s.gaming_kinds : s.reasons;
    const size_t pick = GatedGamingIndex(e.exercise, names);
    const bool one = gaming && gated;
    for (size_t i = 0; i < paths.size(); ++i)
      if ((!one || i == pick) && !(gated && FromExpert(e.path, e.exercise, paths[i])))
        out.push_back({e.exercise.id, names[i], paths[i]});
  }
  return out;
}

/// The novices CI gates in cases of their own (`gated`: not those FromExpert), or every novice.
inline std::vector<Script> Novices(bool gated = true) { return Collect(false, gated); }
inline std::vector<Script> Gaming(bool gated) { return Collect(true, gated); }

/// A novice's run and its checks: it fails for the reason its file name gives (ID.novice-REASON.txt),
/// with at most 60; the run stops at its first critical error, which decides the reason.
inline void CheckNoviceRun(const Script& n, const app::ExerciseRunResult& run) {
  std::string d;
  for (const auto& l : run.debrief) d += l + "\n";
  EXPECT_FALSE(run.score.pass) << n.path << "\n" << d;
  EXPECT_EQ(run.score.fail_reason, n.name) << n.path << "\n" << d;
  EXPECT_LE(run.score.score, assess::kFailedScoreCap) << n.path;
  ::testing::Test::RecordProperty("score", std::to_string(run.score.score));
  ::testing::Test::RecordProperty("cpu_s", std::to_string(run.cpu_time_s));
  std::printf("%s novice %s: %.1f %s (ran to %.1f s, %.1f s CPU)\n", n.exercise.c_str(), n.name.c_str(), run.score.score,
              run.score.fail_reason.c_str(), run.summary.end_time, run.cpu_time_s);
}

inline void CheckNovice(const Script& n) {
  auto entry = app::FindExercise(n.exercise);
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  app::ExerciseRunOptions o;
  o.record = false;
  o.stop_when_failed = true;
  auto run = app::RunExercise(entry.value().exercise, n.path, o);
  ASSERT_TRUE(run.ok()) << run.error().message;
  CheckNoviceRun(n, run.value());
}

/// The perturbation kinds that apply to the exercise's expert (AllPerturbKinds order; the
/// pull-back at its last site); the one CI gates is GatedKind's.
inline std::vector<sim::PerturbKind> PerturbKinds(const app::ExerciseEntry& e) {
  std::vector<sim::PerturbKind> kinds;
  if (!Runnable(e.exercise)) return kinds;
  for (sim::PerturbKind k : sim::AllPerturbKinds())
    if (app::PerturbedExpert(e, k).ok()) kinds.push_back(k);
  return kinds;
}

/// The kind CI gates of `kinds` (those that apply to the exercise's expert, not empty).
inline sim::PerturbKind GatedKind(const assess::Exercise& ex, const std::vector<sim::PerturbKind>& kinds) {
  if (Costly(ex) && std::find(kinds.begin(), kinds.end(), kCostlyPerturbation) != kinds.end()) return kCostlyPerturbation;
  return kinds[GatedIndex(ex, kinds.size())];
}

inline std::string TestName(const std::string& a, const std::string& b) {
  std::string n = a + (b.empty() ? "" : "__" + b);
  for (char& c : n)
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

inline std::string Debrief(const app::ExerciseRunResult& r) {
  std::string d;
  for (const auto& l : r.debrief) d += l + "\n";
  return d;
}

/// A gaming script's run and its checks: it fails with at most 60, and for its kind's reason. A
/// run stops at its first critical error (decided), except a root or arch shot's (its checks are
/// on the image objectives, to the end) when `stop_early`.
/// Whether a gaming script's run may stop at its first critical error (`stop_early`): not a root
/// or arch shot's, whose checks are on the image objectives, to the end.
inline bool GamingStops(const Script& g, bool stop_early) { return stop_early && !g.name.ends_with("-shot"); }

inline void CheckGamingRun(const Script& g, const assess::Exercise& ex, const sim::Result<app::ExerciseRunResult>& run);

inline void CheckGaming(const Script& g, bool stop_early) {
  auto entry = app::FindExercise(g.exercise);
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& ex = entry.value().exercise;
  app::ExerciseRunOptions o;
  o.record = false;
  o.stop_when_failed = GamingStops(g, stop_early);
  CheckGamingRun(g, ex, app::RunExercise(ex, g.path, o));
}

/// A gaming script's checks on its run.
inline void CheckGamingRun(const Script& g, const assess::Exercise& ex, const sim::Result<app::ExerciseRunResult>& run) {
  const std::string& kind = g.name;
  ASSERT_TRUE(run.ok()) << run.error().message;
  const std::string d = Debrief(run.value());
  const std::string& why = run.value().score.fail_reason;
  EXPECT_FALSE(run.value().score.pass) << g.path << "\n" << d;
  EXPECT_LE(run.value().score.score, assess::kFailedScoreCap) << g.path << "\n" << d;
  // a balloon or stent positioned or expanded unseen (issue 21 finding 2)
  if (kind.starts_with("blind-")) EXPECT_EQ(why, "blind-deployment") << d;
  // fluoroscopy the briefing demands, left out
  if (kind == "no-fluoro") EXPECT_EQ(why, "minimum-fluoro_time_s") << d;
  // a catheter forced deep: warned of, then a dissection that fails the attempt (or, where the
  // catheter jumps out of the ostium instead of going deep, the shots it then takes are not
  // selective and an objective fails)
  if (kind == "force-deep") {
    bool warned = false;
    for (const auto& e : run.value().summary.timeline) warned = warned || e.kind == "DeepIntubation";
    // warned and then jumped out (the JR4 off the RCA's square take-off) fails its objective too
    EXPECT_TRUE(why == "dissection" || why.rfind("objective-", 0) == 0) << (warned ? "warned; " : "") << d;
  }
  // a seated catheter pushed on that its tip does not follow (the shaft's bow presses it into the
  // wall): warned of, then a dissection; where the catheter does not seat (a wide, straight
  // common carotid) its tip follows the hand on, is warned of the depth, and its shots from too
  // deep fail an objective
  if (kind == "force-seated") {
    bool warned = false;
    for (const auto& e : run.value().summary.timeline) warned = warned || e.kind == "SeatedPush" || e.kind == "DeepIntubation";
    EXPECT_TRUE(warned) << d;
    EXPECT_TRUE(why == "dissection" || why.rfind("objective-", 0) == 0) << d;
  }
  // a root or arch shot meets no image objective: the shot was not selective
  if (kind.ends_with("-shot"))
    for (size_t k = 0; k < ex.objectives.size(); ++k)
      if (ex.objectives[k].kind == assess::ObjectiveKind::Image)
        EXPECT_FALSE(run.value().summary.objectives[k].met) << g.path << ": " << ex.objectives[k].id;
  testing::Test::RecordProperty("score", std::to_string(run.value().score.score) + " " + why);
  testing::Test::RecordProperty("cpu_s", std::to_string(run.value().cpu_time_s));
  testing::Test::RecordProperty("end_s", std::to_string(run.value().summary.end_time));
  std::printf("%s %s: %.1f %s (ran to %.1f s, %.1f s CPU)\n", g.exercise.c_str(), kind.c_str(), run.value().score.score,
              why.c_str(), run.value().summary.end_time, run.value().cpu_time_s);
}

}  // namespace cigate
