// ScriptPlayer: plays an input script (script.h) into a World, one call per step, so scripted
// runs (expert and novice runs, benchmarks, tests, the haptic driver's scripted device) go
// through exactly the StepInput a hand would produce.
//
// Timing. Time is counted in steps of the player's dt from the first Advance (step 0 covers
// [0, dt)). A line with an absolute start begins at step round(start / dt); a relative line
// begins round(delay / dt) steps after the previous line's action ended (`^DELAY`: after it
// started). Push, pull, roll and hold last ceil(duration / dt) steps; the last step moves only the remainder, so a push covers exactly
// its distance. Insert takes no time (it ends the step it starts). Withdraw lasts until the world
// reports the instrument at depth 0, then removes it; exchange withdraws, inserts the new device in
// the same slot and pushes it back to the depth the old one had at the exchange's start (a push of
// that distance at the same speed). Actions on one instrument that overlap add their velocities.
//
// Limits. Create refuses a line whose speed or roll rate is above the World's limits
// (WorldDesc::max_push_speed, max_roll_rate), naming the line, the value and the limit; a last
// partial step (the remainder of the distance) never commands more than the limit, so a line at
// the limit (200 mm at 200 mm/s) plays; below it the remainder may exceed the line's rate by a
// few ulps of rounding, kept so that the shipped scripts' results stay as they were.
// Overlapping lines on one instrument whose sum passes a limit are refused by Advance, naming the
// later line.
//
// Procedure verbs. inject commands the injection in its first step and lasts
// ceil(volume / rate / dt) steps; cine likewise for its length; fluoro and carm take no time.
// Create refuses an injection rate above ContrastDesc::max_rate_mL_s and a C-arm angle past
// ImagingDesc's travel (WorldDesc::procedure); inject refuses, on its line, an instrument that is
// not in the body (at depth 0 or withdrawn).
//
// Start state, balloons and stents. place inserts its device and calls World::PlaceTo in the
// first step (before World::Step), so several place lines lay a coaxial start state; a refusal
// (no such segment, off the path, too long) names the line. inflate, deflate and unsheathe
// command the World's therapy in their first step and last their ramp (inflate / deflate) or
// length / speed (unsheathe); Create refuses inflating or deflating a device with no balloon and
// unsheathing one with no self-expanding stent or flow diverter (by the device the name holds
// at that line), and a pressure far (1.5 x) above the device's rated burst pressure; when played,
// what the World refuses (World::CheckProcedure: still inside the guide, does not fit the vessel,
// burst, not inflated) is refused on its line with the World's reason. One balloon or stent
// command per step: two on the same step, the later line's wins.
//
// Slots. Instrument names map to World slots in order of first insert (at most kMaxInstruments);
// a name withdrawn and inserted again keeps its slot. Instruments already in the World when the
// script starts (an exercise's start state) are given to Create as `placed`: they hold slots
// 0..n-1 in that order and count as inserted, so the script moves them by name. Create checks the names and device ids up
// front, so a script that cannot play is refused before the first step.
//
// Errors name the script file and line ("f.txt:12: reason"). Advance allocates nothing unless it
// reports an error.
#pragma once

#include <string>
#include <vector>

#include "sim/device.h"
#include "sim/script.h"
#include "sim/status.h"
#include "sim/world.h"

namespace sim {

/// An instrument in the World before the script's first line (slot = its index in the list).
struct PlacedInstrument {
  std::string name;    ///< the script's name for it
  std::string device;  ///< catalog id
};

class ScriptPlayer {
 public:
  /// A player for `script` stepping at world.dt (unit: s, > 0) within the World's limits.
  /// `catalog` (may be nullptr: no check) is used to refuse unknown device ids on their line.
  /// Refuses a script with more instrument names than kMaxInstruments, naming the line of the
  /// first one too many, and a line above the World's speed or roll-rate limit. `placed`: the
  /// instruments the World already holds in slots 0..placed.size()-1 (see "Slots").
  static Result<ScriptPlayer> Create(const Script& script, const DeviceCatalog* catalog = nullptr,
                                     const WorldDesc& world = WorldDesc{},
                                     const std::vector<PlacedInstrument>& placed = {});

  /// Call once before each world.Step: starts the actions whose time has come (inserting,
  /// removing and exchanging instruments in `world`) and writes every slot's command into `in`
  /// and the procedure's one-shot commands (inject, fluoro, cine, carm) into in.procedure
  /// (the commands are overwritten; other fields of `in` are left alone). An Error names the
  /// script line (a World refusal of insert/remove, a withdrawal that stalls).
  Status Advance(World& world, StepInput& in);

  /// A player for `other` in the state it would be in now had it played the steps this one did:
  /// several scripts that begin alike run their common opening once (the tests' shared openings,
  /// tests/app/shared_prefix.h). Valid when `other`'s lines before `line` are this script's (the
  /// same actions; line numbers aside), its instrument names are this one's in the same slots, no
  /// line of this script from `line` on has begun, and no line of `other` from `line` on would
  /// have begun by now; refused otherwise, saying which. Created as Create makes it, then given
  /// this player's progress on the common lines.
  Result<ScriptPlayer> Branch(const Script& other, int line, const DeviceCatalog* catalog, const WorldDesc& world,
                              const std::vector<PlacedInstrument>& placed = {}) const;
  /// The first line at which `b` differs from `a` (actions compared, line numbers aside); the
  /// shorter one's length when one is the other's beginning.
  static int FirstDifference(const Script& a, const Script& b);

  /// True when every action has ended.
  bool done() const { return finished_ == static_cast<int>(actions_.size()); }
  /// Steps advanced so far.
  int64_t step() const { return step_; }
  /// Simulated time of the next step's start (unit: s).
  Real time() const { return static_cast<Real>(step_) * dt_; }
  /// Number of instrument names (slots 0..slot_count()-1 are used).
  int slot_count() const { return static_cast<int>(names_.size()); }
  /// Script name of the instrument in `slot` ("" if unused).
  const std::string& name(int slot) const;
  /// Slot of an instrument name, or -1.
  int SlotOf(const std::string& name) const;
  /// Steps at which each action started / ended (-1 while not yet), by action index.
  int64_t started_at(int action) const { return actions_[action].start_step; }
  int64_t ended_at(int action) const { return actions_[action].end_step; }
  const Script& script() const { return script_; }

 private:
  enum class Phase { Pending, Running, WithdrawThenInsert, PushBack, Done };
  struct Play {
    int slot = -1;             ///< instrument slot, -1 for hold
    Phase phase = Phase::Pending;
    int64_t start_step = -1;   ///< known once the start is known (absolute or previous ended)
    int64_t end_step = -1;
    int64_t run_steps = 0;     ///< fixed-duration actions: steps they last
    int64_t push_steps = 0;    ///< exchange push-back: steps
    int64_t push_from = 0;     ///< exchange push-back: first step
    Real velocity = 0;         ///< push velocity of full steps (unit: m/s)
    Real last_velocity = 0;    ///< push velocity of the last step
    Real roll_rate = 0;        ///< unit: rad/s
    Real last_roll_rate = 0;
    Real target_depth = 0;     ///< exchange: depth to push back to (unit: m)
    Real best_depth = 0;       ///< withdraw: smallest depth seen (stall check, unit: m)
    int64_t best_step = 0;     ///< withdraw: step of best_depth
  };

  ScriptPlayer() = default;
  Error LineError(int action, const std::string& reason) const;
  Status Start(int i, World& world, StepInput& in);
  Status Run(int i, World& world, StepInput& in);
  void Finish(int i);
  void Started(int i);
  void Released(int i);
  void Schedule(int line, int64_t start);

  Script script_;
  std::vector<Play> actions_;
  std::vector<std::string> names_;
  Real dt_ = 1e-3;
  Real max_push_speed_ = 0, max_roll_rate_ = 0;  ///< the World's limits (unit: m/s, rad/s)
  int last_mover_[kMaxInstruments] = {};         ///< the last action that commanded each slot this step
  int64_t step_ = 0;
  int finished_ = 0;
  // the lines a step visits, so a step costs the lines it plays, not the lines still to come
  // (a million one-step holds play in linear time); all reserved in Create (no allocation per step)
  std::vector<std::pair<int64_t, int>> waiting_;  ///< min-heap of (start step, line): starts known, not yet begun
  std::vector<int> running_;                      ///< begun and not Done, ascending
  std::vector<int> visit_;                        ///< this step's lines, a min-heap by index
  bool inside_[kMaxInstruments] = {};  ///< inserted by this player and not removed since
};

}  // namespace sim
