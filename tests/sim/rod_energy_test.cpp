// The rod's energy terms (sim/src/device/rod_energy.h) against finite differences of their own
// energy: each term's gradient, and its Hessian (exact where the term's Hessian is exact: the
// bending Gauss-Newton Hessian where the residual vanishes, the clamped stretch in tension, the
// wall inside a stage), at every edge and vertex of a curved rod with rest curvature and twist.
// Also: the energy a term gives with its gradient is bitwise the one the line search's merit
// evaluates, and the linearised twist's slope is the true reference twist's.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "device/rod.h"
#include "device/rod_energy.h"

namespace {

using namespace sim;
using rodmath::Curv;
using rodmath::Curvature;
using rodmath::M3;
using rodterm::StencilHessian;

using Nodes = std::vector<Vec3>;
using EnergyFn = std::function<Real(const Nodes&)>;
using GradFn = std::function<Eigen::VectorXd(const Nodes&)>;

// a helix of radius 4 mm with ~1 mm edges, perturbed by up to 0.15 mm per node
Nodes CurvedRod(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-1, 1);
  Nodes x(n);
  for (int i = 0; i < n; ++i) {
    const Real a = 0.25 * i;
    x[i] = Vec3{4e-3 * std::cos(a), 4e-3 * std::sin(a), 0.6e-3 * i} + Vec3{u(rng), u(rng), u(rng)} * 0.15e-3;
  }
  return x;
}

Eigen::VectorXd Flat(const Nodes& v) {
  Eigen::VectorXd f(3 * v.size());
  for (size_t i = 0; i < v.size(); ++i)
    for (int p = 0; p < 3; ++p) f[3 * i + p] = v[i][p];
  return f;
}

Eigen::VectorXd FdGradient(const EnergyFn& e, Nodes x, Real h) {
  Eigen::VectorXd g(3 * x.size());
  for (size_t i = 0; i < x.size(); ++i)
    for (int p = 0; p < 3; ++p) {
      const Real x0 = x[i][p];
      x[i][p] = x0 + h;
      const Real ep = e(x);
      x[i][p] = x0 - h;
      const Real em = e(x);
      x[i][p] = x0;
      g[3 * i + p] = (ep - em) / (2 * h);
    }
  return g;
}

Eigen::MatrixXd FdJacobian(const GradFn& grad, Nodes x, Real h) {
  const int m = static_cast<int>(3 * x.size());
  Eigen::MatrixXd j(grad(x).size(), m);
  for (size_t i = 0; i < x.size(); ++i)
    for (int p = 0; p < 3; ++p) {
      const Real x0 = x[i][p];
      x[i][p] = x0 + h;
      const Eigen::VectorXd gp = grad(x);
      x[i][p] = x0 - h;
      const Eigen::VectorXd gm = grad(x);
      x[i][p] = x0;
      j.col(3 * i + p) = (gp - gm) / (2 * h);
    }
  return j;
}

// max |a - ref| within rel of max |ref|
::testing::AssertionResult Close(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref, Real rel) {
  const Real scale = ref.cwiseAbs().maxCoeff();
  const Real err = (a - ref).cwiseAbs().maxCoeff();
  if (scale > 0 && err <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max error " << err << " vs scale " << scale << "\nanalytic\n"
                                       << a << "\nreference\n" << ref;
}

Eigen::Matrix3d Mat(const M3& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}
Eigen::Matrix3d Mat(const Real* m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m[3 * r + c];
  return e;
}

// the full 9x9 stencil Hessian (nodes i-1, i, i+1) from its six blocks
Eigen::MatrixXd Stencil(const StencilHessian& h) {
  Eigen::MatrixXd s(9, 9);
  const Eigen::Matrix3d mm = Mat(h.mm), oo = Mat(h.oo), pp = Mat(h.pp), om = Mat(h.om), pm = Mat(h.pm), po = Mat(h.po);
  s.block<3, 3>(0, 0) = mm;
  s.block<3, 3>(3, 3) = oo;
  s.block<3, 3>(6, 6) = pp;
  s.block<3, 3>(3, 0) = om;
  s.block<3, 3>(0, 3) = om.transpose();
  s.block<3, 3>(6, 0) = pm;
  s.block<3, 3>(0, 6) = pm.transpose();
  s.block<3, 3>(6, 3) = po;
  s.block<3, 3>(3, 6) = po.transpose();
  return s;
}

constexpr Real kH = 1e-7;  // finite-difference step (unit: m), 1e-4 of an edge

TEST(RodEnergy, StretchGradientAndHessianMatchFiniteDifferences) {
  const Nodes rod = CurvedRod(12, 1);
  for (int j = 0; j + 1 < static_cast<int>(rod.size()); ++j) {
    for (Real strain : {0.04, -0.03}) {  // rest length shorter (tension) and longer (compression)
      const Real le = Distance(rod[j + 1], rod[j]);
      const rodterm::Stretch st{5.9e3 * (1 + 0.1 * j), le / (1 + strain)};
      const EnergyFn energy = [&](const Nodes& x) { return st.Energy(x[0], x[1]); };
      auto grad = [&](const Nodes& x, rodterm::Stretch::Geometric mode) {
        const auto ev = st.Evaluate(x[0], x[1], mode);
        Eigen::VectorXd g(6);
        for (int p = 0; p < 3; ++p) {
          g[p] = -ev.grad_b[p];
          g[3 + p] = ev.grad_b[p];
        }
        return g;
      };
      const Nodes x{rod[j], rod[j + 1]};
      const auto exact = st.Evaluate(x[0], x[1], rodterm::Stretch::Geometric::Exact);
      const auto clamped = st.Evaluate(x[0], x[1], rodterm::Stretch::Geometric::Clamped);
      // the assembly's energy is the merit's, bit for bit
      EXPECT_EQ(exact.energy, st.Energy(x[0], x[1]));
      EXPECT_EQ(st.GradientB(x[0], x[1]), exact.grad_b);
      EXPECT_TRUE(Close(grad(x, rodterm::Stretch::Geometric::Exact), FdGradient(energy, x, kH), 1e-6)) << "edge " << j;
      Eigen::MatrixXd h(6, 6);
      const Eigen::Matrix3d b = Mat(exact.hess);
      h << b, -b, -b, b;
      const GradFn g = [&](const Nodes& y) { return grad(y, rodterm::Stretch::Geometric::Exact); };
      EXPECT_TRUE(Close(h, FdJacobian(g, x, kH), 1e-6)) << "edge " << j << " strain " << strain;
      // the solve's Hessian drops the geometric part only in compression, where it is negative
      if (strain > 0) {
        EXPECT_TRUE(Close(Mat(clamped.hess), Mat(exact.hess), 1e-15));
      } else {
        const Eigen::Matrix3d c = Mat(clamped.hess);
        EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues().minCoeff(), -1e-12 * c.norm());
      }
    }
  }
}

TEST(RodEnergy, CurvatureJacobiansMatchFiniteDifferences) {
  const Nodes rod = CurvedRod(12, 2);
  for (int i = 1; i + 1 < static_cast<int>(rod.size()); ++i) {
    const Nodes x{rod[i - 1], rod[i], rod[i + 1]};
    const Curv c = Curvature(x[0], x[1], x[2], true);
    EXPECT_EQ(c.kb, Curvature(x[0], x[1], x[2], false).kb);
    const GradFn kb = [](const Nodes& y) {
      const Vec3 k = Curvature(y[0], y[1], y[2], false).kb;
      return Eigen::Vector3d(k.x, k.y, k.z).eval();
    };
    Eigen::MatrixXd j(3, 9);
    j << Mat(c.jm), Mat(c.j0), Mat(c.jp);
    EXPECT_TRUE(Close(j, FdJacobian(kb, x, kH), 1e-6)) << "vertex " << i;
  }
}

TEST(RodEnergy, BendGradientAndHessianMatchFiniteDifferences) {
  const Nodes rod = CurvedRod(12, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<Real> u(-1, 1);
  for (int i = 1; i + 1 < static_cast<int>(rod.size()); ++i) {
    const Nodes x{rod[i - 1], rod[i], rod[i + 1]};
    const Vec3 kb = Curvature(x[0], x[1], x[2], false).kb;
    // rest curvature: near the actual one but not equal (a shaped tip, bent away from its rest)
    const Vec3 kbar = kb * 0.6 + Vec3{u(rng), u(rng), u(rng)} * 0.05;
    for (const Vec3& rest : {kbar, kb}) {
      const rodterm::Bend bend{3e-6 + 1e-6 * i, 1.1e-3, rest};
      const EnergyFn energy = [&](const Nodes& y) { return bend.Energy(y[0], y[1], y[2]); };
      const GradFn grad = [&](const Nodes& y) {
        Vec3 g[3];
        bend.Gradient(Curvature(y[0], y[1], y[2], true), g);
        return Flat({g[0], g[1], g[2]});
      };
      const Curv c = Curvature(x[0], x[1], x[2], true);
      EXPECT_EQ(bend.EnergyOf(c.kb), bend.Energy(x[0], x[1], x[2]));
      // (at the rest shape the gradient vanishes: checked away from it)
      if (rest != kb) {
        EXPECT_TRUE(Close(grad(x), FdGradient(energy, x, kH), 1e-6)) << "vertex " << i;
      }
      StencilHessian hs;
      bend.GaussNewton(c, hs);
      Eigen::MatrixXd j(3, 9);
      j << Mat(c.jm), Mat(c.j0), Mat(c.jp);
      // the six blocks are J^T B J
      EXPECT_TRUE(Close(Stencil(hs), bend.Stiffness() * j.transpose() * j, 1e-12)) << "vertex " << i;
      // and at the rest shape (zero residual) the exact Hessian
      if (rest == kb) {
        EXPECT_TRUE(Close(Stencil(hs), FdJacobian(grad, x, kH), 1e-5)) << "vertex " << i;
      }
    }
  }
}

TEST(RodEnergy, BendMaterialAngleDerivativesMatchFiniteDifferences) {
  const Nodes rod = CurvedRod(10, 5);
  for (int i = 1; i + 1 < static_cast<int>(rod.size()); ++i) {
    const Vec3 t0 = Normalized(rod[i] - rod[i - 1]), t1 = Normalized(rod[i + 1] - rod[i]);
    const Vec3 tv = Normalized(t0 + t1);
    const Vec3 kb = Curvature(rod[i - 1], rod[i], rod[i + 1], false).kb;
    // the rest binormal |kbar| tv x n(beta), n turned by beta about tv with the material frame
    for (Real kk : {0.7 * sim::Length(kb), sim::Length(kb)}) {
      const Vec3 n0 = kk == sim::Length(kb) ? Normalized(Cross(kb, tv)) : rodmath::OrthoUnit(Vec3{0.3, 1, -0.2}, tv);
      rodterm::Bend bend{4e-6, 1e-3, {}};
      auto energy = [&](Real beta) {
        rodterm::Bend b = bend;
        b.kbar = Cross(tv, rodmath::Rotate(n0, tv, beta)) * kk;
        return b.EnergyOf(kb);
      };
      Real g, h;
      bend.MaterialAngle(kb, n0, kk, g, h);
      const Real d = 1e-5;
      const Real fd_g = (energy(d) - energy(-d)) / (2 * d);
      EXPECT_NEAR(g, fd_g, 1e-6 * std::fabs(bend.Stiffness() * kk * sim::Length(kb))) << "vertex " << i;
      // Gauss-Newton second derivative: exact where kb = kbar
      if (kk == sim::Length(kb)) {
        const Real fd_h = (energy(d) - 2 * energy(0) + energy(-d)) / (d * d);
        EXPECT_NEAR(h, fd_h, 1e-4 * h) << "vertex " << i;
      }
    }
  }
}

TEST(RodEnergy, TwistGradientAndHessianMatchFiniteDifferences) {
  const rodterm::Twist tw{2.2e-6, 0.9e-3};
  const Real th0 = 0.3, th1 = -0.1, ref = 0.05, d = 1e-6;
  auto e = [&](Real a, Real b) { return tw.Energy(rodterm::Twist::Of(a, b, ref)); };
  const Real m = rodterm::Twist::Of(th0, th1, ref);
  EXPECT_NEAR(tw.Stiffness() * m, (e(th0, th1 + d) - e(th0, th1 - d)) / (2 * d), 1e-9 * tw.Stiffness());
  EXPECT_NEAR(-tw.Stiffness() * m, (e(th0 + d, th1) - e(th0 - d, th1)) / (2 * d), 1e-9 * tw.Stiffness());
  EXPECT_NEAR(tw.Stiffness(), (e(th0, th1 + d) - 2 * e(th0, th1) + e(th0, th1 - d)) / (d * d), 1e-4 * tw.Stiffness());
}

TEST(RodEnergy, LinearTwistGradientAndHessianMatchFiniteDifferences) {
  const Nodes rod = CurvedRod(10, 6);
  for (int i = 1; i + 1 < static_cast<int>(rod.size()); ++i) {
    const Nodes xl{rod[i - 1], rod[i], rod[i + 1]};
    const Curv c = Curvature(xl[0], xl[1], xl[2], false);
    for (bool ghost : {false, true}) {  // the proximal vertex: node i+1 is the ghost, not a DOF
      const int n = ghost ? 2 : 3;
      rodterm::LinearTwist lt{0.02, c.kb, -0.5 / Distance(xl[1], xl[0]), ghost ? 0.0 : 0.5 / Distance(xl[2], xl[1])};
      const rodterm::Twist tw{1.5e-6, 1e-3};
      Nodes x = xl;
      for (auto& p : x) p += Vec3{1, -2, 0.5} * 1e-5;  // away from the expansion point
      x.resize(n);
      const EnergyFn energy = [&](const Nodes& y) { return tw.Energy(lt.At(y.data(), xl.data(), 1, n)); };
      const GradFn grad = [&](const Nodes& y) {
        Nodes g(3);
        lt.AddGradient(tw.Stiffness(), lt.At(y.data(), xl.data(), 1, n), g.data(), 1, n);
        g.resize(n);
        return Flat(g);
      };
      EXPECT_TRUE(Close(grad(x), FdGradient(energy, x, kH), 1e-6)) << "vertex " << i;
      StencilHessian hs{};
      lt.AddHessian(tw.Stiffness(), hs);
      EXPECT_TRUE(Close(Stencil(hs).topLeftCorner(3 * n, 3 * n), FdJacobian(grad, x, kH), 1e-6)) << "vertex " << i;
    }
  }
}

// the reference twist of vertex i at positions x, with the edges' frames d1 carried from the
// positions x0 by parallel transport in time (TransportFrames) and compared by parallel transport
// in space (VertexFrame)
Real ReferenceTwist(const Nodes& x0, const Nodes& x, const Vec3& d1a, const Vec3& d1b) {
  const Vec3 s0 = Normalized(x0[1] - x0[0]), s1 = Normalized(x0[2] - x0[1]);
  const Vec3 t0 = Normalized(x[1] - x[0]), t1 = Normalized(x[2] - x[1]);
  const Vec3 a = rodmath::OrthoUnit(rodmath::Transport(d1a, s0, t0), t0);
  const Vec3 b = rodmath::OrthoUnit(rodmath::Transport(d1b, s1, t1), t1);
  return rodmath::SignedAngle(rodmath::OrthoUnit(rodmath::Transport(a, t0, t1), t1), b, t1);
}

TEST(RodEnergy, LinearTwistIsTheReferenceTwistsSlope) {
  // Bergou 2008 §7: moving the nodes changes the reference twist; the linearised twist the
  // position solve carries must have the true slope (as the rod's reference twist is measured)
  const Nodes rod = CurvedRod(10, 7);
  for (int i = 1; i + 1 < static_cast<int>(rod.size()); ++i) {
    const Nodes x0{rod[i - 1], rod[i], rod[i + 1]};
    const Vec3 t0 = Normalized(x0[1] - x0[0]), t1 = Normalized(x0[2] - x0[1]);
    const Vec3 d1a = rodmath::OrthoUnit(Vec3{0.2, 1, 0.4}, t0);
    const Vec3 d1b = rodmath::Rotate(rodmath::OrthoUnit(rodmath::Transport(d1a, t0, t1), t1), t1, 0.3);
    const Curv c = Curvature(x0[0], x0[1], x0[2], false);
    const rodterm::LinearTwist lt{0, c.kb, -0.5 / Distance(x0[1], x0[0]), 0.5 / Distance(x0[2], x0[1])};
    const EnergyFn ref = [&](const Nodes& y) { return ReferenceTwist(x0, y, d1a, d1b); };
    const EnergyFn lin = [&](const Nodes& y) { return lt.At(y.data(), x0.data(), 1, 3); };
    EXPECT_TRUE(Close(FdGradient(lin, x0, kH), FdGradient(ref, x0, kH), 1e-5)) << "vertex " << i;
  }
}

TEST(RodEnergy, InertiaGradientAndHessianMatchFiniteDifferences) {
  const rodterm::Inertia in{4e-6, 1e-5, 1e-3};
  const Vec3 xt{1e-3, 2e-3, -1e-3}, x0{0.5e-3, 2.2e-3, -0.7e-3};
  const Nodes x{{1.2e-3, 1.9e-3, -0.8e-3}};
  const EnergyFn energy = [&](const Nodes& y) { return in.Energy(y[0], xt, x0); };
  const GradFn grad = [&](const Nodes& y) { return Flat({in.Gradient(y[0], xt, x0)}); };
  EXPECT_TRUE(Close(grad(x), FdGradient(energy, x, kH), 1e-6));
  EXPECT_TRUE(Close(Eigen::Matrix3d::Identity() * in.Hessian(), FdJacobian(grad, x, kH), 1e-6));
  const Vec3 f{0.1, -0.2, 0.05};
  const EnergyFn load = [&](const Nodes& y) { return rodterm::LoadEnergy(f, y[0]); };
  EXPECT_TRUE(Close(FdGradient(load, x, kH), Flat({f * -1.0}), 1e-6));
}

TEST(RodEnergy, WallGradientAndHessianMatchFiniteDifferences) {
  rodterm::Wall w;
  w.k1 = 2e3;
  w.k2 = 5e5;
  w.y = 0.1e-3;
  w.kf = 40;
  const Vec3 normal = Normalized(Vec3{0.2, 1, 0.1});
  const Vec3 slip{2e-3, 0, 1e-3};
  const Vec3 x0{1e-3, 0, 0};
  const Real h = 1e-3, touch = rodterm::kTouch * 0.4e-3;
  for (Real gap : {-0.05e-3, -0.3e-3}) {  // the soft stage, past the yield
    const Nodes x{x0 + Vec3{0.01e-3, 0.02e-3, -0.03e-3}};
    const EnergyFn energy = [&](const Nodes& y) {
      const Vec3 dx = y[0] - x0;
      return w.NormalEnergy(rodterm::Wall::Gap(gap, normal, dx)) + w.FrictionEnergy(rodterm::Wall::TangentSlip(normal, slip, dx, h));
    };
    // the gradient as the assembly writes it: -n N(g) + kf P_t slip
    const GradFn grad = [&](const Nodes& y) {
      const Vec3 dx = y[0] - x0;
      const Real g = rodterm::Wall::Gap(gap, normal, dx);
      return Flat({normal * -w.NormalForce(g) + rodterm::Wall::TangentSlip(normal, slip, dx, h) * w.kf});
    };
    EXPECT_TRUE(Close(grad(x), FdGradient(energy, x, kH), 1e-6)) << "gap " << gap;
    const Real g = rodterm::Wall::Gap(gap, normal, x[0] - x0);
    EXPECT_TRUE(Close(Mat(w.Hessian(normal, g, touch)), FdJacobian(grad, x, kH), 1e-6)) << "gap " << gap;
  }
  // out of touch: no force, no energy, no stiffness
  EXPECT_EQ(w.NormalForce(1e-4), 0);
  EXPECT_EQ(w.NormalEnergy(1e-4), 0);
  w.kf = 0;
  EXPECT_EQ(Mat(w.Hessian(normal, 1e-4, touch)).norm(), 0);
}

TEST(RodEnergy, VoronoiLengthIsHalfTheAdjacentEdges) {
  const Real s[4] = {0, 1e-3, 3e-3, 6e-3};
  EXPECT_DOUBLE_EQ(rodterm::VoronoiLength(s, 4, 0), 0.5e-3);
  EXPECT_DOUBLE_EQ(rodterm::VoronoiLength(s, 4, 1), 1.5e-3);
  EXPECT_DOUBLE_EQ(rodterm::VoronoiLength(s, 4, 3), 1.5e-3);
}

}  // namespace

namespace sim {

// the position solve's private steps, as Solve calls them
struct RodTestAccess {
  static int FreeNodes(const Rod& r) { return r.boundary_.mode == ProximalMode::Free ? r.n_ : r.n_ - 1; }
  // a dynamic step's start (what Step does before its Newton iterations) and the first assembly
  static void BeginSolve(Rod& r, const RodContact* c, int count) {
    r.BeginStep();
    r.LagRestCurvature(r.boundary_.mode == ProximalMode::Clamped);
    r.PrepareContacts(c, count, FreeNodes(r), true);
    for (int i = 0; i < r.n_; ++i) r.x_lin_[i] = r.x_[i];
    (void)r.Assemble(c, count, FreeNodes(r), true, true);
  }
  static Real Assemble(Rod& r, const RodContact* c, int count) { return r.Assemble(c, count, FreeNodes(r), false, true); }
  static Real Potential(const Rod& r, const Vec3* x, const RodContact* c, int count) { return r.Potential(x, c, count, true); }
  static Vec3 Gradient(const Rod& r, int i) { return r.grad_[i]; }
};

}  // namespace sim

namespace {

// a rod with a curved, twisted tip: rest curvature in both material directions, torsion
class CurvedTip final : public SectionSource {
 public:
  SectionProps At(Real s) const override {
    SectionProps p;
    p.ei = 3e-6 + 2e-4 * s;
    p.gj = p.ei / 1.3;
    p.ea = 2e3;
    p.mass_per_length = 4e-3;
    p.radius = 0.3e-3;
    p.mu = 0.1;
    if (s < 0.012) {
      p.kappa1 = 150;
      p.kappa2 = -60;
    }
    return p;
  }
};

TEST(RodEnergy, StepPotentialIsItsAssembledEnergyAndGradient) {
  // on a whole rod (rest curvature, twist from a rolled sheath, wall contacts with friction, the
  // ghost behind the sheath): the assembly's energy is the line search's merit bit for bit, and
  // its gradient is the merit's finite-difference gradient
  const CurvedTip src;
  RodParams p;
  p.max_nodes = 64;
  p.spacing_tip = p.spacing_max = 1.5e-3;
  auto made = Rod::Create(p);
  ASSERT_TRUE(made.ok());
  Rod rod = made.value();
  RodBoundary b;
  b.direction = Vec3{1, 0, 0};
  b.insertion = 0.03;
  ASSERT_TRUE(rod.Build(src, 0, b).ok());
  for (int k = 0; k < 40; ++k) {
    b.roll = 0.05 * k;
    b.insertion = 0.03 + 1e-4 * k;
    rod.SetBoundary(b);
    ASSERT_TRUE(rod.Step(src, nullptr, 0).ok);
  }
  // two nodes pressed into a wall, one just short of it
  RodContact c[3];
  const int nodes[3] = {1, 5, 9};
  const Real gaps[3] = {-2e-5, -5e-6, 3e-5};
  for (int k = 0; k < 3; ++k) {
    c[k].node = nodes[k];
    c[k].normal = Normalized(Vec3{0.1 * k, 1, -0.3});
    c[k].gap = gaps[k];
    c[k].surface_slip = Vec3{1e-3, 0, 0};
  }
  sim::RodTestAccess::BeginSolve(rod, c, 3);
  // a Newton iterate away from the solve start
  std::mt19937 rng(8);
  std::uniform_real_distribution<Real> u(-1, 1);
  const int nf = sim::RodTestAccess::FreeNodes(rod);
  for (int i = 0; i < nf; ++i) rod.positions()[i] += Vec3{u(rng), u(rng), u(rng)} * 2e-6;
  const Real e = sim::RodTestAccess::Assemble(rod, c, 3);
  const Nodes x(rod.positions(), rod.positions() + rod.node_count());
  EXPECT_EQ(e, sim::RodTestAccess::Potential(rod, x.data(), c, 3));
  Nodes free(x.begin(), x.begin() + nf);
  const EnergyFn potential = [&](const Nodes& y) {
    Nodes all = x;
    std::copy(y.begin(), y.end(), all.begin());
    return sim::RodTestAccess::Potential(rod, all.data(), c, 3);
  };
  Nodes g(nf);
  for (int i = 0; i < nf; ++i) g[i] = sim::RodTestAccess::Gradient(rod, i);
  EXPECT_TRUE(Close(Flat(g), FdGradient(potential, free, 1e-9), 1e-5));
}

}  // namespace
