// A live run put together: the content and the World (run_builder's RunContent; an exercise
// session's World when the run is a graded attempt), one input source (a script played live, the
// instrument tracker over UDP, or keyboard, mouse and gamepad), and the loop. Used by
// `irsim live` (headless), `irsim ui` (the window) and the exercise screen, so a live run set up
// one way is set up every way. For a graded attempt the World is the exercise session's and
// every step of the loop goes to it (SimLoop's StepObserver), without this file knowing sessions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "content/ct_volume.h"
#include "haptic/bridge.h"
#include "input/hand_driver.h"
#include "realtime/sim_loop.h"
#include "run/run_builder.h"
#include "sim/instrument_io.h"

namespace app::rt {

struct LiveDesc {
  enum class Source { Script, Haptic, Hands } source = Source::Hands;
  std::string anatomy = "pci_standard";
  double rate_hz = 1000;
  std::string script_path;                 ///< Script
  int haptic_port = 0;                     ///< Haptic: UDP port (0: any free one)
  std::string host = "0.0.0.0";            ///< Haptic: address to listen on
  std::vector<std::string> insert;         ///< Haptic, Hands: catalog devices for slots 0, 1, 2
  std::string profile_path;                ///< Haptic: take the devices from a profile's insert lines
  std::string settings_path;               ///< calibration and bindings' speeds (sim/instrument_io.h)
  bool fifo = true;                        ///< ask SCHED_FIFO for the loop's thread
  int snapshot_every = 16;                 ///< World states for the render thread (about 60 Hz)
  CtSetup ct;                              ///< a CT behind the anatomy on the monitors (empty: procedural)
  /// A World made elsewhere (a graded attempt's: the exercise session's) instead of a new one on
  /// `anatomy`: its content and World, stepped at the World's dt (`rate_hz` = 1 / dt), every step
  /// handed to `observer`; `insert` is not used (the tray is the trainee's); the source is the
  /// hands or the tracker (Haptic: the tracker moves the instruments the tray put in). All outlive the
  /// LiveSession. Null: free practice on a World of its own.
  const RunContent* content = nullptr;
  sim::World* world = nullptr;
  const sim::WorldDesc* world_desc = nullptr;  ///< what `world` was made with
  StepObserver* observer = nullptr;
};

class LiveSession {
 public:
  /// Loads and builds everything; the first failure with its file / line message.
  static sim::Result<std::unique_ptr<LiveSession>> Build(const LiveDesc& desc);
  ~LiveSession();

  SimLoop& loop() { return *loop_; }
  sim::World& world() { return *world_; }
  const LiveDesc& desc() const { return desc_; }
  /// The anatomy and catalog (the render thread makes its shadow World on them).
  const RunContent& content() const { return *content_; }
  const sim::VesselTreeDesc& tree() const { return content_->tree(); }
  const sim::DeviceCatalog& catalog() const { return content_->catalog(); }
  /// The run steps a World made elsewhere (a graded attempt).
  bool external() const { return desc_.world != nullptr; }
  const sim::InputSettings& settings() const { return settings_; }
  /// The World's desc (the render thread makes a World of its own with it for the snapshots).
  const sim::WorldDesc& world_desc() const { return world_desc_; }
  /// The bridge (Haptic) or null.
  haptic::HapticBridge* bridge() { return bridge_.get(); }
  /// The hands' driver (Hands) or null: the UI thread publishes HandState into it.
  input::HandDriver* hands() { return hands_; }

 private:
  LiveSession() = default;
  LiveDesc desc_;
  std::unique_ptr<RunContent> own_content_;
  const RunContent* content_ = nullptr;
  sim::InputSettings settings_;
  sim::WorldDesc world_desc_;
  std::unique_ptr<sim::World> own_world_;
  sim::World* world_ = nullptr;
  std::unique_ptr<haptic::HapticBridge> bridge_;
  std::unique_ptr<StepDriver> driver_;
  input::HandDriver* hands_ = nullptr;
  std::unique_ptr<SimLoop> loop_;
};

}  // namespace app::rt
