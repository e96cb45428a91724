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

void BM_WorldStepWireInGuideToLad(benchmark::State& state) {
  static auto anatomy = simtest::ShippedAnatomy("pci_standard");
  auto created = sim::World::Create(sim::WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  if (!created) {
    state.SkipWithError(created.error().message.c_str());
    return;
  }
  sim::World& world = *created.value();
  const std::string placed = simtest::PlaceWireInGuideToLad(world, static_cast<int>(state.range(0)));
  if (!placed.empty()) {
    state.SkipWithError(placed.c_str());
    return;
  }
  sim::StepInput in;
  sim::StepOutput out;
  // step with the wire going back and forth 10 mm/s and turning
  int64_t i = 0;
  for (auto _ : state) {
    simtest::WireInGuideHands(i, in);
    if (world.Step(in, out) != sim::StepStatus::Ok) {
      state.SkipWithError("the step failed");
      break;
    }
    ++i;
  }
  state.counters["nodes"] = out.nodes;
  state.counters["contacts"] = out.contacts;
  // how smooth the motion is (after timing, 500 more steps of the same input): the mean change
  // of a node's displacement from one step to the next (unit: mm). A steady push or roll moves
  // the nodes smoothly (about 0); an unconverged solve on the wall shows as a jitter
  const simtest::Motion m = simtest::MeasureMotion(
      world, 500,
      [&](int, sim::StepInput& hand) { simtest::WireInGuideHands(i++, hand); },
      out);
  state.counters["jitter_mm"] = 1e3 * m.jerk;
}
BENCHMARK(BM_WorldStepWireInGuideToLad)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
