// Runs irsim's commands in-process (app::RunCli, the same entry main uses) with the output and
// message streams captured. Only executable_test.cpp runs the real binary.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "cli/command.h"

namespace apptest {

struct CliRun {
  int code = -1;
  std::string out, err;
  /// stdout and stderr together, as a terminal shows them.
  std::string all() const { return out + err; }
};

inline CliRun Irsim(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  app::Io io{out, err};
  CliRun r;
  r.code = app::RunCli(args, io);
  r.out = out.str();
  r.err = err.str();
  return r;
}

/// `irsim LINE`, LINE split at spaces; "double quotes" keep a path with spaces in one argument.
inline CliRun Irsim(const std::string& line) {
  std::vector<std::string> args;
  std::string cur;
  bool quoted = false, started = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      started = true;
    } else if (c == ' ' && !quoted) {
      if (started) args.push_back(cur);
      cur.clear();
      started = false;
    } else {
      cur += c;
      started = true;
    }
  }
  if (started) args.push_back(cur);
  return Irsim(args);
}

inline int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace apptest
