// The simulation step allocates nothing after creation (DESIGN.md): global operator new is
// counted (tests/support/alloc_counter.h) in this executable of its own, and stepping a World with two coaxial instruments
// through pushes, pulls, rolls, contact, resampling and changes of the lead, with injections,
// fluoroscopy, a cine run and a C-arm move, must not call it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "alloc_counter.h"
#include "scenarios.h"
#include "sim/world.h"


using namespace sim;

// The step, a snapshot into one that holds a state and a restore allocate nothing.
TEST(StepAllocations, WorldStepAllocatesNothing) {
  auto anatomy = simtest::ShippedAnatomy("pci_standard");
  auto created = World::Create(WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  ASSERT_TRUE(w.Insert(0, "cath-5f-jr4"));
  ASSERT_TRUE(w.Insert(1, "wire-035-angled-hydro"));
  StepInput in;
  StepOutput out;
  // warm up: the rod is built on the first steps with length (Build reuses reserved buffers)
  in.instrument[1].push_velocity = 0.04;
  for (int i = 0; i < 200; ++i) ASSERT_EQ(w.Step(in, out), StepStatus::Ok);
  WorldSnapshot snap = w.Snapshot();  // the real-time loop publishes one per frame
  const long before = simtest::Allocations();
  int leads = 0, injections = 0, refused = 0;
  bool wire_led = true;
  for (int i = 0; i < 6000; ++i) {
    // the wire and the catheter take turns leading; both roll
    const bool wire_phase = (i / 1500) % 2 == 0;
    in.instrument[1].push_velocity = wire_phase ? 0.04 : -0.01;
    in.instrument[0].push_velocity = wire_phase ? 0.0 : 0.05;
    in.instrument[0].roll_rate = 2.0 * std::sin(i * 0.01);
    in.instrument[1].roll_rate = 6.0;
    // the procedure: injections (one refused while another runs), fluoroscopy, cine, C-arm
    in.procedure = ProcedureCommand{};
    // through the catheter once it is in (a wire has no lumen to inject through)
    if ((i % 1000 == 700 || i % 1000 == 800) && w.instrument(0).depth > 0) {
      in.procedure.inject = true;
      in.procedure.inject_slot = 0;
      in.procedure.inject_mL = 3;
      in.procedure.inject_rate_mL_s = 6;
    }
    if (i == 100) in.procedure.fluoro = ProcedureCommand::Pedal::On;
    if (i == 4000) in.procedure.fluoro = ProcedureCommand::Pedal::Off;
    if (i == 4500) {
      in.procedure.cine = true;
      in.procedure.cine_s = 1;
    }
    if (i == 2000) {
      in.procedure.carm = true;
      in.procedure.lao_deg = 30;
      in.procedure.cra_deg = 20;
    }
    ASSERT_EQ(w.Step(in, out), StepStatus::Ok) << i;
    for (int e = 0; e < out.event_count; ++e) {
      injections += out.events[e].kind == EventKind::InjectionStarted;
      refused += out.events[e].kind == EventKind::InjectionRefused;
    }
    if (i % 16 == 0) w.Snapshot(snap);
    if (i == 3000) ASSERT_TRUE(w.Restore(snap));
    if (out.instrument[1].leading != wire_led) {
      wire_led = out.instrument[1].leading;
      ++leads;
    }
  }
  EXPECT_EQ(simtest::Allocations() - before, 0);
  // and the counter counts
  const long probe_before = simtest::Allocations();
  std::vector<int> probe(static_cast<size_t>(out.nodes) + 1);
  EXPECT_EQ(simtest::Allocations() - probe_before, 1);
  EXPECT_EQ(probe.size(), static_cast<size_t>(out.nodes) + 1);
  EXPECT_GT(leads, 0);  // the lead changed hands at least once
  EXPECT_GT(out.contacts, 0);
  EXPECT_GE(injections, 5);
  EXPECT_GE(refused, 5);  // the second command of each pair comes while the first runs
  EXPECT_GT(out.procedure.fluoro_s, 3.0);
  EXPECT_EQ(out.procedure.cine_runs, 1);
}

// Balloons and stents: inflating, deflating (a stent put on the wall, a post-dilation on its
// own balloon), an injection meanwhile, a wire pulled back past them, snapshots and a restore, in
// pci_standard with its 70 % LAD lesion: nothing allocates (the therapy state is fixed size).
TEST(StepAllocations, BalloonsAndStentsAllocateNothing) {
  auto anatomy = simtest::ShippedAnatomy("pci_standard:lad_prox_70");
  auto created = World::Create(WorldDesc{}, anatomy, &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  ASSERT_TRUE(w.Insert(0, "guide-6f-jl4"));
  ASSERT_TRUE(w.Insert(1, "stent-30x18"));
  ASSERT_TRUE(w.Insert(2, "wire-014-workhorse"));
  ASSERT_TRUE(w.PlaceTo(0, "left main", 5e-3));
  ASSERT_TRUE(w.PlaceTo(1, "LAD proximal", 30e-3));
  ASSERT_TRUE(w.PlaceTo(2, "LAD distal", 10e-3));
  StepInput in;
  StepOutput out;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(w.Step(in, out), StepStatus::Ok);
  WorldSnapshot snap = w.Snapshot();
  const long before = simtest::Allocations();
  int deployed = 0, deflated = 0;
  for (int i = 0; i < 6000; ++i) {
    in = StepInput{};
    ProcedureCommand& p = in.procedure;
    p.therapy_slot = 1;
    if (i == 10 || i == 2500) {
      p.inflate = true;
      p.inflate_atm = i == 10 ? 12 : 16;
      p.inflate_s = 0.5;
    }
    if (i == 1500 || i == 3500) {
      p.deflate = true;
      p.deflate_s = 0.3;
    }
    if (i == 300) {  // an injection while the balloon is up
      p.inject = true;
      p.inject_slot = 0;
      p.inject_mL = 3;
      p.inject_rate_mL_s = 3;
    }
    if (i > 4000) in.instrument[2].push_velocity = -0.03;  // the wire back past the stent
    ASSERT_EQ(w.Step(in, out), StepStatus::Ok) << i;
    for (int e = 0; e < out.event_count; ++e) {
      deployed += out.events[e].kind == EventKind::StentDeployed;
      deflated += out.events[e].kind == EventKind::BalloonDeflated;
    }
    if (i % 16 == 0) w.Snapshot(snap);
  }
  ASSERT_TRUE(w.Restore(snap));
  EXPECT_EQ(simtest::Allocations() - before, 0);
  EXPECT_EQ(deployed, 1);
  EXPECT_EQ(deflated, 2);
  EXPECT_EQ(w.procedure().stents().size(), 1u);
}
