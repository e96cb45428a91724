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
  int64_t steps = 0;
};

/// Runs `exercise` with the script at `script_path` (its devices must be among the exercise's).
sim::Result<ExerciseRunResult> RunExercise(const assess::Exercise& exercise, const std::string& script_path,
                                           const ExerciseRunOptions& options = {});

/// The run's JSON for `irsim run --json` (score, pass, fail_reason, metrics, objectives,
/// critical, debrief, and the run's figures).
std::string RunJson(const assess::Exercise& exercise, const ExerciseRunResult& run, const std::string& script);

}  // namespace app
