// A motion profile: an input script (sim/script.h) as a hand on the instrument tracker would play
// it, for the emulator. Instruments become channels in order of first insert (as ScriptPlayer's
// slots); push, pull, withdraw and exchange move a channel's depth, roll turns it, at the
// script's speeds; fluoro and cine are pedals held, inject a press of 50 ms, carm a preset (the
// angles must be one of sim::kCarmPresets). Times are continuous (the player counts steps): a
// relative line starts when the previous one ends, a withdrawal lasts depth / speed with the depth
// the script has reached by then. The World is not consulted: what the hand does, not what the
// instrument does (a blocked wire's depth differs from its hand's).
#pragma once

#include <string>
#include <vector>

#include "sim/instrument_io.h"
#include "sim/script.h"
#include "sim/status.h"

namespace app::haptic {

class MotionProfile {
 public:
  /// Refuses more instruments than channels and a carm line that is not a preset (file:line: reason).
  static sim::Result<MotionProfile> Create(const sim::Script& script);

  /// The hand at time t (unit: s): depth (m) and roll (rad) per channel, the panel's levels.
  void At(double t, double (&depth)[sim::kMaxInstruments], double (&roll)[sim::kMaxInstruments],
          sim::PanelState& panel) const;
  /// When the last action ends (unit: s).
  double length() const { return length_; }
  int channels() const { return static_cast<int>(names_.size()); }
  const std::string& name(int k) const { return names_[k]; }
  /// The device id of each channel's first insert.
  const std::string& device(int k) const { return devices_[k]; }

 private:
  struct Move {
    int channel = -1;
    double start = 0, end = 0;
    double depth_from = 0, depth_to = 0;  ///< linear between start and end
    double roll = 0;                      ///< added over the move
    bool exchange = false;                ///< depth_from -> 0 -> depth_from, in two halves
    bool roll_only = false;               ///< a roll: the depth is left to the other moves
  };
  struct Level {
    uint32_t bit = 0;
    double start = 0, end = 0;
  };
  struct Preset {
    double start = 0;
    int index = -1;
  };
  std::vector<Move> moves_;
  std::vector<Level> levels_;
  std::vector<Preset> presets_;
  std::vector<std::string> names_, devices_;
  double length_ = 0;
};

}  // namespace app::haptic
