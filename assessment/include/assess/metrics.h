// The metrics engine: fed one World step at a time with only what the World publishes (the
// StepOutput and its events, plus which segments the contrast opacifies now, read from the
// public procedure state), it measures the attempt and checks the exercise's objectives. What it
// ends with, a RunSummary, is all the scoring (scoring.h) reads: scores are a pure function of
// the recorded run. Published simulator metrics (DOMAIN.md §8): procedure and fluoroscopy time,
// contrast, cine runs, handling errors (wall force, wrong branches), catheter-tip path length
// (Rolls 2017) and placement; for stents (issue 12) the World's measurements of the stent on the
// lesion (coverage, margins, residual stenosis, stent : artery ratio, malapposition).
//
// Feed allocates nothing: every buffer is sized in Create.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "assess/exercise.h"
#include "sim/anatomy_desc.h"
#include "sim/procedure.h"
#include "sim/status.h"
#include "sim/step_io.h"

namespace sim {
class World;
}

namespace assess {

struct MetricValue {
  std::string name;
  double value = 0;
  std::string unit;
};

struct ObjectiveResult {
  std::string id;
  bool met = false;
  double t = -1;        ///< when it was met (unit: s); -1 if not
  bool required = true;
};

/// A critical error: what, when and where.
struct CriticalEvent {
  std::string kind;     ///< "perforation", "contrast-limit", "fluoro-limit", "time-limit", ...
  double t = 0;         ///< unit: s
  std::string segment;  ///< where ("" when it has no place)
  std::string detail;   ///< plain words
};

/// A notable event for the timeline and the debrief (wall-force warnings, injections, cine runs,
/// wrong-branch entries, objectives met).
struct TimelineEvent {
  double t = 0;
  std::string kind;
  std::string instrument;
  std::string segment;
  double value = 0;     ///< a force (N) or a volume (mL), by kind
};

/// One entry of a force/contrast curve, sampled at 10 Hz for the playback curves.
struct CurveSample {
  float t = 0;          ///< unit: s
  float tip_force = 0;  ///< largest tip wall force of the step's instruments (unit: N)
  float contrast_mL = 0;
};

/// Everything scoring and the debrief need of a run.
struct RunSummary {
  std::string exercise_id;
  int exercise_version = 0;
  double end_time = 0;  ///< simulated (unit: s)
  std::vector<MetricValue> metrics;
  std::vector<ObjectiveResult> objectives;
  std::vector<CriticalEvent> critical;
  std::vector<TimelineEvent> timeline;
  std::vector<CurveSample> curves;
};

/// The metric names the engine produces (for the validator), with units. Objective times are
/// "time_to_ID_s" and are added for every objective met.
struct MetricInfo {
  const char* name;
  const char* unit;
  const char* words;  ///< for the debrief: "fluoroscopy time"
};
std::span<const MetricInfo> Metrics();
const MetricInfo* FindMetric(const std::string& name);

/// Value of a metric by name in a summary; nullptr if absent.
const MetricValue* FindValue(const RunSummary& run, const std::string& name);

/// Every segment's contrast level now, for MetricsEngine::Feed: the concentration at the segment's
/// middle over the last injection's inlet concentration, 0..255 for 0..100 % (0 before any
/// injection). `level` is resized to the tree's segments.
void ContrastLevels(const sim::World& world, const sim::VesselTreeDesc& tree, std::vector<uint8_t>& level);

class MetricsEngine {
 public:
  /// An engine for `exercise` in the tree it runs in (the preset applied); `slot_names[k]` is
  /// the instrument name of slot k (scripts and start state). Refuses an objective whose segment
  /// or lesion is not in the tree.
  static sim::Result<std::unique_ptr<MetricsEngine>> Create(const Exercise& exercise, const sim::VesselTreeDesc& tree,
                                                            std::vector<std::string> slot_names);

  /// One step. `opacified[s]` is segment s's contrast now at its middle as a share of the last
  /// injection's inlet concentration, 0..255 for 0..100 % (ContrastLevels; size: segments, or
  /// empty when not known this step: the image objective is then not checked).
  /// `stents` is the procedure's stent list now (sim::Procedure::stents()); empty when none.
  /// `therapy` (sim::Procedure::therapy(); may be null) tells unsheathing and inflating apart.
  void Feed(const sim::StepOutput& out, std::span<const uint8_t> opacified,
            std::span<const sim::StentRecord> stents = {}, const sim::TherapyState* therapy = nullptr);
  /// The trainee takes the exercise's next hint (after the step just fed): a "Hint" timeline
  /// event (value: its cost in points) and the metrics hints_taken and hint_points. Returns the
  /// hint's index, or -1 when every hint has been taken. Allocation-free.
  int TakeHint();
  int hints_taken() const;
  /// True once procedure_s is exceeded: the run should end.
  bool time_up() const;
  /// The summary so far (may be called mid-run, for the crash journal).
  RunSummary Summary() const;
  /// The objectives (in order) and the critical errors so far, without a copy (valid until the
  /// next Feed): what a screen shows while the run goes on.
  std::span<const ObjectiveResult> objectives() const;
  std::span<const CriticalEvent> critical() const;
  /// This engine becomes a copy of `other` (an engine Created for the same exercise and tree):
  /// a consistent snapshot that another thread can summarise while `other` goes on. No
  /// allocation beyond what strings longer than their earlier copies need.
  void CopyStateFrom(const MetricsEngine& other);

  ~MetricsEngine();
  MetricsEngine(const MetricsEngine&) = delete;
  MetricsEngine& operator=(const MetricsEngine&) = delete;

 private:
  MetricsEngine();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace assess
