// The replay player's state (player.cpp draws it): a stored attempt's record played from its
// display track (assess::Playback; no physics), its fluoroscopy monitor and 3D view re-drawn by
// the renderers at the recorded C-arm pose, contrast and instruments, the timeline's markers, and
// the record's verification (cli/replay_verify.h) on a worker with progress and a cancel.
//
// Opening reads the record through the store on the UI thread (the access rules and the store's
// MAC decide; a denial is a message), then decodes it, loads its anatomy and builds the X-ray
// scene on a worker behind a progress bar; the renderers are made on the UI thread's GL context
// at the first frame after. Scrubbing renders only the frame the cursor lands on: the monitor
// shows the last exposed frame at or before it (last-image hold, as the lab's monitor did), the
// 3D view the frame itself.
#pragma once

#include <atomic>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "assess/progression.h"
#include "assess/replay.h"
#include "assess/store.h"
#include "cli/replay_verify.h"
#include "render/view3d.h"
#include "render/xray_renderer.h"
#include "render/xray_scene.h"
#include "run/run_builder.h"

namespace app {

/// A marker on the player's timeline.
struct PlayerMarker {
  enum class Kind { Objective, Warning, Critical, Feedback, Event };
  Kind kind = Kind::Event;
  double t = 0;        ///< unit: s
  std::string label;   ///< "perforation in LAD proximal", "ines: keep the tip coaxial", ...
};

/// The loaded attempt: everything the player shows, built off the UI thread.
struct PlayerData {
  int64_t attempt = 0;
  assess::AttemptDetail detail;
  assess::ReplayRecord record;
  std::string exercise_title;
  std::unique_ptr<RunContent> content;
  XrayAnatomy xray;
  /// Which device each slot holds from a time on (the start's at 0, then the record's inserts
  /// and removals; null: empty).
  struct SlotChange {
    double t = 0;
    int slot = 0;
    const sim::DeviceDesc* device = nullptr;
  };
  std::vector<SlotChange> slots;
  /// Per display frame: the last frame at or before it with the beam on (-1: none yet).
  std::vector<int> exposed;
  std::vector<PlayerMarker> markers;  ///< by time
  RegisteredAttempt registered;
};

/// Decodes `record_bytes` (the store's, MAC checked) of the attempt `detail` describes and builds
/// what the player draws. `db` names the database in messages.
sim::Result<std::unique_ptr<PlayerData>> LoadPlayerData(const assess::AttemptDetail& detail, const std::string& record_bytes,
                                                        const std::string& db);
/// The timeline markers of an attempt: objectives met, warnings, critical errors, feedback at a time.
std::vector<PlayerMarker> PlayerMarkers(const assess::ReplayRecord& record, const std::vector<assess::Feedback>& feedback);
/// The X-ray and 3D scene of display frame `index` (its instruments along the recorded
/// centreline, the contrast of each segment) into `frame`.
void FillDisplayFrame(const PlayerData& data, int index, XrayFrame& frame);

class PlayerView {
 public:
  /// Starts loading on a worker (LoadPlayerData); the cursor opens at `at_s`.
  PlayerView(assess::AttemptDetail detail, std::string record_bytes, std::string db, double at_s);
  ~PlayerView();
  PlayerView(const PlayerView&) = delete;
  PlayerView& operator=(const PlayerView&) = delete;

  int64_t attempt() const { return attempt_; }
  /// True while the worker loads (polls it).
  bool loading();
  double loading_s() const;
  /// Why it could not open ("" while fine).
  const std::string& problem() const { return problem_; }
  PlayerData* data() { return data_.get(); }
  assess::Playback* playback() { return playback_.get(); }

  /// Makes the renderers on the first call (a GL context must be current) and renders the
  /// monitor and the 3D view for the cursor when it moved to another frame; true when it drew.
  bool Render();
  unsigned monitor_texture() const;
  unsigned view3d_texture() const;
  bool monitor_has_image() const { return shown_monitor_ >= 0; }
  const std::string& render_problem() const { return render_problem_; }
  static constexpr int kMonitor = 768;           ///< monitor picture side (pixels)
  static constexpr int k3dWidth = 640, k3dHeight = 480;

  /// Feedback changed: re-reads the markers from `feedback`.
  void SetFeedback(std::vector<assess::Feedback> feedback);

  // the verification badge
  enum class Verify { NotRun, Running, Verified, Mismatch, Cancelled };
  void StartVerify();
  void CancelVerify();
  /// Polls the worker; the state now.
  Verify verify_state();
  double verify_fraction() const;
  const std::string& verify_text() const { return verify_text_; }

  std::optional<assess::Progress> progress;  ///< the trainee's (an instructor's sign-off), read once
  bool progress_read = false;
  std::string comment;     ///< the feedback field
  std::string message;     ///< the last action's result ("feedback saved at 41.2 s")
  bool message_ok = true;
  float speed = 1;         ///< the play speed chosen (0.25x .. 8x)

 private:
  int64_t attempt_ = 0;
  double at_s_ = 0;
  int64_t t0_ns_ = 0;
  std::future<sim::Result<std::unique_ptr<PlayerData>>> pending_;
  std::unique_ptr<PlayerData> data_;
  std::unique_ptr<assess::Playback> playback_;
  std::string problem_;
  // the renderers
  std::unique_ptr<XrayRenderer> xray_;
  std::unique_ptr<View3dRenderer> view3d_;
  XrayFrame frame_;
  bool render_tried_ = false;
  std::string render_problem_;
  int shown_monitor_ = -1, shown_3d_ = -1;
  // the verification
  std::future<VerifyOutcome> verify_;
  std::atomic<bool> verify_cancel_{false};
  std::atomic<int64_t> verify_done_{0}, verify_of_{1};
  Verify verify_state_ = Verify::NotRun;
  std::string verify_text_;
};

}  // namespace app
