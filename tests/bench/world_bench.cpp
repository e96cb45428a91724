// One full World step (sheath, composite layout, wall contacts, implicit rod solve, forces) for a
// 0.014" workhorse wire inside a 6 F JL4 guide catheter in pci_standard, the guide engaged in the
// left main and the wire's tip in the mid LAD, at 100, 200, 400 and 800 nodes (uniform spacing set
// so the rod has that many, within 2 %). Targets (one core, median): 200 nodes <= 250 us; 800 nodes <= 4.5x
// the 200-node step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "scenarios.h"
#include "sim/world.h"

namespace {

const std::vector<std::string> kPath = {"right common femoral", "right external iliac", "right common iliac",
                                        "abdominal aorta",      "descending thoracic aorta", "aortic arch",
                                        "ascending aorta",      "aortic root", "left main", "LAD proximal", "LAD mid"};

void BM_WorldStepWireInGuideToLad(benchmark::State& state) {
  static auto anatomy = simtest::ShippedAnatomy("pci_standard");
  const int nodes = static_cast<int>(state.range(0));
  auto created = sim::World::Create(sim::WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  if (!created) {
    state.SkipWithError(created.error().message.c_str());
    return;
  }
  sim::World& world = *created.value();
  if (!world.Insert(0, "guide-6f-jl4") || !world.Insert(1, "wire-014-workhorse")) {
    state.SkipWithError("insert failed");
    return;
  }
  // path length to 30 mm into the mid LAD (the chain's centrelines as PlaceOnPath joins them,
  // measured on the exported pci_standard: the left main starts 684.2 mm along, at the root's
  // centre, and leaves the root's wall 17.5 mm further); the guide stops 5 mm into the left main
  const double to_lad = 0.7436 + 0.030;
  const double depths[3] = {0.6842 + 0.0175 + 0.005, to_lad, 0};
  // the rod refines itself in bends (the arch, the guide's curves) beyond the uniform spacing as
  // it settles: place, settle, count, and shrink the spacing until the settled rod has the
  // nominal count (within 2 %)
  sim::StepInput in;
  sim::StepOutput out;
  double spacing = to_lad / nodes;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const auto placed = world.PlaceOnPath(kPath, depths, spacing);
    if (!placed) {
      state.SkipWithError(placed.error().message.c_str());
      return;
    }
    for (int i = 0; i < 200; ++i) world.Step(in, out);  // settle
    const int have = world.node_count();
    if (std::abs(have - nodes) <= nodes / 50) break;
    spacing *= static_cast<double>(have) / nodes;
  }
  // step with the wire going back and forth 10 mm/s and turning
  int64_t i = 0;
  for (auto _ : state) {
    in.instrument[1].push_velocity = (i / 500) % 2 ? -0.01 : 0.01;
    in.instrument[1].roll_rate = 2.0;
    world.Step(in, out);
    ++i;
  }
  state.counters["nodes"] = out.nodes;
  state.counters["contacts"] = out.contacts;
}
BENCHMARK(BM_WorldStepWireInGuideToLad)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
