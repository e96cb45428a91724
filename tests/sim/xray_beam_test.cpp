// The beam model (sim/xray_beam.h): the tables against DOMAIN.md §5's 60 keV figures, iodine's K
// edge in the bins, the spectrum's mean energy and output, the AEC's technique and the dose ratio
// it gives.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/xray_beam.h"

namespace {

using namespace sim::xray;

// DOMAIN.md §5 (Derived from NIST): soft tissue 0.217 /cm, cortical bone 0.604, iodine 350
// ~2.7 with solvent, nitinol 7.6, iron 9.5, tungsten 72, platinum 93 at 60 keV
TEST(XrayBeam, TablesMatchTheDomainFiguresAt60keV) {
  EXPECT_NEAR(MuAt(Material::SoftTissue, 60), 21.7, 0.3);
  EXPECT_NEAR(MuAt(Material::CorticalBone, 60) + MuAt(Material::SoftTissue, 60), 60.4, 0.5);
  EXPECT_NEAR(MuAt(Material::Iodine350, 60), 265, 5);
  EXPECT_NEAR(MuAt(Material::Nitinol, 60), 760, 40);
  EXPECT_NEAR(MuAt(Material::StainlessSteel, 60), 930, 50);
  EXPECT_NEAR(MuAt(Material::Tungsten, 60), 7170, 100);
  EXPECT_NEAR(MuAt(Material::PlatinumIridium, 60), 9350, 300);
  // iodine's K edge: x5.5 across 33.17 keV
  EXPECT_NEAR(MuAt(Material::Iodine350, 33.2) / MuAt(Material::Iodine350, 33.1), 5.47, 0.1);
  // tungsten's at 69.5 keV
  EXPECT_GT(MuAt(Material::Tungsten, 70), 3 * MuAt(Material::Tungsten, 69));
}

TEST(XrayBeam, IodineIsDarkestJustAboveItsEdge) {
  const Beam b = MakeBeam(Aec(0.20, false));
  const auto& io = b.mu[int(Material::Iodine350)];
  EXPECT_GT(io[1], io[0]) << "the bin above 33.17 keV holds the K edge";
  EXPECT_GT(io[1], io[2]);
  EXPECT_GT(io[2], io[3]);
  double sum = 0;
  for (float s : b.signal) sum += s;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // the filtered beam's mean energy 45-70 % of the kVp (3 mm Al + 0.2 mm Cu harden it)
  EXPECT_GT(b.mean_kev_open, 0.45 * b.tech.kvp);
  EXPECT_LT(b.mean_kev_open, 0.70 * b.tech.kvp);
}

TEST(XrayBeam, AecRaisesKvpAndDoseWithThickness) {
  const Technique thin = Aec(0.18, false), thick = Aec(0.32, false);
  EXPECT_LT(thin.kvp, thick.kvp);
  EXPECT_NEAR(AecKermaRatio(0.20, 0.20, false), 1.0, 1e-12);
  const double r = AecKermaRatio(0.30, 0.20, false);
  EXPECT_GT(r, 2.0) << "10 cm more water needs more dose";
  EXPECT_LT(r, std::exp(20.0 * 0.10)) << "but less than a fixed 60 keV beam, as kVp rises";
  // tube output rises with kVp: more kerma per mAs
  EXPECT_GT(MakeBeam(thick).kerma_per_mas_1m, MakeBeam(thin).kerma_per_mas_1m);
  // 50 uGy/mAs at 80 kVp, 3 mm Al by construction; 0.2 mm Cu takes about half
  Technique t;
  t.kvp = 80;
  t.cu_mm = 0;
  EXPECT_NEAR(MakeBeam(t).kerma_per_mas_1m, 50e-6, 1e-9);
  t.cu_mm = 0.2;
  EXPECT_LT(MakeBeam(t).kerma_per_mas_1m, 0.7 * 50e-6);
}

}  // namespace
