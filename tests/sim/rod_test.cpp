// Rod model (sim/src/device/rod.cpp) and virtual bench (devicebench.cpp): analytic checks
// against Euler-Bernoulli, the elastica and Euler buckling, invariants (rest shape, length, roll
// transmission) and stability of the stiffest catalog device at the trainer's fixed step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "content.h"
#include "sim/device.h"
#include "sim/devicebench.h"
#include "device/rod.h"

namespace {

using namespace sim;

const DeviceCatalog& Catalog() {
  static DeviceCatalog cat = [] {
    auto r = LoadDeviceCatalog(simtest::ContentDir() + "/devices");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : DeviceCatalog{};
  }();
  return cat;
}
const DeviceDesc& Dev(const char* id) {
  const DeviceDesc* d = Catalog().Find(id);
  EXPECT_NE(d, nullptr) << id;
  static DeviceDesc empty;
  return d ? *d : empty;
}

// uniform straight rod section (SI)
class Uniform final : public SectionSource {
 public:
  explicit Uniform(Real ei, Real k1 = 0) : ei_(ei), k1_(k1) {}
  SectionProps At(Real) const override {
    SectionProps p;
    p.ei = ei_;
    p.gj = ei_ / 1.33;
    p.ea = ei_ * 1e9;  // EA l^2 / EI = 1e3 at 1 mm
    p.mass_per_length = 4e-3;
    p.radius = 0.45e-3;
    p.kappa1 = k1_;
    return p;
  }

 private:
  Real ei_, k1_;
};

// elastica of a clamped cantilever with a dead tip load: theta'' = -(P/EI) cos(theta), theta(0) = 0,
// theta'(L) = 0, shot on theta'(0); returns tip drop / L and pull-in / L
void Elastica(Real alpha, Real& dy, Real& dx) {
  auto shoot = [&](Real k0, Real& y, Real& x) {
    const int n = 4000;
    const Real h = 1.0 / n;
    Real th = 0, om = k0;
    y = x = 0;
    auto f = [&](Real t, Real o, Real& dt, Real& dO) {
      dt = o;
      dO = -alpha * std::cos(t);
    };
    for (int i = 0; i < n; ++i) {
      Real a1, b1, a2, b2, a3, b3, a4, b4;
      f(th, om, a1, b1);
      f(th + 0.5 * h * a1, om + 0.5 * h * b1, a2, b2);
      f(th + 0.5 * h * a2, om + 0.5 * h * b2, a3, b3);
      f(th + h * a3, om + h * b3, a4, b4);
      // Simpson on sin/cos with the midpoint theta
      const Real thm = th + 0.5 * h * a1 + 0.125 * h * h * b1;
      const Real th1 = th + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
      y += h / 6 * (std::sin(th) + 4 * std::sin(thm) + std::sin(th1));
      x += h / 6 * (std::cos(th) + 4 * std::cos(thm) + std::cos(th1));
      om += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
      th = th1;
    }
    return om;  // theta'(L), zero at the solution
  };
  Real lo = 0, hi = alpha, y = 0, x = 0;
  for (int it = 0; it < 80; ++it) {
    const Real mid = 0.5 * (lo + hi);
    (shoot(mid, y, x) > 0 ? hi : lo) = mid;
  }
  shoot(0.5 * (lo + hi), y, x);
  dy = y;
  dx = 1 - x;
}

// The brief quoted tip drop / L = 0.3017, 0.4934, 0.7121 and pull-in / L = 0.0566, 0.1597, 0.3720
// for PL^2/EI = 1, 2, 5. Shooting here and an independent RK4 shooting (Python, 4000 steps, state
// theta, theta', y, x) agree on 0.30172, 0.49346, 0.71379 and 0.05643, 0.16064, 0.38763: the quoted
// values hold for PL^2/EI = 1 and the drop at 2; the quoted PL^2/EI = 5 figures are 0.24% (drop)
// and 4% (pull-in) low, so the test uses the computed elastica.
TEST(Elastica, ShootingReference) {
  const Real alpha[3] = {1, 2, 5}, ref_y[3] = {0.30172, 0.49346, 0.71379}, ref_x[3] = {0.05643, 0.16064, 0.38763};
  for (int k = 0; k < 3; ++k) {
    Real dy, dx;
    Elastica(alpha[k], dy, dx);
    EXPECT_NEAR(dy, ref_y[k], 2e-5) << alpha[k];
    EXPECT_NEAR(dx, ref_x[k], 2e-5) << alpha[k];
  }
}

// a uniform 100 mm section of the 0.035" J wire body (290 N*mm^2), at the trainer's resolution
BenchDesc Cantilever(Real load) {
  BenchDesc b;
  b.test = BenchTest::Cantilever;
  b.length_mm = 100;
  b.offset_mm = 300;
  b.load_N = load;
  return b;
}

TEST(RodBench, SmallDeflectionCantileverMatchesBeamTheory) {
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  const Real ei = 290e-6, L = 0.1;
  const Real p = 0.01 * ei / (L * L);  // PL^2/EI = 0.01
  auto r = RunDeviceBench(d, Cantilever(p));
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Real expect_mm = p * L * L * L / (3 * ei) / kMm;
  EXPECT_NEAR(r->tip_deflection_mm, expect_mm, 0.02 * expect_mm);
  EXPECT_NEAR(r->ei_N_mm2, 290, 1e-6);
  EXPECT_GT(r->nodes, 10);
}

TEST(RodBench, LargeDeflectionCantileverMatchesElastica) {
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  const Real ei = 290e-6, L = 0.1;
  for (Real alpha : {1.0, 2.0, 5.0}) {
    auto r = RunDeviceBench(d, Cantilever(alpha * ei / (L * L)));
    ASSERT_TRUE(r.ok()) << r.error().message;
    Real dy, dx;
    Elastica(alpha, dy, dx);
    EXPECT_NEAR(r->tip_deflection_mm / 100, dy, 0.02 * dy) << "PL^2/EI = " << alpha;
    EXPECT_NEAR(r->tip_horizontal_mm / 100, dx, 0.02 * dx + 2e-3) << "PL^2/EI = " << alpha;
  }
}

TEST(RodBench, SelfWeightCantileverMatchesBeamTheory) {
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  BenchDesc b = Cantilever(0);
  b.gravity = true;
  auto r = RunDeviceBench(d, b);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Real w = DeviceMassPerLength(d) * 9.81, L = 0.1, ei = 290e-6;
  const Real expect_mm = w * std::pow(L, 4) / (8 * ei) / kMm;  // uniform load: w L^4 / 8 EI
  EXPECT_NEAR(r->tip_deflection_mm, expect_mm, 0.02 * expect_mm);
}

TEST(RodBench, BucklingLoadMatchesEuler) {
  BenchDesc b;
  b.test = BenchTest::Buckling;
  b.length_mm = 100;
  b.offset_mm = 300;
  auto r = RunDeviceBench(Dev("wire-035-j-hydro"), b);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Real euler = kPi * kPi * 290e-6 / (4 * 0.01);
  EXPECT_NEAR(r->euler_load_N, euler, 1e-9);
  EXPECT_NEAR(r->critical_load_N, euler, 0.05 * euler);
}

TEST(RodBench, ThreePointBendingRecoversEI) {
  BenchDesc b;
  b.test = BenchTest::ThreePoint;
  b.span_mm = 50;
  b.offset_mm = 300;
  b.load_N = 0.02;
  auto r = RunDeviceBench(Dev("wire-035-amplatz-superstiff"), b);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_NEAR(r->ei_implied_N_mm2, 1850, 0.03 * 1850);
}

TEST(RodBench, TaperedSectionReportsRange) {
  BenchDesc b = Cantilever(0.001);
  b.offset_mm = 0;
  b.length_mm = 60;
  auto r = RunDeviceBench(Dev("wire-035-j-hydro"), b);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->uniform);
  EXPECT_NEAR(r->ei_min_N_mm2, 3, 0.01);
  EXPECT_GT(r->ei_max_N_mm2, 100);
  EXPECT_GT(r->tip_deflection_mm, 0);
}

TEST(RodBench, RefusesSectionBeyondDevice) {
  BenchDesc b = Cantilever(0.01);
  b.offset_mm = 1480;
  EXPECT_FALSE(RunDeviceBench(Dev("wire-035-j-hydro"), b).ok());
}

// a straight rod along +x from a clamp at the origin, tip at x = length
Rod StraightRod(const SectionSource& src, Real length, RodParams p = {}) {
  auto r = Rod::Create(p);
  EXPECT_TRUE(r.ok());
  Rod rod = std::move(r.value());
  RodBoundary b;
  b.position = Vec3{0, 0, 0};
  b.direction = Vec3{1, 0, 0};
  b.insertion = length;
  EXPECT_TRUE(rod.Build(src, 0, b).ok());
  return rod;
}

TEST(Rod, LengthPreservedUnderAxialPush) {
  const DeviceDesc& d = Dev("wire-014-floppy");
  const DeviceSectionSource src(d, 0);
  Rod rod = StraightRod(src, 0.05);
  const Real l0 = rod.Length();
  // 1 N pushing the tip back toward the clamp (a blocked tip under a proximal push)
  rod.external_forces()[0] = Vec3{-1, 0, 0};
  rod.SolveStatic(nullptr, 0, 100, 1e-10);
  EXPECT_LT(std::fabs(rod.Length() - l0) / l0, 1e-3);
  // and dynamically: the sheath pushes 1 N worth while a wall contact holds the tip
  Rod rod2 = StraightRod(src, 0.05);
  RodContact c;
  c.node = 0;
  c.normal = Vec3{-1, 0, 0};
  for (int k = 0; k < 200; ++k) {
    c.gap = -rod2.position(0).x + 0.05;  // wall at x = 50 mm
    RodBoundary b = rod2.boundary();
    rod2.ClearExternal();
    b.position = Vec3{0, 0, 0};
    rod2.SetBoundary(b);
    rod2.external_forces()[rod2.node_count() / 2] = Vec3{1, 0, 0};
    ASSERT_TRUE(rod2.Step(src, &c, 1).ok);
  }
  EXPECT_LT(std::fabs(rod2.Length() - l0) / l0, 1e-3);
}

TEST(Rod, TipRollFollowsSlowProximalRoll) {
  const DeviceDesc& d = Dev("wire-014-workhorse");
  const DeviceSectionSource src(d, 100 * kMm);  // straight tapered body: no rest curvature
  Rod rod = StraightRod(src, 0.3);
  const Vec3 m1_tip0 = rod.material_m1(0);
  const Vec3 axis{1, 0, 0};
  Real worst = 0;
  const int steps = 2000;
  for (int k = 1; k <= steps; ++k) {
    RodBoundary b = rod.boundary();
    b.roll = 2 * kPi * k / steps;  // one turn in 2 s
    rod.SetBoundary(b);
    ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
    const Vec3 m1 = rod.material_m1(0);
    const Real tip_roll = std::atan2(Dot(Cross(m1_tip0, m1), axis), Dot(m1_tip0, m1));
    Real err = std::remainder(tip_roll - b.roll, 2 * kPi);
    worst = std::max(worst, std::fabs(err));
  }
  EXPECT_LT(worst, 5 * kDeg);
}

TEST(Rod, JTipKeepsRestShape) {
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  const DeviceSectionSource src(d, 0);
  Rod rod = StraightRod(src, 0.2);
  std::vector<Vec3> x0(rod.node_count());
  for (int i = 0; i < rod.node_count(); ++i) x0[i] = rod.position(i);
  // the J really is a J: the tip points back (180 deg turn)
  EXPECT_LT(rod.tip_direction().x, -0.95);
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  Real worst = 0;
  for (int i = 0; i < rod.node_count(); ++i) worst = std::max(worst, Distance(rod.position(i), x0[i]));
  EXPECT_LT(worst, 0.1 * kMm);
}

TEST(Rod, ShapedTipPointsWhereRolled) {
  const DeviceDesc& d = Dev("cath-5f-jr4");
  const DeviceSectionSource src(d, 0);
  Rod rod = StraightRod(src, 0.25);
  auto plane_dir = [&]() {  // where the tip points across the axis
    const Vec3 t = rod.tip_direction();
    return Normalized(Vec3{0, t.y, t.z});
  };
  const Vec3 p0 = plane_dir();
  for (int k = 1; k <= 1000; ++k) {
    RodBoundary b = rod.boundary();
    b.roll = 0.5 * kPi * std::min(1.0, k / 500.0);
    rod.SetBoundary(b);
    ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  }
  const Vec3 p1 = plane_dir();
  const Real ang = std::atan2(Dot(Cross(p0, p1), Vec3{1, 0, 0}), Dot(p0, p1));
  EXPECT_NEAR(ang, 0.5 * kPi, 5 * kDeg);
}

TEST(Rod, SuperStiffWireStableAtOneMillisecond) {
  const DeviceDesc& d = Dev("wire-035-amplatz-superstiff");
  const DeviceSectionSource src(d, 0);
  RodParams p;
  p.gravity = Vec3{0, 0, -9.81};
  Rod rod = StraightRod(src, 0.3, p);
  Real emax = 0;
  for (int k = 0; k < 3000; ++k) {
    RodBoundary b = rod.boundary();
    const Real t = k * 1e-3;
    // the operator pushes, pulls, rolls and tilts the sheath
    b.insertion = 0.3 + 0.05 * std::sin(2 * t);
    b.roll = 3 * std::sin(1.3 * t);
    b.direction = Normalized(Vec3{1, 0.3 * std::sin(t), 0.2 * std::cos(0.7 * t)});
    b.position = Vec3{0, 0.01 * std::sin(3 * t), 0};
    rod.SetBoundary(b);
    const RodStepReport rep = rod.Step(src, nullptr, 0);
    ASSERT_TRUE(rep.ok) << k;
    for (int i = 0; i < rod.node_count(); ++i) ASSERT_TRUE(IsFinite(rod.position(i)));
    emax = std::max(emax, rod.ElasticEnergy() + rod.KineticEnergy());
  }
  // bounded: the bending energy of a 30 cm super stiff wire bent to a 0.3 rad tilt is ~1e-3 J
  EXPECT_LT(emax, 0.05);
}

// every catalog device builds in its rest shape and survives a push / roll / tilt at 1 ms
TEST(Rod, EveryCatalogDeviceStepsStably) {
  for (const DeviceDesc& d : Catalog().devices) {
    const DeviceSectionSource src(d, 0);
    Rod rod = StraightRod(src, 0.3);
    for (int k = 0; k < 300; ++k) {
      RodBoundary b = rod.boundary();
      const Real t = k * 1e-3;
      b.insertion = 0.3 + 0.02 * t;
      b.roll = 6 * t;
      b.direction = Normalized(Vec3{1, 0.2 * t, 0});
      rod.SetBoundary(b);
      const RodStepReport rep = rod.Step(src, nullptr, 0);
      ASSERT_TRUE(rep.ok) << d.id << " step " << k;
    }
    for (int i = 0; i < rod.node_count(); ++i) ASSERT_TRUE(IsFinite(rod.position(i))) << d.id;
    EXPECT_LT(rod.ElasticEnergy(), 0.05) << d.id;
    EXPECT_NEAR(rod.Length(), 0.3 + 0.02 * 0.3, 2e-3) << d.id;
  }
}

TEST(Rod, InsertionAddsNodesAndAdvancesTip) {
  const DeviceDesc& d = Dev("wire-035-angled-hydro");
  const DeviceSectionSource src(d, 0);
  Rod rod = StraightRod(src, 0.1);
  const int n0 = rod.node_count();
  const Real x0 = rod.tip().x;
  for (int k = 1; k <= 1000; ++k) {  // 50 mm/s for 1 s
    RodBoundary b = rod.boundary();
    b.insertion = 0.1 + 0.05 * k / 1000.0;
    rod.SetBoundary(b);
    ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  }
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  EXPECT_GT(rod.node_count(), n0 + 5);
  EXPECT_NEAR(rod.tip().x - x0, 0.05, 0.5 * kMm);
  // and retraction removes them again
  for (int k = 1; k <= 1000; ++k) {
    RodBoundary b = rod.boundary();
    b.insertion = 0.15 - 0.05 * k / 1000.0;
    rod.SetBoundary(b);
    ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  }
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  EXPECT_LE(rod.node_count(), n0 + 1);
  EXPECT_NEAR(rod.tip().x, x0, 0.5 * kMm);
}

TEST(Rod, ResampleKeepsShape) {
  // (the braided Simmons is 7-100x stiffer in torsion than in bending along its curves: without
  // the twist energy in the position solve, Bergou 2008 §7, the coarse rod below whirled off
  // with energy growing from round-off, 1e-13 J to 2e-3 J and the tip 126 mm away)
  const DeviceDesc& d = Dev("cath-5f-sim2");
  const DeviceSectionSource src(d, 0);
  RodParams p;
  p.spacing_tip = 2e-3;
  p.spacing_max = 10e-3;
  Rod rod = StraightRod(src, 0.3, p);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  std::vector<Real> s_before;
  std::vector<Vec3> x_before;
  for (int i = 0; i < rod.node_count(); ++i) {
    s_before.push_back(rod.material_s(i));
    x_before.push_back(rod.position(i));
  }
  const int n0 = rod.node_count();
  // finer spacing: edges split, every old node stays exactly where it was
  rod.SetSpacing(1e-3, 2e-3, 0);
  EXPECT_GT(rod.Resample(src), 0);
  EXPECT_GT(rod.node_count(), n0 + 20);
  size_t found = 0;
  for (int i = 0; i < rod.node_count() && found < s_before.size(); ++i)
    if (rod.material_s(i) == s_before[found]) {
      EXPECT_EQ(rod.position(i), x_before[found]);
      ++found;
    }
  EXPECT_EQ(found, s_before.size());
  // no jump: one step moves no node by more than 0.05 mm
  std::vector<Vec3> x_after;
  for (int i = 0; i < rod.node_count(); ++i) x_after.push_back(rod.position(i));
  ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  for (int i = 0; i < rod.node_count(); ++i) EXPECT_LT(Distance(rod.position(i), x_after[i]), 0.05 * kMm) << i;
  // it then relaxes to the finer discretisation of the same rest shape (a 300 mm Simmons 2 tip
  // moves ~1 mm between 10 mm and 1 mm straight-part spacing)
  const Vec3 tip = x_before[0];
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  EXPECT_LT(Distance(rod.tip(), tip), 1.5 * kMm);
  // coarser again: straight parts merge, the curves keep their nodes
  const int n_fine = rod.node_count();
  rod.SetSpacing(2e-3, 10e-3, 0.02);
  EXPECT_GT(rod.Resample(src), 0);
  EXPECT_LT(rod.node_count(), n_fine - 40);
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  EXPECT_LT(Distance(rod.tip(), tip), 1.5 * kMm);
}

TEST(Rod, WallFrictionResistsRoll) {
  const Uniform src(60e-6);  // a 0.014"-class body
  auto run = [&](Real mu, Real& tip_roll, Real& torque) {
    Rod rod = StraightRod(src, 0.2);
    const Vec3 m1_tip0 = rod.material_m1(0);
    std::vector<RodContact> cs(rod.node_count() - 1);
    RodStepReport rep;
    for (int k = 1; k <= 500; ++k) {
      // every node pressed onto a floor 0 mm below by 5 mN
      rod.ClearExternal();
      for (int i = 0; i + 1 < rod.node_count(); ++i) {
        cs[i].node = i;
        cs[i].normal = Vec3{0, 0, 1};
        cs[i].gap = rod.position(i).z;
        cs[i].mu = mu;
        rod.external_forces()[i] = Vec3{0, 0, -5e-3};
      }
      RodBoundary b = rod.boundary();
      b.roll = 0.5 * kPi * k / 500;
      rod.SetBoundary(b);
      rep = rod.Step(src, cs.data(), static_cast<int>(cs.size()));
      ASSERT_TRUE(rep.ok);
    }
    const Vec3 m1 = rod.material_m1(0);
    tip_roll = std::atan2(Dot(Cross(m1_tip0, m1), Vec3{1, 0, 0}), Dot(m1_tip0, m1));
    torque = rep.torque;
  };
  Real roll0, torque0, roll1, torque1;
  run(0.0, roll0, torque0);
  run(0.3, roll1, torque1);
  EXPECT_NEAR(roll0, 0.5 * kPi, 2 * kDeg);  // no friction: the tip follows
  EXPECT_LT(roll1, roll0 - 5 * kDeg);       // friction: the tip lags, the shaft winds up
  EXPECT_GT(torque1, 10 * std::fabs(torque0));
  EXPECT_GT(torque1, 0);  // the operator twists in the direction of the roll
}

TEST(Rod, ContactCarriesLoadAndFrictionResistsSliding) {
  const Uniform src(290e-6);
  Rod rod = StraightRod(src, 0.1);
  // a floor 1 mm below the rod under its tip node; a 0.05 N downward load on the tip
  std::vector<RodContact> cs(1);
  Real fz = 0;
  for (int k = 0; k < 300; ++k) {
    cs[0].node = 0;
    cs[0].normal = Vec3{0, 0, 1};
    cs[0].gap = rod.position(0).z + 1e-3;
    cs[0].mu = 0.3;
    rod.ClearExternal();
    rod.external_forces()[0] = Vec3{0, 0, -0.05};
    ASSERT_TRUE(rod.Step(src, cs.data(), 1).ok);
    fz = rod.contact_force(0).z;
  }
  // beam stiffness 3EI/L^3 = 0.87 N/m: 1 mm takes 0.87 mN, the rest is carried by the floor
  EXPECT_NEAR(fz, 0.05 - 3 * 290e-6 / 1e-3 * 1e-3, 2e-3);
  EXPECT_NEAR(rod.position(0).z, -1e-3, 0.05e-3);
}

// haptic output: pushing a wire whose tip is blocked by a wall, the axial force at the sheath
// balances the wall force; sliding it along a floor with friction costs mu * N
TEST(Rod, AxialForceBalancesWallAndFriction) {
  const Uniform src(290e-6);
  Rod rod = StraightRod(src, 0.05);
  RodContact c;
  c.node = 0;
  c.normal = Vec3{-1, 0, 0};
  c.mu = 0;
  RodStepReport rep;
  for (int k = 1; k <= 300; ++k) {
    c.gap = 0.0502 - rod.position(0).x;  // wall 0.2 mm beyond the tip
    RodBoundary b = rod.boundary();
    b.insertion = 0.05 + 0.3e-3 * std::min(1.0, k / 100.0);  // push 0.3 mm: 0.1 mm into the wall
    rod.SetBoundary(b);
    rep = rod.Step(src, &c, 1);
    ASSERT_TRUE(rep.ok);
  }
  EXPECT_GT(rep.axial_force, 0);
  EXPECT_NEAR(rep.axial_force, -rod.contact_force(0).x, 1e-3 * std::fabs(rep.axial_force) + 1e-6);
  // sliding on a floor: every node pressed down by 2 mN, mu 0.2, pushed forward 10 mm at 10 mm/s
  Rod slide = StraightRod(src, 0.05);
  std::vector<RodContact> cs(slide.node_count());
  Real axial = 0, normal = 0;
  for (int k = 1; k <= 1000; ++k) {
    const int n = slide.node_count();
    cs.resize(n);
    slide.ClearExternal();
    for (int i = 0; i + 1 < n; ++i) {
      cs[i].node = i;
      cs[i].normal = Vec3{0, 0, 1};
      cs[i].gap = slide.position(i).z;
      cs[i].mu = 0.2;
      slide.external_forces()[i] = Vec3{0, 0, -2e-3};
    }
    RodBoundary b = slide.boundary();
    b.insertion = 0.05 + 0.01 * k / 1000.0;
    b.position = Vec3{0.01 * k / 1000.0, 0, 0};  // the sheath moves with the wire: pure sliding
    slide.SetBoundary(b);
    rep = slide.Step(src, cs.data(), n - 1);
    ASSERT_TRUE(rep.ok);
    axial = rep.axial_force;
    normal = 0;
    for (int i = 0; i + 1 < slide.node_count(); ++i) normal += slide.contact_force(i).z;
  }
  EXPECT_NEAR(axial, 0.2 * normal, 0.05 * 0.2 * normal);
}

TEST(Rod, CompositeSumsStiffnessAndWeightsCurvature) {
  const DeviceDesc& wire = Dev("wire-035-amplatz-superstiff");
  const DeviceDesc& cath = Dev("cath-5f-jr4");
  CoaxialLayer layers[2];
  layers[0].device = &cath;
  layers[0].tip_u = 0;
  layers[1].device = &wire;
  layers[1].tip_u = 0.005;  // wire tip 5 mm behind the catheter tip
  const CompositeSectionSource comp(layers, 2);
  const SectionProps a = comp.At(0.012);  // in the primary curve, wire inside
  const SectionProps c = DeviceSectionSource(cath).At(0.012);
  const SectionProps w = DeviceSectionSource(wire).At(0.007);
  EXPECT_NEAR(a.ei, c.ei + w.ei, 1e-12);
  EXPECT_NEAR(a.kappa1, c.kappa1 * c.ei / (c.ei + w.ei), 1e-9);
  EXPECT_EQ(comp.Outermost(0.012), 0);
  EXPECT_EQ(comp.Leading(), 0);
  EXPECT_NEAR(a.radius, 0.5 * cath.outer_diameter_mm * kMm, 1e-12);
  const SectionProps tip = comp.At(0.002);  // catheter only
  EXPECT_NEAR(tip.ei, DeviceSectionSource(cath).At(0.002).ei, 1e-15);
}

TEST(Rod, BadBoundaryIsRejected) {
  const Uniform src(290e-6);
  Rod rod = StraightRod(src, 0.1);
  const Vec3 tip = rod.tip();
  RodBoundary b = rod.boundary();
  b.position = Vec3{std::nan(""), 0, 0};
  rod.SetBoundary(b);
  RodStepReport rep = rod.Step(src, nullptr, 0);
  EXPECT_TRUE(rep.bad_input);
  EXPECT_TRUE(rep.ok);
  b = rod.boundary();
  b.direction = Vec3{0, 0, 0};
  rod.SetBoundary(b);
  rep = rod.Step(src, nullptr, 0);
  EXPECT_TRUE(rep.bad_input);
  EXPECT_LT(Distance(rod.tip(), tip), 1e-9);
}

TEST(Rod, DeterministicSteps) {
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  const DeviceSectionSource src(d, 0);
  auto run = [&]() {
    Rod rod = StraightRod(src, 0.2);
    for (int k = 0; k < 300; ++k) {
      RodBoundary b = rod.boundary();
      b.insertion = 0.2 + 1e-4 * k;
      b.roll = 0.01 * k;
      rod.SetBoundary(b);
      (void)rod.Step(src, nullptr, 0);
    }
    return rod;
  };
  const Rod a = run(), b = run();
  ASSERT_EQ(a.node_count(), b.node_count());
  for (int i = 0; i < a.node_count(); ++i) EXPECT_EQ(a.position(i), b.position(i));
}

TEST(Rod, ACopyIsASnapshotWithoutAllocation) {
  // World keeps its last good state as a copy of the rod: copying into a rod of the same capacity
  // reuses its buffers, and the copy steps on exactly as the original does
  const DeviceDesc& d = Dev("wire-035-j-hydro");
  const DeviceSectionSource src(d, 0);
  Rod rod = StraightRod(src, 0.1);
  Rod snap = StraightRod(src, 0.05);
  auto step = [&](Rod& r, int k) {
    RodBoundary b = r.boundary();
    b.insertion = 0.1 + 2e-4 * k;
    b.roll = 0.02 * k;
    r.SetBoundary(b);
    RodContact c;
    c.node = 0;
    c.normal = Normalized(Vec3{-0.2, 1, 0});
    c.gap = -1e-5;
    return r.Step(src, &c, 1);
  };
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(step(rod, k).ok);
  const Vec3* buffer = snap.positions();
  snap = rod;
  EXPECT_EQ(snap.positions(), buffer);  // the same storage: no reallocation
  for (int k = 50; k < 100; ++k) {
    const RodStepReport ra = step(rod, k), rb = step(snap, k);
    ASSERT_EQ(ra.iterations, rb.iterations);
    EXPECT_EQ(ra.proximal_force, rb.proximal_force);
    EXPECT_EQ(ra.torque, rb.torque);
  }
  ASSERT_EQ(rod.node_count(), snap.node_count());
  for (int i = 0; i < rod.node_count(); ++i) {
    EXPECT_EQ(rod.position(i), snap.position(i));
    EXPECT_EQ(rod.twist(i), snap.twist(i));
  }
}

}  // namespace

TEST(Rod, CreateRefusesABadWall) {
  for (const Real bad : {-1.0, std::nan("")}) {
    for (int which = 0; which < 2; ++which) {
      RodParams p;
      (which == 0 ? p.contact_stiffness : p.contact_yield) = bad;
      auto r = Rod::Create(p);
      ASSERT_FALSE(r);
      EXPECT_NE(r.error().message.find(which == 0 ? "contact_stiffness" : "contact_yield"), std::string::npos)
          << r.error().message;
    }
  }
}
