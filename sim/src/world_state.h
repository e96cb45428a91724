// The World's dynamic state: everything that carries from one step to the next, and nothing
// else. One list of its parts (VisitWorldState) serves the per-step rollback copy, StateHash and
// the tests that check both, so a field added here is hashed and rolled back, or neither.
// Snapshot / Restore copy the whole struct (the rod with its scratch: a full copy, no allocation
// into a snapshot of the same world).
#pragma once

#include <cstdint>
#include <vector>

#include "contact/wall_contact.h"
#include "sim/anatomy.h"
#include "sim/lumen.h"
#include "device/rod.h"
#include "sim/step_io.h"

namespace sim {

constexpr int kMaxRuptures = 8;

/// Per instrument: the hand's grip and the tip's force timers.
struct SlotState {
  Real last_tip_u = -1, last_rel_roll = 0;  // where its layer was on the rod last step
  Real over_rupture = 0;  // time the tip force has been above the rupture force (unit: s)
  Real over_warning = 0;  // time the tip force has been above the warning force (unit: s)
  Real over_grip = 0;     // time the sheath force has been above the hand's grip (unit: s)
  Real since_slip = 1e9;  // time since the grip last slipped (unit: s)
  Real below_warning = 0; // time the tip force has been below 80 % of the warning (unit: s)
  bool warned = false;    // a warning was given in this episode
  bool blocked = false;   // a Blocked was given for this push
  Real extent = 0.03;     // how far from its tip its shape reaches (unit: m)
  Real prev_depth = 0, prev_force = 0;  // depth and sheath force the step before (unit: m, N)
  Real axial_stiffness = 0;  // the rod's secant stiffness against the hand (unit: N/m), 0: unknown
};

struct WorldState {
  explicit WorldState(Rod r) : rod(std::move(r)) {}

  const Anatomy* anatomy = nullptr;  // the world's, fixed: its lumen caches point into it
  Real time = 0;
  int64_t steps = 0;
  InstrumentState instrument[kMaxInstruments];
  SlotState slot[kMaxInstruments];
  Rod rod;
  bool rod_built = false;
  int leader = -1;          // slot whose material the nodes are
  Real rod_insertion = 0;   // the rod's proximal s (= leader depth when last laid out)
  Real last_sheath_force = 0;  // axial force at the sheath after the last step (unit: N)
  Real hand_force = 0;         // the same low-passed: what the hand feels (unit: N)
  RuptureSite ruptures[kMaxRuptures];
  int rupture_count = 0;
  // per node, kept between steps: the lumen's candidate cache and the segment last found
  std::vector<LumenCache> caches;
  std::vector<int> node_segment;
};

/// Calls f(pointer, count) for each part of the dynamic state (the rod's through
/// Rod::VisitState). The per-node arrays are visited up to the rod's node count.
template <class F>
void VisitWorldState(const WorldState& s, F&& f) {
  f(&s.time, 1);
  f(&s.steps, 1);
  for (const InstrumentState& in : s.instrument) {
    f(&in.present, 1);
    f(&in.device, 1);
    f(&in.depth, 1);
    f(&in.roll, 1);
    f(&in.tip, 1);
    f(&in.tip_direction, 1);
    f(&in.tip_segment, 1);
    f(&in.tip_wall_force, 1);
    f(&in.leading, 1);
  }
  for (const SlotState& sl : s.slot) {
    f(&sl.last_tip_u, 1);
    f(&sl.last_rel_roll, 1);
    f(&sl.over_rupture, 1);
    f(&sl.over_warning, 1);
    f(&sl.over_grip, 1);
    f(&sl.since_slip, 1);
    f(&sl.below_warning, 1);
    f(&sl.warned, 1);
    f(&sl.blocked, 1);
    f(&sl.extent, 1);
    f(&sl.prev_depth, 1);
    f(&sl.prev_force, 1);
    f(&sl.axial_stiffness, 1);
  }
  f(&s.rod_built, 1);
  f(&s.leader, 1);
  f(&s.rod_insertion, 1);
  f(&s.last_sheath_force, 1);
  f(&s.hand_force, 1);
  f(&s.rupture_count, 1);
  for (int i = 0; i < s.rupture_count; ++i) {
    f(&s.ruptures[i].position, 1);
    f(&s.ruptures[i].segment, 1);
  }
  s.rod.VisitState(f);
  const int n = s.rod.node_count();
  for (int i = 0; i < n; ++i) {
    const LumenCache& c = s.caches[i];
    f(&c.anchor, 1);
    f(&c.reach, 1);
    f(&c.count, 1);
    f(c.ids, c.count);
    f(&c.block, 1);
  }
  f(s.node_segment.data(), n);
}

/// FNV-1a over every visited part (World::StateHash).
uint64_t HashWorldState(const WorldState& state);

/// Copies src's dynamic state into dst, a state of the same world: O(nodes), no allocation.
void CopyWorldState(WorldState& dst, const WorldState& src);

}  // namespace sim
