// Basic value types of the simulation core. SI units (m, s, N, rad) unless a name says otherwise
// (`_mm`, `_deg`). Eigen stays out of public headers (build time on two cores): Vec3 is a plain
// struct, converted to Eigen maps inside sim/src where the solvers need it.
#pragma once

#include <cmath>
#include <cstdint>

namespace sim {

using Real = double;

/// A point or direction in 3-space (unit: m for points).
struct Vec3 {
  Real x = 0, y = 0, z = 0;

  constexpr Vec3() = default;
  constexpr Vec3(Real x_, Real y_, Real z_) : x(x_), y(y_), z(z_) {}

  constexpr Real operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  Real& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

  constexpr Vec3 operator+(const Vec3& b) const { return {x + b.x, y + b.y, z + b.z}; }
  constexpr Vec3 operator-(const Vec3& b) const { return {x - b.x, y - b.y, z - b.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(Real s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(Real s) const { return {x / s, y / s, z / s}; }
  Vec3& operator+=(const Vec3& b) { x += b.x; y += b.y; z += b.z; return *this; }
  Vec3& operator-=(const Vec3& b) { x -= b.x; y -= b.y; z -= b.z; return *this; }
  Vec3& operator*=(Real s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3& b) const { return x == b.x && y == b.y && z == b.z; }
  constexpr bool operator!=(const Vec3& b) const { return !(*this == b); }
};

constexpr Vec3 operator*(Real s, const Vec3& v) { return v * s; }
constexpr Real Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr Real LengthSq(const Vec3& a) { return Dot(a, a); }
inline Real Length(const Vec3& a) { return std::sqrt(Dot(a, a)); }
inline Real Distance(const Vec3& a, const Vec3& b) { return Length(a - b); }
/// Unit vector along a; returns (0,0,0) for a zero vector.
inline Vec3 Normalized(const Vec3& a) {
  const Real l = Length(a);
  return l > 0 ? a / l : Vec3{};
}
constexpr Vec3 Min(const Vec3& a, const Vec3& b) {
  return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
constexpr Vec3 Max(const Vec3& a, const Vec3& b) {
  return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}
inline bool IsFinite(const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }
/// Any unit vector perpendicular to the unit vector n.
inline Vec3 AnyPerpendicular(const Vec3& n) {
  const Vec3 a = std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return Normalized(Cross(n, a));
}

/// Axis-aligned box (unit: m).
struct Aabb {
  Vec3 lo{1e300, 1e300, 1e300};
  Vec3 hi{-1e300, -1e300, -1e300};
  void Add(const Vec3& p) { lo = Min(lo, p); hi = Max(hi, p); }
  void Add(const Aabb& b) { lo = Min(lo, b.lo); hi = Max(hi, b.hi); }
  bool Empty() const { return lo.x > hi.x; }
};

constexpr Real kMm = 1e-3;  ///< one millimetre in metres
constexpr Real kPi = 3.14159265358979323846;
constexpr Real kDeg = kPi / 180.0;  ///< one degree in radians

}  // namespace sim
