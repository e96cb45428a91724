// Geometry of the discrete rod shared by its layout, energies and twist: 3x3 blocks, parallel
// transport of frames between unit tangents, the curvature binormal with its Jacobians (Bergou et
// al. 2008 §4.2 / §7) and the vertex material frame. Header-only so the solver's loops inline it.
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/types.h"

namespace sim::rodmath {

/// 3x3 matrix, row-major.
struct M3 {
  Real m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  Real& operator()(int r, int c) { return m[3 * r + c]; }
  Real operator()(int r, int c) const { return m[3 * r + c]; }
};

inline M3 Outer(const Vec3& a, const Vec3& b) {
  M3 o;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o(r, c) = a[r] * b[c];
  return o;
}
inline M3 Scale(const M3& a, Real s) {
  M3 o;
  for (int k = 0; k < 9; ++k) o.m[k] = a.m[k] * s;
  return o;
}
inline Vec3 MulT(const M3& a, const Vec3& v) {  // a^T v
  return {a(0, 0) * v.x + a(1, 0) * v.y + a(2, 0) * v.z, a(0, 1) * v.x + a(1, 1) * v.y + a(2, 1) * v.z,
          a(0, 2) * v.x + a(1, 2) * v.y + a(2, 2) * v.z};
}
// out = s * a^T b
inline void AtB(const M3& a, const M3& b, Real s, Real out[9]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = s * (a(0, r) * b(0, c) + a(1, r) * b(1, c) + a(2, r) * b(2, c));
}

// parallel transport of v from unit tangent a to unit tangent b (Rodrigues about a x b)
inline Vec3 Transport(const Vec3& v, const Vec3& a, const Vec3& b) {
  const Vec3 k = Cross(a, b);
  const Real c = Dot(a, b);
  if (c < -0.999999) return v - 2 * Dot(v, a) * a;  // reversal: reflect (degenerate, not expected)
  return v * c + Cross(k, v) + k * (Dot(k, v) / (1 + c));
}
// rotation of v about unit axis by angle
inline Vec3 Rotate(const Vec3& v, const Vec3& axis, Real ang) {
  const Real c = std::cos(ang), s = std::sin(ang);
  return v * c + Cross(axis, v) * s + axis * (Dot(axis, v) * (1 - c));
}
// signed angle from a to b about unit axis t (a, b perpendicular to t)
inline Real SignedAngle(const Vec3& a, const Vec3& b, const Vec3& t) {
  return std::atan2(Dot(Cross(a, b), t), Dot(a, b));
}
// unit part of d normal to unit t (any normal if d is along t)
inline Vec3 OrthoUnit(const Vec3& d, const Vec3& t) {
  const Vec3 p = d - t * Dot(d, t);
  const Real l = sim::Length(p);
  return l > 1e-12 ? p / l : AnyPerpendicular(t);
}

/// Curvature binormal at a vertex and its Jacobians (3x3 per stencil node), Bergou 2008 §4.2 / §7.
struct Curv {
  Vec3 kb;
  M3 jm, j0, jp;  // d kb / d x_{i-1}, x_i, x_{i+1}
};
// kb = 2 e0 x e1 / (|e0||e1| + e0.e1); the Jacobians only when asked
inline Curv Curvature(const Vec3& xm, const Vec3& x0, const Vec3& xp, bool jacobians) {
  Curv c;
  const Vec3 e0 = x0 - xm, e1 = xp - x0;
  const Real l0 = sim::Length(e0), l1 = sim::Length(e1);
  const Real d = std::max(l0 * l1 + Dot(e0, e1), 1e-30);
  c.kb = Cross(e0, e1) * (2.0 / d);
  if (!jacobians) return c;
  const Vec3 a = (l0 > 0 ? e0 * (l1 / l0) : Vec3{}) + e1;  // |e1| t0 + e1
  const Vec3 b = (l1 > 0 ? e1 * (l0 / l1) : Vec3{}) + e0;  // |e0| t1 + e0
  const Real inv = 1.0 / d;
  // jm = (2 [e1]x + kb a^T) / D,  jp = (2 [e0]x - kb b^T) / D,  j0 = -(jm + jp)
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) {
      c.jm(r, q) = c.kb[r] * a[q] * inv;
      c.jp(r, q) = -c.kb[r] * b[q] * inv;
    }
  const Real s1 = 2 * inv;
  c.jm(0, 1) -= s1 * e1.z; c.jm(0, 2) += s1 * e1.y; c.jm(1, 0) += s1 * e1.z;
  c.jm(1, 2) -= s1 * e1.x; c.jm(2, 0) -= s1 * e1.y; c.jm(2, 1) += s1 * e1.x;
  c.jp(0, 1) -= s1 * e0.z; c.jp(0, 2) += s1 * e0.y; c.jp(1, 0) += s1 * e0.z;
  c.jp(1, 2) -= s1 * e0.x; c.jp(2, 0) -= s1 * e0.y; c.jp(2, 1) += s1 * e0.x;
  for (int k = 0; k < 9; ++k) c.j0.m[k] = -(c.jm.m[k] + c.jp.m[k]);
  return c;
}

/// Nodes, lagged edge frames and material angles of the rod, with the ghost node behind the sheath.
struct FrameView {
  const Vec3* x;
  const Vec3* d1;
  const Real* theta;
  int n;
  Vec3 ghost;
  Vec3 Node(int i) const { return i < n ? x[i] : ghost; }
};

/// Vertex i's material frame (m1, m2), tangent tv and reference twist. The reference twist is kept
/// continuous in time (unwrapped against its last value `ref_prev`), as Bergou et al. 2010
/// ("Discrete Viscous Threads", §4.2) do: a raw angle in (-pi, pi] would jump by 2 pi once the
/// edge frames' holonomy passes pi (a whirling shaped tip) and inject 2 pi of twist.
inline void VertexFrame(const FrameView& f, int i, Real ref_prev, Vec3& tv, Vec3& m1, Vec3& m2, Real& ref_twist) {
  const Vec3 t0 = Normalized(f.Node(i) - f.Node(i - 1));
  const Vec3 t1 = Normalized(f.Node(i + 1) - f.Node(i));
  tv = Normalized(t0 + t1);
  const Vec3 p = OrthoUnit(Transport(f.d1[i - 1], t0, t1), t1);
  const Real raw = SignedAngle(p, OrthoUnit(f.d1[i], t1), t1);
  ref_twist = ref_prev + std::remainder(raw - ref_prev, 2 * kPi);
  const Vec3 dv = OrthoUnit(Transport(f.d1[i - 1], t0, tv), tv);
  // material angle at the vertex, measured from dv: theta_{i-1} + half the edge-to-edge twist
  const Real a = f.theta[i - 1] + 0.5 * (f.theta[i] + ref_twist - f.theta[i - 1]);
  const Vec3 bv = Cross(tv, dv);
  m1 = dv * std::cos(a) + bv * std::sin(a);
  m2 = Cross(tv, m1);
}

}  // namespace sim::rodmath
