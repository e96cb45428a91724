// Perturbed scripts (format and timeline rule in sim/script_perturb.h).
#include "sim/script_perturb.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sim {

namespace {

constexpr Real kSpeedSlow = 0.7, kSpeedFast = 1.4;    // issue 21: push and pull speeds x0.7 and x1.4
constexpr Real kHoldShort = 0.7, kHoldLong = 1.3;     // holds -+30 %
constexpr Real kRollStep = 15 * kDeg, kMinRoll = 1 * kDeg;  // rolls -+15 deg
constexpr Real kPullback = 5e-3, kPullbackSpeed = 10e-3;    // one 5 mm pull-back and re-advance

std::string Num(Real v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// one line of the output: its text after the time token, its time token and its timing
struct Entry {
  std::string time;   // the time token ("+", "^0.5", "53.6")
  std::string rest;   // the verb and its arguments (with any comment)
  bool absolute = false, from_start = false;
  Real start = 0;     // absolute start or the delay (unit: s)
  Real duration = 0;  // unit: s (0 where the player decides: withdraw, exchange)
  Real nominal_start = 0, nominal_end = 0;  // in the unperturbed timeline
};

// starts and ends of `entries` played in order (the player's rule for `+` and `^`); an absolute
// entry's start is taken as given
void Timeline(const std::vector<Entry>& entries, std::vector<Real>& start, std::vector<Real>& end) {
  start.assign(entries.size(), 0);
  end.assign(entries.size(), 0);
  Real prev_start = 0, prev_end = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    start[i] = e.absolute ? e.start : (e.from_start ? prev_start : prev_end) + e.start;
    end[i] = start[i] + e.duration;
    prev_start = start[i];
    prev_end = end[i];
  }
}

// the verb's text regenerated from the action (the lines a perturbation changes)
std::string MoveText(const ScriptAction& a) {
  return std::string(ActionVerbName(a.verb)) + " " + a.instrument + " " + Num(a.distance * 1e3) + " mm at " +
         Num(a.speed * 1e3) + " mm/s";
}
std::string RollText(const ScriptAction& a) {
  return "roll " + a.instrument + " " + Num(a.angle / kDeg) + " deg at " + Num(a.rate / kDeg) + " deg/s";
}
std::string HoldText(const ScriptAction& a) { return "hold " + Num(a.duration) + " s"; }

// the action changed by the kind (true when it changed)
bool Apply(PerturbKind kind, Real max_speed, ScriptAction& a) {
  const bool move = a.verb == ActionVerb::Push || a.verb == ActionVerb::Pull;
  if ((kind == PerturbKind::Slow || kind == PerturbKind::Fast) && move) {
    a.speed = std::min(a.speed * (kind == PerturbKind::Slow ? kSpeedSlow : kSpeedFast), max_speed);
    a.duration = a.distance / a.speed;
    return true;
  }
  if ((kind == PerturbKind::HoldShort || kind == PerturbKind::HoldLong) && a.verb == ActionVerb::Hold) {
    a.duration *= kind == PerturbKind::HoldShort ? kHoldShort : kHoldLong;
    return true;
  }
  if ((kind == PerturbKind::RollLess || kind == PerturbKind::RollMore) && a.verb == ActionVerb::Roll) {
    const Real mag = std::max(std::fabs(a.angle) + (kind == PerturbKind::RollMore ? kRollStep : -kRollStep), kMinRoll);
    a.angle = std::copysign(mag, a.angle);
    a.duration = mag / a.rate;
    return true;
  }
  return false;
}

// the script's lines (action i is on text line script.actions[i].line), split at the time token
std::vector<Entry> Entries(const Script& script, const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::vector<Entry> entries;
  for (const ScriptAction& a : script.actions) {
    Entry e;
    const std::string& l = lines[static_cast<size_t>(a.line - 1)];
    const size_t b = l.find_first_not_of(" \t");
    const size_t t = l.find_first_of(" \t", b);
    e.time = l.substr(b, t - b);
    e.rest = l.substr(l.find_first_not_of(" \t", t));
    e.absolute = !a.relative;
    e.from_start = a.from_start;
    e.start = a.start;
    e.duration = a.duration;
    entries.push_back(e);
  }
  return entries;
}

}  // namespace

const std::vector<PerturbKind>& AllPerturbKinds() {
  static const std::vector<PerturbKind> kinds = {PerturbKind::Slow,     PerturbKind::Fast,     PerturbKind::HoldShort,
                                                 PerturbKind::HoldLong, PerturbKind::RollLess, PerturbKind::RollMore,
                                                 PerturbKind::Pullback};
  return kinds;
}

const char* PerturbKindName(PerturbKind k) {
  switch (k) {
    case PerturbKind::Slow: return "slow";
    case PerturbKind::Fast: return "fast";
    case PerturbKind::HoldShort: return "hold-short";
    case PerturbKind::HoldLong: return "hold-long";
    case PerturbKind::RollLess: return "roll-less";
    case PerturbKind::RollMore: return "roll-more";
    case PerturbKind::Pullback: return "pullback";
  }
  return "?";
}

Result<PerturbKind> ParsePerturbKind(const std::string& name) {
  std::string names;
  for (PerturbKind k : AllPerturbKinds()) {
    if (name == PerturbKindName(k)) return k;
    names += std::string(names.empty() ? "" : ", ") + PerturbKindName(k);
  }
  return MakeError(ErrorCode::InvalidArgument, "unknown perturbation " + QuoteToken(name) + " (" + names + ")");
}

std::vector<int> PullbackSites(const Script& script) {
  std::vector<int> sites;
  const auto& acts = script.actions;
  for (size_t i = 0; i < acts.size(); ++i)
    if (acts[i].verb == ActionVerb::Push &&
        (i + 1 == acts.size() || (acts[i + 1].relative && !acts[i + 1].from_start)))
      sites.push_back(static_cast<int>(i));
  return sites;
}

bool PerturbApplies(const Script& script, PerturbKind kind) {
  if (kind == PerturbKind::Pullback) return !PullbackSites(script).empty();
  for (ScriptAction a : script.actions)
    if (Apply(kind, 1e9, a)) return true;
  return false;
}

Result<std::string> PerturbScript(const Script& script, const std::string& text, PerturbKind kind, int site,
                                  const WorldDesc& world) {
  if (!PerturbApplies(script, kind))
    return MakeError(ErrorCode::InvalidArgument,
                     script.source + ": perturbation " + PerturbKindName(kind) + " changes nothing in this script");
  std::vector<Entry> entries = Entries(script, text);
  std::vector<Real> ns, ne;
  Timeline(entries, ns, ne);
  for (size_t i = 0; i < entries.size(); ++i) {
    entries[i].nominal_start = ns[i];
    entries[i].nominal_end = ne[i];
  }

  // the changed lines
  int after = -1;
  if (kind == PerturbKind::Pullback) {
    const std::vector<int> sites = PullbackSites(script);
    if (site < -1 || site >= static_cast<int>(sites.size()))
      return MakeError(ErrorCode::InvalidArgument, script.source + ": pull-back site " + std::to_string(site) +
                                                       " is out of range (0.." + std::to_string(sites.size() - 1) + ")");
    after = sites[site < 0 ? sites.size() - 1 : static_cast<size_t>(site)];
  } else {
    for (size_t i = 0; i < entries.size(); ++i) {
      ScriptAction a = script.actions[i];
      if (!Apply(kind, world.max_push_speed, a)) continue;
      entries[i].duration = a.duration;
      entries[i].rest = a.verb == ActionVerb::Roll ? RollText(a) : a.verb == ActionVerb::Hold ? HoldText(a) : MoveText(a);
    }
  }
  if (after >= 0) {
    ScriptAction back = script.actions[static_cast<size_t>(after)];
    back.distance = kPullback;
    back.speed = std::min(back.speed, kPullbackSpeed);
    Entry pull, push;
    pull.time = push.time = "+";
    pull.duration = push.duration = kPullback / back.speed;
    pull.nominal_start = pull.nominal_end = push.nominal_start = push.nominal_end = entries[static_cast<size_t>(after)].nominal_end;
    back.verb = ActionVerb::Pull;
    pull.rest = MoveText(back) + "   # perturbed: an extra pull-back ...";
    back.verb = ActionVerb::Push;
    push.rest = MoveText(back) + "   # ... and re-advance";
    entries.insert(entries.begin() + after + 1, {pull, push});
  }

  // absolute lines keep their place in the hand's timeline: moved by the lag of the line before
  std::vector<Real> ps, pe;
  for (size_t i = 0; i < entries.size(); ++i) {
    if (!entries[i].absolute || i == 0) continue;
    Timeline(entries, ps, pe);
    const Entry& p = entries[i - 1];
    const Real lag = entries[i].nominal_start < p.nominal_end ? ps[i - 1] - p.nominal_start : pe[i - 1] - p.nominal_end;
    if (std::fabs(lag) < 1e-9) continue;
    entries[i].start = std::max<Real>(0, entries[i].nominal_start + lag);
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", entries[i].start);
    entries[i].time = b;
  }

  std::string out = "# " + script.source + ", perturbed: " + PerturbKindName(kind);
  if (after >= 0) out += " after line " + std::to_string(script.actions[static_cast<size_t>(after)].line);
  out += " (sim/script_perturb.h)\n";
  for (const Entry& e : entries) out += e.time + "  " + e.rest + "\n";
  return out;
}

}  // namespace sim
