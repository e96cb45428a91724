// What one World step takes and gives: the operator's commands, the state of each instrument
// after the step, the forces and the events. This is all that assessment/ reads of the
// simulation (DESIGN.md: scoring is a pure function of the recorded run), so it holds plain
// values only, no World internals.
#pragma once

#include "sim/types.h"

namespace sim {

struct DeviceDesc;

constexpr int kMaxInstruments = 3;
constexpr int kMaxEvents = 16;

/// What the operator's hand does to one instrument this step.
struct InstrumentCommand {
  Real push_velocity = 0;  ///< unit: m/s, positive advances
  Real roll_rate = 0;      ///< unit: rad/s, positive clockwise seen from the operator
};

struct StepInput {
  InstrumentCommand instrument[kMaxInstruments];  ///< by slot
  // the procedure's commands (contrast, fluoroscopy, C-arm, balloons, stents) go here (issue 12)
};

enum class EventKind {
  WallForceWarning,  ///< the tip's wall force rose above the segment's warning force
  Rupture,           ///< the tip's wall force stayed above the rupture force: perforation
  Blocked,           ///< an instrument could not move as commanded (closed tip ahead, end of travel, slips in the hand)
};
const char* EventKindName(EventKind k);

struct Event {
  EventKind kind = EventKind::WallForceWarning;
  int instrument = -1;  ///< slot
  Real time = 0;        ///< unit: s
  Vec3 position;        ///< unit: m
  Real force = 0;       ///< unit: N
  int segment = -1;     ///< vessel segment index
};

/// One instrument after the step.
struct InstrumentState {
  bool present = false;
  const DeviceDesc* device = nullptr;
  Real depth = 0;          ///< inserted length beyond the sheath (unit: m)
  Real roll = 0;           ///< proximal roll (unit: rad)
  Vec3 tip;                ///< distal tip position (unit: m)
  Vec3 tip_direction;      ///< unit vector, pointing distally
  int tip_segment = -1;    ///< vessel segment the tip is in (nearest)
  Real tip_wall_force = 0; ///< wall contact force at the tip (unit: N)
  bool leading = false;    ///< its tip is the most distal
};

enum class StepStatus {
  Ok,
  BadInput,  ///< non-finite or out-of-range command, or a layout the rod cannot hold: nothing changed
  Diverged,  ///< the solver produced a non-finite state: the world is back in the state before the step
};

struct StepOutput {
  Real time = 0;  ///< after the step (unit: s); on BadInput / Diverged the unchanged time
  InstrumentState instrument[kMaxInstruments];
  Real sheath_force = 0;   ///< axial resistance felt at the sheath, positive resists insertion (unit: N)
  Real sheath_torque = 0;  ///< torque felt at the sheath (unit: N·m)
  int nodes = 0;
  int contacts = 0;
  Real max_wall_force = 0;  ///< largest node contact force (unit: N)
  int event_count = 0;
  Event events[kMaxEvents];  ///< valid until the next step
};

}  // namespace sim
