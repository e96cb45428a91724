// The analytic tree lumen's BVH queries (sim/src/anatomy/tree_lumen.cpp): the exact branch and
// bound query gives what the candidate-set query gives, bit for bit, on every shipped anatomy;
// so do the stored and the searched fillet partners; the simplification of densely sampled
// centrelines keeps every sample of every shipped and generated tree; and a densely sampled copy
// of a tree (as an imported CT centreline is), simplified, answers as the original and as its
// unsimplified self within the simplification's tolerance, lesions included, through the cache too.
#include "anatomy/tree_lumen.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dense_tree.h"
#include "figures.h"
#include "scenarios.h"
#include "sim/generators.h"
#include "sim/rng.h"

namespace {

using sim::Real;
using sim::Vec3;

const sim::TreeLumen& TreeOf(const sim::Anatomy& a) {
  const auto* t = dynamic_cast<const sim::TreeLumen*>(&a.lumen());
  if (!t) std::abort();
  return *t;
}

// points around every segment's lumen: at random arc lengths, in random directions, from the
// axis to 1.3 radii out (inside, on and beyond the wall, across junctions and domes)
std::vector<Vec3> PointsAround(const sim::Anatomy& a, int per_segment, uint64_t seed) {
  sim::Rng rng(seed);
  std::vector<Vec3> pts;
  for (const sim::SegmentGeometry& g : a.segments()) {
    for (int k = 0; k < per_segment; ++k) {
      const size_t i = std::min(g.lumen_center.size() - 2, size_t(rng.Uniform() * (g.lumen_center.size() - 1)));
      const Real w = rng.Uniform();
      const Vec3 c = g.lumen_center[i] * (1 - w) + g.lumen_center[i + 1] * w;
      const Real r = std::max(g.lumen_radius[i], g.lumen_radius[i + 1]);
      const Vec3 dir = sim::Normalized(Vec3{rng.Normal(), rng.Normal(), rng.Normal()});
      pts.push_back(c + dir * (1.3 * r * rng.Uniform()));
    }
  }
  return pts;
}

void ExpectSame(const sim::LumenSample& a, const sim::LumenSample& b, const std::string& where) {
  EXPECT_EQ(a.distance, b.distance) << where;
  EXPECT_EQ(a.normal.x, b.normal.x) << where;
  EXPECT_EQ(a.normal.y, b.normal.y) << where;
  EXPECT_EQ(a.normal.z, b.normal.z) << where;
  EXPECT_EQ(a.segment, b.segment) << where;
}

const char* const kShipped[] = {"pci_standard",
                                "pci_standard:lad_prox_70",
                                "pci_standard:lcx_prox_eccentric_60",
                                "pci_standard:lad_mid_cto",
                                "pci_left_dominant",
                                "neuro_type1_arch",
                                "neuro_type1_arch:mca_bifurcation_aneurysm",
                                "neuro_type1_arch:basilar_tip_aneurysm",
                                "neuro_type3_arch:left_ica_origin_stenosis"};

TEST(TreeLumen, ExactQueryIsTheCandidateSetQueryBitForBit) {
  for (const char* name : kShipped) {
    const auto anatomy = simtest::ShippedAnatomy(name);
    const sim::TreeLumen& lumen = TreeOf(*anatomy);
    ASSERT_TRUE(lumen.partner_lists()) << name;
    int i = 0;
    for (const Vec3& p : PointsAround(*anatomy, 200, 11)) {
      ExpectSame(lumen.Exact(p), lumen.Query(p, nullptr), std::string(name) + " point " + std::to_string(i++));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(TreeLumen, SearchedFilletPartnersAreTheStoredOnes) {
  for (const char* name : {"pci_standard", "neuro_type1_arch:mca_bifurcation_aneurysm"}) {
    const auto anatomy = simtest::ShippedAnatomy(name);
    const sim::TreeLumen& stored = TreeOf(*anatomy);
    const sim::TreeLumen searched(stored.primitives(), 0);
    ASSERT_FALSE(searched.partner_lists());
    int i = 0;
    for (const Vec3& p : PointsAround(*anatomy, 200, 12)) {
      const std::string where = std::string(name) + " point " + std::to_string(i++);
      ExpectSame(searched.Query(p, nullptr), stored.Query(p, nullptr), where);
      ExpectSame(searched.Exact(p), stored.Query(p, nullptr), where);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

// a wire's nodes move 0.02 mm per query, each with its own cache, along every segment: cached
// answers are the exact ones (the dense tree's candidate sets overflow the cache, so this also
// covers the switch to exact queries and back)
void ExpectCachedIsExact(const sim::Anatomy& anatomy, const std::string& name) {
  const sim::TreeLumen& lumen = TreeOf(anatomy);
  sim::Rng rng(5);
  for (size_t s = 0; s < anatomy.segments().size(); ++s) {
    const sim::SegmentGeometry& g = anatomy.segments()[s];
    const Real r = g.lumen_radius.front();
    const Vec3 off = sim::Normalized(Vec3{rng.Normal(), rng.Normal(), rng.Normal()}) * (0.8 * r);
    sim::LumenCache cache;
    const Real step = 0.02e-3;
    for (Real t = 0; t < std::min(g.length, 12e-3); t += step) {
      const Vec3 p = anatomy.PointAt(static_cast<int>(s), t) + off;
      ExpectSame(lumen.Query(p, &cache), lumen.Exact(p), name + " segment " + std::to_string(s));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(TreeLumen, CachedQueriesAreExact) {
  ExpectCachedIsExact(*simtest::ShippedAnatomy("pci_standard"), "pci_standard");
}

bool SamePrimitives(const std::vector<sim::LumenPrimitive>& a, const std::vector<sim::LumenPrimitive>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const sim::LumenPrimitive &x = a[i], &y = b[i];
    if (!(x.a == y.a && x.b == y.b && x.ra == y.ra && x.rb == y.rb && x.segment == y.segment &&
          x.blend_with == y.blend_with && x.blend == y.blend))
      return false;
  }
  return true;
}

// the lumen's primitives as built without simplification
std::vector<sim::LumenPrimitive> Unsimplified(const sim::Anatomy& a) {
  std::vector<sim::SegmentGeometry> segs = a.segments();
  return sim::BuildLumenPrimitives(a.tree(), segs, false);
}

// every sample of every shipped anatomy (with each preset) and of generated trees (both recipes,
// 8 seeds at full variability, and the mean trees at 0.8 and 1.2 mm spacing; the default is 2 mm)
// is kept: their lumens are what they were before the simplification, bit for bit. (At 0.6 mm
// spacing some samples of straight runs go, within the tolerance.)
TEST(TreeLumen, SimplificationKeepsEverySampleOfShippedAndGeneratedTrees) {
  const std::vector<std::vector<std::string>> recipes = {{"access_aorta", "coronary"}, {"access_aorta", "neuro"}};
  std::vector<std::pair<std::string, sim::VesselTreeDesc>> trees;
  for (const char* name : {"pci_standard", "pci_left_dominant", "neuro_type1_arch", "neuro_type3_arch"}) {
    const auto base = simtest::ShippedAnatomy(name);
    trees.push_back({name, base->tree()});
    for (const auto& p : base->tree().presets)
      trees.push_back({std::string(name) + ":" + p.name, sim::ApplyPreset(base->tree(), p.name).value()});
  }
  auto generate = [&](const std::vector<std::string>& parts, const sim::GeneratorParams& p, const std::string& what) {
    auto t = sim::GenerateTree(parts, p);
    ASSERT_TRUE(t) << what << ": " << t.error().message;
    trees.push_back({what, t.value()});
  };
  for (const auto& parts : recipes) {
    for (int seed = 1; seed <= 8; ++seed) {
      sim::GeneratorParams p;
      p.seed = seed;
      p.variability = 1;
      generate(parts, p, parts.back() + " seed " + std::to_string(seed));
    }
    for (const Real spacing : {0.8, 1.2}) {
      sim::GeneratorParams p;
      p.point_spacing_mm = spacing;
      generate(parts, p, parts.back() + " at " + std::to_string(spacing) + " mm");
    }
  }
  for (const auto& [name, tree] : trees) {
    auto built = sim::Anatomy::Build(tree);
    ASSERT_TRUE(built) << name << ": " << built.error().message;
    EXPECT_TRUE(SamePrimitives(TreeOf(*built.value()).primitives(), Unsimplified(*built.value()))) << name;
  }
}

// a densely sampled copy of `name` (every centreline piece split in `parts`), simplified,
// against itself unsimplified: distances within the tolerance at the sample (the primitive's
// radius; 2 um at most), normals within `normal_tol`, at points around every segment and along
// every lesion
void ExpectSimplifiedWithinTolerance(const std::string& name, int parts, Real normal_tol) {
  const auto original = simtest::ShippedAnatomy(name);
  auto built = sim::Anatomy::Build(simtest::Densify(original->tree(), parts));
  ASSERT_TRUE(built) << built.error().message;
  const sim::Anatomy& dense = *built.value();
  const sim::TreeLumen& simplified = TreeOf(dense);
  const sim::TreeLumen full(Unsimplified(dense));
  // coarser than the dense copy: fewer primitives than the original has samples, about
  EXPECT_LT(simplified.primitives().size(), full.primitives().size() / 4) << name;
  std::vector<Vec3> pts = PointsAround(dense, 300, 21);
  // along each lesion's extent, on the axis and out to the wall
  sim::Rng rng(22);
  for (const sim::LesionDesc& l : dense.tree().lesions) {
    const int s = sim::FindSegment(dense.tree(), l.segment);
    const sim::SegmentGeometry& g = dense.segments()[s];
    const Real c = l.position * g.length, half = 0.5 * std::max({l.length_mm, l.dome_mm}) * sim::kMm;
    for (int k = 0; k < 200; ++k) {
      const Real t = std::clamp(c - 1.5 * half + 3 * half * rng.Uniform(), 0.0, g.length);
      const Vec3 dir = sim::Normalized(Vec3{rng.Normal(), rng.Normal(), rng.Normal()});
      pts.push_back(dense.PointAt(s, t) + dir * (1.2 * g.radius.front() * rng.Uniform()));
    }
  }
  Real worst_d = 0, worst_n = 0;
  int i = 0;
  for (const Vec3& p : pts) {
    const sim::LumenSample qa = full.Query(p, nullptr), qb = simplified.Query(p, nullptr);
    const std::string where = name + " point " + std::to_string(i++);
    worst_d = std::max(worst_d, std::fabs(qa.distance - qb.distance));
    EXPECT_NEAR(qa.distance, qb.distance, sim::kSimplifyTolerance) << where;
    // the normal is only meaningful near the wall (deep inside, the nearest side may flip)
    if (qa.distance > -0.5 * sim::kMm) {
      worst_n = std::max(worst_n, sim::Length(qa.normal - qb.normal));
      EXPECT_NEAR(sim::Length(qa.normal - qb.normal), 0, normal_tol) << where;
    }
    ExpectSame(simplified.Exact(p), qb, where);
    if (::testing::Test::HasFailure()) break;
  }
  simtest::RecordFigures(name + "_split", "%s split in %d: %zu primitives of %zu, worst distance %.3g m, worst normal %.3g\n", name.c_str(), parts,
              simplified.primitives().size(), full.primitives().size(), worst_d, worst_n);
}

TEST(TreeLumen, ASimplifiedDenseLumenIsTheUnsimplifiedOneWithinTheTolerance) {
  // CT 0.1 mm (split in 16) with every kind of lesion: stenosis, eccentric, CTO, aneurysm
  for (const char* name : {"pci_standard", "pci_standard:lad_prox_70", "pci_standard:lcx_prox_eccentric_60",
                           "pci_standard:lad_mid_cto", "neuro_type1_arch:mca_bifurcation_aneurysm"})
    ExpectSimplifiedWithinTolerance(name, 16, 0.05);
}

// pci_standard exported through the anatomy API with every centreline piece split in 8 (about
// 30 000 points, one per 0.06 mm): the same lumen, simplified, so the same distances within the
// simplification's tolerance, with or without the cache. The 1e6-point copy is in
// tree_lumen_bench.
TEST(TreeLumen, ADenselySampledTreeAnswersAsTheOriginal) {
  const auto original = simtest::ShippedAnatomy("pci_standard");
  const sim::VesselTreeDesc dense_desc = simtest::Densify(original->tree(), 8);
  auto parsed = sim::ParseAnatomyJson(sim::AnatomyToJson(dense_desc), "dense pci_standard");
  ASSERT_TRUE(parsed) << parsed.error().message;
  auto built = sim::Anatomy::Build(parsed.value());
  ASSERT_TRUE(built) << built.error().message;
  const sim::Anatomy& dense = *built.value();
  EXPECT_GT(simtest::CountPoints(dense.tree()), 8 * simtest::CountPoints(original->tree()) - 8 * 30 * 2);
  const sim::TreeLumen& a = TreeOf(*original);
  const sim::TreeLumen& b = TreeOf(dense);
  Real worst_d = 0, worst_n = 0;
  int i = 0;
  for (const Vec3& p : PointsAround(*original, 300, 13)) {
    const sim::LumenSample qa = a.Query(p, nullptr), qb = b.Query(p, nullptr);
    const std::string where = "point " + std::to_string(i++);
    worst_d = std::max(worst_d, std::fabs(qa.distance - qb.distance));
    EXPECT_NEAR(qa.distance, qb.distance, sim::kSimplifyTolerance) << where;
    if (qa.distance > -0.5 * sim::kMm) {
      worst_n = std::max(worst_n, sim::Length(qa.normal - qb.normal));
      EXPECT_NEAR(sim::Length(qa.normal - qb.normal), 0, 0.05) << where;
    }
    ExpectSame(b.Exact(p), qb, where);
    if (::testing::Test::HasFailure()) break;
  }
  simtest::RecordFigures("dense_vs_original", "dense vs original: worst distance %.3g m, worst normal %.3g\n", worst_d, worst_n);
  ExpectCachedIsExact(dense, "dense pci_standard");
}

}  // namespace
