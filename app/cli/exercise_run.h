// Running an exercise headless: an exercise session (session/exercise_session.h) driven by a
// script as the trainee's hands, or by a recorded input log (replay verify), one step at a time.
// Used by `irsim run`, `irsim replay verify`, `demo-db` and the exercise tests; the window drives
// the same session from its 1 kHz loop, so an attempt scored one way is scored every way.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "assess/exercise.h"
#include "assess/metrics.h"
#include "assess/replay.h"
#include "assess/scoring.h"
#include "curricula/files.h"
#include "sim/script_perturb.h"
#include "sim/status.h"
#include "assess/demo.h"
#include "assess/store.h"
#include "session/exercise_session.h"
#include "sim/world.h"

namespace sim {
class ScriptPlayer;
}

namespace app {

struct ExerciseRunOptions {
  bool record = true;  ///< keep the replay record (display track, hashes, input log)
  /// Called about once a second of wall time with the summary so far and the record so far
  /// (the crash journal); may be empty.
  std::function<void(const assess::RunSummary&, const std::string& record_so_far)> journal;
  /// A recorded input log to play instead of the script (replay verify): its entries, how many
  /// steps to run and the instrument names of the slots. nullptr = play the script.
  struct Replay {
    const assess::InputLog* log = nullptr;
    int64_t steps = 0;
    std::vector<std::string> slot_names;
    std::string driver = "unrecorded";  ///< the record's driver, kept in the re-simulated record
    /// the record's state hashes (may be nullptr): the run stops after the first step whose hash
    /// differs from its recorded one (verify names the first mismatch; what follows it is moot)
    const std::vector<assess::HashEntry>* hashes = nullptr;
    /// each hint entry of the log is asked for before its step (so taken after it, as it was)
  };
  const Replay* replay = nullptr;
  /// A script's run: the exercise's next hint is asked for at each of these simulated times
  /// (unit: s, ascending; `irsim run --hint-at`), taken after the step that starts there.
  std::vector<double> hint_at_s;
  /// Stop at the first critical error the rubric names (ExerciseSession::failed): the attempt has
  /// failed and its fail reason is decided; the summary is as of that step (the tests' novice and
  /// gaming runs, whose outcome is all they check).
  bool stop_when_failed = false;
  /// A script's run (the tests' shared openings, tests/app/shared_prefix.h): asked after each
  /// step's player Advance, before the World steps, with the player as it was before it and as it
  /// is; a Branch returned makes the run go on from here as the run of that script would
  /// (sim::ScriptPlayer::Branch of the player before the step, checked as any exercise script,
  /// then advanced), stopping at its first critical error if it says so. May be empty.
  struct Branch {
    std::string script_path;
    int line = 0;  ///< its first line that is not the running script's
    bool stop_when_failed = false;
  };
  std::function<const Branch*(const sim::ScriptPlayer& before, const sim::ScriptPlayer& player)> branch;
  /// Called every simulated second with the steps done (and, for a replay, the steps it has);
  /// false stops the run with the error "cancelled" (the player's verification). May be empty.
  std::function<bool(int64_t done, int64_t of)> progress;
};

/// Runs `exercise` with the script at `script_path` (its devices must be among the exercise's; it
/// may not `place`: the World starts from the exercise's start state, the record's input log
/// holds no start, and a replay takes it from the record's exercise text).
sim::Result<ExerciseRunResult> RunExercise(const assess::Exercise& exercise, const std::string& script_path,
                                           const ExerciseRunOptions& options = {});

/// The exercise's expert script (curricula/exercises/ID.expert.txt) perturbed by `kind`
/// (sim/script_perturb.h; `site`: which pull-back site, -1 the last), as script text. Used by
/// `irsim exercises perturb` and the perturbed-expert tests.
sim::Result<std::string> PerturbedExpert(const ExerciseEntry& entry, sim::PerturbKind kind, int site = -1);
/// How many pull-back sites the exercise's expert script has (0 when it has none or no expert).
int ExpertPullbackSites(const ExerciseEntry& entry);

/// Re-simulates a replay record's input log with the current physics (to show it, or to seek in
/// it), keeping a World snapshot every `snapshot_every_s` simulated seconds: seeking back
/// restores the nearest snapshot at or before the time and steps on from there, instead of
/// replaying from the start.
class ReplaySimulation {
 public:
  static sim::Result<std::unique_ptr<ReplaySimulation>> Create(const assess::ReplayRecord& record,
                                                               const assess::Exercise& exercise,
                                                               double snapshot_every_s = 5);
  /// To the state after the step that ends at or before t (clamped to the record's length).
  sim::Status Seek(double t);
  /// One step forward (false at the record's end).
  sim::Result<bool> StepOnce();
  int64_t step() const { return step_; }
  double time() const;
  const sim::World& world() const { return *world_; }
  int snapshots() const;
  /// World steps computed since creation (seeking back from a snapshot costs few).
  int64_t steps_computed() const { return computed_; }
  ~ReplaySimulation();

 private:
  ReplaySimulation() = default;
  struct Snap;
  const assess::ReplayRecord* record_ = nullptr;
  std::unique_ptr<RunContent> content_;
  std::unique_ptr<sim::World> world_;
  std::vector<Snap> snaps_;
  int64_t every_ = 5000, step_ = 0, computed_ = 0;
  size_t next_input_ = 0;
  sim::StepInput in_;
};

/// The run's JSON for `irsim run --json` (score, pass, fail_reason, metrics, objectives,
/// critical, debrief, and the run's figures).
std::string RunJson(const assess::Exercise& exercise, const ExerciseRunResult& run, const std::string& script);

/// A demo database's content from the shipped files only (`irsim demo-db`, the headless run):
/// the curricula's stages and rules and every exercise they name, each with the real runs of its
/// scripts (`runs`: none, the expert's, or the expert's and the novices') and the benchmark of
/// its expert run. `said` is told each run ("real run ID FILE: score 100.0 pass").
struct ShippedDemoContent {
  std::vector<assess::CurriculumRules> curricula;
  std::vector<assess::DemoExercise> exercises;
  int runs = 0;  ///< real runs made
};
enum class DemoRuns { None, Experts, All };
/// `track` (a track id, "" every track): only that track's stages and exercises.
sim::Result<ShippedDemoContent> ShippedDemo(DemoRuns runs, const std::function<void(const std::string&)>& said = {},
                                            const std::string& track = "");

}  // namespace app
