// The procedure stage of one 1 ms step: contrast transport over the whole tree with a bolus in
// it (pci_standard: 1120 cells; neuro_type1_arch: 1616), and the full stage with the fluoroscopy
// pedal down. Target (issue 12): <= 50 us per 1 ms step on one core, aim 10.
#include <benchmark/benchmark.h>

#include <string>

#include "scenarios.h"
#include "sim/procedure.h"
#include "sim/world.h"

namespace {

using namespace sim;

InjectCommand Shot(const Anatomy& a, const char* segment, Real mL, Real rate) {
  InjectCommand c;
  c.start = true;
  c.segment = FindSegment(a.tree(), segment);
  c.s = 5e-3;
  c.volume_mL = mL;
  c.rate_mL_s = rate;
  return c;
}

// a bolus every 3 s (8 mL at 4 mL/s for 2 s), so the tree always holds one in transit
void ContrastBench(benchmark::State& state, const std::string& anatomy, const char* segment, Real severity) {
  auto a = simtest::ShippedAnatomy(anatomy);
  auto made = ContrastModel::Create(a, ContrastDesc{});
  if (!made) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  ContrastModel& m = *made.value();
  if (severity >= 0 && !m.SetLesionSeverity(0, severity)) {
    state.SkipWithError("no lesion 0");
    return;
  }
  const InjectCommand shot = Shot(*a, segment, 8, 4);
  ProcedureEvents ev;
  for (int i = 0; i < 500; ++i) {
    ev.Clear();
    m.Step(1e-3, i == 0 ? shot : InjectCommand{}, ev);
  }
  int k = 500;
  for (auto _ : state) {
    ev.Clear();
    m.Step(1e-3, k % 3000 == 0 ? shot : InjectCommand{}, ev);
    ++k;
  }
  state.counters["cells"] = m.cell_count();
  state.counters["substeps"] = m.substeps();
}

void BM_ContrastPci(benchmark::State& s) { ContrastBench(s, "pci_standard", "left main", -1); }
void BM_ContrastPci90Lad(benchmark::State& s) { ContrastBench(s, "pci_standard:lad_prox_70", "left main", 90); }
void BM_ContrastNeuro(benchmark::State& s) {
  ContrastBench(s, "neuro_type1_arch:mca_bifurcation_aneurysm", "left common carotid", -1);
}

void BM_ProcedureStagePci(benchmark::State& state) {
  auto a = simtest::ShippedAnatomy("pci_standard:lad_prox_70");
  auto made = Procedure::Create(a, ProcedureDesc{});
  if (!made) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  Procedure& p = *made.value();
  ProcedureInput in;
  ProcedureOutput out;
  in.imaging.fluoro = ImagingCommand::Pedal::On;
  in.imaging.pulse_rate = 15;
  in.inject = Shot(*a, "left main", 8, 4);
  p.Step(1e-3, in, out);
  in = ProcedureInput{};
  int k = 1;
  for (auto _ : state) {
    in.inject = k % 3000 == 0 ? Shot(*a, "left main", 8, 4) : InjectCommand{};
    p.Step(1e-3, in, out);
    ++k;
  }
}

// no contrast anywhere (before the first injection: every physics-only run)
void BM_ContrastPciIdle(benchmark::State& state) {
  auto a = simtest::ShippedAnatomy("pci_standard");
  auto made = ContrastModel::Create(a, ContrastDesc{});
  if (!made) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  ContrastModel& m = *made.value();
  ProcedureEvents ev;
  for (auto _ : state) {
    ev.Clear();
    m.Step(1e-3, InjectCommand{}, ev);
  }
  state.counters["substeps"] = m.substeps();
}

// The whole World step with balloons and stents (issue 12): a guide in the left main, the wire
// in the distal LAD and a 3.0 x 18 mm stent on the 70 % lesion, still (range 0), its balloon
// held at 14 atm (1) or the stent deployed and the balloon down (2): the therapy's per-step
// cost is the balloon ramp and the treated lumen's zones in every contact query.
void BM_WorldStepStent(benchmark::State& state) {
  auto a = simtest::ShippedAnatomy("pci_standard:lad_prox_70");
  auto made = World::Create(WorldDesc{}, a, &simtest::ShippedCatalog());
  if (!made) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  World& w = *made.value();
  if (!w.Insert(0, "guide-6f-jl4") || !w.Insert(1, "stent-30x18") || !w.Insert(2, "wire-014-workhorse") ||
      !w.PlaceTo(0, "left main", 7e-3) || !w.PlaceTo(1, "LAD proximal", 30e-3) || !w.PlaceTo(2, "LAD distal", 10e-3)) {
    state.SkipWithError("placing failed");
    return;
  }
  StepInput in;
  StepOutput out;
  for (int i = 0; i < 200; ++i) (void)w.Step(in, out);
  if (state.range(0) >= 1) {
    in.procedure.therapy_slot = 1;
    in.procedure.inflate = true;
    in.procedure.inflate_atm = 14;
    in.procedure.inflate_s = 0.2;
    (void)w.Step(in, out);
    in = StepInput{};
    for (int i = 0; i < 300; ++i) (void)w.Step(in, out);
  }
  if (state.range(0) >= 2) {
    in.procedure.therapy_slot = 1;
    in.procedure.deflate = true;
    (void)w.Step(in, out);
    in = StepInput{};
    for (int i = 0; i < 100; ++i) (void)w.Step(in, out);
  }
  for (auto _ : state) (void)w.Step(in, out);
  state.counters["nodes"] = out.nodes;
  state.counters["zones"] = w.procedure().therapy().zone_count;
}

}  // namespace

BENCHMARK(BM_WorldStepStent)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastPciIdle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastPci)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastPci90Lad)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastNeuro)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProcedureStagePci)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
