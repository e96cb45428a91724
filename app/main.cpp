// irsim: the IR Trainer executable. `irsim --help` lists the subcommands.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli/command.h"

static void PrintHelp() {
  std::printf("IR Trainer %s: a simulator for practising PCI and neurovascular procedures.\n\n", IRSIM_VERSION);
  std::printf("usage: irsim [--content DIR] COMMAND [ARGS]   (irsim COMMAND --help for each)\n\ncommands:\n");
  for (const auto& c : app::Commands()) std::printf("  %-12s %s\n", c.name, c.summary);
}

static int Run(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // global options
  while (!args.empty() && args[0] == "--content") {
    if (args.size() < 2) {
      std::fprintf(stderr, "irsim: --content needs a folder\n");
      return 2;
    }
    app::SetContentDir(args[1]);
    args.erase(args.begin(), args.begin() + 2);
  }
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintHelp();
    return 0;
  }
  if (args[0] == "--version") {
    std::printf("irsim %s\n", IRSIM_VERSION);
    return 0;
  }
  for (const auto& c : app::Commands()) {
    if (args[0] != c.name) continue;
    std::vector<std::string> rest(args.begin() + 1, args.end());
    for (const auto& a : rest)
      if (a == "--help" || a == "-h") {
        std::printf("%s", c.help);
        return 0;
      }
    app::Args parsed(c.name, rest);
    return c.run(parsed);
  }
  std::fprintf(stderr, "irsim: unknown command '%s' (see 'irsim --help')\n", args[0].c_str());
  return 2;
}

int main(int argc, char** argv) {
  // the one catch-all, for third-party exceptions (STYLE.md §6)
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "irsim: internal error: %s\n", e.what());
    return 1;
  }
}
