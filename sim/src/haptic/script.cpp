// Input script parser (format in sim/script.h).
#include "sim/script.h"
#include "text_file.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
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

bool ParseNumber(const std::string& s, Real& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

}  // namespace

const char* ActionVerbName(ActionVerb v) {
  switch (v) {
    case ActionVerb::Insert: return "insert";
    case ActionVerb::Push: return "push";
    case ActionVerb::Pull: return "pull";
    case ActionVerb::Roll: return "roll";
    case ActionVerb::Hold: return "hold";
    case ActionVerb::Withdraw: return "withdraw";
    case ActionVerb::Exchange: return "exchange";
  }
  return "";
}

Result<Script> ParseScript(const std::string& text, const std::string& source) {
  Script script;
  script.source = source;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::set<std::string> known;
  auto fail = [&](const std::string& reason) {
    return MakeError(ErrorCode::Invalid, source + ":" + std::to_string(line_no) + ": " + reason);
  };
  while (std::getline(in, raw)) {
    ++line_no;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    Line line;
    std::istringstream ws(raw);
    for (std::string w; ws >> w;) line.words.push_back(w);
    if (line.words.empty()) continue;

    ScriptAction a;
    a.line = line_no;
    // time
    const std::string t = line.Take();
    Real value = 0;
    if (t[0] == '+') {
      Real delay = 0;
      if (t.size() > 1 && (!ParseNumber(t.substr(1), delay) || delay < 0))
        return fail("'" + t + "' is not a time: use seconds (2.5), + (after the previous action) or +DELAY");
      a.start = delay;
      a.relative = true;
    } else if (ParseNumber(t, value) && value >= 0) {
      a.start = value;
    } else {
      return fail("'" + t + "' is not a time: use seconds (2.5), + (after the previous action) or +DELAY");
    }
    // verb
    const std::string verb = line.Take();
    // "N UNIT" with a required unit
    auto quantity = [&](const char* what, const char* unit, Real scale, Real& out, bool positive) -> std::string {
      const std::string n = line.Take(), u = line.Take();
      if (n.empty()) return std::string("missing ") + what + " (" + unit + ")";
      if (!ParseNumber(n, out)) return "'" + n + "' is not a number (" + what + ")";
      if (u != unit) return std::string(what) + " needs the unit " + unit + (u.empty() ? "" : ", got '" + u + "'");
      if (positive && !(out > 0)) return std::string(what) + " must be positive";
      out *= scale;
      return "";
    };
    // optional "at N UNIT"
    auto rate = [&](const char* unit, Real scale, Real fallback, Real& out) -> std::string {
      if (line.Peek() != "at") {
        out = fallback;
        return "";
      }
      line.Take();
      return quantity("speed", unit, scale, out, true);
    };
    auto instrument = [&]() -> std::string {
      a.instrument = line.Take();
      if (a.instrument.empty()) return "missing instrument name";
      return "";
    };
    std::string err;
    constexpr Real kDefaultSpeed = 20e-3, kDefaultRate = 90 * kDeg;
    if (verb == "insert") {
      a.verb = ActionVerb::Insert;
      if ((err = instrument()).empty()) {
        a.device = line.Take();
        if (a.device.empty()) err = "insert needs a device id";
      }
    } else if (verb == "push" || verb == "pull") {
      a.verb = verb == "push" ? ActionVerb::Push : ActionVerb::Pull;
      if ((err = instrument()).empty() && (err = quantity("distance", "mm", 1e-3, a.distance, true)).empty())
        err = rate("mm/s", 1e-3, kDefaultSpeed, a.speed);
      if (err.empty()) a.duration = a.distance / a.speed;
    } else if (verb == "roll") {
      a.verb = ActionVerb::Roll;
      if ((err = instrument()).empty() && (err = quantity("angle", "deg", kDeg, a.angle, false)).empty())
        err = rate("deg/s", kDeg, kDefaultRate, a.rate);
      if (err.empty() && a.angle == 0) err = "roll angle must not be 0";
      if (err.empty()) a.duration = std::fabs(a.angle) / a.rate;
    } else if (verb == "hold") {
      a.verb = ActionVerb::Hold;
      err = quantity("duration", "s", 1.0, a.duration, true);
    } else if (verb == "withdraw") {
      a.verb = ActionVerb::Withdraw;
      if ((err = instrument()).empty()) err = rate("mm/s", 1e-3, 50e-3, a.speed);
    } else if (verb == "exchange") {
      a.verb = ActionVerb::Exchange;
      if ((err = instrument()).empty()) {
        a.device = line.Take();
        if (a.device.empty()) err = "exchange needs the new device id";
        else err = rate("mm/s", 1e-3, 50e-3, a.speed);
      }
    } else if (verb.empty()) {
      err = "missing action after the time";
    } else {
      err = "unknown action '" + verb + "' (insert, push, pull, roll, hold, withdraw, exchange)";
    }
    if (err.empty() && !line.Done()) err = "unexpected '" + line.Peek() + "'";
    if (!err.empty()) return fail(err);
    if (a.verb == ActionVerb::Insert) {
      known.insert(a.instrument);
    } else if (!a.instrument.empty() && !known.count(a.instrument)) {
      return fail("instrument '" + a.instrument + "' is not inserted on an earlier line");
    }
    script.actions.push_back(a);
  }
  if (script.actions.empty()) return MakeError(ErrorCode::Invalid, source + ": no actions");
  return script;
}

Result<Script> LoadScript(const std::string& path) {
  auto text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseScript(text.value(), path);
}

}  // namespace sim
