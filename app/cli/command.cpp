#include "cli/command.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "content/content.h"
#include "render/drr.h"
#include "sim/script.h"

namespace app {

void Print(std::ostream& os, const char* fmt, ...) {
  char small[1024];
  va_list ap;
  va_start(ap, fmt);
  va_list again;
  va_copy(again, ap);
  const int n = std::vsnprintf(small, sizeof small, fmt, ap);
  va_end(ap);
  if (n < 0) {
    va_end(again);
    os.setstate(std::ios::failbit);
    return;
  }
  if (static_cast<size_t>(n) < sizeof small) {
    os.write(small, n);
  } else {
    std::string big(static_cast<size_t>(n) + 1, '\0');
    std::vsnprintf(big.data(), big.size(), fmt, again);
    os.write(big.data(), n);
  }
  va_end(again);
}

const char* Version() { return IRSIM_VERSION; }

namespace {
std::string Print17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace

bool Args::Flag(const std::string& name) {
  auto it = std::find(args_.begin(), args_.end(), name);
  if (it == args_.end()) return false;
  args_.erase(it);
  return true;
}

bool Args::HasOption(const std::string& name) const {
  return std::find(args_.begin(), args_.end(), name) != args_.end();
}

std::string Args::Option(const std::string& name, const std::string& fallback) {
  auto it = std::find(args_.begin(), args_.end(), name);
  if (it == args_.end()) return fallback;
  if (it + 1 == args_.end()) {
    Fail(name + " needs a value");
    args_.erase(it);
    return fallback;
  }
  std::string v = *(it + 1);
  if (v.size() > 2 && v.rfind("--", 0) == 0) {
    Fail(name + " needs a value, and is followed by the option " + sim::QuoteToken(v));
    args_.erase(it);
    return fallback;
  }
  args_.erase(it, it + 2);
  // an empty value (--hz '') is a mistake, not a request for the default
  if (v.empty()) Fail(name + " needs a value, got an empty one");
  return v.empty() ? fallback : v;
}

double Args::Number(const std::string& name, double fallback) {
  const bool given = std::find(args_.begin(), args_.end(), name) != args_.end();
  const std::string s = Option(name, "");
  if (!given || failed()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || s.empty() || !std::isfinite(v)) {
    Fail(name + " needs a number, got " + sim::QuoteToken(s));
    return fallback;
  }
  return v;
}

double Args::Number(const std::string& name, double fallback, double lo, double hi) {
  const bool given = std::find(args_.begin(), args_.end(), name) != args_.end();
  const bool before = failed();
  const double v = Number(name, fallback);
  if (!given || failed() != before || failed()) return v;
  if (!(v >= lo && v <= hi)) {
    char b[160];
    std::snprintf(b, sizeof b, " needs a number from %g to %g, got %.17g", lo, hi, v);
    Fail(name + b);
    return fallback;
  }
  return v;
}

int64_t Args::Integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi) {
  const bool given = std::find(args_.begin(), args_.end(), name) != args_.end();
  const bool before = failed();
  const double v = Number(name, static_cast<double>(fallback));
  if (!given || failed() != before || failed()) return fallback;
  // compared as doubles before any cast: a cast of 1e300 to an integer is undefined
  if (!(v == std::floor(v) && v >= static_cast<double>(lo) && v <= static_cast<double>(hi))) {
    Fail(name + " needs a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
         sim::QuoteToken(Print17(v)));
    return fallback;
  }
  return static_cast<int64_t>(v);
}

bool Args::HasPositional() const {
  return std::any_of(args_.begin(), args_.end(), [](const std::string& a) { return a.rfind("--", 0) != 0; });
}

std::string Args::Positional(const std::string& what) {
  for (auto it = args_.begin(); it != args_.end(); ++it) {
    if (it->rfind("--", 0) == 0) continue;
    std::string v = *it;
    args_.erase(it);
    return v;
  }
  Fail("missing " + what);
  return "";
}

bool Args::Finish() {
  if (!failed() && !args_.empty()) Fail("unknown argument " + sim::QuoteToken(args_.front()));
  return !failed();
}

void Args::Fail(const std::string& reason) {
  if (error_.empty()) error_ = reason;
}

int Args::Usage() const {
  Print(*err_, "irsim %s: %s (see 'irsim %s --help')\n", command_.c_str(), error_.c_str(), command_.c_str());
  return 2;
}

namespace {

void PrintHelp(std::ostream& out) {
  Print(out, "IR Trainer %s: a simulator for practising PCI and neurovascular procedures.\n\n", Version());
  Print(out, "usage: irsim [--content DIR] COMMAND [ARGS]   (irsim COMMAND --help for each)\n\ncommands:\n");
  for (const Command* c : Commands()) Print(out, "  %-12s %s\n", c->name, c->summary);
}

int Dispatch(std::vector<std::string> args, Io& io) {
  // global options
  while (!args.empty() && args[0] == "--content") {
    if (args.size() < 2 || args[1].empty()) {
      Print(io.err, "irsim: --content needs a folder\n");
      return 2;
    }
    SetContentDir(args[1]);
    args.erase(args.begin(), args.begin() + 2);
  }
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintHelp(io.out);
    return 0;
  }
  if (args[0] == "--version") {
    Print(io.out, "irsim %s\n", Version());
    return 0;
  }
  for (const Command* c : Commands()) {
    if (args[0] != c->name) continue;
    std::vector<std::string> rest(args.begin() + 1, args.end());
    for (const auto& a : rest)
      if (a == "--help" || a == "-h") {
        Print(io.out, "%s", c->help);
        return 0;
      }
    Args parsed(c->name, rest, io.err);
    return c->run(parsed, io);
  }
  Print(io.err, "irsim: unknown command %s (see 'irsim --help')\n", sim::QuoteToken(args[0]).c_str());
  return 2;
}

}  // namespace

int RunCli(const std::vector<std::string>& args, Io& io) {
  const int code = Dispatch(args, io);
  // a full disk or a closed pipe loses the output: that is a failure, not a success
  io.out.flush();
  if (!io.out) {
    Print(io.err, "irsim: writing the output failed (disk full or pipe closed?)\n");
    return 1;
  }
  return code;
}

void CtOptions(Args& args, CtSetup* out) {
  *out = CtSetup{};
  out->file = args.Option("--ct", "");
  out->frame = args.Option("--ct-frame", "");
  const std::string iodine = args.Option("--ct-iodine", "");
  out->iodine_hu = args.Number("--ct-iodine-hu", 150, -1000, kIodineMaxHu - 1);
  if (args.failed()) return;
  if (out->file.empty() && (!out->frame.empty() || !iodine.empty() || args.HasOption("--ct-iodine-hu")))
    return args.Fail("--ct-frame, --ct-iodine and --ct-iodine-hu need --ct FILE.nii.gz");
  if (!iodine.empty() && !ParseCtIodine(iodine, &out->iodine))
    return args.Fail("--ct-iodine must be keep or remove, not '" + iodine + "'");
}

}  // namespace app
