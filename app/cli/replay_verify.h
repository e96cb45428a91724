// Verifying a replay record: its exercise text checked against what a database registered (or
// the shipped file), its header against the exercise, then its input log re-simulated with this
// build and every state hash, the metrics, the objectives and the score compared. One function
// for `irsim replay verify` and the replay player's badge (which runs it on a worker, with
// progress and a cancel).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "assess/exercise.h"
#include "assess/replay.h"
#include "sim/status.h"

namespace app {

/// What a database registered for the attempt a stored record is (read through the store, whose
/// keyed MAC has already accepted the record's bytes).
struct RegisteredAttempt {
  std::string db;               ///< the database's path (for messages)
  int64_t attempt = 0;
  std::string exercise_id;
  int version = 0;
  std::string exercise_sha256;  ///< the registered content of that exercise version
};

struct VerifyOutcome {
  bool verified = false;
  bool cancelled = false;
  /// Verified: "WHERE: verified: N state hashes over S steps, M metrics, score X (pass)"; else
  /// the first mismatch or the refusal, naming the record.
  std::string text;
  std::string checked;  ///< what the exercise text was checked against (verified only)
};

/// The record's exercise text against `registered` (null: the shipped exercise file of its id).
/// "" and `checked` set, or the refusal.
std::string CheckRecordExercise(const assess::ReplayRecord& record, const std::string& where,
                                const RegisteredAttempt* registered, std::string* checked);

/// The exercise the record carries, parsed against the device catalog.
sim::Result<assess::Exercise> RecordedExercise(const assess::ReplayRecord& record, const std::string& where);

/// The whole check. `progress(done, of)` is called every simulated second of the re-simulation;
/// returning false cancels it (outcome.cancelled).
VerifyOutcome VerifyRecord(const assess::ReplayRecord& record, const std::string& where, const RegisteredAttempt* registered,
                           const std::function<bool(int64_t done, int64_t of)>& progress = {});

}  // namespace app
