// World: coaxial insertion rules, determinism, walls that hold, closed tips, vessels too small.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scenarios.h"
#include "sim/rng.h"
#include "sim/world.h"

using namespace sim;

namespace {

std::unique_ptr<World> MakeWorld(std::shared_ptr<const Anatomy> a) {
  auto w = World::Create(WorldDesc{}, std::move(a), &simtest::ShippedCatalog());
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  return std::move(w.value());
}

// a straight 3 mm tube that narrows to 0.6 mm radius between 40 and 60 mm
VesselTreeDesc NarrowingTube() {
  VesselTreeDesc t;
  t.name = "narrowing";
  SegmentDesc s;
  s.name = "tube";
  for (int i = 0; i <= 100; ++i) {
    const double z = i;
    const double r = z < 40 ? 3.0 : (z < 60 ? 3.0 - 2.4 * (z - 40) / 20 : 0.6);
    s.points.push_back({{0, 0, z}, r});
  }
  // walls that do not tear, so that only the fit stops the instrument
  s.rupture_force_N = 1e4;
  s.warning_force_N = 5e3;
  t.segments = {s};
  return t;
}

}  // namespace

TEST(World, InsertRefusesWhatDoesNotNest) {
  auto w = MakeWorld(simtest::ShippedAnatomy("pci_standard"));
  ASSERT_TRUE(w->Insert(0, "cath-5f-jl4"));
  ASSERT_TRUE(w->Insert(1, "wire-035-j-hydro"));  // 0.89 mm wire in a 5 F catheter's lumen
  const Status two_wires = w->Insert(2, "wire-014-workhorse");
  ASSERT_FALSE(two_wires);
  EXPECT_NE(two_wires.error().message.find("does not fit inside 'wire-035-j-hydro'"), std::string::npos)
      << two_wires.error().message;
  EXPECT_NE(w->Insert(1, "wire-014-workhorse").error().message.find("already holds"), std::string::npos);
  EXPECT_NE(w->Insert(2, "no-such-device").error().message.find("no device 'no-such-device'"), std::string::npos);
  EXPECT_NE(w->Insert(3, "wire-014-workhorse").error().message.find("does not exist"), std::string::npos);
  // an instrument inside the body cannot just vanish
  StepInput in;
  in.instrument[0].push_velocity = 0.05;
  StepOutput out;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  const Status rm = w->Remove(0);
  ASSERT_FALSE(rm);
  EXPECT_NE(rm.error().message.find("withdraw it first"), std::string::npos) << rm.error().message;
  EXPECT_TRUE(w->Remove(1));  // the wire never left the sheath
}

TEST(World, BadInputMovesNothing) {
  auto w = MakeWorld(simtest::ShippedAnatomy("pci_standard"));
  ASSERT_TRUE(w->Insert(0, "wire-035-angled-hydro"));
  StepInput in;
  StepOutput out;
  in.instrument[0].push_velocity = 0.05;
  for (int i = 0; i < 200; ++i) ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
  const uint64_t h = w->StateHash();
  in.instrument[0].push_velocity = std::nan("");
  EXPECT_EQ(w->Step(in, out), StepStatus::BadInput);
  in.instrument[0].push_velocity = 5.0;  // 5 m/s: no hand does that
  EXPECT_EQ(w->Step(in, out), StepStatus::BadInput);
  EXPECT_EQ(w->StateHash(), h);
}

TEST(World, SameInputsGiveBitIdenticalStates) {
  // 10,000 steps with contact, pushes and rolls, in two worlds; a third with one input changed
  auto anatomy = simtest::ShippedAnatomy("pci_standard");
  auto a = MakeWorld(anatomy), b = MakeWorld(anatomy), c = MakeWorld(anatomy);
  for (World* w : {a.get(), b.get(), c.get()}) ASSERT_TRUE(w->Insert(0, "wire-035-angled-hydro"));
  StepOutput out;
  int contacts = 0;
  for (int i = 0; i < 10000; ++i) {
    StepInput in;
    in.instrument[0].push_velocity = 0.04 + 0.02 * std::sin(i * 0.003);
    in.instrument[0].roll_rate = 3.0 * std::sin(i * 0.001);
    ASSERT_EQ(a->Step(in, out), StepStatus::Ok);
    contacts += out.contacts;
    ASSERT_EQ(b->Step(in, out), StepStatus::Ok);
    if (i == 5000) in.instrument[0].roll_rate += 1e-6;
    ASSERT_EQ(c->Step(in, out), StepStatus::Ok);
    if (i % 1000 == 999) {
      ASSERT_EQ(a->StateHash(), b->StateHash()) << "step " << i;
    }
  }
  EXPECT_GT(contacts, 10000);
  EXPECT_NE(a->StateHash(), c->StateHash());
}

TEST(World, WallsHoldTheWire) {
  auto anatomy = simtest::ShippedAnatomy("pci_standard");
  auto w = MakeWorld(anatomy);
  ASSERT_TRUE(w->Insert(0, "wire-035-angled-hydro"));
  StepInput in;
  in.instrument[0].push_velocity = 0.05;
  in.instrument[0].roll_rate = 2.0;
  StepOutput out;
  Real worst = -1;
  for (int i = 0; i < 8000; ++i) {
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    if (i % 100) continue;
    for (int k = 0; k < w->node_count(); ++k)
      worst = std::max(worst, anatomy->lumen().Query(w->node(k), nullptr).distance);
  }
  // every node's centre inside the lumen, with at most 0.1 mm of give
  EXPECT_LT(worst, 0.1e-3);
  // and the wire went somewhere: 400 mm pushed, its spinning angled tip goes up the iliac to the
  // aortic bifurcation, where it may go on up or cross over and down the other side
  const std::string seg = anatomy->tree().segments[out.instrument[0].tip_segment].name;
  EXPECT_TRUE(seg == "abdominal aorta" || seg == "descending thoracic aorta" || seg.rfind("left ", 0) == 0) << seg;
}

TEST(World, CannotPassAClosedTip) {
  auto w = MakeWorld(simtest::ShippedAnatomy("pci_standard"));
  ASSERT_TRUE(w->Insert(0, "balloon-30x15"));  // closed tip (a balloon on its own shaft)
  ASSERT_TRUE(w->Insert(1, "wire-010-neuro"));
  StepInput in;
  in.instrument[0].push_velocity = 0.02;
  in.instrument[1].push_velocity = 0.05;
  StepOutput out;
  bool blocked = false;
  for (int i = 0; i < 2000; ++i) {
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    for (int e = 0; e < out.event_count; ++e) blocked |= out.events[e].kind == EventKind::Blocked;
    ASSERT_LE(out.instrument[1].depth, out.instrument[0].depth + 1e-12);
  }
  EXPECT_TRUE(blocked);
}

TEST(World, TooLargeForTheVesselBuildsForceInsteadOfAdvancing) {
  auto tube = Anatomy::Build(NarrowingTube());
  ASSERT_TRUE(tube) << tube.error().message;
  auto w = MakeWorld(tube.value());
  ASSERT_TRUE(w->Insert(0, "guide-6f-jl4"));  // 2 mm outer diameter: stops where the radius is 1 mm
  ASSERT_TRUE(w->Insert(1, "wire-035-amplatz-superstiff"));
  StepInput in;
  in.instrument[0].push_velocity = 0.02;
  in.instrument[1].push_velocity = 0.02;
  StepOutput out;
  Real peak = 0, late = 0;
  int blocked[2] = {0, 0};
  for (int i = 0; i < 4000; ++i) {
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    peak = std::max(peak, out.sheath_force);
    if (i >= 3000) late += out.sheath_force / 1000;
    for (int e = 0; e < out.event_count; ++e)
      if (out.events[e].kind == EventKind::Blocked && out.events[e].instrument >= 0 && out.events[e].instrument < 2)
        ++blocked[out.events[e].instrument];
  }
  // the guide's tip is held where the lumen is 2 mm wide (z = 40 + 20 * 2/2.4 = 56.7 mm) less
  // what the wall yields (WorldDesc::wall_yield of the 1 mm radius: where the lumen's radius is
  // 0.7 mm, z = 59.2 mm)
  const Real r_stop = 1.0 - WorldDesc{}.wall_yield * 1.0;
  EXPECT_LT(out.instrument[0].tip.z, (40 + 20 * (3.0 - r_stop) / 2.4 + 0.8) * 1e-3);
  EXPECT_GT(out.sheath_force, 0.5);
  // the push is stopped by the hand's grip slipping (a Blocked event), not carried on into a
  // sheath force no hand could give (the guide's tip is only ~60 mm in, still near the sheath)
  // and the force is then held near the grip (without the slip: 0.8 kN mean over the last
  // second, 1.4 kN peak)
  const Real grip = WorldDesc{}.max_hand_force;
  // one Blocked each for the whole jam, though the grip slips and holds again many times
  EXPECT_EQ(blocked[0], 1);
  EXPECT_EQ(blocked[1], 1);
  EXPECT_LT(late, 1.5 * grip) << "mean sheath force over the last second " << late << " N";
  EXPECT_GT(late, 0.5 * grip) << "mean sheath force over the last second " << late << " N";
  EXPECT_LT(peak, 4 * grip) << "sheath force " << peak << " N";
}

// The narrowing tube with walls that warn at 1 N and never rupture.
std::shared_ptr<const Anatomy> WarningTube() {
  VesselTreeDesc t = NarrowingTube();
  t.segments[0].rupture_force_N = 1e4;
  t.segments[0].warning_force_N = 1.0;
  auto tube = Anatomy::Build(t);
  EXPECT_TRUE(tube) << tube.error().message;
  return tube ? tube.value() : nullptr;
}

// The segments' wall-force thresholds are for a guidewire tip; a 2 mm guide's tip gets 2.25x
// (its rim is longer: WorldDesc::rupture_tip_diameter). In a tube whose walls warn at 1 N, the
// guide pushed into the narrowing is warned only past 2.25 N.
TEST(World, LargerTipsHaveHigherWallForceThresholds) {
  const auto tube = WarningTube();
  ASSERT_TRUE(tube);
  auto w = MakeWorld(tube);
  ASSERT_TRUE(w->Insert(0, "guide-6f-jl4"));
  ASSERT_TRUE(w->Insert(1, "wire-035-amplatz-superstiff"));
  StepInput in;
  in.instrument[0].push_velocity = 0.02;
  in.instrument[1].push_velocity = 0.02;
  StepOutput out;
  const Real scale = 2.0e-3 / WorldDesc{}.rupture_tip_diameter;
  Real warned_at = -1;
  int above = 0;  // steps in a row the tip force has been above the scaled warning force
  for (int i = 0; i < 4000 && warned_at < 0; ++i) {
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    above = out.instrument[0].tip_wall_force > 1.0 * scale ? above + 1 : 0;
    for (int e = 0; e < out.event_count; ++e)
      if (out.events[e].kind == EventKind::WallForceWarning) warned_at = out.events[e].force;
  }
  ASSERT_GT(warned_at, 0) << "no warning";
  EXPECT_GT(warned_at, 1.0 * scale);
  // and once the force has been held above it for warning_hold (20 steps), not later
  EXPECT_EQ(above, 20);
}

// A warning is for pressing, not for a peak: the same push warns once the force is held above
// the warning force for warning_hold; a hold longer than the whole push gives no warning at all.
TEST(World, WarningNeedsTheForceHeld) {
  const auto tube = WarningTube();
  ASSERT_TRUE(tube);
  for (const Real hold : {0.0, 10.0}) {
    WorldDesc d;
    d.warning_hold = hold;
    auto created = World::Create(d, tube, &simtest::ShippedCatalog());
    ASSERT_TRUE(created) << created.error().message;
    World& w = *created.value();
    ASSERT_TRUE(w.Insert(0, "guide-6f-jl4"));
    ASSERT_TRUE(w.Insert(1, "wire-035-amplatz-superstiff"));
    StepInput in;
    in.instrument[0].push_velocity = 0.02;
    in.instrument[1].push_velocity = 0.02;
    StepOutput out;
    int warnings = 0;
    Real peak = 0;
    for (int i = 0; i < 3000; ++i) {
      ASSERT_EQ(w.Step(in, out), StepStatus::Ok);
      peak = std::max(peak, out.instrument[0].tip_wall_force);
      for (int e = 0; e < out.event_count; ++e) warnings += out.events[e].kind == EventKind::WallForceWarning;
    }
    ASSERT_GT(peak, 2.0 * 2.0e-3 / WorldDesc{}.rupture_tip_diameter) << "the push must press";
    EXPECT_EQ(warnings, hold == 0 ? 1 : 0) << "warning_hold " << hold << " s, peak " << peak << " N";
  }
}

TEST(World, CreateRefusesNegativeHolds) {
  for (int which = 0; which < 2; ++which) {
    WorldDesc d;
    (which == 0 ? d.warning_hold : d.rupture_hold) = -0.01;
    auto w = World::Create(d, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
    ASSERT_FALSE(w);
    EXPECT_NE(w.error().message.find(which == 0 ? "warning_hold" : "rupture_hold"), std::string::npos)
        << w.error().message;
  }
}

TEST(World, CreateRefusesABadWall) {
  for (const Real bad : {0.0, -1.0, std::nan("")}) {
    for (int which = 0; which < 2; ++which) {
      WorldDesc d;
      (which == 0 ? d.wall_stiffness : d.wall_yield) = bad;
      auto w = World::Create(d, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
      ASSERT_FALSE(w);
      EXPECT_NE(w.error().message.find(which == 0 ? "wall_stiffness" : "wall_yield"), std::string::npos)
          << w.error().message;
    }
  }
}

TEST(World, CreateRefusesBadThresholdDiameter) {
  WorldDesc d;
  d.rupture_tip_diameter = 0;
  auto w = World::Create(d, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("rupture_tip_diameter"), std::string::npos) << w.error().message;
}

// A J-tip forms as it leaves the sheath, curling back toward the puncture: the vessel goes on
// past the puncture, so the J forms in the lumen instead of jamming its tip into a closed end of
// the tree (that gave a 55 N tip force, a warning, and in a longer run a false rupture).
TEST(World, JTipFormsAtThePunctureWithoutAnEvent) {
  auto w = MakeWorld(simtest::ShippedAnatomy("pci_standard"));
  ASSERT_TRUE(w->Insert(0, "wire-035-j-hydro"));
  StepInput in;
  in.instrument[0].push_velocity = 0.04;
  StepOutput out;
  int events = 0;
  Real worst_tip = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    worst_tip = std::max(worst_tip, out.instrument[0].tip_wall_force);
    for (int e = 0; e < out.event_count; ++e) events += out.events[e].kind != EventKind::Blocked;
  }
  EXPECT_EQ(events, 0) << "worst tip force " << worst_tip << " N";
  EXPECT_LT(worst_tip, 1.0);
}

// A step the Newton iterations leave unconverged must not feed its error into the next step:
// from the inertial prediction x0 + v h it kept part of a velocity the solve had not balanced,
// and with the soft wall a free span of the body swung from wall to wall by itself (this scene,
// world_bench's at 800 nodes, started from the prediction: nodes moved 0.32 mm per step on
// average with no input at all, the wall forces reached 530 N). Started from x0 the rod settles
// (measured: 0.7 um per step with no input, 0.12 N), and pushed and rolled as in world_bench it
// moves smoothly (the change of a node's displacement from one step to the next: 3.5 um on
// average; 257 um from the prediction).
TEST(World, TheRodSettlesAndMovesSmoothly) {
  auto created = World::Create(WorldDesc{}, simtest::ShippedAnatomy("pci_standard"), &simtest::ShippedCatalog());
  ASSERT_TRUE(created) << created.error().message;
  World& w = *created.value();
  const std::string placed = simtest::PlaceWireInGuideToLad(w, 800);
  ASSERT_TRUE(placed.empty()) << placed;
  StepOutput out;
  for (const bool moving : {false, true}) {
    const simtest::Motion m = simtest::MeasureMotion(
        w, 400,
        [&](int, StepInput& in) {
          in.instrument[1].push_velocity = moving ? 0.01 : 0.0;
          in.instrument[1].roll_rate = moving ? 2.0 : 0.0;
        },
        out);
    ASSERT_TRUE(m.ok);
    SCOPED_TRACE(moving ? "pushed 10 mm/s and rolled 2 rad/s" : "no input");
    if (!moving) {
      EXPECT_LT(m.step, 10e-6);
    }
    EXPECT_LT(m.jerk, 20e-6);
    EXPECT_LT(out.max_wall_force, 20.0);
  }
}

// A super-stiff wire pushed at the stated maximum speed into a 60 mm blind tube: the hand holds
// no more than its grip. (Before the hand felt the low-passed force and knew the rod's stiffness,
// the rod, jammed, alternated between 0 and ~3.3 kN from one step to the next at a fixed depth;
// the grip, keyed on the last step's force, let a steady ~3 kN stand at the tip and the sheath
// to the end of the run.)
TEST(World, AJammedStiffWireIsHeldAtTheGrip) {
  VesselTreeDesc t;
  t.name = "blind";
  SegmentDesc s;
  s.name = "tube";
  for (int i = 0; i <= 60; ++i) s.points.push_back({{0, 0, static_cast<double>(i)}, 3.0});
  t.segments = {s};
  auto tube = Anatomy::Build(t);
  ASSERT_TRUE(tube) << tube.error().message;
  auto w = MakeWorld(tube.value());
  ASSERT_TRUE(w->Insert(0, "wire-035-amplatz-superstiff"));
  StepInput in;
  StepOutput out;
  const Real grip = WorldDesc{}.max_hand_force;
  double sum = 0, late_max = 0;
  int n = 0;
  for (int k = 0; k < 2500; ++k) {
    in.instrument[0].push_velocity = k < 1000 ? WorldDesc{}.max_push_speed : 0;  // push 200 mm, then hold
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok) << k;
    if (k >= 400 && k < 1000) {
      sum += out.sheath_force;
      ++n;
    }
    if (k >= 1100) late_max = std::max(late_max, std::fabs(out.sheath_force) + out.instrument[0].tip_wall_force);
  }
  EXPECT_LT(sum / n, 2 * grip) << "mean sheath force while jammed";
  EXPECT_LT(late_max, grip) << "force left standing once the hand stops pushing";
}
