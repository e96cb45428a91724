// ScriptPlayer (timing and slot rules in sim/script_player.h).
//
// Design: every line becomes a small state machine (Pending -> Running [-> WithdrawThenInsert ->
// PushBack] -> Done) over integer step counts, so timing never drifts with floating-point sums and
// two runs of one script give the same StepInput sequence bit for bit. Lines are visited in file
// order each step: a relative line depends only on the line before it, so one forward pass starts
// every line whose time has come, including chains of zero-duration inserts in the same step.
#include "sim/script_player.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>

namespace sim {

namespace {

/// Depth below which a withdrawn instrument counts as out (unit: m).
constexpr Real kOutDepth = 1e-9;
/// A withdrawal that gains less than this in kStallTime is stuck (unit: m, s).
constexpr Real kStallProgress = 1e-6;
constexpr Real kStallTime = 2.0;

int64_t Steps(Real seconds, Real dt) { return static_cast<int64_t>(std::llround(seconds / dt)); }

/// Whole steps needed to cover `duration` (the last one may be partial), at least 1.
int64_t CoverSteps(Real duration, Real dt) {
  const int64_t n = static_cast<int64_t>(std::ceil(duration / dt - 1e-6));
  return n < 1 ? 1 : n;
}

std::string Mm(Real m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", m * 1e3);
  return buf;
}

std::string Format(const char* fmt, Real v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

/// The rate of the last, partial step of a move of `amount` at `rate` over `steps` steps: the
/// remainder over dt, never above the World's `limit` (200 mm at 200 mm/s leaves
/// 0.20000000000000573 m/s by rounding, which the World would refuse). Below the limit the
/// remainder is kept as computed, a few ulps above `rate` at most: clamping it to `rate` would
/// change the shipped scripts' results (the JL4 script's 550 mm at 40 mm/s ends at 0.04 + 4e-14).
Real LastRate(Real amount, Real rate, Real dt, int64_t steps, Real limit) {
  const Real last = (amount - rate * dt * static_cast<Real>(steps - 1)) / dt;
  return last < limit ? last : limit;
}

}  // namespace

Result<ScriptPlayer> ScriptPlayer::Create(const Script& script, const DeviceCatalog* catalog, const WorldDesc& world,
                                          const std::vector<PlacedInstrument>& placed) {
  const Real dt = world.dt;
  if (!(dt > 0) || !std::isfinite(dt))
    return MakeError(ErrorCode::InvalidArgument, script.source + ": the step dt must be positive");
  ScriptPlayer p;
  p.script_ = script;
  p.dt_ = dt;
  p.max_push_speed_ = world.max_push_speed;
  p.max_roll_rate_ = world.max_roll_rate;
  p.actions_.resize(script.actions.size());
  const DeviceDesc* device_of[kMaxInstruments] = {};
  p.names_.reserve(kMaxInstruments);
  if (placed.size() > static_cast<size_t>(kMaxInstruments))
    return MakeError(ErrorCode::InvalidArgument, script.source + ": " + std::to_string(placed.size()) +
                                                     " instruments in place at the start (at most " +
                                                     std::to_string(kMaxInstruments) + ")");
  for (const PlacedInstrument& pi : placed) {
    device_of[p.slot_count()] = catalog ? catalog->Find(pi.device) : nullptr;
    p.inside_[p.slot_count()] = true;
    p.names_.push_back(pi.name);
  }
  for (size_t i = 0; i < script.actions.size(); ++i) {
    const ScriptAction& a = script.actions[i];
    Play& play = p.actions_[i];
    // slots in order of first insert
    if (!a.instrument.empty()) {
      play.slot = p.SlotOf(a.instrument);
      if (play.slot < 0) {
        if (a.verb != ActionVerb::Insert && a.verb != ActionVerb::Place)
          return p.LineError(static_cast<int>(i), "instrument " + QuoteToken(a.instrument) + " is not inserted on an earlier line");
        if (p.slot_count() == kMaxInstruments)
          return p.LineError(static_cast<int>(i), QuoteToken(a.instrument) + " would be instrument " +
                                                      std::to_string(kMaxInstruments + 1) + " (at most " +
                                                      std::to_string(kMaxInstruments) + " at a time)");
        play.slot = p.slot_count();
        p.names_.push_back(a.instrument);
      }
    }
    const bool names_device = a.verb == ActionVerb::Insert || a.verb == ActionVerb::Exchange || a.verb == ActionVerb::Place;
    if (catalog && names_device && !catalog->Find(a.device))
      return p.LineError(static_cast<int>(i), "unknown device " + QuoteToken(a.device));
    // what each name holds at this line, for the balloon and stent verbs
    if (catalog && names_device) device_of[play.slot] = catalog->Find(a.device);
    const DeviceDesc* held = play.slot >= 0 ? device_of[play.slot] : nullptr;
    if (held && (a.verb == ActionVerb::Inflate || a.verb == ActionVerb::Deflate) && !(held->balloon_diameter_mm > 0))
      return p.LineError(static_cast<int>(i), QuoteToken(a.instrument) + " (" + held->id + ") has no balloon to " +
                                                  ActionVerbName(a.verb));
    // contrast goes down a lumen: the catalog's inner diameter says which instruments have one
    if (held && a.verb == ActionVerb::Inject && !(held->inner_diameter_mm > 0))
      return p.LineError(static_cast<int>(i), QuoteToken(a.instrument) + " (" + held->id +
                                                  ") has no lumen to inject through (the catalog gives it no inner "
                                                  "diameter): inject from a catheter");
    if (held && a.verb == ActionVerb::Unsheathe &&
        !(held->stent_type == StentType::SelfExpanding || held->stent_type == StentType::FlowDiverter))
      return p.LineError(static_cast<int>(i), QuoteToken(a.instrument) + " (" + held->id +
                                                  ") carries no self-expanding stent or flow diverter to unsheathe");
    if (held && a.verb == ActionVerb::Inflate && a.pressure_atm > held->rated_burst_atm * 1.5)
      return p.LineError(static_cast<int>(i), Format("inflation pressure %g atm", a.pressure_atm) + " is far above " +
                                                  held->id + "'s rated burst pressure of " +
                                                  Format("%g atm", held->rated_burst_atm));
    // the World's limits, so a line it would refuse is refused here, before the first step
    const bool moves = a.verb == ActionVerb::Push || a.verb == ActionVerb::Pull || a.verb == ActionVerb::Withdraw ||
                       a.verb == ActionVerb::Exchange;
    if (moves && !(a.speed <= world.max_push_speed))
      return p.LineError(static_cast<int>(i), std::string(ActionVerbName(a.verb)) + " speed " +
                                                  Format("%g mm/s", a.speed * 1e3) + " is above the World's limit of " +
                                                  Format("%g mm/s", world.max_push_speed * 1e3));
    if (a.verb == ActionVerb::Roll && !(a.rate <= world.max_roll_rate))
      return p.LineError(static_cast<int>(i), "roll rate " + Format("%g deg/s", a.rate / kDeg) +
                                                  " is above the World's limit of " +
                                                  Format("%g deg/s", world.max_roll_rate / kDeg));
    // fixed durations as whole steps, the remainder in the last one
    if (a.verb == ActionVerb::Push || a.verb == ActionVerb::Pull) {
      play.run_steps = CoverSteps(a.distance / a.speed, dt);
      const Real sign = a.verb == ActionVerb::Push ? 1 : -1;
      play.velocity = sign * a.speed;
      play.last_velocity = sign * LastRate(a.distance, a.speed, dt, play.run_steps, world.max_push_speed);
    } else if (a.verb == ActionVerb::Roll) {
      play.run_steps = CoverSteps(std::fabs(a.angle) / a.rate, dt);
      const Real sign = a.angle > 0 ? 1 : -1;
      play.roll_rate = sign * a.rate;
      play.last_roll_rate = sign * LastRate(std::fabs(a.angle), a.rate, dt, play.run_steps, world.max_roll_rate);
    } else if (a.verb == ActionVerb::Hold) {
      play.run_steps = Steps(a.duration, dt);
      if (play.run_steps < 1) play.run_steps = 1;
    } else if (a.verb == ActionVerb::Inject || a.verb == ActionVerb::Cine || a.verb == ActionVerb::Inflate ||
               a.verb == ActionVerb::Deflate || a.verb == ActionVerb::Unsheathe) {
      play.run_steps = CoverSteps(a.duration, dt);
    }
    // the procedure's limits (the World would refuse the step)
    const ContrastDesc& contrast = world.procedure.contrast;
    const ImagingDesc& imaging = world.procedure.imaging;
    if (a.verb == ActionVerb::Inject && !(a.rate_mL_s <= contrast.max_rate_mL_s))
      return p.LineError(static_cast<int>(i), "injection rate " + Format("%g mL/s", a.rate_mL_s) +
                                                  " is above the injector's limit of " +
                                                  Format("%g mL/s", contrast.max_rate_mL_s));
    if (a.verb == ActionVerb::Carm && !(std::fabs(a.lao_deg) <= imaging.max_lao_deg))
      return p.LineError(static_cast<int>(i), Format("C-arm %g deg ", std::fabs(a.lao_deg)) +
                                                  (a.lao_deg < 0 ? "RAO" : "LAO") + " is past its travel of " +
                                                  Format("%g deg", imaging.max_lao_deg));
    if (a.verb == ActionVerb::Carm && !(std::fabs(a.cra_deg) <= imaging.max_cra_deg))
      return p.LineError(static_cast<int>(i), Format("C-arm %g deg ", std::fabs(a.cra_deg)) +
                                                  (a.cra_deg < 0 ? "CAU" : "CRA") + " is past its travel of " +
                                                  Format("%g deg", imaging.max_cra_deg));
  }
  // the lines whose start is known now: absolute ones (and a first relative one); a relative
  // line's start is known when the line before it ends (Released)
  const size_t n = script.actions.size();
  p.waiting_.reserve(n);
  p.running_.reserve(n);
  p.visit_.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (!script.actions[i].relative || i == 0) p.waiting_.push_back({Steps(script.actions[i].start, dt), static_cast<int>(i)});
  std::make_heap(p.waiting_.begin(), p.waiting_.end(), std::greater<>());
  return p;
}

namespace {

bool SameAction(const ScriptAction& a, const ScriptAction& b) {
  return a.start == b.start && a.relative == b.relative && a.from_start == b.from_start && a.duration == b.duration &&
         a.verb == b.verb && a.instrument == b.instrument && a.device == b.device && a.distance == b.distance &&
         a.speed == b.speed && a.angle == b.angle && a.rate == b.rate && a.volume_mL == b.volume_mL &&
         a.rate_mL_s == b.rate_mL_s && a.on == b.on && a.frame_rate == b.frame_rate && a.lao_deg == b.lao_deg &&
         a.cra_deg == b.cra_deg && a.segment == b.segment && a.pressure_atm == b.pressure_atm;
}

}  // namespace

int ScriptPlayer::FirstDifference(const Script& a, const Script& b) {
  const size_t n = std::min(a.actions.size(), b.actions.size());
  size_t i = 0;
  while (i < n && SameAction(a.actions[i], b.actions[i])) ++i;
  return static_cast<int>(i);
}

Result<ScriptPlayer> ScriptPlayer::Branch(const Script& other, int line, const DeviceCatalog* catalog,
                                          const WorldDesc& world, const std::vector<PlacedInstrument>& placed) const {
  const std::string where = other.source + ": a branch of " + script_.source + " at its line " + std::to_string(line);
  auto refuse = [&](const std::string& why) { return MakeError(ErrorCode::Invalid, where + ": " + why); };
  if (line < 0 || line > static_cast<int>(actions_.size()) || line > static_cast<int>(other.actions.size()))
    return refuse("no such line");
  if (FirstDifference(script_, other) < line) return refuse("the lines before it differ");
  if (world.dt != dt_) return refuse("another step");
  for (int j = line; j < static_cast<int>(actions_.size()); ++j)
    if (actions_[j].phase != Phase::Pending) return refuse("line " + std::to_string(j) + " of this script has begun");
  auto made = Create(other, catalog, world, placed);
  if (!made) return made.error();
  ScriptPlayer q = std::move(made.value());
  if (q.names_ != names_) return refuse("the instruments differ");
  for (int j = 0; j < line; ++j) q.actions_[j] = actions_[j];
  std::copy(std::begin(last_mover_), std::end(last_mover_), std::begin(q.last_mover_));
  std::copy(std::begin(inside_), std::end(inside_), std::begin(q.inside_));
  q.step_ = step_;
  q.finished_ = finished_;
  q.running_ = running_;
  // the starts known now: this player's for the common lines, `other`'s own (absolute) from `line`
  // on, and `line`'s if the line before it has begun or ended as its start needs
  std::vector<std::pair<int64_t, int>> waiting;
  for (const auto& w : waiting_)
    if (w.second < line) waiting.push_back(w);
  for (const auto& w : q.waiting_)
    if (w.second >= line) waiting.push_back(w);
  if (line > 0 && line < static_cast<int>(other.actions.size()) && other.actions[line].relative) {
    const Play& before = actions_[line - 1];
    const int64_t delay = Steps(other.actions[line].start, dt_);
    if (other.actions[line].from_start && before.phase != Phase::Pending) waiting.push_back({before.start_step + delay, line});
    if (!other.actions[line].from_start && before.phase == Phase::Done) waiting.push_back({before.end_step + delay, line});
  }
  for (const auto& w : waiting)
    if (w.second >= line && w.first < step_)
      return refuse("its line " + std::to_string(w.second) + " would have begun at step " + std::to_string(w.first));
  q.waiting_ = std::move(waiting);
  q.waiting_.reserve(q.actions_.size());
  std::make_heap(q.waiting_.begin(), q.waiting_.end(), std::greater<>());
  q.visit_.clear();
  return q;
}

const std::string& ScriptPlayer::name(int slot) const {
  static const std::string kNone;
  return slot >= 0 && slot < slot_count() ? names_[slot] : kNone;
}

int ScriptPlayer::SlotOf(const std::string& n) const {
  for (int k = 0; k < slot_count(); ++k)
    if (names_[k] == n) return k;
  return -1;
}

Error ScriptPlayer::LineError(int action, const std::string& reason) const {
  return MakeError(ErrorCode::Invalid,
                   script_.source + ":" + std::to_string(script_.actions[action].line) + ": " + reason);
}

void ScriptPlayer::Finish(int i) {
  actions_[i].phase = Phase::Done;
  actions_[i].end_step = step_;
  ++finished_;
}

// line i has started: a `^DELAY` line after it (relative to its start) now has its start
void ScriptPlayer::Started(int i) {
  const int next = i + 1;
  if (next < static_cast<int>(actions_.size()) && script_.actions[next].relative && script_.actions[next].from_start &&
      actions_[next].phase == Phase::Pending)
    Schedule(next, actions_[i].start_step + Steps(script_.actions[next].start, dt_));
}

// line i is Done: a `+DELAY` line after it (relative to its end) now has its start
void ScriptPlayer::Released(int i) {
  const int next = i + 1;
  if (next < static_cast<int>(actions_.size()) && script_.actions[next].relative && !script_.actions[next].from_start &&
      actions_[next].phase == Phase::Pending)
    Schedule(next, actions_[i].end_step + Steps(script_.actions[next].start, dt_));
}

// a line whose start is now known: this step (visited later in it, as its index is higher than
// the line that made it known) or a later one
void ScriptPlayer::Schedule(int line, int64_t start) {
  if (start <= step_) {
    visit_.push_back(line);
    std::push_heap(visit_.begin(), visit_.end(), std::greater<>());
  } else {
    waiting_.push_back({start, line});
    std::push_heap(waiting_.begin(), waiting_.end(), std::greater<>());
  }
}

Status ScriptPlayer::Start(int i, World& world, StepInput& in) {
  const ScriptAction& a = script_.actions[i];
  Play& p = actions_[i];
  p.start_step = step_;
  ProcedureCommand& pc = in.procedure;
  switch (a.verb) {
    case ActionVerb::Fluoro:
      pc.fluoro = a.on ? ProcedureCommand::Pedal::On : ProcedureCommand::Pedal::Off;
      pc.pulse_rate = a.on ? a.frame_rate : pc.pulse_rate;
      Finish(i);
      return Ok{};
    case ActionVerb::Carm:
      pc.carm = true;
      pc.lao_deg = a.lao_deg;
      pc.cra_deg = a.cra_deg;
      Finish(i);
      return Ok{};
    case ActionVerb::Cine:
      pc.cine = true;
      pc.cine_fps = a.frame_rate;
      pc.cine_s = a.duration;
      p.phase = Phase::Running;
      return Ok{};
    case ActionVerb::Inject:
      if (!inside_[p.slot] || !(world.instrument(p.slot).depth > 0))
        return LineError(i, QuoteToken(a.instrument) + " is not in the body: nothing to inject from");
      pc.inject = true;
      pc.inject_slot = p.slot;
      pc.inject_mL = a.volume_mL;
      pc.inject_rate_mL_s = a.rate_mL_s;
      p.phase = Phase::Running;
      return Ok{};
    case ActionVerb::Insert: {
      if (Status s = world.Insert(p.slot, a.device); !s) return LineError(i, s.error().message);
      inside_[p.slot] = true;
      Finish(i);
      return Ok{};
    }
    case ActionVerb::Place: {
      if (Status s = world.Insert(p.slot, a.device); !s) return LineError(i, s.error().message);
      if (Status s = world.PlaceTo(p.slot, a.segment, a.distance); !s) {
        (void)world.Remove(p.slot);
        return LineError(i, s.error().message);
      }
      inside_[p.slot] = true;
      Finish(i);
      return Ok{};
    }
    case ActionVerb::Inflate:
    case ActionVerb::Deflate:
    case ActionVerb::Unsheathe: {
      if (!inside_[p.slot] || !(world.instrument(p.slot).depth > 0))
        return LineError(i, QuoteToken(a.instrument) + " is not in the body");
      pc.therapy_slot = p.slot;
      pc.inflate = a.verb == ActionVerb::Inflate;
      pc.inflate_atm = a.pressure_atm;
      pc.inflate_s = a.duration;
      pc.deflate = a.verb == ActionVerb::Deflate;
      pc.deflate_s = a.duration;
      pc.unsheathe = a.verb == ActionVerb::Unsheathe;
      pc.unsheathe_m = a.distance;
      pc.unsheathe_speed = a.speed;
      if (const char* why = world.CheckProcedure(pc)) {
        pc.inflate = pc.deflate = pc.unsheathe = false;
        return LineError(i, std::string("cannot ") + ActionVerbName(a.verb) + " " + QuoteToken(a.instrument) + " (" +
                                world.instrument(p.slot).device->id + "): " + why);
      }
      p.phase = Phase::Running;
      return Ok{};
    }
    case ActionVerb::Withdraw:
    case ActionVerb::Exchange: {
      if (!inside_[p.slot]) return LineError(i, QuoteToken(a.instrument) + " is not in the body");
      const Real depth = world.instrument(p.slot).depth;
      p.target_depth = depth;
      p.best_depth = depth;
      p.best_step = step_;
      p.phase = a.verb == ActionVerb::Withdraw ? Phase::Running : Phase::WithdrawThenInsert;
      return Ok{};
    }
    default:
      if (p.slot >= 0 && !inside_[p.slot])
        return LineError(i, QuoteToken(a.instrument) + " is not in the body");
      p.phase = Phase::Running;
      return Ok{};
  }
}

Status ScriptPlayer::Run(int i, World& world, StepInput& in) {
  const ScriptAction& a = script_.actions[i];
  Play& p = actions_[i];
  const bool withdrawing =
      (a.verb == ActionVerb::Withdraw && p.phase == Phase::Running) || p.phase == Phase::WithdrawThenInsert;
  if (withdrawing) {
    // pull back at the speed until the world reports the instrument out, then remove it
    const Real depth = world.instrument(p.slot).depth;
    if (depth <= kOutDepth) {
      if (Status s = world.Remove(p.slot); !s) return LineError(i, s.error().message);
      inside_[p.slot] = false;
      if (a.verb == ActionVerb::Withdraw) {
        Finish(i);
        return Ok{};
      }
      // exchange: the new device in the same slot, pushed back to the old depth
      if (Status s = world.Insert(p.slot, a.device); !s) return LineError(i, s.error().message);
      inside_[p.slot] = true;
      p.phase = Phase::PushBack;
      p.push_from = step_;
      p.push_steps = p.target_depth > kOutDepth ? CoverSteps(p.target_depth / a.speed, dt_) : 0;
      p.velocity = a.speed;
      if (p.push_steps > 0) p.last_velocity = LastRate(p.target_depth, a.speed, dt_, p.push_steps, max_push_speed_);
    } else {
      // stall check: the instrument must keep coming out
      if (depth < p.best_depth - kStallProgress) {
        p.best_depth = depth;
        p.best_step = step_;
      } else if (static_cast<Real>(step_ - p.best_step) * dt_ > kStallTime) {
        return LineError(i, QuoteToken(a.instrument) + " does not come out (stuck at " + Mm(depth) + ")");
      }
      in.instrument[p.slot].push_velocity -= depth / dt_ < a.speed ? depth / dt_ : a.speed;
      return Ok{};
    }
  }
  if (p.phase == Phase::PushBack) {
    const int64_t k = step_ - p.push_from;
    if (k >= p.push_steps) {
      Finish(i);
      return Ok{};
    }
    in.instrument[p.slot].push_velocity += k + 1 == p.push_steps ? p.last_velocity : p.velocity;
    return Ok{};
  }
  // fixed-duration actions
  const int64_t k = step_ - p.start_step;
  if (k >= p.run_steps) {
    Finish(i);
    return Ok{};
  }
  const bool last = k + 1 == p.run_steps;
  if (a.verb == ActionVerb::Push || a.verb == ActionVerb::Pull)
    in.instrument[p.slot].push_velocity += last ? p.last_velocity : p.velocity;
  else if (a.verb == ActionVerb::Roll)
    in.instrument[p.slot].roll_rate += last ? p.last_roll_rate : p.roll_rate;
  return Ok{};
}

Status ScriptPlayer::Advance(World& world, StepInput& in) {
  for (auto& c : in.instrument) c = InstrumentCommand{};
  in.procedure = ProcedureCommand{};
  // this step's lines in line order: those running, and those whose start has come
  visit_.assign(running_.begin(), running_.end());  // ascending: already a min-heap
  running_.clear();
  while (!waiting_.empty() && waiting_.front().first <= step_) {
    std::pop_heap(waiting_.begin(), waiting_.end(), std::greater<>());
    visit_.push_back(waiting_.back().second);
    waiting_.pop_back();
    std::push_heap(visit_.begin(), visit_.end(), std::greater<>());
  }
  while (!visit_.empty()) {
    std::pop_heap(visit_.begin(), visit_.end(), std::greater<>());
    const int i = visit_.back();
    visit_.pop_back();
    Play& p = actions_[i];
    if (p.phase == Phase::Pending) {
      if (Status s = Start(i, world, in); !s) return s;
      Started(i);
      if (p.phase == Phase::Done) {
        Released(i);
        continue;
      }
    }
    if (Status s = Run(i, world, in); !s) return s;
    if (p.slot >= 0) last_mover_[p.slot] = i;
    if (p.phase == Phase::Done) Released(i);
    else running_.push_back(i);
  }
  // overlapping lines on one instrument add up: their sum must stay within the World's limits
  for (int k = 0; k < slot_count(); ++k) {
    const InstrumentCommand& c = in.instrument[k];
    if (std::fabs(c.push_velocity) > max_push_speed_)
      return LineError(last_mover_[k], "with the lines overlapping it, " + QuoteToken(names_[k]) + " would move at " +
                                           Format("%g mm/s", std::fabs(c.push_velocity) * 1e3) +
                                           ", above the World's limit of " + Format("%g mm/s", max_push_speed_ * 1e3));
    if (std::fabs(c.roll_rate) > max_roll_rate_)
      return LineError(last_mover_[k], "with the lines overlapping it, " + QuoteToken(names_[k]) + " would roll at " +
                                           Format("%g deg/s", std::fabs(c.roll_rate) / kDeg) +
                                           ", above the World's limit of " + Format("%g deg/s", max_roll_rate_ / kDeg));
  }
  ++step_;
  return Ok{};
}

}  // namespace sim
