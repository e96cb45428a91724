// Fixed outputs of sim::Rng for fixed seeds: the generated anatomies are a function of these
// numbers, so any change of the generator or of the order of its draws shows here first.
#include "sim/rng.h"

#include <gtest/gtest.h>

namespace {

// PCG32's own reference: pcg32-demo (pcg-random.org, pcg-c-basic) seeded with initstate 42 and
// initseq 54 prints these six numbers first
TEST(Rng, MatchesThePcg32Reference) {
  sim::Rng rng(42, 54);
  const uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (uint32_t e : expected) EXPECT_EQ(rng.NextU32(), e);
}

// Uniform() takes the high 32 bits from the first draw, the low 21 from the second (the order
// GCC 12 gave the single expression this was before, so that every anatomy stayed the same)
TEST(Rng, UniformDrawsTheHighBitsFirst) {
  sim::Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) {
    const uint64_t hi = b.NextU32();
    const uint64_t lo = b.NextU32();
    EXPECT_EQ(a.Uniform(), double(hi << 21 ^ lo) / 9007199254740992.0) << "draw " << i;
  }
}

TEST(Rng, FixedOutputsForASeed) {
  sim::Rng a(42);
  const double uniform[] = {0.44214481343844159, 0.95367623964970305, 0.26525758032193059,
                            0.32107586040901648, 0.45017589069475061, 0.27301328655668922};
  for (double e : uniform) EXPECT_EQ(a.Uniform(), e);

  sim::Rng b(7, 3);
  EXPECT_EQ(b.Uniform(0.5, 2.0), 1.7860214826653948);
  EXPECT_EQ(b.Normal(), -1.1936158135095778);
  EXPECT_EQ(b.Normal(1.0, 0.1), 0.9845339653486872);
  EXPECT_EQ(b.state(), 9739229236023129807ull);

  sim::Rng c;  // the default seed and stream
  EXPECT_EQ(c.NextU32(), 465482994u);
  EXPECT_EQ(c.Uniform(), 0.90696016929717638);
}

TEST(Rng, NormalIsClampedToTwoDeviations) {
  sim::Rng rng(1);
  for (int i = 0; i < 10000; ++i) {
    const double x = rng.Normal(5.0, 1.0);
    ASSERT_GE(x, 3.0);
    ASSERT_LE(x, 7.0);
  }
}

}  // namespace
