#include "cli/command.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace app {

static std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}

CommandRegistrar::CommandRegistrar(const Command& c) {
  auto& r = Registry();
  r.push_back(c);
  std::sort(r.begin(), r.end(), [](const Command& a, const Command& b) { return std::string(a.name) < b.name; });
}

const std::vector<Command>& Commands() { return Registry(); }

static std::string& ContentDirRef() {
  static std::string dir = [] {
    const char* env = std::getenv("IRSIM_CONTENT");
    return std::string(env && *env ? env : IRSIM_CONTENT_DIR);
  }();
  return dir;
}
const std::string& ContentDir() { return ContentDirRef(); }
void SetContentDir(const std::string& dir) { ContentDirRef() = dir; }

bool Args::Flag(const std::string& name) {
  auto it = std::find(args_.begin(), args_.end(), name);
  if (it == args_.end()) return false;
  args_.erase(it);
  return true;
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
  args_.erase(it, it + 2);
  return v;
}

double Args::Number(const std::string& name, double fallback) {
  const std::string s = Option(name, "");
  if (s.empty()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) {
    Fail(name + " needs a number, got '" + s + "'");
    return fallback;
  }
  return v;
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
  if (!failed() && !args_.empty()) Fail("unknown argument '" + args_.front() + "'");
  return !failed();
}

void Args::Fail(const std::string& reason) {
  if (error_.empty()) error_ = reason;
}

int Args::Usage() const {
  std::fprintf(stderr, "irsim %s: %s (see 'irsim %s --help')\n", command_.c_str(), error_.c_str(), command_.c_str());
  return 2;
}

}  // namespace app
