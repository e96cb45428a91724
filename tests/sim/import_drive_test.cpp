// Driving devices in an imported anatomy by a script (issue 27): in the stEVE arch-to-Willis
// wall, a 6F vertebral catheter laid from the access (the aortic root) round the arch into the
// left common carotid, and a 0.035" angled hydrophilic wire pushed out of it up the LCCA into the
// cervical and intracranial ICA (the stEVE LCCA curve runs on as the ICA to its terminal
// bifurcation). Every step succeeds, no node leaves the lumen, the tip ends high in the ICA.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "real_anatomy.h"
#include "scenarios.h"
#include "sim/script.h"
#include "sim/script_player.h"
#include "sim/world.h"

using namespace sim;

namespace {

TEST(ImportDrive, WireUpTheLeftIcaOfSteve) {
  simtest::RealImport imp = simtest::ImportSteve();
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  auto created = World::Create(WorldDesc{}, imp.anatomy, &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  const char* text =
      "0 place cath cath-6f-vert to LCCA 10 mm\n"
      "0 place wire wire-035-angled-hydro to LCCA 15 mm\n"
      "+ push wire 100 mm at 25 mm/s\n"
      "+ roll wire 90 deg at 180 deg/s\n"
      "+ push wire 60 mm at 20 mm/s\n"
      "+ hold 0.5 s\n";
  auto script = ParseScript(text, "steve_lcca.txt");
  ASSERT_TRUE(script) << script.error().message;
  auto player = ScriptPlayer::Create(script.value(), &simtest::ShippedCatalog());
  ASSERT_TRUE(player) << player.error().message;
  StepInput in;
  StepOutput out;
  const int lcca = FindSegment(imp.tree, "LCCA");
  Real worst = -1;
  int64_t steps = 0;
  while (!player->done() && steps < 20000) {
    ASSERT_TRUE(player->Advance(w, in)) << "step " << steps;
    ASSERT_EQ(w.Step(in, out), StepStatus::Ok) << "step " << steps;
    ++steps;
    if (steps % 50) continue;
    for (int n = 0; n < w.node_count(); ++n) {
      const Real d = imp.anatomy->lumen().Query(w.node(n), nullptr).distance;
      worst = std::max(worst, d);
      ASSERT_LT(d, 0.1e-3) << "step " << steps << " node " << n << " is " << d * 1e3 << " mm outside";
    }
  }
  ASSERT_TRUE(player->done());
  // the wire's tip (node 0, the leading tip) in the LCCA's lumen, past 150 of its 271 mm: in the
  // ICA, toward the skull base
  const Vec3 tip = w.node(0);
  const LumenSample s = imp.anatomy->lumen().Query(tip, nullptr);
  EXPECT_EQ(s.segment, lcca);
  const auto& c = imp.anatomy->segments()[lcca].centerline;
  Real along = 0, at = 0, best = 1e300;
  for (size_t k = 0; k < c.size(); ++k) {
    if (k > 0) along += Distance(c[k], c[k - 1]);
    if (Distance(c[k], tip) < best) best = Distance(c[k], tip), at = along;
  }
  EXPECT_GT(at, 0.150) << "tip " << at * 1e3 << " mm along the LCCA of " << along * 1e3;
  EXPECT_GT(tip.z, 0.5);  // cranial: the circle of Willis lies at z = 0.6 m
  std::printf("wire tip %.1f mm along the LCCA of %.1f, z %.1f mm; worst node %.3f mm from the wall (negative: inside)\n", at * 1e3, along * 1e3, tip.z * 1e3, worst * 1e3);
  RecordProperty("tip_along_lcca_mm", std::to_string(at * 1e3));
  RecordProperty("worst_outside_mm", std::to_string(worst * 1e3));
}

}  // namespace
