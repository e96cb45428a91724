// Lumen query benchmarks (mesh lumen, sim/src/anatomy/mesh_lumen.cpp).
//
// BM_MeshLumenNearWall: 200 points of a guidewire lying near the wall, each moving 0.05 mm per
// query and keeping its LumenCache, as device nodes do between 1 kHz steps. Reports
// ns_per_point. A scenario is a wall mesh plus wire paths (polylines sampled every 0.05 mm), so
// another anatomy (e.g. the shipped pci_standard tree, meshed with MeshLumen) is added by
// writing one more Make...Scenario() and one more BENCHMARK_CAPTURE line.
//
// BM_MeshLumenCreate: creation time and memory of the query for meshes up to ~1M triangles.
//
// Run: build-mesh/tests/bench/lumen_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "anatomy/mesh_lumen_internal.h"
#include "real_anatomy.h"
#include "scenarios.h"
#include "test_meshes.h"
#include "sim/anatomy.h"
#include "sim/mesh.h"

namespace {

using sim::Real;
using sim::TriMesh;
using sim::Vec3;

constexpr Real kMm = 1e-3;
constexpr Real kStep = 0.05 * kMm;  // motion of each point between queries
constexpr int kPoints = 200;

// [SECTION] scenarios ------------------------------------------------------------------------------

struct WireScenario {
  std::string name;
  TriMesh mesh;
  sim::VesselTreeDesc tree;
  std::vector<std::vector<Vec3>> paths;  // each sampled every kStep
};

using simtest::Tube;

// a curved coronary-like tube: 1.5 mm radius, 100 mm long, bent on a 40 mm arc with an S in z
Vec3 CurvedCentre(Real s) {
  const Real big_r = 40 * kMm;
  return {big_r * std::cos(s / big_r), big_r * std::sin(s / big_r), 3 * kMm * std::sin(s / (15 * kMm))};
}

WireScenario MakeCurvedTubeScenario() {
  WireScenario sc;
  sc.name = "curved_tube_r1.5";
  const Real length = 100 * kMm, r = 1.5 * kMm;
  sc.mesh = Tube(CurvedCentre, length, r, 28, 0.35 * kMm);  // edges ~0.34 mm around, 0.35 mm along
  // one wire hugging the outer curve: 0.05 .. 0.30 mm inside the wall, slowly rolling round
  std::vector<Vec3> path;
  for (Real s = 1 * kMm; s < length - 1 * kMm; s += kStep) {
    const Vec3 t = sim::Normalized(CurvedCentre(s + 1e-6) - CurvedCentre(s - 1e-6));
    const Vec3 out = sim::Normalized(Vec3{CurvedCentre(s).x, CurvedCentre(s).y, 0});
    const Vec3 u = sim::Normalized(out - t * sim::Dot(out, t)), v = sim::Cross(t, u);
    const Real depth = (0.05 + 0.25 * (0.5 + 0.5 * std::sin(s / (3 * kMm)))) * kMm;
    const Real roll = 0.6 * std::sin(s / (20 * kMm));
    path.push_back(CurvedCentre(s) + (u * std::cos(roll) + v * std::sin(roll)) * (r - depth));
  }
  sc.paths.push_back(path);
  return sc;
}

// the shipped coronary tree: its analytic lumen meshed by MeshLumen (grid h, 0.4 mm as
// Anatomy::WallMesh), wire paths along every coronary segment longer than 10 mm, 0.05 .. 0.30 mm
// inside the wall, rolling slowly round the centreline (the analytic lumen says where the wall is)
WireScenario MakePciScenario(Real h) {
  WireScenario sc;
  sc.name = "pci_standard_h" + std::to_string(static_cast<int>(std::lround(h / kMm * 1000))) + "um";
  auto anatomy = simtest::ShippedAnatomy("pci_standard");
  sc.tree = anatomy->tree();
  // the imported path: the exported STL read back (float32 vertices, welded), as a patient
  // mesh from a segmentation tool would arrive
  const std::string stl = "/tmp/irsim_lumen_bench_pci_standard.stl";
  if (!sim::WriteStl(sim::MeshLumen(anatomy->lumen(), h), stl)) std::abort();
  auto read = sim::ReadStl(stl);
  if (!read) std::abort();
  sc.mesh = std::move(read.value());
  std::remove(stl.c_str());
  const auto& segs = anatomy->segments();
  for (int i = 0; i < static_cast<int>(segs.size()); ++i) {
    if (sc.tree.segments[i].region != "coronary" || segs[i].length < 10 * kMm) continue;
    std::vector<Vec3> path;
    for (Real s = 1 * kMm; s < segs[i].length - 1 * kMm; s += kStep) {
      Vec3 t;
      const Vec3 c = anatomy->PointAt(i, s, &t);
      // healthy radius at the nearest centreline point
      size_t k = 0;
      for (size_t j = 1; j < segs[i].centerline.size(); ++j) {
        if (sim::Distance(segs[i].centerline[j], c) < sim::Distance(segs[i].centerline[k], c)) k = j;
      }
      const Real r = segs[i].radius[k];
      const Vec3 u = sim::AnyPerpendicular(t), v = sim::Cross(t, u);
      const Real depth = (0.05 + 0.25 * (0.5 + 0.5 * std::sin(s / (3 * kMm)))) * kMm;
      const Real roll = 3 * std::sin(s / (20 * kMm));
      const Vec3 p = c + (u * std::cos(roll) + v * std::sin(roll)) * std::max(Real(0), r - depth);
      // keep the wire near the wall: where the offset lands elsewhere (an ostium inside the
      // aorta, a bifurcation, a lesion) the path is cut
      const Real d = anatomy->lumen().Query(p, nullptr).distance;
      if (d >= -0.4 * kMm && d <= 0) {
        path.push_back(p);
        continue;
      }
      if (path.size() >= 40) sc.paths.push_back(path);
      path.clear();
    }
    if (path.size() >= 40) sc.paths.push_back(path);
  }
  return sc;
}

// the imported stEVE arch-to-Willis wall (issue 27: 3,584 coarse triangles, faces turned out)
// with its imported tree: wire paths along every segment longer than 10 mm, 0.05 .. 0.30 mm inside
// the wall, rolling slowly round the centreline (the mesh's own lumen says where the wall is)
WireScenario MakeSteveScenario() {
  WireScenario sc;
  sc.name = "steve_arch_to_willis";
  simtest::RealImport imp = simtest::ImportSteve();
  if (!imp.error.empty()) {
    std::fprintf(stderr, "stEVE: %s\n", imp.error.c_str());
    std::abort();
  }
  sc.tree = imp.tree;
  sc.mesh = imp.anatomy->WallMesh();
  const sim::LumenQuery& lumen = imp.anatomy->lumen();
  const auto& segs = imp.anatomy->segments();
  for (int i = 0; i < static_cast<int>(segs.size()); ++i) {
    if (segs[i].length < 10 * kMm) continue;
    std::vector<Vec3> path;
    for (Real s = 1 * kMm; s < segs[i].length - 1 * kMm; s += kStep) {
      Vec3 t;
      const Vec3 c = imp.anatomy->PointAt(i, s, &t);
      const Vec3 u = sim::AnyPerpendicular(t), v = sim::Cross(t, u);
      const Real roll = 3 * std::sin(s / (20 * kMm));
      const Vec3 dir = u * std::cos(roll) + v * std::sin(roll);
      const Real depth = (0.05 + 0.25 * (0.5 + 0.5 * std::sin(s / (3 * kMm)))) * kMm;
      // march out from the centreline to the wall along dir, then back in by depth
      Real lo = 0, hi = 30 * kMm;
      for (int it = 0; it < 40; ++it) {
        const Real mid = 0.5 * (lo + hi);
        (lumen.Query(c + dir * mid, nullptr).distance < 0 ? lo : hi) = mid;
      }
      const Vec3 p = c + dir * std::max(Real(0), lo - depth);
      const Real d = lumen.Query(p, nullptr).distance;
      if (d >= -0.4 * kMm && d <= 0) {
        path.push_back(p);
        continue;
      }
      if (path.size() >= 40) sc.paths.push_back(path);
      path.clear();
    }
    if (path.size() >= 40) sc.paths.push_back(path);
  }
  return sc;
}

// the points: spread evenly along the paths (node k on path k % paths), all advancing one sample
// per query and reflecting at the ends of their path (no teleport, so caches stay warm)
struct Wire {
  const std::vector<Vec3>* path;
  int start;
};

std::vector<Wire> SpreadPoints(const WireScenario& sc) {
  std::vector<Wire> w;
  const int np = static_cast<int>(sc.paths.size());
  for (int k = 0; k < kPoints; ++k) {
    const auto& path = sc.paths[k % np];
    const int on_path = (kPoints - k % np + np - 1) / np;  // points sharing this path
    const int j = k / np;
    w.push_back({&path, static_cast<int>(static_cast<int64_t>(path.size()) * j / std::max(1, on_path))});
  }
  return w;
}

inline const Vec3& At(const Wire& w, int64_t i) {
  const int64_t n = static_cast<int64_t>(w.path->size());
  const int64_t period = 2 * (n - 1);
  int64_t k = (w.start + i) % period;
  if (k >= n) k = period - k;
  return (*w.path)[k];
}

struct Built {
  WireScenario scenario;
  std::unique_ptr<sim::LumenQuery> lumen;
};

const Built& GetScenario(const std::string& name) {
  static std::vector<std::unique_ptr<Built>> built;
  for (const auto& b : built) {
    if (b->scenario.name == name) return *b;
  }
  auto b = std::make_unique<Built>();
  if (name == "curved_tube_r1.5") b->scenario = MakeCurvedTubeScenario();
  if (name == "pci_standard_h400um") b->scenario = MakePciScenario(0.4 * kMm);
  if (name == "steve_arch_to_willis") b->scenario = MakeSteveScenario();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = sim::MakeMeshLumen(b->scenario.mesh, b->scenario.tree);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok()) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), r.error().message.c_str());
    std::abort();
  }
  b->lumen = std::move(r.value());
  const sim::MeshLumenStats st = sim::GetMeshLumenStats(*b->lumen);
  std::fprintf(stderr, "%s: %d triangles, %zu wire paths, MakeMeshLumen %.2f s, %zu band cells (%zu skipped), %.1f ids/cell, %.0f MB\n",
               name.c_str(), st.triangles, b->scenario.paths.size(), seconds, st.band_cells, st.skipped_cells,
               double(st.candidate_ids) / double(std::max<size_t>(1, st.band_cells)), st.bytes / 1e6);
  built.push_back(std::move(b));
  return *built.back();
}

// [SECTION] benchmarks -----------------------------------------------------------------------------

void BM_MeshLumenNearWall(benchmark::State& state, const std::string& scenario) {
  const Built& b = GetScenario(scenario);
  const std::vector<Wire> wires = SpreadPoints(b.scenario);
  std::vector<sim::LumenCache> caches(wires.size());
  int64_t i = 0, in_band = 0;
  Real sum = 0;
  for (auto _ : state) {
    for (size_t k = 0; k < wires.size(); ++k) {
      const sim::LumenSample s = b.lumen->Query(At(wires[k], i), &caches[k]);
      sum += s.distance;
    }
    ++i;
  }
  benchmark::DoNotOptimize(sum);
  int64_t samples = 0;
  for (const auto& path : b.scenario.paths) {
    for (const Vec3& p : path) in_band += sim::MeshLumenBandCandidates(*b.lumen, p) > 0;
    samples += static_cast<int64_t>(path.size());
  }
  const sim::MeshLumenStats st = sim::GetMeshLumenStats(*b.lumen);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(wires.size()));
  state.counters["ns_per_point"] = benchmark::Counter(static_cast<double>(state.iterations()) * wires.size() * 1e-9,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["triangles"] = st.triangles;
  state.counters["band_share"] = static_cast<double>(in_band) / static_cast<double>(samples);
}
BENCHMARK_CAPTURE(BM_MeshLumenNearWall, curved_tube, std::string("curved_tube_r1.5"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MeshLumenNearWall, pci_standard, std::string("pci_standard_h400um"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MeshLumenNearWall, steve_arch_to_willis, std::string("steve_arch_to_willis"))->Unit(benchmark::kMicrosecond);

// creation of the query for a coronary tube and for an aorta-sized tube of ~1M triangles
void BM_MeshLumenCreate(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  TriMesh mesh;
  if (which == 0) {
    mesh = Tube(CurvedCentre, 100 * kMm, 1.5 * kMm, 28, 0.35 * kMm);
  } else {
    // 12 mm radius, 800 mm long, 0.35 mm triangles: ~1M triangles
    auto centre = [](Real s) { return Vec3{s, 20 * kMm * std::sin(s / (100 * kMm)), 0}; };
    mesh = Tube(centre, 800 * kMm, 12 * kMm, 216, 0.35 * kMm);
  }
  sim::MeshLumenStats st;
  for (auto _ : state) {
    auto r = sim::MakeMeshLumen(mesh, {});
    if (!r.ok()) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    st = sim::GetMeshLumenStats(*r.value());
    benchmark::DoNotOptimize(r.value().get());
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["triangles"] = st.triangles;
  state.counters["band_cells"] = static_cast<double>(st.band_cells);
  state.counters["ids_per_cell"] = static_cast<double>(st.candidate_ids) / static_cast<double>(st.band_cells);
  state.counters["query_MB"] = st.bytes / 1e6;
  state.counters["skipped_cells"] = static_cast<double>(st.skipped_cells);
  state.counters["bricks"] = static_cast<double>(st.bricks);
  state.counters["peak_rss_MB"] = ru.ru_maxrss / 1e3;
}
BENCHMARK(BM_MeshLumenCreate)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
