// Bad input at the CLI and in scripts, as a new user would try it (issue 11): each is refused
// before the run with what is wrong and where (file:line, value, limit), or runs correctly. Bad
// arguments print one line and exit 2; a failed command exits 1.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <streambuf>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.h"

using apptest::CliRun;
using apptest::Irsim;
using apptest::Lines;
using nlohmann::json;

namespace {

std::string TempPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "irsim_refusal_" + info->name() + "_" + name;
}

std::string WriteScript(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

CliRun Simulate(const std::string& script, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"simulate", "--anatomy", "pci_standard", "--script", script, "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return Irsim(args);
}

// The World's limit is checked by the player on the line, with the value and the limit, instead
// of "t = 0.000000 s: the world refused the script's input as out of range".
TEST(Refusals, ASpeedAboveTheWorldsLimitNamesLineValueAndLimit) {
  const std::string s = WriteScript("fast.txt", "0 insert wire wire-035-j-hydro\n+ push wire 50 mm at 300 mm/s\n");
  const CliRun r = Simulate(s);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "irsim simulate: " + s + ":2: push speed 300 mm/s is above the World's limit of 200 mm/s\n");
  EXPECT_TRUE(r.out.empty());
}

// The stated maximum is legal: 200 mm at 200 mm/s runs (its last step no longer rounds above it).
TEST(Refusals, APushAtTheStatedMaximumRuns) {
  const std::string s = WriteScript("max.txt", "0 insert wire wire-035-j-hydro\n+ push wire 200 mm at 200 mm/s\n");
  const CliRun r = Simulate(s);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["final"]["instruments"][0]["depth_mm"].get<double>(), 200, 0.5);
}

// What would hang (a 1e12 mm push), run millions of empty steps (a start at 1e300 s) or be cut
// silently (hold 1e9 s) is refused before the first step, with the limit.
TEST(Refusals, ScriptsPastTheCapsAreRefusedBeforeRunning) {
  struct Case {
    const char* line;
    const char* message;
  } cases[] = {
      {"+ push wire 1e12 mm", "distance 1e+12 mm is longer than any device can travel (at most 5000 mm)"},
      {"1e300 push wire 10 mm", "push starts at 1e+300 s, past the 3600 s a script may last"},
      {"+ hold 1e9 s", "hold from 0 s lasts 1e+09 s and would end at 1e+09 s, past the 3600 s a script may last"},
  };
  for (const Case& c : cases) {
    const std::string s = WriteScript("cap.txt", std::string("0 insert wire wire-035-j-hydro\n") + c.line + "\n");
    const CliRun r = Simulate(s);
    EXPECT_EQ(r.code, 1) << c.line;
    EXPECT_EQ(r.err, "irsim simulate: " + s + ":2: " + c.message + "\n") << c.line;
  }
}

// `push wire 10\0xyz mm` is not 10 mm; a 1 MB token is echoed as 40 characters.
TEST(Refusals, GarbageInANumberAndHugeTokens) {
  const std::string nul = WriteScript("nul.txt", std::string("0 insert wire wire-035-j-hydro\n+ push wire 10") + '\0' +
                                                     "xyz mm\n");
  const CliRun r = Simulate(nul);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "irsim simulate: " + nul + ":2: '10\\x00xyz' is not a number (distance)\n");
  const std::string big(1 << 20, 'z');
  const std::string huge = WriteScript("huge.txt", "0 insert wire wire-035-j-hydro\n+ push wire " + big + " mm\n");
  const CliRun h = Simulate(huge);
  EXPECT_EQ(h.code, 1);
  EXPECT_LT(h.err.size(), 200u) << h.err.substr(0, 200);
  EXPECT_NE(h.err.find("'" + std::string(40, 'z') + "...' is not a number"), std::string::npos) << h.err.substr(0, 200);
  // on the command line too
  const CliRun c = Irsim(std::vector<std::string>{big});
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(c.err, "irsim: unknown command '" + std::string(40, 'z') + "...' (see 'irsim --help')\n");
}

// An empty value is a mistake, not a request for the default.
TEST(Refusals, AnEmptyOptionValueIsAUsageError) {
  for (const char* option : {"--hz", "--duration", "--anatomy", "--states"}) {
    std::vector<std::string> args = {"simulate", "--anatomy", "pci_standard", "--script", "x.txt"};
    if (std::string(option) == "--anatomy") args[2] = "";
    else args.insert(args.end(), {option, ""});
    const CliRun r = Irsim(args);
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_EQ(Lines(r.err), 1) << option << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(option) + " needs a value, got an empty one"), std::string::npos) << r.err;
  }
}

// A stream that refuses every byte, as stdout on /dev/full does.
class FullBuffer : public std::streambuf {
 protected:
  int overflow(int) override { return traits_type::eof(); }
  std::streamsize xsputn(const char*, std::streamsize) override { return 0; }
};

TEST(Refusals, OutputThatCannotBeWrittenFails) {
  FullBuffer full;
  std::ostream out(&full);
  std::ostringstream err;
  app::Io io{out, err};
  EXPECT_EQ(app::RunCli({"anatomy", "list"}, io), 1);
  EXPECT_EQ(err.str(), "irsim: writing the output failed (disk full or pipe closed?)\n");
}

TEST(Refusals, HeadlessWithAnUnknownAnatomyFails) {
  const std::string dir = TempPath("out");
  const CliRun r = Irsim(std::vector<std::string>{"headless", "--out", dir, "--anatomy", "nope"});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("irsim headless: no anatomy named 'nope' (known: "), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir));  // refused before anything is written
}

// A non-UTF-8 file name still gives the JSON (the byte written as U+FFFD); a non-UTF-8
// instrument name is refused on its line before the run.
TEST(Refusals, NonUtf8NamesNeverLoseTheJson) {
  const std::string s = WriteScript("name\xff.txt", "0 insert wire wire-035-j-hydro\n+ push wire 5 mm\n");
  const CliRun r = Simulate(s, {"--states", TempPath("states\xff.jsonl")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out.substr(0, 300);
  EXPECT_EQ(j["script"].get<std::string>(), TempPath("name\xef\xbf\xbd.txt"));
  const std::string bad = WriteScript("inst.txt", "0 insert w\xfe wire-035-j-hydro\n");
  const CliRun b = Simulate(bad);
  EXPECT_EQ(b.code, 1);
  EXPECT_EQ(b.err, "irsim simulate: " + bad + ":1: instrument name 'w\\xFE' is not UTF-8 text\n");
}

// A bench solve that does not converge says so and fails, instead of a deflection of 0.
TEST(Refusals, DevicebenchThatDoesNotConvergeFails) {
  const CliRun r = Irsim("devicebench --device wire-035-j-hydro --load 1e6 --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("the static solve did not converge at 1e+06 N: force residual 1e+06 N"), std::string::npos)
      << r.err;
  const CliRun ok = Irsim("devicebench --device wire-035-j-hydro --load 0.01 --json");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_GT(json::parse(ok.out)["tip_deflection_mm"].get<double>(), 1.0);
}

}  // namespace
