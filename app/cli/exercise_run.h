// Running an exercise headless: the exercise's anatomy and limits in a World, a script as the
// trainee's hands, the metrics engine fed every step, the replay record written as it goes, and
// the score and debrief at the end. Used by `irsim run`, `irsim replay verify`, `demo-db` and
// the exercise tests, so a run scored one way is scored every way.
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
#include "sim/status.h"
#include "assess/store.h"
#include "sim/world.h"

namespace app {

/// The curricula folder: $IRSIM_CURRICULA, else the source tree's curricula/.
std::string CurriculaDir();
/// What exercise files may name: the shipped anatomies and the device catalog.
curricula::ContentIndex AppContentIndex(const sim::DeviceCatalog* catalog);

/// Every exercise file of the curricula folder, validated (the first refusal is returned).
struct ExerciseEntry {
  std::string path;
  assess::Exercise exercise;
};
sim::Result<std::vector<ExerciseEntry>> LoadExercises();
/// One exercise by id, or the path of an exercise file.
sim::Result<ExerciseEntry> FindExercise(const std::string& id_or_path);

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
  };
  const Replay* replay = nullptr;
};

struct ExerciseRunResult {
  assess::RunSummary summary;
  assess::ScoreResult score;
  std::vector<std::string> debrief;
  assess::ReplayRecord record;  ///< filled when options.record
  double wall_time_s = 0;
  double cpu_time_s = 0;  ///< this thread's CPU time: what the run costs, whatever else the machine runs
  int64_t steps = 0;
};

/// Runs `exercise` with the script at `script_path` (its devices must be among the exercise's).
sim::Result<ExerciseRunResult> RunExercise(const assess::Exercise& exercise, const std::string& script_path,
                                           const ExerciseRunOptions& options = {});

/// How the trainee database records a shipped exercise: its curriculum, stage and stage name
/// from the curriculum files (an exercise no curriculum names is stage 1 of its track), the pass
/// mark, the unlock rule's passes in a row; `expert` (optional) gives the expert benchmark (its
/// score and key metrics) from a real expert run.
assess::ExerciseDesc StoreExerciseDesc(const assess::Exercise& exercise, const ExerciseRunResult* expert = nullptr);
/// assess::Sha256Hex of the exercise file's bytes: the content the database registers for its
/// version and checks each attempt against ("unreadable" if the file cannot be read).
std::string ExerciseContentSha256(const assess::Exercise& exercise);
/// StoreExerciseDesc of every shipped exercise (db init, a database's schema upgrade).
std::vector<assess::ExerciseDesc> ShippedExerciseDescs();

/// What the trainee database keeps of a finished run: score, pass, metrics, objectives, the
/// critical errors and timeline as events, the debrief, the replay record (complete, end_ms 0).
assess::AttemptResult StoreResult(const ExerciseRunResult& run);

/// The World's description for an exercise: its contrast and injection limits, the patient (MACD).
sim::WorldDesc ExerciseWorldDesc(const assess::Exercise& exercise);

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
  std::shared_ptr<const sim::Anatomy> anatomy_;
  std::unique_ptr<sim::DeviceCatalog> catalog_;
  std::unique_ptr<sim::World> world_;
  std::vector<Snap> snaps_;
  int64_t every_ = 5000, step_ = 0, computed_ = 0;
  size_t next_input_ = 0;
  sim::StepInput in_;
};

/// The run's JSON for `irsim run --json` (score, pass, fail_reason, metrics, objectives,
/// critical, debrief, and the run's figures).
std::string RunJson(const assess::Exercise& exercise, const ExerciseRunResult& run, const std::string& script);

}  // namespace app
