// CLI subcommands of `irsim`. Each cli/*.cpp file registers its commands with a static
// IRSIM_COMMAND(...) so main.cpp never changes when one is added.
// Exit codes: 0 ok, 1 the command failed (message on stderr), 2 bad arguments (one line).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace app {

/// Arguments after the subcommand name, with helpers that report a bad one as a one-line reason.
class Args {
 public:
  Args(std::string command, std::vector<std::string> args) : command_(std::move(command)), args_(std::move(args)) {}

  /// True (and removed) when the flag is present.
  bool Flag(const std::string& name);
  /// Value after `name` (removed with it); `fallback` if absent. Sets an error if it has no value.
  std::string Option(const std::string& name, const std::string& fallback = "");
  /// Numeric option; sets an error if it is not a finite number.
  double Number(const std::string& name, double fallback);
  /// Next positional argument (removed), or "" with an error naming `what`.
  std::string Positional(const std::string& what);
  /// True if there is another positional argument (not starting with "--").
  bool HasPositional() const;
  /// After parsing: any leftover argument is an error. Returns false and prints the reason.
  bool Finish();
  /// Records a usage error (the first one is kept).
  void Fail(const std::string& reason);
  bool failed() const { return !error_.empty(); }
  /// Prints "irsim CMD: reason" and returns 2.
  int Usage() const;

 private:
  std::string command_;
  std::vector<std::string> args_;
  std::string error_;
};

using CommandFn = int (*)(Args& args);

struct Command {
  const char* name;
  const char* summary;  ///< one line for `irsim --help`
  const char* help;     ///< full text for `irsim NAME --help`
  CommandFn run;
};

/// Registers a command at static-initialisation time.
struct CommandRegistrar {
  explicit CommandRegistrar(const Command& c);
};
const std::vector<Command>& Commands();

/// The content folder: --content DIR, else $IRSIM_CONTENT, else the source tree's content/.
const std::string& ContentDir();
void SetContentDir(const std::string& dir);

}  // namespace app

#define IRSIM_CONCAT2(a, b) a##b
#define IRSIM_CONCAT(a, b) IRSIM_CONCAT2(a, b)
#define IRSIM_COMMAND(...) static ::app::CommandRegistrar IRSIM_CONCAT(irsim_command_, __LINE__)(::app::Command{__VA_ARGS__})
