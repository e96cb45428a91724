// Input script parser (format in sim/script.h).
#include "sim/script.h"
#include "text_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace sim {

namespace {

struct Line {
  std::vector<std::string> words;
  size_t next = 0;
  bool Done() const { return next >= words.size(); }
  const std::string& Peek() const { static const std::string empty; return Done() ? empty : words[next]; }
  std::string Take() { return Done() ? "" : words[next++]; }
};

/// No catheter or wire is longer than this (exchange wires are 3 m): a longer push or pull is a
/// typo, not a move (unit: m).
constexpr Real kMaxTravel = 5.0;

/// The whole token is one finite number: strtod stopping early (`10mm`, `10\0xyz`) is refused.
bool ParseNumber(const std::string& s, Real& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

/// Length of the UTF-8 sequence starting at s[i] (RFC 3629: no overlong forms, no surrogates,
/// at most U+10FFFF), 0 if it is not one.
size_t Utf8Length(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size() || b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

std::string Seconds(Real t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", t);
  return buf;
}

std::string Num(Real v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// No single injection is larger than this (a left ventriculogram is 30-45 mL, GK): a larger one
/// is a typo (unit: mL).
constexpr Real kMaxInjection_mL = 100;
/// No balloon holds more (non-compliant balloons are rated to 20-22 atm, DOMAIN.md §7, GK).
constexpr Real kMaxPressure_atm = 40;

std::string Millimetres(Real m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g mm", m * 1e3);
  return buf;
}

}  // namespace

bool IsUtf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = Utf8Length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string QuoteToken(const std::string& token) {
  constexpr int kMaxShown = 40;  // characters
  std::string q(1, '\'');
  int shown = 0;
  size_t i = 0;
  for (; i < token.size() && shown < kMaxShown; ++shown) {
    const size_t n = Utf8Length(token, i);
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (n == 0 || c < 0x20 || c == 0x7F) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02X", c);
      q += esc;
      ++i;
    } else {
      q.append(token, i, n);
      i += n;
    }
  }
  if (i < token.size()) q += "...";
  q += '\'';
  return q;
}

const char* ActionVerbName(ActionVerb v) {
  switch (v) {
    case ActionVerb::Insert: return "insert";
    case ActionVerb::Push: return "push";
    case ActionVerb::Pull: return "pull";
    case ActionVerb::Roll: return "roll";
    case ActionVerb::Hold: return "hold";
    case ActionVerb::Withdraw: return "withdraw";
    case ActionVerb::Exchange: return "exchange";
    case ActionVerb::Inject: return "inject";
    case ActionVerb::Fluoro: return "fluoro";
    case ActionVerb::Cine: return "cine";
    case ActionVerb::Carm: return "carm";
    case ActionVerb::Place: return "place";
    case ActionVerb::Inflate: return "inflate";
    case ActionVerb::Deflate: return "deflate";
    case ActionVerb::Unsheathe: return "unsheathe";
  }
  return "";
}

bool UsesProcedure(const Script& script) {
  for (const ScriptAction& a : script.actions)
    if (a.verb == ActionVerb::Inject || a.verb == ActionVerb::Fluoro || a.verb == ActionVerb::Cine ||
        a.verb == ActionVerb::Carm || a.verb == ActionVerb::Inflate || a.verb == ActionVerb::Deflate ||
        a.verb == ActionVerb::Unsheathe)
      return true;
  return false;
}

namespace {

// a line's words, the comment after '#' removed; "a quoted name" is one word (segment names
// have spaces). `unclosed` when a quote is not closed.
Line SplitLine(std::string raw, bool& unclosed) {
  const size_t hash = raw.find('#');
  if (hash != std::string::npos) raw.resize(hash);
  Line line;
  unclosed = false;
  size_t i = 0;
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; };
  while (i < raw.size()) {
    while (i < raw.size() && space(raw[i])) ++i;
    if (i >= raw.size()) break;
    std::string w;
    if (raw[i] == '"') {
      const size_t end = raw.find('"', i + 1);
      if (end == std::string::npos) {
        unclosed = true;
        return line;
      }
      w = raw.substr(i + 1, end - i - 1);
      i = end + 1;
    } else {
      while (i < raw.size() && !space(raw[i])) w += raw[i++];
    }
    line.words.push_back(w);
  }
  return line;
}

// the time: seconds, "+" (after the previous action) or "+DELAY"
std::string ParseTime(Line& line, ScriptAction& a) {
  const std::string t = line.Take();
  Real value = 0;
  if (t[0] == '+' || t[0] == '^') {
    Real delay = 0;
    if (t.size() > 1 && (!ParseNumber(t.substr(1), delay) || delay < 0))
      return QuoteToken(t) + " is not a time: use seconds (2.5), + (after the previous action), +DELAY or ^DELAY";
    a.start = delay;
    a.relative = true;
    a.from_start = t[0] == '^';
  } else if (ParseNumber(t, value) && value >= 0) {
    a.start = value;
  } else {
    return QuoteToken(t) + " is not a time: use seconds (2.5), + (after the previous action), +DELAY or ^DELAY";
  }
  return "";
}

// the unit as written, or the spellings people write for it (ml, ml/s, sec)
bool SameUnit(const std::string& u, const std::string& unit) {
  if (u == unit) return true;
  if (unit == "mL") return u == "ml";
  if (unit == "mL/s") return u == "ml/s";
  if (unit == "s") return u == "sec";
  return false;
}

// "N UNIT" with a required unit
std::string ParseQuantity(Line& line, const char* what, const char* unit, Real scale, Real& out, bool positive) {
  const std::string n = line.Take(), u = line.Take();
  if (n.empty()) return std::string("missing ") + what + " (" + unit + ")";
  if (!ParseNumber(n, out)) return QuoteToken(n) + " is not a number (" + what + ")";
  if (!SameUnit(u, unit)) return std::string(what) + " needs the unit " + unit + (u.empty() ? "" : ", got " + QuoteToken(u));
  if (positive && !(out > 0)) return std::string(what) + " must be positive";
  out *= scale;
  return "";
}

// optional "at N UNIT"
std::string ParseRate(Line& line, const char* unit, Real scale, Real fallback, Real& out) {
  if (line.Peek() != "at") {
    out = fallback;
    return "";
  }
  line.Take();
  return ParseQuantity(line, "speed", unit, scale, out, true);
}

// names end up in messages and JSON: UTF-8 text, no control bytes; `missing` if there is none
std::string ParseName(Line& line, const char* what, const char* missing, std::string& out) {
  out = line.Take();
  if (out.empty()) return missing;
  if (!IsUtf8(out)) return std::string(what) + " " + QuoteToken(out) + " is not UTF-8 text";
  for (unsigned char c : out)
    if (c < 0x20 || c == 0x7F) return std::string(what) + " " + QuoteToken(out) + " has a control character";
  return "";
}

// the verb and its arguments; the duration of a move from its distance and speed
std::string ParseAction(Line& line, ScriptAction& a) {
  const std::string verb = line.Take();
  auto instrument = [&] { return ParseName(line, "instrument name", "missing instrument name", a.instrument); };
  std::string err;
  constexpr Real kDefaultSpeed = 20e-3, kDefaultRate = 90 * kDeg;
  // a coronary hand injection (DOMAIN.md [51]: LCA 7.1 mL at 2.1 mL/s; the shipped experts 3-5 mL/s)
  constexpr Real kDefaultInjectRate = 3;
  if (verb == "insert") {
    a.verb = ActionVerb::Insert;
    if ((err = instrument()).empty()) err = ParseName(line, "device id", "insert needs a device id", a.device);
  } else if (verb == "push" || verb == "pull") {
    a.verb = verb == "push" ? ActionVerb::Push : ActionVerb::Pull;
    if ((err = instrument()).empty() && (err = ParseQuantity(line, "distance", "mm", 1e-3, a.distance, true)).empty())
      err = ParseRate(line, "mm/s", 1e-3, kDefaultSpeed, a.speed);
    if (err.empty() && a.distance > kMaxTravel)
      err = "distance " + Millimetres(a.distance) + " is longer than any device can travel (at most " +
            Millimetres(kMaxTravel) + ")";
    if (err.empty()) a.duration = a.distance / a.speed;
  } else if (verb == "roll") {
    a.verb = ActionVerb::Roll;
    if ((err = instrument()).empty() && (err = ParseQuantity(line, "angle", "deg", kDeg, a.angle, false)).empty())
      err = ParseRate(line, "deg/s", kDeg, kDefaultRate, a.rate);
    if (err.empty() && a.angle == 0) err = "roll angle must not be 0";
    if (err.empty()) a.duration = std::fabs(a.angle) / a.rate;
  } else if (verb == "hold") {
    a.verb = ActionVerb::Hold;
    err = ParseQuantity(line, "duration", "s", 1.0, a.duration, true);
  } else if (verb == "withdraw") {
    a.verb = ActionVerb::Withdraw;
    if ((err = instrument()).empty()) err = ParseRate(line, "mm/s", 1e-3, 50e-3, a.speed);
  } else if (verb == "exchange") {
    a.verb = ActionVerb::Exchange;
    if ((err = instrument()).empty() &&
        (err = ParseName(line, "device id", "exchange needs the new device id", a.device)).empty())
      err = ParseRate(line, "mm/s", 1e-3, 50e-3, a.speed);
  } else if (verb == "inject") {
    a.verb = ActionVerb::Inject;
    if ((err = instrument()).empty() && (err = ParseQuantity(line, "volume", "mL", 1.0, a.volume_mL, false)).empty()) {
      if (!(a.volume_mL > 0)) err = "injection volume " + Num(a.volume_mL) + " mL must be positive";
      else if (a.volume_mL > kMaxInjection_mL)
        err = "injection volume " + Num(a.volume_mL) + " mL is more than one injection can be (at most " +
              Num(kMaxInjection_mL) + " mL)";
      else if (line.Done()) a.rate_mL_s = kDefaultInjectRate;
      else if (line.Take() != "at") err = "inject's rate is written: at N mL/s";
      else if ((err = ParseQuantity(line, "rate", "mL/s", 1.0, a.rate_mL_s, false)).empty() && !(a.rate_mL_s > 0))
        err = "injection rate " + Num(a.rate_mL_s) + " mL/s must be positive";
    }
    if (err.empty()) a.duration = a.volume_mL / a.rate_mL_s;
  } else if (verb == "fluoro") {
    a.verb = ActionVerb::Fluoro;
    const std::string state = line.Take();
    if (state == "off") {
      a.on = false;
    } else if (state == "on") {
      a.on = true;
      a.frame_rate = 15;
      if (line.Peek() == "at") line.Take();
      if (!line.Done() && (err = ParseQuantity(line, "pulse rate", "pps", 1.0, a.frame_rate, false)).empty() &&
          !(a.frame_rate == 3.75 || a.frame_rate == 7.5 || a.frame_rate == 15 || a.frame_rate == 30))
        err = "fluoroscopy pulse rate " + Num(a.frame_rate) + " pps is not offered (3.75, 7.5, 15 or 30 pps)";
    } else {
      err = "fluoro needs on or off" + (state.empty() ? std::string() : ", got " + QuoteToken(state));
    }
  } else if (verb == "cine") {
    a.verb = ActionVerb::Cine;
    a.frame_rate = 15;
    if ((err = ParseQuantity(line, "duration", "s", 1.0, a.duration, true)).empty() && line.Peek() == "at") {
      line.Take();
      if ((err = ParseQuantity(line, "frame rate", "fps", 1.0, a.frame_rate, false)).empty() &&
          !(a.frame_rate == 15 || a.frame_rate == 30))
        err = "cine frame rate " + Num(a.frame_rate) + " fps is not offered (15 or 30 fps)";
    }
  } else if (verb == "carm") {
    a.verb = ActionVerb::Carm;
    // AP, or [LAO|RAO N] [CRA|CAU N]: the side word gives the sign, the number is >= 0
    auto angle = [&](const char* plus, const char* minus, Real& out) -> std::string {
      const std::string side = line.Peek();
      if (side != plus && side != minus) return "";
      line.Take();
      const std::string n = line.Take();
      Real v = 0;
      if (n.empty()) return side + " needs an angle in degrees";
      if (!ParseNumber(n, v)) return QuoteToken(n) + " is not a number (" + side + " angle)";
      if (v < 0) return side + " angle " + Num(v) + " deg must be >= 0 (" + minus + " is the other way)";
      out = side == plus ? v : -v;
      return "";
    };
    if (line.Peek() == "AP") {
      line.Take();
    } else if (line.Peek() == "lateral" || line.Peek() == "LAT") {  // the neuro view: the beam side to side
      line.Take();
      a.lao_deg = 90;
    } else if ((err = angle("LAO", "RAO", a.lao_deg)).empty() && [&] {
                 const size_t lao_given = line.next > 2;
                 if ((err = angle("CRA", "CAU", a.cra_deg)).empty() && !lao_given)
                   err = angle("LAO", "RAO", a.lao_deg);  // CRA 20 LAO 30: either order
                 return err.empty();
               }() &&
               line.next == 2) {  // neither side given
      err = "carm needs AP, or LAO/RAO N and/or CRA/CAU N" +
            (line.Done() ? std::string() : ", got " + QuoteToken(line.Peek()));
    }
  } else if (verb == "place") {
    // place NAME DEVICE to SEGMENT N mm
    a.verb = ActionVerb::Place;
    if ((err = instrument()).empty() && (err = ParseName(line, "device id", "place needs a device id", a.device)).empty()) {
      if (line.Take() != "to") err = "place needs: place NAME DEVICE to \"SEGMENT\" N mm";
      else if ((err = ParseName(line, "segment name", "place needs a segment name after to", a.segment)).empty() &&
               (err = ParseQuantity(line, "depth into the segment", "mm", 1e-3, a.distance, false)).empty() &&
               !(a.distance >= 0 && a.distance <= 1.0))
        err = "depth into the segment " + Millimetres(a.distance) + " must be in [0, 1000] mm";
    }
  } else if (verb == "inflate") {
    // inflate NAME P atm [over T s]
    a.verb = ActionVerb::Inflate;
    if ((err = instrument()).empty() && (err = ParseQuantity(line, "pressure", "atm", 1.0, a.pressure_atm, false)).empty()) {
      if (!(a.pressure_atm > 0)) err = "inflation pressure " + Num(a.pressure_atm) + " atm must be positive";
      else if (a.pressure_atm > kMaxPressure_atm)
        err = "inflation pressure " + Num(a.pressure_atm) + " atm is more than any balloon holds (at most " +
              Num(kMaxPressure_atm) + " atm)";
      else if (line.Peek() == "over") {
        line.Take();
        if ((err = ParseQuantity(line, "inflation time", "s", 1.0, a.duration, false)).empty() && a.duration < 0)
          err = "inflation time " + Num(a.duration) + " s must not be negative";
      }
    }
  } else if (verb == "deflate") {
    a.verb = ActionVerb::Deflate;
    if ((err = instrument()).empty() && line.Peek() == "over") {
      line.Take();
      if ((err = ParseQuantity(line, "deflation time", "s", 1.0, a.duration, false)).empty() && a.duration < 0)
        err = "deflation time " + Num(a.duration) + " s must not be negative";
    }
  } else if (verb == "unsheathe") {
    // unsheathe NAME L mm [at V mm/s]
    a.verb = ActionVerb::Unsheathe;
    if ((err = instrument()).empty() && (err = ParseQuantity(line, "length", "mm", 1e-3, a.distance, true)).empty())
      err = ParseRate(line, "mm/s", 1e-3, 5e-3, a.speed);
    if (err.empty() && a.distance > 0.2) err = "unsheathing length " + Millimetres(a.distance) + " is longer than any stent (at most 200 mm)";
    if (err.empty() && a.speed > 0.05) err = "unsheathing speed " + Num(a.speed * 1e3) + " mm/s is above 50 mm/s";
    if (err.empty()) a.duration = a.distance / a.speed;
  } else if (verb.empty()) {
    err = "missing action after the time";
  } else {
    err = "unknown action " + QuoteToken(verb) +
          " (insert, push, pull, roll, hold, withdraw, exchange, inject, fluoro, cine, carm, place, inflate, deflate, unsheathe)";
  }
  if (err.empty() && !line.Done()) err = "unexpected " + QuoteToken(line.Peek());
  return err;
}

// the script's length: this line's start and end against the cap
std::string CheckScriptTime(const ScriptAction& a, Real& previous_start, Real& previous_end) {
  const Real start = !a.relative ? a.start : a.from_start ? previous_start + a.start : previous_end + a.start;
  const Real end = start + a.duration;
  if (start > kMaxScriptTime)
    return std::string(ActionVerbName(a.verb)) + " starts at " + Seconds(start) + ", past the " +
           Seconds(kMaxScriptTime) + " a script may last";
  if (end > kMaxScriptTime)
    return std::string(ActionVerbName(a.verb)) + " from " + Seconds(start) + " lasts " + Seconds(a.duration) +
           " and would end at " + Seconds(end) + ", past the " + Seconds(kMaxScriptTime) + " a script may last";
  previous_start = start;
  previous_end = end;
  return "";
}

}  // namespace

Result<Script> ParseScript(const std::string& text, const std::string& source, const std::vector<std::string>& placed) {
  Script script;
  script.source = source;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::set<std::string> known(placed.begin(), placed.end());
  Real previous_start = 0;  // when the line before starts
  Real previous_end = 0;  // when the line before ends (withdraw / exchange: a lower bound)
  int first_other = 0;    // line of the first action that is not a place (0: none yet)
  auto fail = [&](const std::string& reason) {
    return MakeError(ErrorCode::Invalid, source + ":" + std::to_string(line_no) + ": " + reason);
  };
  while (std::getline(in, raw)) {
    ++line_no;
    bool unclosed = false;
    Line line = SplitLine(raw, unclosed);
    if (unclosed) return fail("a quoted name is not closed (missing \")");
    if (line.words.empty()) continue;
    ScriptAction a;
    a.line = line_no;
    if (std::string e = ParseTime(line, a); !e.empty()) return fail(e);
    if (std::string e = ParseAction(line, a); !e.empty()) return fail(e);
    if (std::string e = CheckScriptTime(a, previous_start, previous_end); !e.empty()) return fail(e);
    // place builds the start state: only before anything moves, at time 0
    if (a.verb == ActionVerb::Place) {
      if (std::find(placed.begin(), placed.end(), a.instrument) != placed.end())
        return fail("place is not allowed: " + QuoteToken(a.instrument) +
                    " is already in place in the start state this script starts from");
      if (first_other > 0)
        return fail("place is only valid before the first motion (line " + std::to_string(first_other) +
                    " comes first); use insert and push after it");
      if (a.start != 0) return fail("place sets the start state: its time must be 0 or +");
      if (known.count(a.instrument)) return fail("instrument " + QuoteToken(a.instrument) + " is already in the body");
    } else if (first_other == 0 && a.verb != ActionVerb::Insert) {
      first_other = line_no;
    }
    // an instrument is named by an earlier insert (or place)
    if (a.verb == ActionVerb::Insert || a.verb == ActionVerb::Place) {
      known.insert(a.instrument);
    } else if (!a.instrument.empty() && !known.count(a.instrument)) {
      return fail("instrument " + QuoteToken(a.instrument) + " is not inserted on an earlier line");
    }
    script.actions.push_back(a);
  }
  if (script.actions.empty()) return MakeError(ErrorCode::Invalid, source + ": no actions");
  return script;
}

Result<Script> LoadScript(const std::string& path, const std::vector<std::string>& placed) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return MakeError(ErrorCode::NotFound, path + ": is a folder, not a script file");
  auto text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseScript(text.value(), path, placed);
}

}  // namespace sim
