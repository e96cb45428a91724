// Virtual bench tests on the trainer's rod model (rod.h): cantilever, three-point bending and
// buckling of a catalog device section. The rod is built exactly as the trainer builds it
// (Rod::Build, same TargetSpacing), so what the bench reports is what the trainee feels.
#include "sim/devicebench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "device/rod.h"

namespace sim {

bool ParseBenchTest(const std::string& name, BenchTest& test) {
  if (name == "cantilever") test = BenchTest::Cantilever;
  else if (name == "three-point") test = BenchTest::ThreePoint;
  else if (name == "buckling") test = BenchTest::Buckling;
  else return false;
  return true;
}

const char* BenchTestName(BenchTest test) {
  switch (test) {
    case BenchTest::Cantilever: return "cantilever";
    case BenchTest::ThreePoint: return "three-point";
    case BenchTest::Buckling: return "buckling";
  }
  return "?";
}

namespace {

/// A static solve counts as converged when its force residual is below this fraction of the
/// load (or of 1 uN for a tiny load) plus a floor: the Newton solve stalls near 1e-9 N on sound
/// problems (residuals of 1e-12..3e-9 N measured for 1 mN..1 N on the catalog's devices), and
/// sits at the whole load when it fails (1e6 N residual at 1e6 N).
constexpr Real kResidualFraction = 1e-3;
constexpr Real kResidualFloor = 1e-8;  // unit: N

Status CheckConverged(const BenchResult& out) {
  const Real accepted = kResidualFraction * std::max(out.load_N, 1e-6) + kResidualFloor;
  if (out.residual_N <= accepted) return Ok{};
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "bench: the static solve did not converge at %g N: force residual %g N after %d iterations "
                "(converged means below %g N); no deflection to report",
                out.load_N, out.residual_N, out.iterations, accepted);
  return MakeError(ErrorCode::Invalid, buf);
}

// static solve with load stepping; returns false if the rod diverged
bool SolveLoaded(Rod& rod, int steps, const RodContact* contacts, int nc, std::vector<Real>& w_node, Vec3 load,
                 BenchResult& out) {
  for (int k = 1; k <= steps; ++k) {
    rod.ClearExternal();
    const Real f = static_cast<Real>(k) / steps;
    for (int i = 0; i < rod.node_count(); ++i)
      if (w_node[i] != 0) rod.external_forces()[i] = load * (w_node[i] * f);
    const Real tol = 1e-9 * std::max(Length(load), 1e-6);
    const RodStepReport rep = rod.SolveStatic(contacts, nc, 400, tol);
    out.iterations += rep.iterations;
    out.residual_N = rep.residual;
    for (int i = 0; i < rod.node_count(); ++i)
      if (!IsFinite(rod.position(i))) return false;
  }
  return true;
}

// the bench's geometry against the device: a section that exists, a load that is a number
Status CheckBench(const DeviceDesc& d, const BenchDesc& b, Real len_mm) {
  if (!(len_mm > 0)) return MakeError(ErrorCode::InvalidArgument, "bench: length / span must be > 0 mm");
  if (!(b.offset_mm >= 0)) return MakeError(ErrorCode::InvalidArgument, "bench: offset must be >= 0 mm");
  if (b.offset_mm + len_mm > d.length_mm + 1e-9)
    return MakeError(ErrorCode::InvalidArgument, "bench: offset + length exceeds the device length (" +
                                                     std::to_string(d.length_mm) + " mm)");
  if (b.test != BenchTest::Buckling && !(std::isfinite(b.load_N) && b.load_N >= 0))
    return MakeError(ErrorCode::InvalidArgument, "bench: load must be >= 0 N");
  return Ok{};
}

// buckling: straight clamped-free section, inertia count of the tangent stiffness (rod.h),
// against Euler's clamped-free load
Result<BenchResult> RunBuckling(Rod& rod, const DeviceSectionSource& src, const RodBoundary& bd, Real L, Real ei_mean,
                                Real ei_max, BenchResult out) {
  Status st = rod.Build(src, 0, bd);
  if (!st.ok()) return st.error();
  std::vector<Real> s(rod.node_count());
  std::vector<Vec3> x(rod.node_count());
  for (int i = 0; i < rod.node_count(); ++i) {
    s[i] = rod.material_s(i);
    x[i] = Vec3{L - s[i], 0, 0};
  }
  st = rod.BuildFromPoints(src, s.data(), x.data(), static_cast<int>(s.size()), bd);
  if (!st.ok()) return st.error();
  out.nodes = rod.node_count();
  out.euler_load_N = kPi * kPi * ei_mean / (4 * L * L);
  out.critical_load_N = rod.CriticalAxialLoad(100 * kPi * kPi * ei_max / (4 * L * L));
  return out;
}

// deflection from the unloaded rest shape; with --gravity it includes the section's weight
Result<BenchResult> RunCantilever(Rod& rod, const BenchDesc& b, Real len_mm, std::vector<Real>& w, BenchResult out) {
  const Vec3 tip0 = rod.position(0);
  w[0] = 1.0;
  if (!SolveLoaded(rod, std::max(1, b.load_steps), nullptr, 0, w, Vec3{0, 0, -b.load_N}, out))
    return MakeError(ErrorCode::Invalid, "bench: the rod diverged");
  if (Status c = CheckConverged(out); !c) return c.error();
  const Vec3 tip = rod.position(0);
  out.tip_deflection_mm = (tip0.z - tip.z) / kMm;
  out.tip_horizontal_mm = (tip0.x - tip.x) / kMm;
  const Vec3 dir = rod.tip_direction();
  out.tip_slope_deg = std::atan2(-dir.z, std::hypot(dir.x, dir.y)) / kDeg;
  if (out.tip_deflection_mm > 0) out.ei_implied_N_mm2 = b.load_N * std::pow(len_mm, 3) / (3 * out.tip_deflection_mm);
  return out;
}

// three-point: pinned at the proximal support (x = 0), roller (unilateral contact, +z) at the
// distal support, load shared by the two nodes around midspan by linear interpolation
Result<BenchResult> RunThreePoint(Rod& rod, const BenchDesc& b, Real len_mm, Real L, std::vector<Real>& w,
                                  BenchResult out) {
  const int n = rod.node_count();
  const Real smid = 0.5 * L;
  int j = 0;
  while (j + 2 < n && rod.material_s(j + 1) < smid) ++j;
  const Real f = (smid - rod.material_s(j)) / (rod.material_s(j + 1) - rod.material_s(j));
  w[j] = 1 - f;
  w[j + 1] = f;
  auto midz = [&]() { return rod.position(j).z * (1 - f) + rod.position(j + 1).z * f; };
  auto supports = [&]() { return 0.5 * (rod.position(0).z + rod.position(n - 1).z); };
  RodContact roller;
  roller.node = 0;
  roller.normal = Vec3{0, 0, 1};
  roller.mu = 0;
  // the roller sits where the unloaded rod's distal end is
  const Real z_support = rod.position(0).z;
  const Real d0 = midz() - supports();
  for (int k = 1; k <= std::max(1, b.load_steps); ++k) {
    // a 0.1 um preload keeps the roller active from the first Newton iteration (the deflection
    // is measured against the supports' actual heights, so it cancels)
    roller.gap = rod.position(0).z - z_support - 1e-7;
    rod.ClearExternal();
    for (int i = 0; i < n; ++i)
      if (w[i] != 0) rod.external_forces()[i] = Vec3{0, 0, -b.load_N * w[i] * k / std::max(1, b.load_steps)};
    const RodStepReport rep = rod.SolveStatic(&roller, 1, 400, 1e-9 * std::max(b.load_N, 1e-6));
    out.iterations += rep.iterations;
    out.residual_N = rep.residual;
  }
  for (int i = 0; i < n; ++i)
    if (!IsFinite(rod.position(i))) return MakeError(ErrorCode::Invalid, "bench: the rod diverged");
  if (Status c = CheckConverged(out); !c) return c.error();
  out.midspan_deflection_mm = (d0 - (midz() - supports())) / kMm;
  if (out.midspan_deflection_mm > 0)
    out.ei_implied_N_mm2 = b.load_N * std::pow(len_mm, 3) / (48 * out.midspan_deflection_mm);
  return out;
}

}  // namespace

Result<BenchResult> RunDeviceBench(const DeviceDesc& d, const BenchDesc& b) {
  BenchResult out;
  out.device = d.id;
  out.test = b.test;
  out.load_N = b.load_N;
  out.offset_mm = b.offset_mm;
  const Real len_mm = b.test == BenchTest::ThreePoint ? (b.span_mm > 0 ? b.span_mm : b.length_mm) : b.length_mm;
  out.length_mm = len_mm;
  out.span_mm = b.test == BenchTest::ThreePoint ? len_mm : 0;
  if (Status c = CheckBench(d, b, len_mm); !c) return c.error();

  // the section's bending stiffness: range and mean over 400 samples
  const Real s0 = b.offset_mm * kMm, L = len_mm * kMm;
  Real ei_min = 0, ei_max = 0;
  DeviceEIRange(d, s0, s0 + L, ei_min, ei_max);
  Real ei_mean = 0;
  for (int k = 0; k < 400; ++k) ei_mean += DeviceEI(d, s0 + L * (k + 0.5) / 400) / 400;
  out.ei_N_mm2 = ei_mean * 1e6;
  out.ei_min_N_mm2 = ei_min * 1e6;
  out.ei_max_N_mm2 = ei_max * 1e6;
  out.uniform = ei_max - ei_min <= 1e-3 * ei_max;

  RodParams rp = b.rod;
  // the trainer's resolution along the device: its spacing grows from the device tip, so a section
  // starting `offset` from the tip starts at the spacing the trainer uses there
  rp.spacing_tip = std::min(rp.spacing_max, rp.spacing_tip + rp.spacing_growth * s0);
  if (b.gravity) rp.gravity = Vec3{0, 0, -9.81};
  auto created = Rod::Create(rp);
  if (!created.ok()) return created.error();
  Rod& rod = created.value();
  const DeviceSectionSource src(d, s0);
  RodBoundary bd;
  bd.position = Vec3{0, 0, 0};
  bd.direction = Vec3{1, 0, 0};  // the section runs from the clamp at x = 0 to its free end at +x
  bd.insertion = L;
  bd.mode = b.test == BenchTest::ThreePoint ? ProximalMode::Pinned : ProximalMode::Clamped;
  if (b.test == BenchTest::Buckling) return RunBuckling(rod, src, bd, L, ei_mean, ei_max, out);

  // the loaded tests start from the rod as the trainer builds it
  Status st = rod.Build(src, 0, bd);
  if (!st.ok()) return st.error();
  out.nodes = rod.node_count();
  std::vector<Real> w(rod.node_count(), 0.0);
  if (b.test == BenchTest::Cantilever) return RunCantilever(rod, b, len_mm, w, out);
  return RunThreePoint(rod, b, len_mm, L, w, out);
}

}  // namespace sim
