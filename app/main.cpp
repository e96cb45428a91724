// irsim: the IR Trainer executable. `irsim --help` lists the subcommands (cli/commands.cpp).
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/command.h"

int main(int argc, char** argv) {
  // the one catch-all, for third-party exceptions (STYLE.md §6)
  try {
    app::Io io{std::cout, std::cerr};
    const int code = app::RunCli(std::vector<std::string>(argv + 1, argv + argc), io);
    // cout shares stdout's buffer (synced with stdio): what it could not write is seen here too
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "irsim: writing the output failed\n");
      return 1;
    }
    return code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "irsim: internal error: %s\n", e.what());
    return 1;
  }
}
