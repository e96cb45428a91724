// CLI subcommands of `irsim`. Each command lives in its own cli/*_cmd.cpp file, which defines a
// `const Command kXxxCommand`; cli/commands.cpp lists them all in one table (a static library
// would drop self-registering objects nobody references, so the table is explicit).
// Commands write to the streams they are given, never to stdout/stderr directly, so the tests
// run them in-process and the write failures of the real streams are seen by RunCli.
// Exit codes: 0 ok, 1 the command failed (message on err), 2 bad arguments (one line on err).
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <vector>

namespace app {

/// The streams a command writes to: its output and its messages.
struct Io {
  std::ostream& out;
  std::ostream& err;
};

/// printf-style formatting into a stream (the commands' tables and summaries are printf formats).
void Print(std::ostream& os, const char* fmt, ...) __attribute__((format(printf, 2, 3)));

/// Arguments after the subcommand name, with helpers that report a bad one as a one-line reason.
class Args {
 public:
  Args(std::string command, std::vector<std::string> args, std::ostream& err)
      : command_(std::move(command)), args_(std::move(args)), err_(&err) {}

  /// True (and removed) when the flag is present.
  bool Flag(const std::string& name);
  /// True when `name` is among the arguments (not removed).
  bool HasOption(const std::string& name) const;
  /// Value after `name` (removed with it); `fallback` if absent. Sets an error if it has no value,
  /// the value is empty, or the next word is another option ("--anatomy --hz 5": --anatomy has
  /// no value; the error names it, not '5').
  std::string Option(const std::string& name, const std::string& fallback = "");
  /// Numeric option; sets an error if it is not a finite number (the whole value, nothing after it).
  double Number(const std::string& name, double fallback);
  /// Numeric option in [lo, hi]; sets an error naming the range otherwise.
  double Number(const std::string& name, double fallback, double lo, double hi);
  /// Whole-number option in [lo, hi] (2.5, 1e300 and -1 for a count are refused, never cast);
  /// sets an error naming the range otherwise.
  int64_t Integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi);
  /// Next positional argument (removed), or "" with an error naming `what`.
  std::string Positional(const std::string& what);
  /// True if there is another positional argument (not starting with "--").
  bool HasPositional() const;
  /// After parsing: any leftover argument is an error. Returns false when there is an error.
  bool Finish();
  /// Records a usage error (the first one is kept).
  void Fail(const std::string& reason);
  bool failed() const { return !error_.empty(); }
  /// Prints "irsim CMD: reason (see 'irsim CMD --help')" on the error stream and returns 2.
  int Usage() const;

 private:
  std::string command_;
  std::vector<std::string> args_;
  std::string error_;
  std::ostream* err_;
};

struct CtSetup;
/// The CT behind the anatomy (render/drr.h): --ct FILE.nii[.gz] [--ct-frame TRANSFORM]
/// [--ct-iodine keep|remove] [--ct-iodine-hu HU]; the others without --ct are an error.
void CtOptions(Args& args, CtSetup* out);
/// The help lines for them (a literal, for the commands' help texts).
#define IRSIM_CT_OPTIONS_HELP                                                                                  \
  "--ct FILE.nii[.gz]: the patient is that CT's digitally reconstructed radiograph, not the procedural\n"      \
  "one (docs/ct.md); --ct-frame lps|ras|TRANSFORM.json maps the CT's patient frame onto the anatomy's\n"      \
  "(default: the CT's contrast-filled heart on the anatomy's aortic root); --ct-iodine keep|remove the\n"     \
  "CT's own contrast (remove: voxels from --ct-iodine-hu HU, default 150, up to 699 HU become blood).\n"

using CommandFn = int (*)(Args& args, Io& io);

struct Command {
  const char* name;
  const char* summary;  ///< one line for `irsim --help`
  const char* help;     ///< full text for `irsim NAME --help`
  CommandFn run;
};

/// Every command, in the order `irsim --help` lists them (the table in cli/commands.cpp).
std::span<const Command* const> Commands();

/// Runs `irsim ARGS` (argv without the program name): global options, help, the command. Checks
/// that io.out took everything written to it (a full disk, a closed pipe): exit 1 if not.
int RunCli(const std::vector<std::string>& args, Io& io);

const char* Version();

}  // namespace app
