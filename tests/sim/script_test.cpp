// Input script parser: the vocabulary, units, timing, and every refusal with file and line.
#include <gtest/gtest.h>

#include "sim/script.h"

using namespace sim;

TEST(Script, ParsesEveryVerbInSI) {
  auto s = ParseScript(
      "# a J-wire to the root\n"
      "0 insert wire wire-035-j-hydro\n"
      "+ push wire 400 mm at 50 mm/s   # fast\n"
      "+0.5 roll wire -90 deg at 180 deg/s\n"
      "+ pull wire 20 mm\n"
      "+ hold 2 s\n"
      "12 exchange wire wire-035-stiff at 40 mm/s\n"
      "+ withdraw wire\n",
      "s.txt");
  ASSERT_TRUE(s) << s.error().message;
  const auto& a = s->actions;
  ASSERT_EQ(a.size(), 7u);
  EXPECT_EQ(a[0].verb, ActionVerb::Insert);
  EXPECT_EQ(a[0].device, "wire-035-j-hydro");
  EXPECT_EQ(a[1].verb, ActionVerb::Push);
  EXPECT_TRUE(a[1].relative);
  EXPECT_DOUBLE_EQ(a[1].distance, 0.4);
  EXPECT_DOUBLE_EQ(a[1].speed, 0.05);
  EXPECT_DOUBLE_EQ(a[1].duration, 8.0);
  EXPECT_DOUBLE_EQ(a[2].start, 0.5);
  EXPECT_NEAR(a[2].angle, -kPi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(a[2].duration, 0.5);
  EXPECT_DOUBLE_EQ(a[3].speed, 0.02);  // default speed
  EXPECT_DOUBLE_EQ(a[4].duration, 2.0);
  EXPECT_FALSE(a[5].relative);
  EXPECT_DOUBLE_EQ(a[5].start, 12.0);
  EXPECT_EQ(a[5].device, "wire-035-stiff");
  EXPECT_DOUBLE_EQ(a[6].speed, 0.05);
  EXPECT_EQ(a[6].line, 8);
}

namespace {
std::string ErrorOf(const std::string& text) {
  auto s = ParseScript(text, "bad.txt");
  return s ? "(accepted)" : s.error().message;
}
}  // namespace

TEST(Script, RefusalsNameFileLineAndReason) {
  EXPECT_EQ(ErrorOf("0 insert w x\nsoon push w 1 mm\n"),
            "bad.txt:2: 'soon' is not a time: use seconds (2.5), + (after the previous action) or +DELAY");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ shove w 1 mm\n"),
            "bad.txt:2: unknown action 'shove' (insert, push, pull, roll, hold, withdraw, exchange)");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w 10 cm\n"), "bad.txt:2: distance needs the unit mm, got 'cm'");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w -10 mm\n"), "bad.txt:2: distance must be positive");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w ten mm\n"), "bad.txt:2: 'ten' is not a number (distance)");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w 10 mm at 0 mm/s\n"), "bad.txt:2: speed must be positive");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ roll w 0 deg\n"), "bad.txt:2: roll angle must not be 0");
  EXPECT_EQ(ErrorOf("0 insert w\n"), "bad.txt:1: insert needs a device id");
  EXPECT_EQ(ErrorOf("0 push w 10 mm\n"), "bad.txt:1: instrument 'w' is not inserted on an earlier line");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ hold 2 s now\n"), "bad.txt:2: unexpected 'now'");
  EXPECT_EQ(ErrorOf("# nothing\n\n"), "bad.txt: no actions");
  EXPECT_NE(LoadScript("/nonexistent.txt").error().message.find("/nonexistent.txt"), std::string::npos);
}
