// The live procedure screen (issue 14): one frame of the UI thread for a live run, between the
// backend's NewFrame and Present: the hands (keyboard and mouse through Dear ImGui's input state,
// the gamepad through GLFW) published to the loop, pause and help handled, the loop's newest
// frame drawn with LivePanel, and the monitors: the live fluoroscopy monitor (the largest panel;
// exposed from the render thread's own World at each new pulse or cine frame, holding the last
// image with the pedal up), the reference monitor (the last image stored when the pedal came up,
// or the roadmap), the 3D view as a toggle. The C-arm (presets and free angles), the injector
// (volume, rate) and the pedals are buttons that post to the loop's queue.
// `irsim ui` runs it in a window, `irsim ui-snapshot --screen procedure` and the tests in an
// OSMesa context with keys put into ImGui's input state. The monitor's image source is one
// function, ExposeMonitor.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "input/bindings.h"
#include "render/frame.h"
#include "run/live_session.h"
#include "ui/live_panel.h"

namespace app {

class LiveScreen {
 public:
  explicit LiveScreen(rt::LiveSession& session);
  /// One UI frame (inside an ImGui frame).
  void Frame();
  bool paused() const { return paused_; }
  /// True once after the header's Atlas button was pressed (the window shows the atlas then).
  bool TakeAtlasRequest() {
    const bool r = atlas_;
    atlas_ = false;
    return r;
  }
  bool help() const { return help_; }
  /// A gamepad moved a stick or pressed a button since the screen opened (the attempt's driver).
  bool gamepad_used() const { return gamepad_used_; }
  /// An exercise's tray: only these devices are offered (empty: the whole catalog), and the
  /// slots' instrument names shown beside them.
  void SetTray(std::vector<std::string> devices, std::vector<std::string> slot_names) {
    tray_ = std::move(devices);
    for (int k = 0; k < sim::kMaxInstruments; ++k) slot_names_[k] = k < (int)slot_names.size() ? slot_names[k] : "";
    fit_key_ = "?";
  }
  /// A C-arm view an exercise names, offered as a preset button after the lab's own (LAO +, CRA +).
  struct View {
    std::string name;
    double lao_deg = 0, cra_deg = 0;
  };
  /// The exercise's views (its image objectives'): each a preset button labelled with its name;
  /// one the lab's presets already hold (same name and angles) is not offered twice.
  void SetViews(const std::vector<View>& views);
  /// An exercise's panel (drawn beside the reference monitor instead of the readouts) and its
  /// banner (under the header), each drawn inside the screen's window every frame.
  void SetExercisePanel(std::function<void(const rt::LiveFrame&)> panel, std::function<void(const rt::LiveFrame&)> banner) {
    exercise_panel_ = std::move(panel);
    banner_ = std::move(banner);
  }
  /// The engineering readouts (nodes, contacts, the loop, the device link) are shown.
  bool developer() const { return developer_; }
  void set_developer(bool on) { developer_ = on; }
  /// Chooses tray device `device` for the empty `slot` (what the slot's combo does); false when it does not fit.
  bool Choose(int slot, const std::string& device);
  /// The frame drawn last.
  const rt::LiveFrame& frame() { return session_.loop().frame(); }
  /// The render thread's World: the loop's newest snapshot restored (never the live World).
  const sim::World* shadow() const { return shadow_.get(); }
  /// Tray devices that fit in `slot` with what is in now (World::CheckInsert on the render
  /// thread's World); empty for a slot that is taken.
  const std::vector<std::string>& fits(int slot) const { return fits_[slot]; }
  /// The live monitor's renderer (null until the first frame, or when GL lacks what it needs:
  /// then monitor_status() says why).
  FrameRenderer* renderer() { return renderer_.get(); }
  const std::string& monitor_status() const { return monitor_status_; }
  /// Exposures so far (one per pulse or cine frame seen).
  int64_t exposures() const { return exposures_; }
  /// The reference monitor holds a stored image.
  bool has_reference() const { return reference_tex_ != 0; }
  /// The balloon panel's target pressure (unit: atm) and the slot it is for (-1: no balloon in).
  float target_atm() const { return target_atm_; }
  void set_target_atm(float atm) { target_atm_ = atm; }
  int balloon_slot() const { return balloon_slot_; }
  /// Each exposure waits for the CT patient's full-size DRR of its pose (offscreen snapshots);
  /// otherwise it takes the DRR worker's newest (coarse while the C-arm moves).
  void set_wait_for_patient(bool on) { wait_patient_ = on; }
  /// Monitor size in pixels (square).
  static constexpr int kMonitor = 1024;

 private:
  void UpdateShadow(const rt::LiveFrame& f);
  std::vector<std::string> Tray() const;
  void DrawCatalog(const rt::LiveFrame& f);
  void UpdateMonitor();
  void ExposeMonitor(int64_t pulse);
  void DrawLayout(const rt::LiveFrame& f);
  void DrawLiveMonitor(float side);
  void DrawReferenceMonitor(float side);
  void DrawControls(const rt::LiveFrame& f);
  void PostProcedure(const sim::ProcedureCommand& c);

  rt::LiveSession& session_;
  LivePanel panel_;
  input::HandState hands_;
  bool help_ = false, paused_ = false, pad_start_ = false, pad_back_ = false, atlas_ = false;
  bool gamepad_used_ = false;
  std::unique_ptr<sim::World> shadow_;
  std::string fit_key_ = "?";
  std::vector<std::string> fits_[sim::kMaxInstruments];
  int choice_[sim::kMaxInstruments] = {-1, -1, -1};
  std::vector<std::string> tray_;
  std::string slot_names_[sim::kMaxInstruments];
  std::vector<View> views_;  ///< the exercise's views beyond the lab's presets
  // the monitors
  std::unique_ptr<FrameRenderer> renderer_;
  std::string monitor_status_;
  bool wait_patient_ = false;
  bool renderer_tried_ = false, beam_was_on_ = false, show3d_ = false, roadmap_ = false, have_image_ = false;
  int64_t last_pulse_ = -1, exposures_ = 0;
  unsigned reference_tex_ = 0;
  std::string reference_label_ = "no stored image";
  Camera3d camera_;
  float az_ = -30;
  // the controls
  float inject_mL_ = 8, inject_rate_ = 4, lao_ = 0, cra_ = 0;
  bool carm_edit_ = false;
  bool atlas_paused_ = false;  ///< the Atlas button paused the loop (resumed when the screen is drawn again)  ///< the C-arm sliders were moved and not yet sent (else they show the pose in force)
  bool developer_ = false;
  std::function<void(const rt::LiveFrame&)> exercise_panel_, banner_;
  int pulse_index_ = 2;
  float target_atm_ = 8;   ///< the indeflator's target on the balloon panel (unit: atm)
  int balloon_slot_ = -1;  ///< the balloon the panel shows (-1: none)
};

}  // namespace app
