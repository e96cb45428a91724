// irsim jigsaw (issue 25): a file of actions played on the coronary tree, its outcomes and score
// as JSON; every bad line refused with its line number and reason before anything is played; the
// pieces written as STL are closed (admesh, where installed, fixes nothing in them).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_run.h"

using apptest::Irsim;

namespace {

class JigsawCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/irsim_jigsaw_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Events(const std::string& text) {
    const std::string p = dir_ + "/events.txt";
    std::ofstream(p) << text;
    return p;
  }
  apptest::CliRun Play(const std::string& mode, const std::string& text, const std::string& extra = "") {
    return Irsim("jigsaw --region coronary --mode " + mode + " --level 1 --events " + Events(text) + " --json" + extra);
  }
  std::string dir_;
};

TEST_F(JigsawCli, PlaysTheActionsAndPrintsEachOutcomeAndTheScore) {
  const auto r = Play("assemble", "# the LAD group home, another far away, a hint, 30 s\nput 0 home 0 0 0\nput 1 home 0 0 300\nhint 1\nwait 30\n");
  ASSERT_EQ(r.code, 0) << r.all();
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["pieces"].size(), 3u);
  EXPECT_EQ(j["pieces"][0]["name"], "left main and LAD with its branches");
  ASSERT_EQ(j["actions"].size(), 4u);
  EXPECT_EQ(j["actions"][0]["line"], 2);
  EXPECT_EQ(j["actions"][0]["outcome"], "snapped");
  EXPECT_EQ(j["actions"][1]["outcome"], "aside");
  EXPECT_EQ(j["actions"][2]["parent"], 0);  // the circumflex leaves the left main
  EXPECT_EQ(j["tally"]["done"], 1);
  EXPECT_EQ(j["tally"]["hints"], 1);
  EXPECT_NEAR(j["score"].get<double>(), 100.0 / 3 - 10, 1e-9);
}

TEST_F(JigsawCli, RefusesABadLineWithItsNumberAndReason) {
  const std::pair<const char*, const char*> cases[] = {
      {"put 0 home 0 0 0\nfly 1\n", ":2: unknown action 'fly'"},
      {"\n\nname 0 LAD\n", ":3: 'name' is a name action, this game is assemble"},
      {"put 7 home 0 0 0\n", ":1: '7' is not a piece number (0 to 2)"},
      {"put 0 1 2 x\n", ":1: 'x' is not a number"},
      {"put 0 1 2\n", ":1: put P [home] X Y Z [RX RY RZ]"},
      {"wait -3\n", ":1: wait SECONDS: one number, not negative"},
  };
  for (const auto& [text, why] : cases) {
    const auto r = Play("assemble", text);
    EXPECT_EQ(r.code, 1) << text;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "nothing is played: " << r.out;
  }
  const auto route = Irsim("jigsaw --region coronary --mode route --events " + Events("click LAD middle\n"));
  EXPECT_EQ(route.code, 1);
  EXPECT_NE(route.err.find(":1: click SEGMENT: 'LAD middle' is not a segment of the coronary region"), std::string::npos) << route.err;
  const auto level = Irsim("jigsaw --region willis --mode name --level 9 --events " + Events(""));
  EXPECT_EQ(level.code, 2);
  EXPECT_NE(level.err.find("levels 1 to 3, not 9"), std::string::npos) << level.err;
  const auto region = Irsim("jigsaw --region heart --mode name --events " + Events(""));
  EXPECT_EQ(region.code, 2);
  EXPECT_NE(region.err.find("unknown jigsaw region 'heart'"), std::string::npos) << region.err;
}

TEST_F(JigsawCli, ThePiecesAreClosedForAdmesh) {
  const auto r = Play("name", "", " --stl " + dir_ + "/stl");
  ASSERT_EQ(r.code, 0) << r.all();
  for (const char* f : {"piece0", "piece1", "piece2", "frame"}) ASSERT_TRUE(std::filesystem::exists(dir_ + "/stl/" + f + ".stl")) << f;
  if (std::system("command -v admesh > /dev/null 2>&1") != 0) GTEST_SKIP() << "admesh is not installed (apt-get install admesh)";
  for (const char* f : {"piece0", "piece1", "piece2", "frame"}) {
    const std::string cmd = "admesh " + dir_ + "/stl/" + f + ".stl";
    std::string text;
    if (FILE* p = popen(cmd.c_str(), "r")) {
      char buf[4096];
      for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
      pclose(p);
    }
    EXPECT_NE(text.find("All facets connected."), std::string::npos) << f << ":\n" << text;
    EXPECT_NE(text.find("Edges fixed           :     0"), std::string::npos) << f << ":\n" << text;
    EXPECT_NE(text.find("Backwards edges       :     0"), std::string::npos) << f << ":\n" << text;
  }
}

}  // namespace
