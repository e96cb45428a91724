// The procedure stage of one 1 ms step: contrast transport over the whole tree with a bolus in
// it (pci_standard: 1120 cells; neuro_type1_arch: 1616), and the full stage with the fluoroscopy
// pedal down. Target (issue 12): <= 50 us per 1 ms step on one core, aim 10.
#include <benchmark/benchmark.h>

#include <string>

#include "scenarios.h"
#include "sim/procedure.h"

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

}  // namespace

BENCHMARK(BM_ContrastPciIdle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastPci)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastPci90Lad)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContrastNeuro)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProcedureStagePci)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
