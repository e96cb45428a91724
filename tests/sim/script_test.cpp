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
            "bad.txt:2: 'soon' is not a time: use seconds (2.5), + (after the previous action), +DELAY or ^DELAY");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ shove w 1 mm\n"),
            "bad.txt:2: unknown action 'shove' (insert, push, pull, roll, hold, withdraw, exchange, inject, fluoro, cine, "
            "carm, place, inflate, deflate, unsheathe)");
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

// The procedure's verbs (issue 12): inject, fluoro, cine, carm, in their units, and whether a
// script uses them.
TEST(Script, ParsesTheProcedureVerbs) {
  auto s = ParseScript(
      "0 insert cath cath-5f-jl4\n"
      "+ carm LAO 30 CRA 20\n"
      "+ carm RAO 20 CAU 10\n"
      "+ carm AP\n"
      "+ carm CAU 25\n"
      "+ fluoro on 7.5 pps\n"
      "+ fluoro on\n"
      "+ inject cath 8 mL at 4 mL/s\n"
      "+ fluoro off\n"
      "+ cine 4 s at 30 fps\n"
      "+ cine 2 s\n",
      "p.txt");
  ASSERT_TRUE(s) << s.error().message;
  const auto& a = s->actions;
  ASSERT_EQ(a.size(), 11u);
  EXPECT_EQ(a[1].verb, ActionVerb::Carm);
  EXPECT_EQ(a[1].lao_deg, 30);
  EXPECT_EQ(a[1].cra_deg, 20);
  EXPECT_EQ(a[2].lao_deg, -20);
  EXPECT_EQ(a[2].cra_deg, -10);
  EXPECT_EQ(a[3].lao_deg, 0);
  EXPECT_EQ(a[3].cra_deg, 0);
  EXPECT_EQ(a[4].lao_deg, 0);
  EXPECT_EQ(a[4].cra_deg, -25);
  EXPECT_EQ(a[5].verb, ActionVerb::Fluoro);
  EXPECT_TRUE(a[5].on);
  EXPECT_EQ(a[5].frame_rate, 7.5);
  EXPECT_EQ(a[6].frame_rate, 15);  // default
  EXPECT_EQ(a[7].verb, ActionVerb::Inject);
  EXPECT_EQ(a[7].instrument, "cath");
  EXPECT_EQ(a[7].volume_mL, 8);
  EXPECT_EQ(a[7].rate_mL_s, 4);
  EXPECT_DOUBLE_EQ(a[7].duration, 2.0);
  EXPECT_FALSE(a[8].on);
  EXPECT_EQ(a[8].duration, 0);
  EXPECT_EQ(a[9].verb, ActionVerb::Cine);
  EXPECT_EQ(a[9].duration, 4);
  EXPECT_EQ(a[9].frame_rate, 30);
  EXPECT_EQ(a[10].frame_rate, 15);
  EXPECT_TRUE(UsesProcedure(s.value()));
  auto plain = ParseScript("0 insert w x\n+ push w 10 mm\n", "q.txt");
  ASSERT_TRUE(plain);
  EXPECT_FALSE(UsesProcedure(plain.value()));
}

TEST(Script, ProcedureRefusalsNameFileLineAndReason) {
  const std::string pre = "0 insert cath cath-5f-jl4\n";
  EXPECT_EQ(ErrorOf(pre + "+ inject cath -8 mL at 4 mL/s\n"), "bad.txt:2: injection volume -8 mL must be positive");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath 0 mL at 4 mL/s\n"), "bad.txt:2: injection volume 0 mL must be positive");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath nan mL at 4 mL/s\n"), "bad.txt:2: 'nan' is not a number (volume)");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath inf mL at 4 mL/s\n"), "bad.txt:2: 'inf' is not a number (volume)");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath 500 mL at 4 mL/s\n"),
            "bad.txt:2: injection volume 500 mL is more than one injection can be (at most 100 mL)");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath 8 cc at 4 mL/s\n"), "bad.txt:2: volume needs the unit mL, got 'cc'");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath 8 mL 4 mL/s\n"), "bad.txt:2: inject's rate is written: at N mL/s");
  EXPECT_EQ(ErrorOf(pre + "+ inject cath 8 mL at -4 mL/s\n"), "bad.txt:2: injection rate -4 mL/s must be positive");
  EXPECT_EQ(ErrorOf(pre + "+ inject guide 8 mL at 4 mL/s\n"),
            "bad.txt:2: instrument 'guide' is not inserted on an earlier line");
  EXPECT_EQ(ErrorOf(pre + "+ inject\n"), "bad.txt:2: missing instrument name");
  EXPECT_EQ(ErrorOf(pre + "+ fluoro on 10 pps\n"),
            "bad.txt:2: fluoroscopy pulse rate 10 pps is not offered (3.75, 7.5, 15 or 30 pps)");
  EXPECT_EQ(ErrorOf(pre + "+ fluoro on 15 Hz\n"), "bad.txt:2: pulse rate needs the unit pps, got 'Hz'");
  EXPECT_EQ(ErrorOf(pre + "+ fluoro maybe\n"), "bad.txt:2: fluoro needs on or off, got 'maybe'");
  EXPECT_EQ(ErrorOf(pre + "+ fluoro off 15 pps\n"), "bad.txt:2: unexpected '15'");
  EXPECT_EQ(ErrorOf(pre + "+ cine 4 s at 24 fps\n"), "bad.txt:2: cine frame rate 24 fps is not offered (15 or 30 fps)");
  EXPECT_EQ(ErrorOf(pre + "+ cine -4 s\n"), "bad.txt:2: duration must be positive");
  EXPECT_EQ(ErrorOf(pre + "+ carm LAO -30\n"), "bad.txt:2: LAO angle -30 deg must be >= 0 (RAO is the other way)");
  EXPECT_EQ(ErrorOf(pre + "+ carm LAO\n"), "bad.txt:2: LAO needs an angle in degrees");
  EXPECT_EQ(ErrorOf(pre + "+ carm LAO inf\n"), "bad.txt:2: 'inf' is not a number (LAO angle)");
  EXPECT_EQ(ErrorOf(pre + "+ carm left 30\n"), "bad.txt:2: carm needs AP, or LAO/RAO N and/or CRA/CAU N, got 'left'");
  EXPECT_EQ(ErrorOf(pre + "+ carm CRA 20 LAO 30 RAO 10\n"), "bad.txt:2: unexpected 'RAO'");
}

// A number is the whole token: `10\0xyz` (a NUL inside) and `10mm` are not 10.
TEST(Script, ANumberWithTrailingBytesIsRefused) {
  const std::string nul = std::string("0 insert w x\n+ push w 10") + '\0' + "xyz mm\n";
  EXPECT_EQ(ErrorOf(nul), "bad.txt:2: '10\\x00xyz' is not a number (distance)");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w 10mm\n"), "bad.txt:2: '10mm' is not a number (distance)");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ hold 2x s\n"), "bad.txt:2: '2x' is not a number (duration)");
  EXPECT_EQ(ErrorOf("1e400 insert w x\n"),
            "bad.txt:1: '1e400' is not a time: use seconds (2.5), + (after the previous action), +DELAY or ^DELAY");
}

// What would only run the World empty or toward the cap is refused with the limit.
TEST(Script, LinesPastTheScriptLengthAreRefusedWithTheLimit) {
  EXPECT_EQ(ErrorOf("0 insert w x\n1e300 push w 10 mm\n"),
            "bad.txt:2: push starts at 1e+300 s, past the 3600 s a script may last");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ hold 1e9 s\n"),
            "bad.txt:2: hold from 0 s lasts 1e+09 s and would end at 1e+09 s, past the 3600 s a script may last");
  // relative lines add up: two 2000 s holds end at 4000 s
  EXPECT_EQ(ErrorOf("0 insert w x\n+ hold 2000 s\n+1 hold 2000 s\n"),
            "bad.txt:3: hold from 2001 s lasts 2000 s and would end at 4001 s, past the 3600 s a script may last");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w 1e12 mm\n"),
            "bad.txt:2: distance 1e+12 mm is longer than any device can travel (at most 5000 mm)");
  // a long push that fits in an hour is fine, and so is one ending exactly at the cap
  EXPECT_EQ(ErrorOf("0 insert w x\n+ push w 4000 mm at 2 mm/s\n"), "(accepted)");
  EXPECT_EQ(ErrorOf("0 insert w x\n+ hold 3600 s\n"), "(accepted)");
}

// Names go into messages and JSON: UTF-8 without control bytes, refused on their line otherwise.
TEST(Script, NamesMustBeUtf8Text) {
  EXPECT_EQ(ErrorOf("0 insert w\xff x\n"), "bad.txt:1: instrument name 'w\\xFF' is not UTF-8 text");
  EXPECT_EQ(ErrorOf("0 insert w dev\xc3\n"), "bad.txt:1: device id 'dev\\xC3' is not UTF-8 text");
  EXPECT_EQ(ErrorOf(std::string("0 insert w") + '\x01' + " x\n"),
            "bad.txt:1: instrument name 'w\\x01' has a control character");
  EXPECT_EQ(ErrorOf("0 insert fil\xc3\xa9 x\n"), "(accepted)");  // é
  EXPECT_TRUE(IsUtf8("ascii \xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_FALSE(IsUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(IsUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(IsUtf8("\xf4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_FALSE(IsUtf8("\xe2\x82"));          // cut short
}

// A 1 MB token is echoed as its first 40 characters.
TEST(Script, EchoedTokensAreCut) {
  const std::string big(1 << 20, 'a');
  const std::string e = ErrorOf("0 insert w x\n+ " + big + " w 1 mm\n");
  EXPECT_EQ(e, "bad.txt:2: unknown action '" + std::string(40, 'a') + "...' (insert, push, pull, roll, hold, withdraw, exchange, inject, fluoro, cine, carm, place, inflate, deflate, unsheathe)");
  EXPECT_EQ(QuoteToken(std::string(40, 'b')), "'" + std::string(40, 'b') + "'");
  EXPECT_EQ(QuoteToken("\xc3\xa9t\xc3\xa9"), "'\xc3\xa9t\xc3\xa9'");
}

TEST(Script, AFolderIsNotAScript) {
  const std::string dir = ::testing::TempDir();
  auto s = LoadScript(dir);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, dir + ": is a folder, not a script file");
}

// place, inflate, deflate and unsheathe in SI; a quoted segment name is one word
TEST(Script, ParsesTheBalloonAndStentVerbs) {
  auto s = ParseScript(
      "0 place guide guide-6f-jl4 to \"left main\" 5 mm\n"
      "+ place wire wire-014-workhorse to \"LAD distal\" 10 mm   # inside the guide\n"
      "+ place b balloon-30x20 to \"LAD proximal\" 20.5 mm\n"
      "+ inflate b 12 atm over 5 s\n"
      "+ inflate b 14 atm\n"
      "+ deflate b over 3 s\n"
      "+ deflate b\n"
      "+ unsheathe b 40 mm at 5 mm/s\n"
      "+ unsheathe b 16 mm\n",
      "p.txt");
  ASSERT_TRUE(s) << s.error().message;
  const auto& a = s->actions;
  ASSERT_EQ(a.size(), 9u);
  EXPECT_EQ(a[0].verb, ActionVerb::Place);
  EXPECT_EQ(a[0].instrument, "guide");
  EXPECT_EQ(a[0].device, "guide-6f-jl4");
  EXPECT_EQ(a[0].segment, "left main");
  EXPECT_NEAR(a[0].distance, 5e-3, 1e-15);
  EXPECT_EQ(a[1].segment, "LAD distal");
  EXPECT_NEAR(a[2].distance, 20.5e-3, 1e-15);
  EXPECT_EQ(a[3].verb, ActionVerb::Inflate);
  EXPECT_EQ(a[3].pressure_atm, 12);
  EXPECT_EQ(a[3].duration, 5);
  EXPECT_EQ(a[4].duration, 0);  // at once
  EXPECT_EQ(a[5].verb, ActionVerb::Deflate);
  EXPECT_EQ(a[5].duration, 3);
  EXPECT_EQ(a[6].duration, 0);
  EXPECT_EQ(a[7].verb, ActionVerb::Unsheathe);
  EXPECT_NEAR(a[7].distance, 40e-3, 1e-15);
  EXPECT_NEAR(a[7].speed, 5e-3, 1e-15);
  EXPECT_NEAR(a[7].duration, 8, 1e-12);
  EXPECT_NEAR(a[8].speed, 5e-3, 1e-15);  // the default
  EXPECT_TRUE(UsesProcedure(s.value()));
}

TEST(Script, BalloonAndStentRefusalsNameFileLineAndReason) {
  auto err = [](const std::string& text) {
    auto s = ParseScript(text, "bad.txt");
    return s ? std::string() : s.error().message;
  };
  EXPECT_EQ(err("0 place g guide-6f-jl4 to \"left main\" 5 mm\n1 place w wire-014-workhorse to \"LAD distal\" 1 mm\n"),
            "bad.txt:2: place sets the start state: its time must be 0 or +");
  EXPECT_EQ(err("0 insert w wire-014-workhorse\n+ push w 5 mm\n+ place g guide-6f-jl4 to \"left main\" 5 mm\n"),
            "bad.txt:3: place is only valid before the first motion (line 2 comes first); use insert and push after it");
  EXPECT_EQ(err("0 place g guide-6f-jl4 \"left main\" 5 mm\n"),
            "bad.txt:1: place needs: place NAME DEVICE to \"SEGMENT\" N mm");
  EXPECT_EQ(err("0 place g guide-6f-jl4 to \"left main\" -5 mm\n"),
            "bad.txt:1: depth into the segment -5 mm must be in [0, 1000] mm");
  EXPECT_EQ(err("0 place g guide-6f-jl4 to \"left main 5 mm\n"), "bad.txt:1: a quoted name is not closed (missing \")");
  EXPECT_EQ(err("0 place g guide-6f-jl4 to \"left main\" 5 mm\n0 place g guide-6f-jl4 to \"left main\" 5 mm\n"),
            "bad.txt:2: instrument 'g' is already in the body");
  EXPECT_EQ(err("0 insert b balloon-30x20\n+ inflate b 0 atm\n"), "bad.txt:2: inflation pressure 0 atm must be positive");
  EXPECT_EQ(err("0 insert b balloon-30x20\n+ inflate b 50 atm\n"),
            "bad.txt:2: inflation pressure 50 atm is more than any balloon holds (at most 40 atm)");
  EXPECT_EQ(err("0 insert b balloon-30x20\n+ inflate b inf atm\n"), "bad.txt:2: 'inf' is not a number (pressure)");
  EXPECT_EQ(err("0 insert b balloon-30x20\n+ inflate b 8 atm over -1 s\n"),
            "bad.txt:2: inflation time -1 s must not be negative");
  EXPECT_EQ(err("0 insert b balloon-30x20\n+ deflate b over -1 s\n"), "bad.txt:2: deflation time -1 s must not be negative");
  EXPECT_EQ(err("0 insert s stent-se-carotid-8x40\n+ unsheathe s -4 mm\n"), "bad.txt:2: length must be positive");
  EXPECT_EQ(err("0 insert s stent-se-carotid-8x40\n+ unsheathe s 400 mm\n"),
            "bad.txt:2: unsheathing length 400 mm is longer than any stent (at most 200 mm)");
  EXPECT_EQ(err("+ inflate b 8 atm\n"), "bad.txt:1: instrument 'b' is not inserted on an earlier line");
}

// issue 21, finding 10: the lines a trainee writes: `carm lateral`, the angles in either order,
// `fluoro on at 15 pps`, an injection without a rate (3 mL/s), `ml` and `sec`, and `^DELAY`
// (relative to the previous line's start: an injection half a second into a cine)
TEST(Script, ParsesTheLinesTraineesWrite) {
  auto s = ParseScript(
      "0 insert cath cath-5f-jl4\n"
      "+ carm lateral\n"
      "+ carm CRA 20 LAO 30\n"
      "+ fluoro on at 15 pps\n"
      "+ inject cath 8 mL\n"
      "+ inject cath 6 ml at 3 ml/s\n"
      "+ hold 2 sec\n"
      "+ cine 4 s at 15 fps\n"
      "^0.5 inject cath 8 mL at 4 mL/s\n"
      "+ carm RAO 30\n",
      "t.txt");
  ASSERT_TRUE(s) << s.error().message;
  const auto& a = s->actions;
  EXPECT_DOUBLE_EQ(a[1].lao_deg, 90);
  EXPECT_DOUBLE_EQ(a[1].cra_deg, 0);
  EXPECT_DOUBLE_EQ(a[2].lao_deg, 30);
  EXPECT_DOUBLE_EQ(a[2].cra_deg, 20);
  EXPECT_TRUE(a[3].on);
  EXPECT_DOUBLE_EQ(a[3].frame_rate, 15);
  EXPECT_DOUBLE_EQ(a[4].rate_mL_s, 3);
  EXPECT_DOUBLE_EQ(a[4].duration, 8.0 / 3);
  EXPECT_DOUBLE_EQ(a[5].volume_mL, 6);
  EXPECT_DOUBLE_EQ(a[5].rate_mL_s, 3);
  EXPECT_DOUBLE_EQ(a[6].duration, 2);
  EXPECT_TRUE(a[8].relative);
  EXPECT_TRUE(a[8].from_start);
  EXPECT_DOUBLE_EQ(a[8].start, 0.5);
  EXPECT_FALSE(a[9].from_start);
  // still refused: a side twice, a word that is no rate, an unknown view word
  EXPECT_EQ(ErrorOf("0 insert c x\n+ carm LAO 30 LAO 20\n"), "bad.txt:2: unexpected 'LAO'");
  EXPECT_EQ(ErrorOf("0 insert c x\n+ inject c 8 mL quickly\n"), "bad.txt:2: inject's rate is written: at N mL/s");
  EXPECT_EQ(ErrorOf("0 insert c x\n+ hold 2 minutes\n"), "bad.txt:2: duration needs the unit s, got 'minutes'");
  EXPECT_NE(ErrorOf("0 insert c x\n^x push c 1 mm\n").find("^DELAY"), std::string::npos);
}
