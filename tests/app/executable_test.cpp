// The one test of the real irsim executable (IRSIM_EXE), end to end: main's streams, exit codes
// and the write check on stdout. Everything else runs the commands in-process (cli_run.h).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "files.h"

namespace {

struct Exec {
  int code = -1;
  std::string out;
};

/// Runs `sh -c "IRSIM ARGS"`, capturing stdout (stderr as the redirections in ARGS say).
Exec RunIrsim(const std::string& args) {
  Exec r;
  FILE* p = popen((std::string("\"") + IRSIM_EXE + "\" " + args).c_str(), "r");
  if (!p) return r;
  char buf[65536];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

using simtest::ReadFile;

TEST(IrsimExecutable, RunsAScriptEndToEndAndFailsWhenStdoutIsFull) {
  const std::string dir = ::testing::TempDir();
  const std::string script = dir + "irsim_e2e.txt", err = dir + "irsim_e2e_err.txt";
  std::ofstream(script) << "0 insert wire wire-035-j-hydro\n+ push wire 20 mm at 40 mm/s\n";
  // a short run: JSON on stdout, exit 0
  const Exec ok = RunIrsim("simulate --anatomy pci_standard --script " + script + " --json 2>" + err);
  ASSERT_EQ(ok.code, 0) << ReadFile(err);
  const nlohmann::json j = nlohmann::json::parse(ok.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << ok.out.substr(0, 400);
  EXPECT_NEAR(j["final"]["instruments"][0]["depth_mm"].get<double>(), 20, 0.1);
  // a bad argument: one line on stderr, exit 2
  const Exec bad = RunIrsim("simulate --anatomy pci_standard --hz abc 2>" + err);
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(bad.out.empty());
  EXPECT_NE(ReadFile(err).find("--hz needs a number, got 'abc'"), std::string::npos) << ReadFile(err);
  // stdout on a full disk: the output is lost, so the run failed
  const Exec full = RunIrsim("--help >/dev/full 2>" + err);
  EXPECT_EQ(full.code, 1);
  EXPECT_NE(ReadFile(err).find("writing the output failed"), std::string::npos) << ReadFile(err);
}

}  // namespace
