// The rod's banded LDL^T (sim/src/device/band_ldlt.h) against Eigen's dense solvers: solutions of
// random SPD and indefinite banded systems, the inertia count (non-positive pivots = negative
// eigenvalues, Sylvester's law, which the buckling bench relies on), the block assembly, and the
// clamp of a zero pivot.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "device/band_ldlt.h"

namespace {

using sim::Real;
namespace band = sim::band;

struct Banded {
  int n;
  std::vector<Real> a;  // lower band, band_ldlt.h layout
  Eigen::MatrixXd dense;
};

// random symmetric matrix with half bandwidth kK, diagonal shifted by `shift` (SPD when the shift
// exceeds the off-diagonal row sums)
Banded RandomBanded(int n, Real shift, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-1, 1);
  Banded b{n, std::vector<Real>(static_cast<size_t>(n) * band::kW, 0.0), Eigen::MatrixXd::Zero(n, n)};
  for (int r = 0; r < n; ++r)
    for (int c = std::max(0, r - band::kK); c <= r; ++c) {
      const Real v = r == c ? shift + u(rng) : u(rng);
      band::AddEntry(b.a.data(), r, c, v);
      b.dense(r, c) += v;
      if (r != c) b.dense(c, r) += v;
    }
  return b;
}

Eigen::VectorXd RandomVector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-1, 1);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

// solves with the band factor; returns the non-positive pivot count
int BandSolve(Banded b, const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
  std::vector<Real> inv_d(b.n);
  const int bad = band::Factor(b.a.data(), b.n, 1e-300, inv_d.data());
  x = rhs;
  band::Solve(b.a.data(), inv_d.data(), b.n, x.data());
  return bad;
}

int NegativeEigenvalues(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  int neg = 0;
  for (int i = 0; i < m.rows(); ++i) neg += es.eigenvalues()[i] < 0;
  return neg;
}

TEST(BandLdlt, SpdSolveMatchesEigenLdlt) {
  // sizes below, at and well above the band width (the first-row and interior-row paths)
  for (int n : {1, 5, 8, 9, 17, 60, 301}) {
    const Banded b = RandomBanded(n, 2.0 * band::kW, 11 + n);
    const Eigen::VectorXd rhs = RandomVector(n, 7 + n);
    Eigen::VectorXd x;
    EXPECT_EQ(BandSolve(b, rhs, x), 0) << "n " << n;
    const Eigen::VectorXd ref = b.dense.ldlt().solve(rhs);
    EXPECT_LT((x - ref).norm(), 1e-12 * ref.norm()) << "n " << n;
    EXPECT_LT((b.dense * x - rhs).norm(), 1e-12 * rhs.norm()) << "n " << n;
  }
}

TEST(BandLdlt, IndefiniteSolveAndInertiaMatchEigen) {
  // a small diagonal shift leaves eigenvalues of both signs; no pivoting is needed for a generic
  // matrix (no leading minor vanishes)
  int checked_indefinite = 0;
  for (int n : {6, 24, 90, 200}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const Banded b = RandomBanded(n, 0.5, 1000 * seed + n);
      const Eigen::VectorXd rhs = RandomVector(n, 3 * seed + n);
      Eigen::VectorXd x;
      const int bad = BandSolve(b, rhs, x);
      const int neg = NegativeEigenvalues(b.dense);
      EXPECT_EQ(bad, neg) << "n " << n << " seed " << seed;
      checked_indefinite += neg > 0 && neg < n;
      const Eigen::VectorXd ref = b.dense.partialPivLu().solve(rhs);
      // the error grows with the condition number; random band matrices of this size stay far
      // from singular
      EXPECT_LT((x - ref).norm(), 1e-8 * ref.norm()) << "n " << n << " seed " << seed;
    }
  }
  EXPECT_GT(checked_indefinite, 10);
}

TEST(BandLdlt, AddBlockFillsBothTriangles) {
  // 3x3 blocks between nodes two apart (the bending stencil's reach), either order
  const int nodes = 6, n = 3 * nodes;
  std::vector<Real> a(static_cast<size_t>(n) * band::kW, 0.0);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Identity(n, n) * 40.0;
  for (int r = 0; r < n; ++r) band::AddEntry(a.data(), r, r, 40.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> u(-1, 1);
  for (int na = 0; na < nodes; ++na)
    for (int nb = std::max(0, na - 2); nb <= std::min(nodes - 1, na + 2); ++nb) {
      Real h[9];
      for (int k = 0; k < 9; ++k) h[k] = u(rng);
      if (na == nb)  // a diagonal block must be symmetric
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < p; ++q) h[3 * q + p] = h[3 * p + q];
      band::AddBlock(a.data(), na, nb, h);
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) {
          dense(3 * na + p, 3 * nb + q) += h[3 * p + q];
          if (na != nb) dense(3 * nb + q, 3 * na + p) += h[3 * p + q];
        }
    }
  // AddBlock(na, nb) with na < nb stores its transpose in the lower band: the band holds the
  // dense matrix's lower triangle
  for (int r = 0; r < n; ++r)
    for (int k = 0; k <= std::min(r, band::kK); ++k)
      EXPECT_NEAR(a[r * band::kW + k], dense(r, r - k), 1e-14) << "row " << r << " k " << k;
  EXPECT_LT((dense - dense.transpose()).norm(), 1e-14);
}

TEST(BandLdlt, ZeroPivotIsClampedAndCounted) {
  // a zero row and column: the pivot is replaced by `tiny`, counted, and the solve stays finite
  Banded b = RandomBanded(20, 2.0 * band::kW, 3);
  for (int k = 0; k <= band::kK; ++k) b.a[10 * band::kW + k] = 0;
  for (int r = 11; r <= std::min(19, 10 + band::kK); ++r) b.a[r * band::kW + (r - 10)] = 0;
  std::vector<Real> inv_d(b.n);
  EXPECT_EQ(band::Factor(b.a.data(), b.n, 1e-12, inv_d.data()), 1);
  EXPECT_DOUBLE_EQ(inv_d[10], 1e12);
  std::vector<Real> x(b.n, 1.0);
  band::Solve(b.a.data(), inv_d.data(), b.n, x.data());
  for (Real v : x) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
