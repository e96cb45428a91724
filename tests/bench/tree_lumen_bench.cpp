// Cost of the analytic tree lumen (sim/src/anatomy/tree_lumen.cpp) with a generated tree and with
// a densely sampled copy of it, as an imported CT centreline would be.
//
// BM_TreeLumenNearWall: lumen query cost per point in the coronary tree of pci_standard: 200
// points along a wire near the wall, the wire advancing 0.05 mm between queries (as at 1 kHz at
// 50 mm/s), each point with its own LumenCache. Target: median <= 1 us per point. `dense` is the
// same tree exported through the anatomy API with every centreline piece split so the tree has
// about 1e6 points (simtest::Densify: the same lumen); its query must cost what the generated
// tree's does (the lumen is simplified where densely sampled when it is built, see kDenseGap in
// tree_lumen.h, and its primitives are indexed by a BVH). `primitives` counts the lumen's.
//
// BM_TreeLumenUncached: the same points queried without a cache (every query a full search).
//
// BM_DenseAnatomyLoad: parsing the 1e6-point anatomy's JSON and compiling it (Anatomy::Build).
//
// BM_WorldStepDense: world_bench's step (a wire in a JL4 guide to the mid LAD, 200 nodes) in
// the generated tree, in a copy at a CT pipeline's density (ct_0_1mm: one point per ~0.1 mm)
// and in its 1e6-point copy (one point per ~2 um), in the same run.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "anatomy/tree_lumen.h"
#include "dense_tree.h"
#include "scenarios.h"
#include "sim/world.h"

namespace {

constexpr size_t kDensePoints = 1000000;

const sim::VesselTreeDesc& PciTree() {
  static const sim::VesselTreeDesc tree = simtest::ShippedAnatomy("pci_standard")->tree();
  return tree;
}

// the 1e6-point file's text, as the anatomy API writes it
const std::string& DenseJson() {
  static const std::string text =
      sim::AnatomyToJson(simtest::Densify(PciTree(), simtest::PartsFor(PciTree(), kDensePoints)));
  return text;
}

std::shared_ptr<const sim::Anatomy> LoadDense() {
  auto tree = sim::ParseAnatomyJson(DenseJson(), "dense pci_standard");
  if (!tree) {
    std::fprintf(stderr, "%s\n", tree.error().message.c_str());
    std::abort();
  }
  auto anatomy = sim::Anatomy::Build(tree.value());
  if (!anatomy) {
    std::fprintf(stderr, "%s\n", anatomy.error().message.c_str());
    std::abort();
  }
  return anatomy.value();
}

std::shared_ptr<const sim::Anatomy> Generated() {
  static auto a = simtest::ShippedAnatomy("pci_standard");
  return a;
}
std::shared_ptr<const sim::Anatomy> Dense() {
  static auto a = LoadDense();
  return a;
}
// a CT pipeline's density: every piece split in 16, one point per ~0.1 mm (about 19 000 points)
std::shared_ptr<const sim::Anatomy> Ct() {
  static auto a = sim::Anatomy::Build(simtest::Densify(PciTree(), 16)).value();
  return a;
}

double Primitives(const sim::Anatomy& anatomy) {
  const auto* t = dynamic_cast<const sim::TreeLumen*>(&anatomy.lumen());
  return t ? double(t->primitives().size()) : 0;
}

void SetCounters(benchmark::State& state, const sim::Anatomy& anatomy, int per_iteration) {
  state.SetItemsProcessed(state.iterations() * per_iteration);
  state.counters["primitives"] = Primitives(anatomy);
  state.counters["points"] = double(simtest::CountPoints(anatomy.tree()));
  state.counters["time_per_query"] = benchmark::Counter(double(state.iterations()) * per_iteration,
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_TreeLumenNearWall(benchmark::State& state, std::shared_ptr<const sim::Anatomy> (*make)()) {
  const auto anatomy = make();
  const simtest::WallPath path(*anatomy, simtest::LadChain(), 0.85);
  if (!path.ok()) {
    state.SkipWithError("pci_standard has no left main -> LAD chain");
    return;
  }
  constexpr int kPoints = 200;
  const double spacing = 0.5e-3;
  std::vector<sim::LumenCache> caches(kPoints);
  double advance = 0, sink = 0;
  const double span = path.length() - kPoints * spacing;
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      const sim::LumenSample q = anatomy->lumen().Query(path.At(advance + i * spacing), &caches[i]);
      sink += q.distance;
    }
    advance += 0.05e-3;
    if (advance > span) advance = 0;
  }
  benchmark::DoNotOptimize(sink);
  SetCounters(state, *anatomy, kPoints);
}
BENCHMARK_CAPTURE(BM_TreeLumenNearWall, generated, Generated)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TreeLumenNearWall, ct_0_1mm, Ct)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TreeLumenNearWall, dense, Dense)->Unit(benchmark::kMicrosecond);

void BM_TreeLumenUncached(benchmark::State& state, std::shared_ptr<const sim::Anatomy> (*make)()) {
  const auto anatomy = make();
  const simtest::WallPath path(*anatomy, simtest::LadChain(), 0.85);
  if (!path.ok()) {
    state.SkipWithError("pci_standard has no left main -> LAD chain");
    return;
  }
  constexpr int kPoints = 200;
  const double spacing = 0.5e-3;
  double advance = 0, sink = 0;
  const double span = path.length() - kPoints * spacing;
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) sink += anatomy->lumen().Query(path.At(advance + i * spacing), nullptr).distance;
    advance += 0.05e-3;
    if (advance > span) advance = 0;
  }
  benchmark::DoNotOptimize(sink);
  SetCounters(state, *anatomy, kPoints);
}
BENCHMARK_CAPTURE(BM_TreeLumenUncached, generated, Generated)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TreeLumenUncached, dense, Dense)->Unit(benchmark::kMicrosecond);

void BM_DenseAnatomyLoad(benchmark::State& state) {
  const std::string& text = DenseJson();
  double parse_s = 0, build_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto tree = sim::ParseAnatomyJson(text, "dense pci_standard");
    const auto t1 = std::chrono::steady_clock::now();
    auto anatomy = sim::Anatomy::Build(tree.value());
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(anatomy);
    parse_s += std::chrono::duration<double>(t1 - t0).count();
    build_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["points"] = double(simtest::CountPoints(Dense()->tree()));
  state.counters["primitives"] = Primitives(*Dense());
  state.counters["json_MB"] = text.size() / 1e6;
  state.counters["parse_s"] = parse_s / state.iterations();
  state.counters["build_s"] = build_s / state.iterations();
}
BENCHMARK(BM_DenseAnatomyLoad)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_WorldStepDense(benchmark::State& state, std::shared_ptr<const sim::Anatomy> (*make)()) {
  auto created = sim::World::Create(sim::WorldDesc{}, make(), &simtest::ShippedCatalog());
  if (!created) {
    state.SkipWithError(created.error().message.c_str());
    return;
  }
  sim::World& world = *created.value();
  const std::string placed = simtest::PlaceWireInGuideToLad(world, 200);
  if (!placed.empty()) {
    state.SkipWithError(placed.c_str());
    return;
  }
  sim::StepInput in;
  sim::StepOutput out;
  // world_bench's hands: the wire going back and forth 10 mm/s and turning
  int64_t i = 0;
  for (auto _ : state) {
    simtest::WireInGuideHands(i, in);
    benchmark::DoNotOptimize(world.Step(in, out));
    ++i;
  }
  state.counters["nodes"] = out.nodes;
  state.counters["contacts"] = out.contacts;
  state.counters["points"] = double(simtest::CountPoints(make()->tree()));
  state.counters["primitives"] = Primitives(*make());
}
BENCHMARK_CAPTURE(BM_WorldStepDense, generated, Generated)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldStepDense, ct_0_1mm, Ct)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldStepDense, dense, Dense)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
