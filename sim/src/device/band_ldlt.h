// Banded symmetric LDL^T without pivoting, O(N K^2): the rod's Newton matrix couples each node
// with its two neighbours on either side (bending stencil x_{i-1}, x_i, x_{i+1}), so with 3 DOF
// per node the half bandwidth is K = 3*2 + 2 = 8. Storage is row-major lower band:
// a[r * (K + 1) + k] = A(r, r - k), k = 0..K. No allocation; the caller owns the storage.
#pragma once

#include <algorithm>

#include "sim/types.h"

namespace sim::band {

constexpr int kK = 8;
constexpr int kW = kK + 1;

inline void AddEntry(Real* a, int r, int c, Real v) {
  // lower triangle only
  if (c > r) std::swap(r, c);
  a[r * kW + (r - c)] += v;
}

/// Adds a symmetric 3x3 block h (row-major) coupling node rows 3*na and columns 3*nb.
inline void AddBlock(Real* a, int na, int nb, const Real h[9]) {
  if (na == nb) {
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q <= p; ++q) a[(3 * na + p) * kW + (p - q)] += h[3 * p + q];
    return;
  }
  // off-diagonal block: store A(3na+p, 3nb+q) with na > nb (transpose if needed)
  if (na < nb) {
    Real t[9];
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) t[3 * q + p] = h[3 * p + q];
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) a[(3 * nb + p) * kW + (3 * nb + p - 3 * na - q)] += t[3 * p + q];
    return;
  }
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) a[(3 * na + p) * kW + (3 * na + p - 3 * nb - q)] += h[3 * p + q];
}

namespace detail {
// One of the first kK rows (r < kK), whose band is cut by the matrix edge: fills row r's L and
// returns its pivot before the clamp. w: scratch of kW.
inline Real FirstRow(Real* a, int r, const Real* inv_d, Real* w) {
  Real* row = a + r * kW;
  // w[c] = L(r, c) * D(c)
  for (int c = 0; c < r; ++c) {
    Real sum = row[r - c];
    const Real* crow = a + c * kW;
    for (int j = 0; j < c; ++j) sum -= w[j] * crow[c - j];
    w[c] = sum;
    row[r - c] = sum * inv_d[c];
  }
  Real d = row[0];
  for (int c = 0; c < r; ++c) d -= w[c] * row[r - c];
  return d;
}

// Any later row (r >= kK): every loop bound is a constant, so the compiler unrolls it whole; the
// operations and their order are those of the general LDL^T row (bit-identical results).
inline Real InteriorRow(Real* a, int r, const Real* inv_d) {
  Real* row = a + r * kW;
  const int c0 = r - kK;
  Real w[kK];
#pragma GCC unroll 8
  for (int t = 0; t < kK; ++t) {
    const Real* crow = a + (c0 + t) * kW;
    Real sum = row[kK - t];
#pragma GCC unroll 8
    for (int j = 0; j < t; ++j) sum -= w[j] * crow[t - j];
    w[t] = sum;
    row[kK - t] = sum * inv_d[c0 + t];
  }
  Real d = row[0];
#pragma GCC unroll 8
  for (int t = 0; t < kK; ++t) d -= w[t] * row[kK - t];
  return d;
}
}  // namespace detail

/// Factors in place: the diagonal holds D, the band below holds L (unit diagonal implied),
/// inv_d (size n) receives 1 / D.
/// Returns the number of non-positive pivots (0 for a positive definite matrix). Pivots below
/// `tiny` in magnitude are replaced by `tiny` (counted as non-positive) so the solve stays finite.
inline int Factor(Real* a, int n, Real tiny, Real* inv_d) {
  int bad = 0;
  Real w[kW];
  for (int r = 0; r < n; ++r) {
    Real* row = a + r * kW;
    Real d = r >= kK ? detail::InteriorRow(a, r, inv_d) : detail::FirstRow(a, r, inv_d, w);
    if (!(d > tiny)) {
      ++bad;
      if (!(std::fabs(d) > tiny)) d = d < 0 ? -tiny : tiny;
    }
    row[0] = d;
    inv_d[r] = 1.0 / d;
  }
  return bad;
}

/// Solves A x = b with the factor from Factor (b is overwritten with x).
inline void Solve(const Real* a, const Real* inv_d, int n, Real* b) {
  for (int r = 0; r < n; ++r) {
    const Real* row = a + r * kW;
    Real s = b[r];
    if (r >= kK) {
#pragma GCC unroll 8
      for (int t = 0; t < kK; ++t) s -= row[kK - t] * b[r - kK + t];
    } else {
      for (int c = 0; c < r; ++c) s -= row[r - c] * b[c];
    }
    b[r] = s;
  }
  for (int r = 0; r < n; ++r) b[r] *= inv_d[r];
  // L^T x = z, row-oriented: once x_r is final, remove it from the rows above (contiguous access)
  for (int r = n - 1; r >= 0; --r) {
    const Real* row = a + r * kW;
    const Real xr = b[r];
    const int k1 = std::min(kK, r);
    for (int k = 1; k <= k1; ++k) b[r - k] -= row[k] * xr;
  }
}

}  // namespace sim::band
