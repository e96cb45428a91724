// Exercise (irsim-exercise/1) and curriculum (irsim-curriculum/1) files: their loader and
// validator. Every file is read through sim's JsonReader, so every refusal reads
// "FILE: $.json.path: reason" (an unknown anatomy, device, segment, lesion, metric or view, a
// missing field, a limit below zero, a curriculum naming a missing exercise or with a cycle).
//
// Exercise file (curricula/exercises/ID.json; its scripts ID.expert.txt and
// ID.novice-REASON.txt beside it):
//   {"format": "irsim-exercise/1", "id": "pci-diagnostic-left", "version": 1,
//    "title": "...", "track": "pci" | "neuro", "briefing": "...",
//    "anatomy": "pci_standard", "preset": "lad_prox_70" (optional),
//    "patient": {"weight_kg": 80, "creatinine_mg_dL": 1.0},
//    "start": {"path": [SEGMENT, ...], "instruments": [{"name", "device", "depth_mm"}]} (optional),
//    "devices": [DEVICE_ID, ...],
//    "objectives": [{"id", "kind": "reach"|"engage"|"image"|"cross"|"stent", "instrument",
//                    "segments": [...], "lesion", "hold_s", "view", "tolerance_deg", "required"}],
//    "limits": {"contrast_mL" | "contrast": "macd", "injections", "fluoro_s", "procedure_s"},
//    "hints": [{"text": "...", "cost_points": 2}, ...] (optional: shown on request in the window,
//              in order; each taken costs its points of the score),
//    "rubric": {"pass_mark": 80, "critical": [KIND, ...],
//               "metrics": [{"metric", "target", "limit", "weight", "critical"}]}}
// Curriculum file:
//   {"format": "irsim-curriculum/1", "id", "title",
//    "tracks": [{"id", "title", "stages": [{"id", "title", "exercises": [ID, ...],
//                "unlock": {"after": [STAGE_ID, ...], "passes_in_a_row": 2, "min_score": 80,
//                           "sign_off": true (optional)}}]}]}
// A stage without "after" follows the stage before it in its track (the first has none).
// "sign_off": the stage opens only once an instructor has also signed off its `after` stages for
// the trainee (a rule with nothing after it has nothing to sign off, and is refused).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "assess/exercise.h"
#include "sim/anatomy_desc.h"
#include "sim/device.h"
#include "sim/status.h"

namespace sim {
class JsonNode;
}

namespace curricula {

/// What an exercise may name: the shipped anatomies (by name, as authored, presets not applied)
/// and the device catalog.
struct ContentIndex {
  std::function<sim::Result<sim::VesselTreeDesc>(const std::string& name)> anatomy;
  const sim::DeviceCatalog* catalog = nullptr;
};

/// Loads and validates one exercise file.
/// The `ct` entry of an exercise or anatomy file's JSON object `root` (absent: ct.file stays
/// empty): {"file", "transform", "iodine", "iodine_hu"}, relative paths from `where`'s folder,
/// both files must exist. False with the error recorded at the entry's JSON path.
bool ParseCtEntry(const sim::JsonNode& root, const std::string& where, assess::Exercise::Ct& ct);

sim::Result<assess::Exercise> LoadExercise(const std::string& path, const ContentIndex& content);
sim::Result<assess::Exercise> ParseExercise(const std::string& text, const std::string& where,
                                            const ContentIndex& content);

struct Unlock {
  std::vector<std::string> after;  ///< stage ids that must be completed first
  int passes_in_a_row = 2;         ///< in every exercise of those stages
  double min_score = 80;
  bool sign_off = false;           ///< an instructor must sign off the `after` stages too
};
struct Stage {
  std::string id, title;
  std::vector<std::string> exercises;
  Unlock unlock;
};
struct Track {
  std::string id, title;
  std::vector<Stage> stages;
};
struct Curriculum {
  std::string id, title, source;
  std::vector<Track> tracks;
};

/// Loads a curriculum; every exercise it names must be in `exercise_ids`; the stages' "after"
/// rules must name known stages and form no cycle.
sim::Result<Curriculum> LoadCurriculum(const std::string& path, const std::vector<std::string>& exercise_ids);
sim::Result<Curriculum> ParseCurriculum(const std::string& text, const std::string& where,
                                        const std::vector<std::string>& exercise_ids);

/// The exercise files of a folder (DIR/exercises/*.json), sorted by file name.
std::vector<std::string> ExerciseFiles(const std::string& curricula_dir);
/// The curriculum files of a folder (DIR/*.curriculum.json), sorted.
std::vector<std::string> CurriculumFiles(const std::string& curricula_dir);
/// The scripts beside an exercise file: ID.expert.txt and every ID.novice-*.txt (sorted).
struct ExerciseScripts {
  std::string expert;                  ///< "" if absent
  std::vector<std::string> novices;    ///< paths
  std::vector<std::string> reasons;    ///< the REASON of each novice script
  /// ID.gaming-KIND.txt: attempts at the credit without the skill (do nothing, a root or arch
  /// shot, deploying blind, forcing the catheter): each must fail with at most kFailedScoreCap
  std::vector<std::string> gaming;     ///< paths
  std::vector<std::string> gaming_kinds;  ///< the KIND of each
};
ExerciseScripts ScriptsOf(const std::string& exercise_path, const std::string& id);

}  // namespace curricula
