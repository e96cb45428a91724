// Shared openings (issue 28, "CI time"): scripts of one exercise that begin alike (its expert, a
// novice that goes wrong near the end, a perturbed expert) play their common opening once. The
// trunk (the expert) runs in this process; at the step where a branch's first line of its own
// begins, the process forks (fork(2): the World, the session and its metrics as they are, bit for
// bit), the child goes on as the branch's run would (app::ExerciseRunOptions::branch,
// sim::ScriptPlayer::Branch), runs the branch's checks on its result and exits with their verdict,
// which the parent waits for before it steps on (one core at a time, as ctest -j2 counts them).
// A branch that cannot be taken so (it differs from the first line, or a line that changes the
// World's instruments runs at the step it would branch) runs on its own after the trunk.
// SharedPrefix.BranchesAreBitIdenticalToTheirOwnRuns (exercise_scripts_test.cpp) holds a branch's
// state hashes to its own run's.
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/exercise_run.h"
#include "sim/script.h"
#include "sim/script_player.h"

namespace shared {

/// A forked child's exit status when the branch could not be taken.
constexpr int kCouldNotRun = 3;

struct Branch {
  std::string name;  ///< for messages ("novice wrong-branch")
  std::string path;  ///< its script
  bool stop_when_failed = false;
  std::function<void(const app::ExerciseRunResult&)> check;  ///< its checks (gtest assertions)
  // what Run did with it
  int line = -1;        ///< its first line that is not the trunk's
  bool forked = false;  ///< taken from the trunk (else run on its own)
  double cpu_s = 0;     ///< its CPU time after the fork (the child's), or its own run's
  double at_s = 0;      ///< the simulated time it branched at
};

inline double SelfCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// True when a line that inserts, removes or places an instrument ran in step `s` of `p`: such a
/// step's Advance changed the World, so it cannot be advanced again by another player.
inline bool ChangedTheWorld(const sim::ScriptPlayer& p, int64_t s) {
  const auto& actions = p.script().actions;
  for (int j = 0; j < static_cast<int>(actions.size()); ++j) {
    const sim::ActionVerb v = actions[j].verb;
    const bool changes = v == sim::ActionVerb::Insert || v == sim::ActionVerb::Withdraw ||
                         v == sim::ActionVerb::Exchange || v == sim::ActionVerb::Place;
    if (changes && p.started_at(j) >= 0 && p.started_at(j) <= s && (p.ended_at(j) < 0 || p.ended_at(j) >= s)) return true;
  }
  return false;
}

/// Runs `trunk` (with `options`, its result to `trunk_check`) and every branch: forked from the
/// trunk where it can be, else on its own. The branch's results are checked in its child.
inline void Run(const assess::Exercise& ex, const std::string& trunk, app::ExerciseRunOptions options,
                const std::function<void(const app::ExerciseRunResult&)>& trunk_check, std::vector<Branch>& branches) {
  std::vector<std::string> start;
  for (const assess::StartInstrument& si : ex.start) start.push_back(si.name);
  auto trunk_script = sim::LoadScript(trunk, start);
  ASSERT_TRUE(trunk_script.ok()) << trunk_script.error().message;
  std::vector<app::ExerciseRunOptions::Branch> to(branches.size());
  std::vector<double> absolute(branches.size(), -1);  // the start of a branch's own first line, if absolute (unit: s)
  for (size_t i = 0; i < branches.size(); ++i) {
    auto s = sim::LoadScript(branches[i].path, start);
    ASSERT_TRUE(s.ok()) << s.error().message;
    branches[i].line = sim::ScriptPlayer::FirstDifference(trunk_script.value(), s.value());
    to[i] = {branches[i].path, branches[i].line, branches[i].stop_when_failed};
    const size_t l = static_cast<size_t>(branches[i].line);
    if (l < s.value().actions.size() && !s.value().actions[l].relative) absolute[i] = s.value().actions[l].start;
  }
  Branch* child = nullptr;  // set in a forked child: the branch it runs
  int parts_before = 0;     // the child's: the test's results recorded before the fork (the parent's)
  auto result = [] { return ::testing::UnitTest::GetInstance()->current_test_info()->result(); };
  options.branch = [&](const sim::ScriptPlayer& before, const sim::ScriptPlayer& player) -> const app::ExerciseRunOptions::Branch* {
    if (child) return nullptr;
    const int64_t s = before.step();
    for (size_t i = 0; i < branches.size(); ++i) {
      Branch& b = branches[i];
      // the trunk's own line `line` begins in this step (the branch's would too, or later), or the
      // branch's own, absolute, begins in it with the trunk's not begun before
      if (b.forked || b.line <= 0 || b.line >= static_cast<int>(player.script().actions.size())) continue;
      const int64_t a_start = player.started_at(b.line);
      const bool b_starts = absolute[i] >= 0 && s > 0 && std::llround(absolute[i] / (before.time() / static_cast<double>(s))) == s;
      if (!(a_start == s || (b_starts && (a_start < 0 || a_start == s))) || ChangedTheWorld(player, s)) continue;
      b.forked = true;
      b.at_s = before.time();
      std::fflush(nullptr);
      const pid_t pid = fork();
      if (pid == 0) {
        child = &b;
        parts_before = result()->total_part_count();
        return &to[i];
      }
      int status = 0;
      rusage u{};
      if (pid < 0 || wait4(pid, &status, 0, &u) != pid) {
        ADD_FAILURE() << b.name << ": fork or wait failed";
        continue;
      }
      b.cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
      // a branch the run could not take (sim::ScriptPlayer::Branch refused it: its own line would
      // have begun earlier) runs on its own after the trunk, where a real refusal is reported
      if (WIFEXITED(status) && WEXITSTATUS(status) == kCouldNotRun) {
        b.forked = false;
        b.line = -1;
        continue;
      }
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
          << b.name << " (" << b.path << ", branched at " << b.at_s << " s) failed: its messages are above";
    }
    return nullptr;
  };
  auto run = app::RunExercise(ex, trunk, options);
  if (child) {
    // the forked child: the branch's checks, its verdict as the exit status
    if (!run.ok()) {
      std::printf("%s: could not branch at %.1f s (%s): it runs on its own\n", child->name.c_str(), child->at_s,
                  run.error().message.c_str());
      std::fflush(nullptr);
      _exit(kCouldNotRun);
    } else {
      run.value().cpu_time_s = SelfCpuSeconds();  // this process's own: since the fork
      child->check(run.value());
      std::printf("%s: branched at %.1f s of %s\n", child->name.c_str(), child->at_s, trunk.c_str());
    }
    std::fflush(nullptr);
    bool failed = false;
    for (int k = parts_before; k < result()->total_part_count(); ++k) failed = failed || result()->GetTestPartResult(k).failed();
    _exit(failed ? 1 : 0);
  }
  ASSERT_TRUE(run.ok()) << run.error().message;
  trunk_check(run.value());
  for (Branch& b : branches) {
    if (b.forked) continue;
    app::ExerciseRunOptions o = options;
    o.branch = nullptr;
    o.stop_when_failed = b.stop_when_failed;
    const double c0 = SelfCpuSeconds();
    auto own = app::RunExercise(ex, b.path, o);
    b.cpu_s = SelfCpuSeconds() - c0;
    ASSERT_TRUE(own.ok()) << b.name << ": " << own.error().message;
    SCOPED_TRACE(b.name + " (on its own: it shares no step with " + trunk + ")");
    b.check(own.value());
  }
}

}  // namespace shared
