// Frames and twist: the edges' reference frames carried in time along the new tangents, and the
// staggered twist solve after the positions ("quasi-static twist", Bergou 2008 §5; Bergou et al.
// 2010 "Discrete Viscous Threads"): one tridiagonal Newton step on the material angles theta of
// the edges, with the twist term, the bend-twist coupling through the rest-curvature direction
// (Gauss-Newton), the external torques and the wall's lagged rolling friction.
#include <algorithm>
#include <cmath>

#include "device/rod.h"

namespace sim {

using rodmath::FrameView;
using rodmath::OrthoUnit;
using rodmath::Rotate;
using rodmath::SignedAngle;
using rodmath::Transport;

void Rod::TransportFrames() {
  for (int j = 0; j + 1 < n_; ++j) {
    const Vec3 t = Normalized(x_[j + 1] - x_[j]);
    d1_[j] = OrthoUnit(Transport(d1_[j], tan_[j], t), t);
    tan_[j] = t;
  }
}

// [SECTION] twist: tridiagonal Newton on theta

void Rod::SolveTwist() {
  const int n = n_;
  const int ne = n - 1;  // real edges 0..n-2; theta_[n-1] is the ghost (sheath) edge
  const bool clamped = boundary_.mode == ProximalMode::Clamped;
  const FrameView fv{x_.data(), d1_.data(), theta_.data(), n, Ghost()};
  Real* lo = tri_a_.data();  // sub-diagonal A(j, j-1)
  Real* di = tri_b_.data();
  Real* up = tri_c_.data();  // super-diagonal A(j, j+1)
  Real* g = tri_r_.data();
  for (int j = 0; j < ne; ++j) lo[j] = di[j] = up[j] = g[j] = 0;
  const int last_vertex = LastVertex();
  Real kmax = 0;
  for (int i = 1; i <= last_vertex; ++i) {
    Vec3 tv, m1, m2;
    Real rt;
    const Real p1 = rest_turn1_[i], p2 = rest_turn2_[i];
    const Real phi = std::hypot(p1, p2);
    if (phi > 1e-14) {
      rodmath::VertexFrame(fv, i, twist_ref_[i], tv, m1, m2, rt);
    } else {
      // no rest curvature: only the reference twist is needed (tangents from TransportFrames)
      const Vec3& t0 = tan_[i - 1];
      const Vec3 t1 = i + 1 < n ? tan_[i] : -boundary_.direction;
      const Vec3 pp = Transport(fv.d1[i - 1], t0, t1);
      const Real raw = SignedAngle(pp, fv.d1[i], t1);
      rt = twist_ref_[i] + std::remainder(raw - twist_ref_[i], 2 * kPi);
    }
    twist_ref_[i] = rt;
    const rodterm::Twist twist = TwistOf(i);
    const Real k = twist.Stiffness();
    kmax = std::max(kmax, k);
    const Real tw = rodterm::Twist::Of(theta_[i - 1], theta_[i], rt);
    const bool right_free = i < ne;
    g[i - 1] -= k * tw;
    di[i - 1] += k;
    if (right_free) {
      g[i] += k * tw;
      di[i] += k;
      up[i - 1] -= k;
      lo[i] -= k;
    }
    // the vertex's material angle is the mean of its edges' (half of each derivative)
    if (phi > 1e-14) {
      const Vec3 xp = i + 1 < n ? x_[i + 1] : fv.ghost;
      const rodmath::Curv c = rodmath::Curvature(x_[i - 1], x_[i], xp, false);
      Real gb, hb;
      BendOf(i).MaterialAngle(c.kb, rodterm::RestNormal(m1, m2, p1, p2, phi), rodterm::RestBendScale(phi), gb, hb);
      g[i - 1] += 0.5 * gb;
      di[i - 1] += 0.25 * hb;
      if (right_free) {
        g[i] += 0.5 * gb;
        di[i] += 0.25 * hb;
        up[i - 1] += 0.25 * hb;
        lo[i] += 0.25 * hb;
      }
    }
  }
  for (int j = 0; j < ne; ++j) g[j] -= ext_torque_[j];
  AddRollFriction(g, di, ne);
  // without a driven roll the twist has a free rotation: a tiny diagonal keeps it regular
  if (!clamped || ne == 1)
    for (int j = 0; j < ne; ++j) di[j] += 1e-9 * std::max(kmax, 1e-30);
  // Thomas algorithm on A d = -g
  for (int j = 0; j < ne; ++j) g[j] = -g[j];
  for (int j = 1; j < ne; ++j) {
    const Real w = lo[j] / di[j - 1];
    di[j] -= w * up[j - 1];
    g[j] -= w * g[j - 1];
  }
  g[ne - 1] /= di[ne - 1];
  for (int j = ne - 2; j >= 0; --j) g[j] = (g[j] - up[j] * g[j + 1]) / di[j];
  for (int j = 0; j < ne; ++j)
    if (std::isfinite(g[j])) theta_[j] += g[j];
}

// Wall friction against rolling: the lagged regularised Coulomb torque mu N r of each pressed node
// on its two edges, as a stiffness on this step's roll (the scheme of the positional friction).
void Rod::AddRollFriction(Real* g, Real* di, int ne) const {
  const Real h = params_.dt;
  for (int i = 0; i < n_; ++i) {
    if (roll_friction_[i] <= 0) continue;
    const Real r = std::max(props_[i].radius, 1e-6);
    for (int j = i - 1; j <= i; ++j) {
      if (j < 0 || j >= ne) continue;
      const Real dth = theta_[j] - theta_start_[j];
      // as for sliding (SetSlipFloor): a roll the hand is turning meets at most mu N r
      const Real k = 0.5 * roll_friction_[i] /
                     std::max({std::fabs(dth), params_.friction_velocity * h / r, roll_slip_floor_ * h});
      g[j] += k * dth;
      di[j] += k;
    }
  }
}

// [SECTION] frame queries

Vec3 Rod::material_m1(int j) const {
  const Vec3 t = j + 1 < n_ ? Normalized(x_[j + 1] - x_[j]) : -boundary_.direction;
  const Vec3 d1 = OrthoUnit(d1_[j], t);
  return Rotate(d1, t, theta_[j]);
}

void Rod::EdgeRolls(Real* out) const {
  // twist at vertex v (between edges v - 1 and v) is theta_v + ref_v - theta_{v-1}, so edge j's
  // roll is -(theta_j - sum of ref_v for v > j) (the material angle is minus the roll)
  Real ref = 0;
  for (int j = n_ - 2; j >= 0; --j) {
    ref += twist_ref_[j + 1];
    out[j] = -(theta_[j] - ref);
  }
}

Vec3 Rod::tip_direction() const { return n_ >= 2 ? Normalized(x_[0] - x_[1]) : Vec3{}; }

}  // namespace sim
