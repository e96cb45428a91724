// Soak on the imported real anatomies (issue 27): the stEVE arch-to-Willis wall entered from the
// right iliac and the VMTK aorta from its inlet, random pushes, pulls and twists (up to 50 mm/s
// and 2 turns/s) of a wire inside a catheter, seeded. Every step must succeed, no state may turn
// non-finite, no node may leave the lumen by more than 0.1 mm except through a rupture.
// IRSIM_SOAK_SECONDS sets the simulated time per anatomy (default 600 s; ctest runs 60 s, and the
// full 600 under the label validation).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "real_anatomy.h"
#include "scenarios.h"
#include "sim/rng.h"
#include "sim/world.h"


using namespace sim;

namespace {

double SoakSeconds() {
  const char* s = std::getenv("IRSIM_SOAK_SECONDS");
  return s && *s ? std::atof(s) : 600.0;
}

void Soak(const simtest::RealImport& imp, double seconds, double max_depth) {
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  auto created = World::Create(WorldDesc{}, imp.anatomy, &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  ASSERT_TRUE(w.Insert(0, "cath-5f-jr4"));
  ASSERT_TRUE(w.Insert(1, "wire-035-angled-hydro"));
  Rng rng(20261224);
  StepInput in;
  StepOutput out;
  std::vector<Vec3> ruptures;
  const int64_t steps = static_cast<int64_t>(seconds / 1e-3);
  Real worst = -1, deepest = 0;
  for (int64_t i = 0; i < steps; ++i) {
    if (i % 200 == 0) {
      for (int k = 0; k < 2; ++k) {
        const Real depth = w.instrument(k).depth;
        Real v = rng.Uniform(-0.05, 0.05);
        if (depth > max_depth) v = -std::fabs(v);
        if (depth < 0.05) v = std::fabs(v);
        in.instrument[k].push_velocity = v;
        in.instrument[k].roll_rate = rng.Uniform(-4 * kPi, 4 * kPi);
      }
    }
    ASSERT_EQ(w.Step(in, out), StepStatus::Ok) << "step " << i;
    for (int e = 0; e < out.event_count; ++e)
      if (out.events[e].kind == EventKind::Rupture) ruptures.push_back(out.events[e].position);
    deepest = std::max(deepest, w.instrument(1).depth);
    if (i % 50 != 0) continue;
    for (int n = 0; n < w.node_count(); ++n) {
      const Vec3 x = w.node(n);
      ASSERT_TRUE(IsFinite(x)) << "step " << i << " node " << n;
      bool near_rupture = false;
      for (const Vec3& r : ruptures) near_rupture |= Distance(r, x) < 0.03;
      if (near_rupture) continue;
      const Real d = imp.anatomy->lumen().Query(x, nullptr).distance;
      worst = std::max(worst, d);
      ASSERT_LT(d, 0.1e-3) << "step " << i << " node " << n << " of " << w.node_count() << " is " << d * 1e3
                           << " mm outside the lumen; depths " << w.instrument(0).depth << " " << w.instrument(1).depth
                           << " node at " << x.x * 1e3 << " " << x.y * 1e3 << " " << x.z * 1e3 << " access "
                           << imp.anatomy->AccessPoint().x * 1e3 << " " << imp.anatomy->AccessPoint().y * 1e3 << " "
                           << imp.anatomy->AccessPoint().z * 1e3 << " wall at access "
                           << imp.anatomy->lumen().Query(imp.anatomy->AccessPoint(), nullptr).distance * 1e3;
    }
  }
  EXPECT_GT(deepest, 0.1);  // the hands went somewhere
  ::testing::Test::RecordProperty("worst_outside_mm", std::to_string(worst * 1e3));
  ::testing::Test::RecordProperty("deepest_mm", std::to_string(deepest * 1e3));
  ::testing::Test::RecordProperty("ruptures", std::to_string(ruptures.size()));
}

TEST(ImportedSoak, SteveFromTheAorticRoot) { Soak(simtest::ImportSteve(), SoakSeconds(), 0.4); }

TEST(ImportedSoak, VmtkAortaFromItsInlet) { Soak(simtest::ImportVmtkAorta(), SoakSeconds(), 0.12); }

}  // namespace
