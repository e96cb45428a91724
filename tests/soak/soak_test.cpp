// Soak: random pushes, pulls and twists (up to 50 mm/s and 2 turns/s) of a wire inside a catheter
// for 10 simulated minutes in every shipped anatomy, seeded. Every step must succeed, no state may
// turn non-finite, and no node may leave the lumen by more than 0.1 mm except through a rupture.
// IRSIM_SOAK_SECONDS shortens the run (default 600 s of simulated time per anatomy; ctest runs 60 s
// of it and the full 600 s under the validation label).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "scenarios.h"
#include "sim/rng.h"
#include "sim/world.h"

using namespace sim;

namespace {

double SoakSeconds() {
  const char* s = std::getenv("IRSIM_SOAK_SECONDS");
  return s && *s ? std::atof(s) : 600.0;
}

class Soak : public ::testing::TestWithParam<const char*> {};

TEST_P(Soak, RandomHands) {
  auto anatomy = simtest::ShippedAnatomy(GetParam());
  auto created = World::Create(WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  ASSERT_TRUE(w.Insert(0, "cath-5f-jr4"));
  ASSERT_TRUE(w.Insert(1, "wire-035-angled-hydro"));
  Rng rng(20261213);
  StepInput in;
  StepOutput out;
  std::vector<Vec3> ruptures;
  const int64_t steps = static_cast<int64_t>(SoakSeconds() / 1e-3);
  Real worst = -1;
  int64_t contact_steps = 0;
  for (int64_t i = 0; i < steps; ++i) {
    // a new hand movement every 0.2 s: each instrument pushed or pulled at up to 50 mm/s and
    // turned at up to 2 turns/s, biased to stay within 60 cm of the sheath
    if (i % 200 == 0) {
      for (int k = 0; k < 2; ++k) {
        const Real depth = w.instrument(k).depth;
        Real v = rng.Uniform(-0.05, 0.05);
        if (depth > 0.6) v = -std::fabs(v);
        if (depth < 0.05) v = std::fabs(v);
        in.instrument[k].push_velocity = v;
        in.instrument[k].roll_rate = rng.Uniform(-4 * kPi, 4 * kPi);
      }
    }
    ASSERT_EQ(w.Step(in, out), StepStatus::Ok) << "step " << i;
    for (int e = 0; e < out.event_count; ++e)
      if (out.events[e].kind == EventKind::Rupture) ruptures.push_back(out.events[e].position);
    if (out.contacts > 0) ++contact_steps;
    if (i % 50 != 0) continue;
    for (int n = 0; n < w.node_count(); ++n) {
      const Vec3 x = w.node(n);
      ASSERT_TRUE(IsFinite(x)) << "step " << i << " node " << n;
      bool near_rupture = false;
      for (const Vec3& r : ruptures) near_rupture |= Distance(r, x) < 0.03;
      if (near_rupture) continue;
      const Real d = anatomy->lumen().Query(x, nullptr).distance;
      worst = std::max(worst, d);
      ASSERT_LT(d, 0.1e-3) << "step " << i << " node " << n << " of " << w.node_count() << " is " << d * 1e3
                           << " mm outside the lumen";
    }
  }
  EXPECT_GT(contact_steps, steps / 2);
  RecordProperty("worst_outside_mm", std::to_string(worst * 1e3));
  RecordProperty("ruptures", std::to_string(ruptures.size()));
}

INSTANTIATE_TEST_SUITE_P(Shipped, Soak,
                         ::testing::Values("pci_standard", "pci_left_dominant", "neuro_type1_arch", "neuro_type3_arch"));

}  // namespace
