// FCL against the mesh lumen's own AABB tree (sim/src/anatomy/mesh_lumen.cpp) for the nearest-
// triangle search of an imported wall mesh: the decision of issue 11 ("use FCL for the
// imported-mesh query if it matches the hand-written tree's speed and sign handling"), made
// reproducible.
//
// The mesh: pci_standard's analytic lumen meshed at 0.4 mm (Anatomy::WallMesh, as the app
// exports it). The points: 4000 along the coronary centrelines, 0 .. 1.1 radii out in turning
// directions (inside the lumen near the wall, on it and just outside), as device nodes are.
//  * BM_Nearest/tree: the AABB tree's exact search alone (no narrow band, no warm start), the
//    query's path outside the band.
//  * BM_Nearest/fcl_obbrss: fcl::distance between a BVHModel<OBBRSS> of the same triangles and a
//    zero-radius sphere at the point (FCL 0.7), with nearest points. (BVHModel<AABB> cannot: FCL
//    0.7 has no AABB mesh-to-shape distance.)
//  * BM_MeshLumenQuery: the full mesh lumen query (band, per-point cache) on the same points.
// Counters: max_dd_m, the largest |distance(FCL) - distance(tree)|; other_tri, the share of
// points where FCL names another triangle; sign_flips, the points where the pseudonormal sign
// from FCL's triangle differs from the tree's (the sign must stay the mesh lumen's).
#include <benchmark/benchmark.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <cmath>
#include <memory>
#include <vector>

#include "anatomy/mesh_lumen_internal.h"
#include "scenarios.h"
#include "sim/anatomy.h"
#include "sim/rng.h"

namespace {

using sim::Real;
using sim::Vec3;

struct Scene {
  sim::TriMesh mesh;
  std::unique_ptr<sim::LumenQuery> lumen;
  std::vector<Vec3> points;
};

const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    const auto anatomy = simtest::ShippedAnatomy("pci_standard");
    s.mesh = anatomy->WallMesh(0.4e-3);
    auto lumen = sim::MakeMeshLumen(s.mesh, anatomy->tree());
    if (!lumen) std::abort();
    s.lumen = std::move(lumen.value());
    sim::Rng rng(3);
    const auto& segs = anatomy->segments();
    while (s.points.size() < 4000) {
      const int i = static_cast<int>(rng.Uniform() * segs.size());
      if (anatomy->tree().segments[i].region != "coronary") continue;
      Vec3 t;
      const Real at = rng.Uniform() * segs[i].length;
      const Vec3 c = anatomy->PointAt(i, at, &t);
      const Vec3 u = sim::AnyPerpendicular(t), v = sim::Cross(t, u);
      const Real a = rng.Uniform(0, 6.283185307179586);
      s.points.push_back(c + (u * std::cos(a) + v * std::sin(a)) * (segs[i].radius.front() * rng.Uniform(0, 1.1)));
    }
    return s;
  }();
  return scene;
}

template <class BV>
struct FclMesh {
  std::shared_ptr<fcl::BVHModel<BV>> model = std::make_shared<fcl::BVHModel<BV>>();
  std::unique_ptr<fcl::CollisionObjectd> object;
  std::shared_ptr<fcl::Sphered> point = std::make_shared<fcl::Sphered>(0.0);
  explicit FclMesh(const sim::TriMesh& m) {
    std::vector<fcl::Vector3d> v;
    std::vector<fcl::Triangle> t;
    for (const Vec3& p : m.vertices) v.emplace_back(p.x, p.y, p.z);
    for (const auto& tri : m.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    model->beginModel();
    model->addSubModel(v, t);
    model->endModel();
    object = std::make_unique<fcl::CollisionObjectd>(model);
  }
  // unsigned distance and the nearest triangle
  Real Nearest(const Vec3& p, int* tri) const {
    fcl::CollisionObjectd at(point, fcl::Transform3d(fcl::Translation3d(fcl::Vector3d(p.x, p.y, p.z))));
    fcl::DistanceRequestd request;
    request.enable_nearest_points = true;
    fcl::DistanceResultd result;
    fcl::distance(object.get(), &at, request, result);
    *tri = static_cast<int>(result.b1);
    return result.min_distance;
  }
};

template <class BV>
const FclMesh<BV>& GetFcl() {
  static const FclMesh<BV> m(GetScene().mesh);
  return m;
}

template <class BV>
void Agreement(benchmark::State& state) {
  const Scene& s = GetScene();
  Real worst = 0;
  int other = 0, flips = 0;
  for (const Vec3& p : s.points) {
    Real d2;
    const int t0 = sim::MeshLumenTreeNearest(*s.lumen, p, &d2);
    int t1;
    const Real d = GetFcl<BV>().Nearest(p, &t1);
    worst = std::max(worst, std::fabs(d - std::sqrt(d2)));
    other += t0 != t1;
    const bool in0 = sim::MeshLumenAnswerFrom(*s.lumen, p, t0).distance < 0;
    const bool in1 = sim::MeshLumenAnswerFrom(*s.lumen, p, t1).distance < 0;
    flips += in0 != in1;
  }
  state.counters["max_dd_m"] = worst;
  state.counters["other_tri"] = double(other) / s.points.size();
  state.counters["sign_flips"] = flips;
}

void SetRate(benchmark::State& state, size_t n) {
  state.counters["triangles"] = double(GetScene().mesh.triangles.size());
  state.counters["time_per_query"] =
      benchmark::Counter(double(state.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Nearest_tree(benchmark::State& state) {
  const Scene& s = GetScene();
  Real sink = 0;
  for (auto _ : state) {
    for (const Vec3& p : s.points) {
      Real d2;
      sink += sim::MeshLumenTreeNearest(*s.lumen, p, &d2);
    }
  }
  benchmark::DoNotOptimize(sink);
  SetRate(state, s.points.size());
}
BENCHMARK(BM_Nearest_tree)->Unit(benchmark::kMillisecond);

template <class BV>
void BM_Nearest_fcl(benchmark::State& state) {
  const Scene& s = GetScene();
  const FclMesh<BV>& f = GetFcl<BV>();
  Real sink = 0;
  for (auto _ : state) {
    for (const Vec3& p : s.points) {
      int t;
      sink += f.Nearest(p, &t);
    }
  }
  benchmark::DoNotOptimize(sink);
  SetRate(state, s.points.size());
  Agreement<BV>(state);
}
BENCHMARK_TEMPLATE(BM_Nearest_fcl, fcl::OBBRSSd)->Name("BM_Nearest/fcl_obbrss")->Unit(benchmark::kMillisecond);
// (BVHModel<AABB> has no distance to a shape in FCL 0.7: "distance function between node type 1
// and node type 10 is not supported", min_distance left at DBL_MAX)

void BM_MeshLumenQuery(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<sim::LumenCache> caches(s.points.size());
  Real sink = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < s.points.size(); ++i) sink += s.lumen->Query(s.points[i], &caches[i]).distance;
  }
  benchmark::DoNotOptimize(sink);
  SetRate(state, s.points.size());
}
BENCHMARK(BM_MeshLumenQuery)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
