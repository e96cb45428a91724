// One implicit rod step in free space with ~10 contacts, at 100, 200, 400, 800 nodes (the rod
// solve alone: stretch, bend, twist, contact + friction, banded Newton). The full World step adds
// insertion, layout and contact detection on top; target for the full step: 200 nodes <= 250 us,
// 800 nodes <= 4.5x the 200-node time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sim/device.h"
#include "device/rod.h"

namespace {

using namespace sim;

// a 0.035" wire body with a J tip, uniform spacing so the node count is exact
class WireSection final : public SectionSource {
 public:
  SectionProps At(Real s) const override {
    SectionProps p;
    p.ei = s < 0.03 ? 3e-6 + 287e-6 * s / 0.03 : 290e-6;
    p.gj = p.ei / 1.33;
    p.ea = 5.9e3;
    p.mass_per_length = 4e-3;
    p.radius = 0.445e-3;
    p.mu = 0.05;
    if (s < 3 * kPi * 1e-3) p.kappa1 = 1 / 3e-3;  // 3 mm J
    return p;
  }
};

void BM_RodStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RodParams p;
  p.max_nodes = n + 16;
  p.spacing_tip = p.spacing_max = 2e-3;
  p.spacing_growth = 0;
  p.max_turn_per_edge = 1.0;  // keep the spacing uniform through the J
  auto made = Rod::Create(p);
  if (!made.ok()) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  Rod rod = std::move(made.value());
  const WireSection src;
  RodBoundary b;
  b.direction = Vec3{1, 0, 0};
  b.insertion = (n - 1) * 2e-3;
  if (!rod.Build(src, 0, b).ok()) {
    state.SkipWithError("build failed");
    return;
  }
  // ten contacts spread along the rod against fixed walls on alternating sides that the straight
  // rod would penetrate by 0.05 mm (a wire pressed between the walls of a tortuous tube)
  std::vector<RodContact> cs(10);
  std::vector<Real> wall(10);
  for (int c = 0; c < 10; ++c) {
    const int i = (c + 1) * rod.node_count() / 12;
    const Real side = (c % 2) ? 1.0 : -1.0;
    wall[c] = rod.position(i).y - side * (0.445e-3 - 0.05e-3);  // wall plane y, normal side * y
  }
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (int c = 0; c < 10; ++c) {
      const Real side = (c % 2) ? 1.0 : -1.0;
      cs[c].node = (c + 1) * rod.node_count() / 12;
      cs[c].normal = Vec3{0, side, 0};
      cs[c].gap = side * (rod.position(cs[c].node).y - wall[c]) - 0.445e-3;
      cs[c].mu = 0.05;
    }
    RodBoundary bb = rod.boundary();
    bb.roll = 0.01 * k;
    bb.insertion = b.insertion + 1e-5 * std::abs(k % 200 - 100);  // 10 mm/s back and forth
    rod.SetBoundary(bb);
    ++k;
    state.ResumeTiming();
    RodStepReport rep = rod.Step(src, cs.data(), 10);
    benchmark::DoNotOptimize(rep);
  }
  state.counters["nodes"] = rod.node_count();
}

// composite layout refresh: a 0.014" wire inside a microcatheter, 800 nodes, all properties
// re-read (what the World pays when it refreshes the whole coaxial stack in one step)
void BM_CompositeRefresh(benchmark::State& state) {
  static DeviceDesc wire, micro;
  wire.id = "w";
  wire.outer_diameter_mm = 0.36;
  wire.length_mm = 2000;
  wire.sections = {StiffnessSection{0, 300, 0.1, 60}, StiffnessSection{300, 2000, 60, 60}};
  micro.id = "m";
  micro.outer_diameter_mm = 0.8;
  micro.inner_diameter_mm = 0.53;
  micro.length_mm = 2000;
  micro.sections = {StiffnessSection{0, 150, 1, 3}, StiffnessSection{150, 2000, 3, 30}};
  micro.tip.arcs = {TipArc{5, 15, 90, 0}};
  CoaxialLayer layers[2];
  layers[0].device = &micro;
  layers[1].device = &wire;
  layers[1].tip_u = 0.02;
  const CompositeSectionSource comp(layers, 2);
  RodParams p;
  p.max_nodes = 816;
  p.spacing_tip = p.spacing_max = 2e-3;
  p.spacing_growth = 0;
  Rod rod = std::move(Rod::Create(p).value());
  RodBoundary b;
  b.insertion = 799 * 2e-3;
  if (!rod.Build(comp, 0, b).ok()) {
    state.SkipWithError("build failed");
    return;
  }
  const bool ranged = state.range(0) != 0;
  for (auto _ : state) {
    if (ranged) rod.RefreshProperties(comp, 0.015, 0.025);  // around the wire tip only
    else rod.RefreshProperties(comp);
    benchmark::ClobberMemory();
  }
  state.counters["nodes"] = rod.node_count();
}

}  // namespace

BENCHMARK(BM_CompositeRefresh)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RodStep)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
