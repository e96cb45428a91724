// Lumen query cost per point in the coronary tree of pci_standard (analytic tree lumen): 200
// points along a wire near the wall, the wire advancing 0.05 mm between queries (as at 1 kHz at
// 50 mm/s), each point with its own LumenCache. Target: median <= 1 us per point.
#include <benchmark/benchmark.h>

#include <vector>

#include "scenarios.h"

namespace {

void BM_TreeLumenNearWall(benchmark::State& state) {
  static auto anatomy = simtest::ShippedAnatomy("pci_standard");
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
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.counters["time_per_point"] =
      benchmark::Counter(double(state.iterations()) * kPoints, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TreeLumenNearWall)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
