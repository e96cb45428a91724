// The one place a run is put together: the anatomy (NAME[:PRESET] or a path, built into its
// lumen), the device catalog, the World made from a WorldDesc (RunContent), and for a scripted run
// the script and its player (ScriptedRun). Used by `simulate`, `headless`, `render`, `run`, the
// exercise session, the live loop, the UI and the tests, so a run set up one way is set up every way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "sim/anatomy.h"
#include "sim/device.h"
#include "sim/script.h"
#include "sim/script_player.h"
#include "sim/status.h"
#include "sim/world.h"

namespace app {

/// An anatomy loaded by name and compiled: its tree (as authored, preset applied) and lumen.
struct LoadedAnatomy {
  sim::VesselTreeDesc tree;
  std::shared_ptr<const sim::Anatomy> anatomy;
};
/// "NAME", "NAME:PRESET" (content/anatomy) or a path to an anatomy .json file.
sim::Result<LoadedAnatomy> LoadAnatomy(const std::string& name);

/// The content a run stands on: the anatomy and the catalog, loaded once; the Worlds made on it
/// (the run's own, the render thread's shadow, a replay's) point into it, so it is held by
/// unique_ptr and outlives them.
class RunContent {
 public:
  /// `anatomy`: NAME[:PRESET] or an anatomy .json path.
  static sim::Result<std::unique_ptr<RunContent>> Load(const std::string& anatomy);
  /// A World of this anatomy and catalog.
  sim::Result<std::unique_ptr<sim::World>> MakeWorld(const sim::WorldDesc& desc) const;
  const std::string& name() const { return name_; }
  const sim::VesselTreeDesc& tree() const { return anatomy_.tree; }
  const std::shared_ptr<const sim::Anatomy>& anatomy() const { return anatomy_.anatomy; }
  const sim::DeviceCatalog& catalog() const { return catalog_; }

  RunContent(const RunContent&) = delete;
  RunContent& operator=(const RunContent&) = delete;

 private:
  RunContent() = default;
  std::string name_;
  LoadedAnatomy anatomy_;
  sim::DeviceCatalog catalog_;
};

struct RunDesc {
  std::string anatomy;      ///< NAME[:PRESET] or an anatomy .json path
  std::string script_path;  ///< input script (sim/script.h)
  sim::WorldDesc world;     ///< the World's numerics and limits; the player steps at world.dt
};

/// A scripted run: content, World and player, each pointing at the ones before it (hence not
/// movable; held by unique_ptr).
class ScriptedRun {
 public:
  /// Loads and builds everything; the first failure is returned with its file / line message.
  static sim::Result<std::unique_ptr<ScriptedRun>> Build(const RunDesc& desc);

  /// One step: the player's commands for it, then World::Step. An Error names the script line
  /// (a refused insert, a stalled withdrawal) or, for a World refusal, the step, the commands and
  /// the limits. Diverged is returned as a status (the World rolled back), not an error.
  sim::Result<sim::StepStatus> Step(sim::StepOutput& out);

  const RunDesc& desc() const { return desc_; }
  const RunContent& content() const { return *content_; }
  const sim::VesselTreeDesc& tree() const { return content_->tree(); }
  const std::shared_ptr<const sim::Anatomy>& anatomy() const { return content_->anatomy(); }
  const sim::DeviceCatalog& catalog() const { return content_->catalog(); }
  sim::World& world() { return *world_; }
  const sim::World& world() const { return *world_; }
  const sim::ScriptPlayer& player() const { return *player_; }
  /// Steps taken.
  int64_t steps() const { return steps_; }

  ScriptedRun(const ScriptedRun&) = delete;
  ScriptedRun& operator=(const ScriptedRun&) = delete;

 private:
  ScriptedRun() = default;
  RunDesc desc_;
  std::unique_ptr<RunContent> content_;
  std::unique_ptr<sim::World> world_;
  std::optional<sim::ScriptPlayer> player_;
  sim::StepInput in_;
  int64_t steps_ = 0;
};

}  // namespace app
