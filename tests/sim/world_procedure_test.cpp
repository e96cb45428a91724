// The procedure stage inside the World (issue 12): injections out of an instrument's tip through
// StepInput, the contrast limit's events, fluoroscopy accounting, snapshot / restore and the
// rollback with a bolus in the tree, and bad procedure input refused with nothing changed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenarios.h"
#include "sim/world.h"

using namespace sim;

namespace {

std::unique_ptr<World> GuideInLeftMain(const WorldDesc& desc = WorldDesc{}) {
  auto w = World::Create(desc, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  EXPECT_TRUE(w) << w.error().message;
  EXPECT_EQ(simtest::PlaceWireInGuideToLad(*w.value(), 0), "");
  return std::move(w.value());
}

StepInput Inject(int slot, Real mL, Real rate) {
  StepInput in;
  in.procedure.inject = true;
  in.procedure.inject_slot = slot;
  in.procedure.inject_mL = mL;
  in.procedure.inject_rate_mL_s = rate;
  return in;
}

int Seg(const World& w, const char* name) { return FindSegment(w.anatomy().tree(), name); }

// steps `n` times with nothing commanded; counts the events of `kind`
int StepIdle(World& w, int n, EventKind kind = EventKind::Blocked, StepOutput* last = nullptr) {
  StepInput in;
  StepOutput out;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(w.Step(in, out), StepStatus::Ok);
    for (int e = 0; e < out.event_count; ++e) count += out.events[e].kind == kind;
  }
  if (last) *last = out;
  return count;
}

}  // namespace

// An injection out of the engaged guide (slot 0, its tip in the left main) fills the LAD and the
// LCx, proximal before distal, and the output carries the injection's events and totals.
TEST(WorldProcedure, InjectionFromTheEngagedGuideFillsTheLad) {
  auto w = GuideInLeftMain();
  ASSERT_EQ(w->instrument(0).tip_segment, Seg(*w, "left main"));
  StepOutput out;
  ASSERT_EQ(w->Step(Inject(0, 8, 4), out), StepStatus::Ok);
  int started = 0;
  for (int e = 0; e < out.event_count; ++e)
    if (out.events[e].kind == EventKind::InjectionStarted) {
      ++started;
      EXPECT_EQ(out.events[e].instrument, 0);
      EXPECT_EQ(out.events[e].segment, Seg(*w, "left main"));
      EXPECT_EQ(out.events[e].value, 8);
    }
  EXPECT_EQ(started, 1);
  EXPECT_TRUE(out.procedure.injecting);
  EXPECT_EQ(StepIdle(*w, 3000, EventKind::InjectionEnded, &out), 1);
  EXPECT_NEAR(out.procedure.contrast_mL, 8, 1e-6);
  EXPECT_EQ(out.procedure.injections, 1);
  EXPECT_FALSE(out.procedure.injecting);
  const ContrastState& c = w->procedure().contrast().state();
  ASSERT_EQ(c.injections, 1);
  EXPECT_TRUE(c.log[0].engaged);
  const int nseg = static_cast<int>(w->anatomy().tree().segments.size());
  auto first = [&](const char* seg) { return c.first_opacified[Seg(*w, seg)]; };
  ASSERT_EQ(c.first_opacified.size() % nseg, 0u);
  for (const char* s : {"LAD proximal", "LAD mid", "LAD distal", "LCx proximal"}) EXPECT_GE(first(s), 0) << s;
  EXPECT_LT(first("LAD proximal"), first("LAD mid"));
  EXPECT_LT(first("LAD mid"), first("LAD distal"));
  // the right coronary is not injected (at most the root's faint reflux, later)
  const int rca = Seg(*w, "RCA proximal");
  if (rca >= 0 && c.first_opacified[rca] >= 0) EXPECT_GT(c.first_opacified[rca], first("LAD distal"));
}

// The volume limit through the World: ContrastWarning once 80 % is delivered, ContrastLimit at
// 100 % (the injection crossing it is cut there), and the next injection refused with its reason.
TEST(WorldProcedure, VolumeLimitWarnsAt80AndRefusesAt100) {
  WorldDesc desc;
  desc.procedure.contrast.volume_limit_mL = 20;
  auto w = GuideInLeftMain(desc);
  StepOutput out;
  ASSERT_EQ(w->Step(Inject(0, 8, 8), out), StepStatus::Ok);  // 8 mL: 40 %
  EXPECT_EQ(StepIdle(*w, 1500, EventKind::ContrastWarning), 0);
  ASSERT_EQ(w->Step(Inject(0, 8, 8), out), StepStatus::Ok);  // 16 mL: 80 %
  EXPECT_EQ(StepIdle(*w, 1500, EventKind::ContrastWarning), 1);
  EXPECT_NEAR(w->procedure().contrast().state().total_mL, 16, 1e-6);
  ASSERT_EQ(w->Step(Inject(0, 8, 8), out), StepStatus::Ok);  // would be 24: cut at 20
  EXPECT_EQ(StepIdle(*w, 1500, EventKind::ContrastLimit, &out), 1);
  EXPECT_NEAR(out.procedure.contrast_mL, 20, 1e-6);
  EXPECT_EQ(out.procedure.contrast_limit_mL, 20);
  EXPECT_TRUE(w->procedure().contrast().state().log[2].cut_by_limit);
  // refused: an event, not bad input; nothing more is delivered
  ASSERT_EQ(w->Step(Inject(0, 2, 4), out), StepStatus::Ok);
  int refused = 0;
  for (int e = 0; e < out.event_count; ++e)
    if (out.events[e].kind == EventKind::InjectionRefused) {
      ++refused;
      EXPECT_EQ(out.events[e].value, 2);
      EXPECT_NE(std::string(out.events[e].detail).find("limit"), std::string::npos) << out.events[e].detail;
    }
  EXPECT_EQ(refused, 1);
  StepIdle(*w, 500, EventKind::Blocked, &out);
  EXPECT_NEAR(out.procedure.contrast_mL, 20, 1e-6);
  EXPECT_EQ(out.procedure.injections, 3);
}

// The MACD from the patient: 5 x 70 kg / 1.4 mg/dL = 250 mL; a smaller set limit wins.
TEST(WorldProcedure, PatientGivesTheMacdLimit) {
  WorldDesc desc;
  desc.patient_weight_kg = 70;
  desc.creatinine_mg_dL = 1.4;
  auto w = World::Create(desc, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_NEAR(w.value()->procedure().contrast().state().volume_limit_mL, 250, 1e-9);
  desc.procedure.contrast.volume_limit_mL = 100;
  auto w2 = World::Create(desc, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  ASSERT_TRUE(w2);
  EXPECT_NEAR(w2.value()->procedure().contrast().state().volume_limit_mL, 100, 1e-9);
  desc.creatinine_mg_dL = 0;  // one without the other
  auto bad = World::Create(desc, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("creatinine_mg_dL"), std::string::npos) << bad.error().message;
}

// Fluoroscopy time, cine runs and the C-arm through StepInput; exact step accounting.
TEST(WorldProcedure, FluoroscopyCineAndCarmAccumulate) {
  auto w = GuideInLeftMain();
  StepInput in;
  StepOutput out;
  in.procedure.fluoro = ProcedureCommand::Pedal::On;
  in.procedure.pulse_rate = 15;
  in.procedure.carm = true;
  in.procedure.lao_deg = 30;
  in.procedure.cra_deg = -20;
  ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  StepIdle(*w, 1999, EventKind::Blocked, &out);
  EXPECT_NEAR(out.procedure.fluoro_s, 2.0, 1e-9);
  EXPECT_TRUE(out.procedure.fluoro_on);
  EXPECT_EQ(out.procedure.lao_deg, 30);
  EXPECT_EQ(out.procedure.cra_deg, -20);
  EXPECT_GT(out.procedure.air_kerma_mGy, 0);
  EXPECT_GT(out.procedure.dap_Gy_cm2, 0);
  in = StepInput{};
  in.procedure.fluoro = ProcedureCommand::Pedal::Off;
  in.procedure.cine = true;
  in.procedure.cine_s = 1;
  in.procedure.cine_fps = 15;
  ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  EXPECT_EQ(StepIdle(*w, 1500, EventKind::CineEnded, &out), 1);
  EXPECT_NEAR(out.procedure.fluoro_s, 2.0, 1e-9);
  EXPECT_EQ(out.procedure.cine_runs, 1);
  EXPECT_EQ(out.procedure.cine_frames, 15);
}

// A snapshot taken with a bolus in the tree, restored, gives the same run bit for bit, and the
// state hash covers the contrast (a different bolus, a different hash).
TEST(WorldProcedure, SnapshotRestoreWithABolusGivesTheSameRun) {
  auto w = GuideInLeftMain();
  StepOutput out;
  const uint64_t before_injection = w->StateHash();
  ASSERT_EQ(w->Step(Inject(0, 6, 3), out), StepStatus::Ok);
  StepIdle(*w, 400);
  EXPECT_NE(w->StateHash(), before_injection);
  const WorldSnapshot snap = w->Snapshot();
  const uint64_t at_snap = w->StateHash();
  StepInput in;
  in.instrument[1].push_velocity = 0.005;
  for (int i = 0; i < 800; ++i) ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  const uint64_t end = w->StateHash();
  const Real mL = w->procedure().contrast().state().total_mL;
  const Real lad = w->procedure().contrast().FractionAt(Seg(*w, "LAD mid"), 10e-3);
  ASSERT_TRUE(w->Restore(snap));
  EXPECT_EQ(w->StateHash(), at_snap);
  for (int i = 0; i < 800; ++i) ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  EXPECT_EQ(w->StateHash(), end);
  EXPECT_EQ(w->procedure().contrast().state().total_mL, mL);
  EXPECT_EQ(w->procedure().contrast().FractionAt(Seg(*w, "LAD mid"), 10e-3), lad);
  EXPECT_GT(lad, 0);
}

// Bad procedure input is refused before anything changes: negative, zero or non-finite volume
// or rate, a rate above the injector's, no slot or an empty one, a pulse or frame rate not
// offered, a C-arm angle past its travel.
TEST(WorldProcedure, BadProcedureInputChangesNothing) {
  auto w = GuideInLeftMain();
  StepOutput out;
  StepIdle(*w, 10);
  const uint64_t h = w->StateHash();
  const Real t = w->time();
  std::vector<StepInput> bad = {Inject(0, -8, 4), Inject(0, 0, 4), Inject(0, std::nan(""), 4),
                                Inject(0, INFINITY, 4), Inject(0, 8, -1), Inject(0, 8, 0),
                                Inject(0, 8, 1000), Inject(-1, 8, 4), Inject(3, 8, 4),
                                Inject(2, 8, 4)};  // slot 2 is empty
  StepInput pulse;
  pulse.procedure.fluoro = ProcedureCommand::Pedal::On;
  pulse.procedure.pulse_rate = 10;
  bad.push_back(pulse);
  StepInput carm;
  carm.procedure.carm = true;
  carm.procedure.cra_deg = 80;
  bad.push_back(carm);
  StepInput cine;
  cine.procedure.cine = true;
  cine.procedure.cine_fps = 24;
  bad.push_back(cine);
  for (size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(w->Step(bad[i], out), StepStatus::BadInput) << "case " << i;
    EXPECT_EQ(out.event_count, 0) << "case " << i;
    EXPECT_EQ(out.time, t);
    EXPECT_EQ(w->StateHash(), h) << "case " << i;
  }
  EXPECT_EQ(w->procedure().contrast().state().injections, 0);
  EXPECT_EQ(w->time(), t);
}

// A rupture makes the contrast leak there: the World adds a perforation at the tip, and the next
// injection leaves a stain. (Walls made weak, 0.01 mN, so that the wire's tip ruptures one.)
TEST(WorldProcedure, RuptureAddsAPerforationThatStains) {
  VesselTreeDesc tree = simtest::ShippedAnatomy("pci_standard")->tree();
  for (SegmentDesc& s : tree.segments) {
    s.rupture_force_N = 1e-5;
    s.warning_force_N = 0.5e-5;
  }
  auto anatomy = Anatomy::Build(tree);
  ASSERT_TRUE(anatomy) << anatomy.error().message;
  auto made = World::Create(WorldDesc{}, anatomy.value(), &simtest::ShippedCatalog());
  ASSERT_TRUE(made);
  World& w = *made.value();
  ASSERT_EQ(simtest::PlaceWireInGuideToLad(w, 0), "");
  StepInput in;
  StepOutput out;
  in.instrument[1].push_velocity = 0.02;
  const ContrastState& c = w.procedure().contrast().state();
  const int before = c.perforations;  // the settle may already have torn one
  int ruptures = 0, segment = -1;
  for (int i = 0; i < 3000 && ruptures == 0; ++i) {
    ASSERT_NE(w.Step(in, out), StepStatus::BadInput);
    for (int e = 0; e < out.event_count; ++e)
      if (out.events[e].kind == EventKind::Rupture) {
        ++ruptures;
        segment = out.events[e].segment;
      }
  }
  ASSERT_EQ(ruptures, 1) << "the weak wall did not rupture";
  ASSERT_EQ(c.perforations, before + 1);
  EXPECT_EQ(c.perforation_segment[before], segment);
  auto stain = [&] {
    Real v = 0;
    for (int k = 0; k < c.perforations; ++k) v += c.stain_mL[k];
    return v;
  };
  EXPECT_EQ(stain(), 0);  // nothing injected yet
  ASSERT_EQ(w.Step(Inject(0, 8, 4), out), StepStatus::Ok);
  in.instrument[1].push_velocity = 0;
  for (int i = 0; i < 3000; ++i) ASSERT_NE(w.Step(in, out), StepStatus::BadInput);
  const Real first = stain();
  EXPECT_GT(first, 0);
  ASSERT_EQ(w.Step(Inject(0, 8, 4), out), StepStatus::Ok);
  for (int i = 0; i < 3000; ++i) ASSERT_NE(w.Step(in, out), StepStatus::BadInput);
  EXPECT_GT(stain(), first);  // it grows with each injection
}
