// Perturbed scripts (sim/script_perturb.h): each kind changes what it names and nothing else, the
// absolute lines keep their place in the hand's timeline, and a kind that changes nothing is
// refused. The perturbed text is checked by parsing it again, not by comparing strings.
#include <gtest/gtest.h>

#include "sim/script_perturb.h"

using namespace sim;

namespace {

const char* kExpert =
    "0     insert cath cath-5f-jr4\n"
    "0     insert wire wire-035-j-hydro\n"
    "0     push   cath 50 mm at 20 mm/s\n"      // 2.5 s, then an absolute line
    "2.5   push   cath 100 mm at 40 mm/s\n"     // 2.5 s, alongside the next
    "2.5   push   wire 100 mm at 40 mm/s\n"
    "+     roll   cath 120 deg at 30 deg/s\n"   // 4 s
    "+     hold   2 s\n"
    "11.5  cine   4 s\n"                        // 0.5 s after the hold's end
    "12.0  inject cath 6 mL at 3 mL/s\n"        // during the cine
    "16.0  hold   0.5 s\n";

Script Parse(const std::string& text) {
  auto s = ParseScript(text, "e.txt");
  EXPECT_TRUE(s) << s.error().message;
  return s ? s.value() : Script{};
}

// starts of every line as the player would play them (no withdraw/exchange in these scripts)
std::vector<Real> Starts(const Script& s) {
  std::vector<Real> out;
  Real ps = 0, pe = 0;
  for (const ScriptAction& a : s.actions) {
    const Real st = !a.relative ? a.start : (a.from_start ? ps : pe) + a.start;
    out.push_back(st);
    ps = st;
    pe = st + a.duration;
  }
  return out;
}

Script Perturbed(PerturbKind k, int site = -1) {
  const Script e = Parse(kExpert);
  auto text = PerturbScript(e, kExpert, k, site);
  EXPECT_TRUE(text) << text.error().message;
  return text ? Parse(text.value()) : Script{};
}

}  // namespace

TEST(ScriptPerturb, SlowScalesPushesAndMovesTheShotsWithTheHand) {
  const Script p = Perturbed(PerturbKind::Slow);
  ASSERT_EQ(p.actions.size(), 10u);
  EXPECT_NEAR(p.actions[2].speed, 0.7 * 20e-3, 1e-12);
  EXPECT_NEAR(p.actions[3].speed, 0.7 * 40e-3, 1e-12);
  EXPECT_NEAR(p.actions[5].angle, 120 * kDeg, 1e-12);  // rolls untouched
  const std::vector<Real> s = Starts(p);
  // the first push now lasts 50 / 14 s: the pair after it starts then, side by side
  EXPECT_NEAR(s[3], 50.0 / 14, 1e-3);
  EXPECT_NEAR(s[4], s[3], 1e-3);
  // the cine keeps its 0.5 s after the hold, the injection its 0.5 s into the cine
  const Real hold_end = s[6] + p.actions[6].duration;
  EXPECT_NEAR(s[7] - hold_end, 0.5, 1e-3);
  EXPECT_NEAR(s[8] - s[7], 0.5, 1e-3);
  EXPECT_NEAR(s[9] - s[7], 4.5, 1e-3);
}

TEST(ScriptPerturb, FastIsCappedAtTheWorldsLimit) {
  const char* text = "0 insert cath cath-5f-jr4\n+ push cath 500 mm at 180 mm/s\n";
  const Script e = Parse(text);
  WorldDesc w;
  auto out = PerturbScript(e, text, PerturbKind::Fast, -1, w);
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_NEAR(Parse(out.value()).actions[1].speed, w.max_push_speed, 1e-12);
}

TEST(ScriptPerturb, HoldsAndRollsChangeByTheirAmounts) {
  const Script shorter = Perturbed(PerturbKind::HoldShort), longer = Perturbed(PerturbKind::HoldLong);
  EXPECT_NEAR(shorter.actions[6].duration, 1.4, 1e-9);
  EXPECT_NEAR(longer.actions[9].duration, 0.65, 1e-9);
  EXPECT_NEAR(longer.actions[2].speed, 20e-3, 1e-12);  // moves untouched
  EXPECT_NEAR(Perturbed(PerturbKind::RollLess).actions[5].angle, 105 * kDeg, 1e-9);
  EXPECT_NEAR(Perturbed(PerturbKind::RollMore).actions[5].angle, 135 * kDeg, 1e-9);
  // a counter-clockwise roll grows counter-clockwise, and never shrinks through zero
  const char* ccw = "0 insert w wire-014-neuro\n+ roll w -10 deg at 90 deg/s\n";
  auto more = PerturbScript(Parse(ccw), ccw, PerturbKind::RollMore);
  auto less = PerturbScript(Parse(ccw), ccw, PerturbKind::RollLess);
  ASSERT_TRUE(more && less);
  EXPECT_NEAR(Parse(more.value()).actions[1].angle, -25 * kDeg, 1e-9);
  EXPECT_NEAR(Parse(less.value()).actions[1].angle, -1 * kDeg, 1e-9);
}

TEST(ScriptPerturb, PullbackFollowsAPushThatIsFollowedInTurn) {
  const Script e = Parse(kExpert);
  // line 3 is followed by an absolute line meant to start at its end, line 4 runs alongside line
  // 5, line 5 is followed by a `+` line: only line 5 (action 4) is a site
  EXPECT_EQ(PullbackSites(e), std::vector<int>({4}));
  const Script p = Perturbed(PerturbKind::Pullback, 0);
  ASSERT_EQ(p.actions.size(), 12u);
  EXPECT_EQ(p.actions[5].verb, ActionVerb::Pull);
  EXPECT_EQ(p.actions[6].verb, ActionVerb::Push);
  EXPECT_EQ(p.actions[5].instrument, "wire");
  EXPECT_NEAR(p.actions[5].distance, 5e-3, 1e-12);
  EXPECT_NEAR(p.actions[5].speed, 10e-3, 1e-12);
  // the shots move by the pull-back's 1 s
  const std::vector<Real> s = Starts(p);
  EXPECT_NEAR(s[9], 12.5, 1e-3);
  EXPECT_NEAR(s[10], 13.0, 1e-3);
}

TEST(ScriptPerturb, AKindThatChangesNothingOrABadSiteIsRefused) {
  const char* text = "0 insert cath cath-5f-jr4\n+ push cath 50 mm\n";
  const Script e = Parse(text);
  auto r = PerturbScript(e, text, PerturbKind::RollMore);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "e.txt: perturbation roll-more changes nothing in this script");
  auto site = PerturbScript(e, text, PerturbKind::Pullback, 1);
  ASSERT_FALSE(site);
  EXPECT_EQ(site.error().message, "e.txt: pull-back site 1 is out of range (0..0)");
  EXPECT_TRUE(PerturbScript(e, text, PerturbKind::Pullback, 0));
  auto kind = ParsePerturbKind("sideways");
  ASSERT_FALSE(kind);
  EXPECT_NE(kind.error().message.find("unknown perturbation 'sideways' (slow, fast, hold-short"), std::string::npos);
}
