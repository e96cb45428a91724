// The loop's driver for a script played live (`irsim ui --script`, `irsim live --script`):
// ScriptPlayer::Advance before each step, exactly the StepInput a scripted headless run gives,
// at real-time pace. After the script ends the hands hold still and the run goes on.
#pragma once

#include <string>

#include "realtime/sim_loop.h"
#include "sim/instrument_io.h"
#include "sim/script_player.h"

namespace app::rt {

class ScriptDriver : public StepDriver {
 public:
  explicit ScriptDriver(sim::ScriptPlayer player) : player_(std::move(player)) {}
  DriverStatus Prepare(sim::World& world, int64_t now_ns, sim::StepInput& in) override;
  void Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t now_ns) override;
  DriverStatus Idle(sim::World&, int64_t) override { return {}; }
  void Stop(int64_t) override {}
  sim::ForceFeedback LastFeedback() const override { return feedback_; }
  const sim::ScriptPlayer& player() const { return player_; }

 private:
  sim::ScriptPlayer player_;
  sim::MapperState mapper_;
  sim::ForceFeedback feedback_;
  std::string error_;
};

}  // namespace app::rt
