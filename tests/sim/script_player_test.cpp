// ScriptPlayer: timing of absolute and relative lines, commands per step, overlapping actions,
// withdraw and exchange sequencing, slot mapping, and refusals naming file:line. Runs a real
// World on the shipped pci_standard anatomy with short scripts (a few thousand steps in all).
#include <gtest/gtest.h>

#include <memory>
#include <optional>

#include "content.h"
#include "scenarios.h"
#include "sim/script_player.h"
#include "sim/world.h"

using namespace sim;

namespace {

class ScriptPlayerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    anatomy_ = new std::shared_ptr<const Anatomy>(simtest::ShippedAnatomy("pci_standard"));
    auto cat = LoadDeviceCatalog(simtest::ContentDir() + "/devices");
    ASSERT_TRUE(cat) << cat.error().message;
    catalog_ = new DeviceCatalog(std::move(cat.value()));
  }
  static void TearDownTestSuite() {
    delete anatomy_;
    delete catalog_;
    anatomy_ = nullptr;
    catalog_ = nullptr;
  }

  std::unique_ptr<World> MakeWorld() {
    auto w = World::Create(WorldDesc{}, *anatomy_, catalog_);
    EXPECT_TRUE(w) << w.error().message;
    return w ? std::move(w.value()) : nullptr;
  }

  static ScriptPlayer MakePlayer(const std::string& text) {
    auto s = ParseScript(text, "s.txt");
    EXPECT_TRUE(s) << s.error().message;
    auto p = ScriptPlayer::Create(s.value(), catalog_);
    EXPECT_TRUE(p) << p.error().message;
    return std::move(p.value());
  }

  static Error CreateError(const std::string& text) {
    auto s = ParseScript(text, "s.txt");
    EXPECT_TRUE(s) << s.error().message;
    auto p = ScriptPlayer::Create(s.value(), catalog_);
    EXPECT_FALSE(p);
    return p ? Error{} : p.error();
  }

  /// Advances and steps until done (or max_steps); returns the first player error ("" if none).
  std::string Play(ScriptPlayer& p, World& w, int max_steps, std::vector<StepInput>* inputs = nullptr) {
    StepInput in;
    StepOutput out;
    for (int k = 0; k < max_steps && !p.done(); ++k) {
      if (Status s = p.Advance(w, in); !s) return s.error().message;
      if (inputs) inputs->push_back(in);
      EXPECT_EQ(w.Step(in, out), StepStatus::Ok) << "step " << k;
    }
    return "";
  }

  static std::shared_ptr<const Anatomy>* anatomy_;
  static DeviceCatalog* catalog_;
};

std::shared_ptr<const Anatomy>* ScriptPlayerTest::anatomy_ = nullptr;
DeviceCatalog* ScriptPlayerTest::catalog_ = nullptr;

// [SECTION] no world needed

// a branch (the tests' shared openings) plays on as the other script's own player would, step
// for step, from the step the first line of its own begins; one whose earlier lines differ, or
// taken after that line began, is refused saying so (the World is not stepped: pushes and rolls
// do not read it)
TEST_F(ScriptPlayerTest, ABranchPlaysOnAsTheOtherScriptsOwnPlayer) {
  const char* kA = "0 insert cath cath-5f-jl4\n+ push cath 10 mm at 10 mm/s\n+ roll cath 90 deg at 90 deg/s\n";
  const char* kB = "0 insert cath cath-5f-jl4\n+ push cath 10 mm at 10 mm/s\n+0.2 push cath 5 mm at 20 mm/s\n+ roll cath 9 deg at 90 deg/s\n";
  auto a = ParseScript(kA, "a.txt"), b = ParseScript(kB, "b.txt");
  ASSERT_TRUE(a && b) << (a ? b.error().message : a.error().message);
  EXPECT_EQ(ScriptPlayer::FirstDifference(a.value(), b.value()), 2);
  EXPECT_EQ(ScriptPlayer::FirstDifference(a.value(), a.value()), 3);
  ScriptPlayer pa = MakePlayer(kA), pb = MakePlayer(kB);
  auto wa = MakeWorld(), wb = MakeWorld();
  ASSERT_TRUE(wa && wb);
  StepInput ia, ib;
  std::optional<ScriptPlayer> branch;
  int64_t at = -1;
  for (int k = 0; k < 1600 && !pb.done(); ++k) {
    ASSERT_TRUE(pb.Advance(*wb, ib));
    if (!branch) {
      const ScriptPlayer before = pa;
      ASSERT_TRUE(pa.Advance(*wa, ia));
      if (pa.started_at(2) == k) {
        auto q = before.Branch(b.value(), 2, catalog_, WorldDesc{});
        ASSERT_TRUE(q) << q.error().message;
        branch.emplace(std::move(q.value()));
        at = k;
        // too late now: A's own line 2 has begun
        auto late = pa.Branch(b.value(), 2, catalog_, WorldDesc{});
        ASSERT_FALSE(late);
        EXPECT_NE(late.error().message.find("b.txt: a branch of s.txt at its line 2: line 2 of this script has begun"), std::string::npos)
            << late.error().message;
      }
    }
    if (branch) {
      ASSERT_TRUE(branch->Advance(*wa, ia));  // at the branch step: advanced again, from before it
    }
    {
      EXPECT_EQ(ia.instrument[0].push_velocity, ib.instrument[0].push_velocity) << "step " << k;
      EXPECT_EQ(ia.instrument[0].roll_rate, ib.instrument[0].roll_rate) << "step " << k;
      EXPECT_EQ((branch ? *branch : pa).step(), pb.step());
    }
  }
  EXPECT_GT(at, 900);  // the 10 mm push ends at 1 s
  ASSERT_TRUE(branch);
  EXPECT_TRUE(pb.done());
  EXPECT_TRUE(branch->done());
  auto c = ParseScript("0 insert cath cath-5f-jl4\n+ push cath 11 mm at 10 mm/s\n+ roll cath 9 deg at 90 deg/s\n", "c.txt");
  ASSERT_TRUE(c);
  auto differ = MakePlayer(kA).Branch(c.value(), 2, catalog_, WorldDesc{});
  ASSERT_FALSE(differ);
  EXPECT_NE(differ.error().message.find("c.txt: a branch of s.txt at its line 2: the lines before it differ"), std::string::npos)
      << differ.error().message;
}

TEST_F(ScriptPlayerTest, SlotsInOrderOfFirstInsert) {
  ScriptPlayer p = MakePlayer(
      "0 insert cath cath-5f-jl4\n"
      "0 insert wire wire-035-j-hydro\n"
      "+ withdraw wire\n"
      "+ insert wire wire-035-angled-hydro\n"
      "+ push cath 10 mm\n");
  EXPECT_EQ(p.slot_count(), 2);
  EXPECT_EQ(p.SlotOf("cath"), 0);
  EXPECT_EQ(p.SlotOf("wire"), 1);
  EXPECT_EQ(p.SlotOf("nope"), -1);
  EXPECT_EQ(p.name(1), "wire");
  EXPECT_EQ(p.name(2), "");
  EXPECT_FALSE(p.done());
}

TEST_F(ScriptPlayerTest, RefusesAFourthInstrumentOnItsLine) {
  const Error e = CreateError(
      "0 insert a wire-035-j-hydro\n"
      "# a comment line\n"
      "0 insert b cath-5f-jl4\n"
      "0 insert c guide-6f-ebu35\n"
      "+ hold 1 s\n"
      "+ insert d wire-014-floppy\n");
  EXPECT_EQ(e.message.rfind("s.txt:6: ", 0), 0u) << e.message;
  EXPECT_NE(e.message.find("'d'"), std::string::npos) << e.message;
}

TEST_F(ScriptPlayerTest, RefusesAnUnknownDeviceOnItsLine) {
  Error e = CreateError("0 insert wire wire-035-j-hydro\n+ exchange wire no-such-wire\n");
  EXPECT_EQ(e.message, "s.txt:2: unknown device 'no-such-wire'");
  e = CreateError("\n0 insert wire nothing-here\n");
  EXPECT_EQ(e.message, "s.txt:2: unknown device 'nothing-here'");
}

// [SECTION] timing

TEST_F(ScriptPlayerTest, AbsoluteAndRelativeTimingAndCommands) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-j-hydro\n"      // 0: step 0, takes no time
      "+0.1 push wire 10 mm at 20 mm/s\n"     // 1: steps 100..599
      "1.0 roll wire 90 deg at 180 deg/s\n"   // 2: absolute, steps 1000..1499
      "+ hold 0.2 s\n"                         // 3: steps 1500..1699
      "+0.05 pull wire 2 mm at 10 mm/s\n");    // 4: steps 1750..1949
  std::vector<StepInput> inputs;
  ASSERT_EQ(Play(p, *w, 5000, &inputs), "");
  ASSERT_TRUE(p.done());
  EXPECT_EQ(p.started_at(0), 0);
  EXPECT_EQ(p.ended_at(0), 0);
  EXPECT_EQ(p.started_at(1), 100);
  EXPECT_EQ(p.ended_at(1), 600);
  EXPECT_EQ(p.started_at(2), 1000);
  EXPECT_EQ(p.ended_at(2), 1500);
  EXPECT_EQ(p.started_at(3), 1500);
  EXPECT_EQ(p.ended_at(3), 1700);
  EXPECT_EQ(p.started_at(4), 1750);
  EXPECT_EQ(p.ended_at(4), 1950);
  // done is seen at the Advance of step 1950, which commands nothing
  ASSERT_EQ(inputs.size(), 1951u);
  EXPECT_EQ(inputs[99].instrument[0].push_velocity, 0);
  EXPECT_DOUBLE_EQ(inputs[100].instrument[0].push_velocity, 0.02);
  EXPECT_NEAR(inputs[599].instrument[0].push_velocity, 0.02, 1e-9);
  EXPECT_EQ(inputs[600].instrument[0].push_velocity, 0);
  EXPECT_EQ(inputs[999].instrument[0].roll_rate, 0);
  EXPECT_DOUBLE_EQ(inputs[1000].instrument[0].roll_rate, kPi);
  EXPECT_NEAR(inputs[1499].instrument[0].roll_rate, kPi, 1e-9);
  EXPECT_EQ(inputs[1500].instrument[0].roll_rate, 0);
  EXPECT_EQ(inputs[1600].instrument[0].push_velocity, 0);
  EXPECT_DOUBLE_EQ(inputs[1750].instrument[0].push_velocity, -0.01);
  EXPECT_EQ(inputs[1950].instrument[0].push_velocity, 0);
  // the commanded distances and angle sum exactly
  double pushed = 0, rolled = 0;
  for (const auto& in : inputs) {
    pushed += in.instrument[0].push_velocity * 1e-3;
    rolled += in.instrument[0].roll_rate * 1e-3;
    EXPECT_EQ(in.instrument[1].push_velocity, 0);
  }
  EXPECT_NEAR(pushed, 0.008, 1e-12);
  EXPECT_NEAR(rolled, kPi / 2, 1e-12);
  // and the world followed: the wire is 8 mm in
  EXPECT_TRUE(w->instrument(0).present);
  EXPECT_NEAR(w->instrument(0).depth, 0.008, 1e-4);
}

TEST_F(ScriptPlayerTest, PartialLastStepCoversTheExactDistance) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  // 7 mm at 30 mm/s = 233.33 steps: 234 steps, the last moves the remainder
  ScriptPlayer p = MakePlayer("0 insert wire wire-035-j-hydro\n+ push wire 7 mm at 30 mm/s\n");
  std::vector<StepInput> inputs;
  ASSERT_EQ(Play(p, *w, 1000, &inputs), "");
  EXPECT_EQ(p.ended_at(1) - p.started_at(1), 234);
  double pushed = 0;
  for (const auto& in : inputs) {
    pushed += in.instrument[0].push_velocity * 1e-3;
    EXPECT_LE(in.instrument[0].push_velocity, 0.03 + 1e-12);
  }
  EXPECT_NEAR(pushed, 0.007, 1e-12);
}

TEST_F(ScriptPlayerTest, OverlappingActionsOnOneInstrumentAdd) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-j-hydro\n"
      "0.0 push wire 10 mm at 20 mm/s\n"    // steps 0..499
      "0.2 push wire 6 mm at 30 mm/s\n"     // steps 200..399
      "0.1 roll wire -45 deg at 90 deg/s\n" // steps 100..599
      "0.3 roll wire 30 deg at 60 deg/s\n"); // steps 300..799
  std::vector<StepInput> inputs;
  ASSERT_EQ(Play(p, *w, 2000, &inputs), "");
  EXPECT_DOUBLE_EQ(inputs[150].instrument[0].push_velocity, 0.02);
  EXPECT_DOUBLE_EQ(inputs[250].instrument[0].push_velocity, 0.05);
  EXPECT_DOUBLE_EQ(inputs[450].instrument[0].push_velocity, 0.02);
  EXPECT_DOUBLE_EQ(inputs[150].instrument[0].roll_rate, -kPi / 2);
  EXPECT_NEAR(inputs[350].instrument[0].roll_rate, -kPi / 2 + kPi / 3, 1e-12);
  EXPECT_NEAR(inputs[650].instrument[0].roll_rate, kPi / 3, 1e-12);
  EXPECT_NEAR(w->instrument(0).depth, 0.016, 1e-4);
}

// [SECTION] withdraw and exchange

TEST_F(ScriptPlayerTest, WithdrawLastsUntilOutThenRemovesAndNextLineFollows) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-angled-hydro\n"
      "+ push wire 20 mm at 40 mm/s\n"     // steps 0..499
      "+ withdraw wire at 50 mm/s\n"       // 20 mm at 50 mm/s: at least 400 steps
      "+ insert wire wire-035-j-hydro\n"   // the same name again: the same slot
      "+ push wire 5 mm at 50 mm/s\n");
  StepInput in;
  StepOutput out;
  int64_t out_after = -1;  // the step after which the world reported the wire out
  for (int k = 0; k < 5000 && !p.done(); ++k) {
    ASSERT_TRUE(p.Advance(*w, in));
    const bool withdrawing = p.started_at(2) >= 0 && p.ended_at(2) < 0;
    if (withdrawing) {
      // never faster than the speed, never more than what is left
      EXPECT_LE(in.instrument[0].push_velocity, 0);
      EXPECT_GE(in.instrument[0].push_velocity, -0.05 - 1e-12);
      EXPECT_GE(in.instrument[0].push_velocity * 1e-3, -w->instrument(0).depth - 1e-12);
    }
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    if (withdrawing && out_after < 0 && w->instrument(0).depth <= 1e-9) out_after = k;
  }
  ASSERT_TRUE(p.done());
  EXPECT_EQ(p.started_at(2), 500);
  EXPECT_GE(p.ended_at(2) - p.started_at(2), 400);
  // removed in the Advance right after the world reported depth 0; the next lines follow at once
  ASSERT_GE(out_after, 0);
  EXPECT_EQ(p.ended_at(2), out_after + 1);
  EXPECT_EQ(p.started_at(3), p.ended_at(2));
  EXPECT_EQ(p.started_at(4), p.ended_at(3));
  ASSERT_TRUE(w->instrument(0).present);
  ASSERT_NE(w->instrument(0).device, nullptr);
  EXPECT_EQ(w->instrument(0).device->id, "wire-035-j-hydro");
  EXPECT_NEAR(w->instrument(0).depth, 0.005, 1e-4);
}

TEST_F(ScriptPlayerTest, ExchangeWithdrawsInsertsInTheSameSlotAndPushesBack) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert cath cath-5f-jl4\n"
      "0 insert wire wire-035-angled-hydro\n"
      "+ push wire 30 mm at 50 mm/s\n"                  // steps 0..599
      "+ exchange wire wire-035-j-hydro at 40 mm/s\n"
      "+ hold 0.1 s\n");
  StepInput in;
  StepOutput out;
  int64_t out_after = -1, swapped_at = -1;
  const DeviceDesc* first = nullptr;
  for (int k = 0; k < 5000 && !p.done(); ++k) {
    ASSERT_TRUE(p.Advance(*w, in));
    ASSERT_EQ(w->Step(in, out), StepStatus::Ok);
    if (k == 10) first = w->instrument(1).device;
    const bool exchanging = p.started_at(3) >= 0 && p.ended_at(3) < 0;
    if (exchanging && swapped_at < 0 && out_after < 0 && w->instrument(1).depth <= 1e-9) out_after = k;
    if (swapped_at < 0 && w->instrument(1).present && first && w->instrument(1).device != first) swapped_at = k;
  }
  ASSERT_TRUE(p.done());
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->id, "wire-035-angled-hydro");
  // 30 mm out at 40 mm/s (at least 750 steps), swapped the step after it was out, then
  // exactly 30 mm back in at 40 mm/s (750 steps)
  EXPECT_EQ(p.started_at(3), 600);
  ASSERT_GE(out_after, 0);
  EXPECT_GE(out_after + 1, 600 + 750);
  EXPECT_EQ(swapped_at, out_after + 1);
  EXPECT_EQ(p.ended_at(3), swapped_at + 750);
  EXPECT_EQ(p.started_at(4), p.ended_at(3));
  EXPECT_EQ(p.SlotOf("wire"), 1);
  ASSERT_TRUE(w->instrument(1).present);
  EXPECT_EQ(w->instrument(1).device->id, "wire-035-j-hydro");
  EXPECT_NEAR(w->instrument(1).depth, 0.030, 2e-4);
  EXPECT_TRUE(w->instrument(0).present);  // the catheter stayed
}

// [SECTION] refusals with file:line

TEST_F(ScriptPlayerTest, WorldRefusalOfInsertNamesTheLine) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  // a microcatheter (lumen 0.53 mm) cannot go over a 0.035" (0.89 mm) wire, nor inside it
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-j-hydro\n"
      "+ push wire 5 mm\n"
      "\n"
      "+ insert mc microcath-24f\n");
  const std::string err = Play(p, *w, 2000);
  EXPECT_EQ(err.rfind("s.txt:4: ", 0), 0u) << err;
  EXPECT_GT(err.size(), std::string("s.txt:4: ").size()) << "the world's reason is missing";
}

TEST_F(ScriptPlayerTest, InsertingAPresentInstrumentAgainIsRefusedOnItsLine) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer("0 insert wire wire-035-j-hydro\n+ push wire 2 mm\n+ insert wire wire-035-j-hydro\n");
  const std::string err = Play(p, *w, 2000);
  EXPECT_EQ(err.rfind("s.txt:3: ", 0), 0u) << err;
}

TEST_F(ScriptPlayerTest, MovingAWithdrawnInstrumentIsRefusedOnItsLine) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p =
      MakePlayer("0 insert wire wire-035-j-hydro\n+ push wire 2 mm at 20 mm/s\n+ withdraw wire\n+ push wire 2 mm\n");
  const std::string err = Play(p, *w, 2000);
  EXPECT_EQ(err, "s.txt:4: 'wire' is not in the body");
}

// [SECTION] the procedure's verbs

// inject commands the injection out of its instrument in its first step and lasts volume / rate;
// fluoro and carm take no time; cine lasts its length. The World delivers what was scripted.
TEST_F(ScriptPlayerTest, ProcedureVerbsCommandTheWorld) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert cath cath-5f-jl4\n"
      "0 push cath 300 mm at 100 mm/s\n"
      "+ carm LAO 30 CRA 20\n"
      "+ fluoro on 15 pps\n"
      "+ inject cath 2 mL at 4 mL/s\n"
      "+ fluoro off\n"
      "+ cine 1 s at 30 fps\n");
  std::vector<StepInput> inputs;
  ASSERT_EQ(Play(p, *w, 10000, &inputs), "");
  const int64_t push_end = p.ended_at(1);
  EXPECT_EQ(p.started_at(2), push_end);
  EXPECT_EQ(p.ended_at(2), push_end);  // carm: no time
  EXPECT_EQ(p.started_at(4), push_end);
  EXPECT_EQ(p.ended_at(4) - p.started_at(4), 500);  // 2 mL at 4 mL/s
  EXPECT_EQ(p.ended_at(6) - p.started_at(6), 1000);
  int injects = 0, carms = 0, cines = 0;
  for (size_t k = 0; k < inputs.size(); ++k) {
    const ProcedureCommand& c = inputs[k].procedure;
    if (c.inject) {
      ++injects;
      EXPECT_EQ(static_cast<int64_t>(k), p.started_at(4));
      EXPECT_EQ(c.inject_slot, 0);
      EXPECT_EQ(c.inject_mL, 2);
      EXPECT_EQ(c.inject_rate_mL_s, 4);
    }
    if (c.carm) {
      ++carms;
      EXPECT_EQ(c.lao_deg, 30);
      EXPECT_EQ(c.cra_deg, 20);
      EXPECT_EQ(inputs[k].procedure.fluoro, ProcedureCommand::Pedal::On);  // same step
    }
    cines += c.cine;
  }
  EXPECT_EQ(injects, 1);
  EXPECT_EQ(carms, 1);
  EXPECT_EQ(cines, 1);
  const ContrastState& cs = w->procedure().contrast().state();
  EXPECT_NEAR(cs.total_mL, 2, 1e-9);
  EXPECT_EQ(cs.injections, 1);
  EXPECT_NEAR(w->procedure().imaging().state().fluoro_s(), 0.5, 1e-9);
  EXPECT_EQ(w->procedure().imaging().state().cine_runs, 1);
}

TEST_F(ScriptPlayerTest, InjectingFromAnInstrumentNotInTheBodyIsRefusedOnItsLine) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer("0 insert cath cath-5f-jl4\n+ inject cath 8 mL at 4 mL/s\n");
  EXPECT_EQ(Play(p, *w, 100), "s.txt:2: 'cath' is not in the body: nothing to inject from");
  EXPECT_EQ(w->procedure().contrast().state().injections, 0);
}

TEST_F(ScriptPlayerTest, ProcedureValuesPastTheWorldsLimitsAreRefusedOnTheirLine) {
  EXPECT_EQ(CreateError("0 insert cath cath-5f-jl4\n+ inject cath 8 mL at 40 mL/s\n").message,
            "s.txt:2: injection rate 40 mL/s is above the injector's limit of 30 mL/s");
  EXPECT_EQ(CreateError("0 carm CRA 60\n").message, "s.txt:1: C-arm 60 deg CRA is past its travel of 50 deg");
  EXPECT_EQ(CreateError("0 carm RAO 130\n").message, "s.txt:1: C-arm 130 deg RAO is past its travel of 120 deg");
}

// [SECTION] determinism

TEST_F(ScriptPlayerTest, SameScriptSameStates) {
  const char* text =
      "0 insert wire wire-035-j-hydro\n"
      "+ push wire 15 mm at 30 mm/s\n"
      "0.2 roll wire 120 deg at 240 deg/s\n"
      "+ pull wire 3 mm at 20 mm/s\n";
  uint64_t hash[2];
  for (int run = 0; run < 2; ++run) {
    auto w = MakeWorld();
    ASSERT_TRUE(w);
    ScriptPlayer p = MakePlayer(text);
    ASSERT_EQ(Play(p, *w, 3000), "");
    ASSERT_TRUE(p.done());
    hash[run] = w->StateHash();
  }
  EXPECT_EQ(hash[0], hash[1]);
}

}  // namespace

namespace {

// [SECTION] the World's limits

TEST_F(ScriptPlayerTest, SpeedsAboveTheWorldsLimitsAreRefusedOnTheirLine) {
  EXPECT_EQ(CreateError("0 insert wire wire-035-j-hydro\n+ push wire 10 mm at 300 mm/s\n").message,
            "s.txt:2: push speed 300 mm/s is above the World's limit of 200 mm/s");
  EXPECT_EQ(CreateError("0 insert wire wire-035-j-hydro\n+ push wire 10 mm\n+ withdraw wire at 250 mm/s\n").message,
            "s.txt:3: withdraw speed 250 mm/s is above the World's limit of 200 mm/s");
  EXPECT_EQ(CreateError("0 insert wire wire-035-j-hydro\n+ roll wire 90 deg at 2000 deg/s\n").message,
            "s.txt:2: roll rate 2000 deg/s is above the World's limit of 1440 deg/s");
  // the limits are the WorldDesc's the player is made for
  WorldDesc slow;
  slow.max_push_speed = 0.05;
  auto s = ParseScript("0 insert wire wire-035-j-hydro\n+ push wire 10 mm at 60 mm/s\n", "s.txt");
  ASSERT_TRUE(s);
  auto p = ScriptPlayer::Create(s.value(), catalog_, slow);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message, "s.txt:2: push speed 60 mm/s is above the World's limit of 50 mm/s");
}

// 200 mm at the stated maximum of 200 mm/s: the last step's remainder computes 0.20000000000000573
// m/s, above the World's limit; the player commands the limit itself and the World accepts every step.
TEST_F(ScriptPlayerTest, AMoveAtTheLimitPlays) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-j-hydro\n"
      "+ push wire 200 mm at 200 mm/s\n"
      "+ roll wire 720 deg at 1440 deg/s\n"
      "+ pull wire 200 mm at 200 mm/s\n");
  std::vector<StepInput> inputs;
  EXPECT_EQ(Play(p, *w, 5000, &inputs), "");
  EXPECT_TRUE(p.done());
  const WorldDesc d;
  for (const StepInput& in : inputs) {
    ASSERT_LE(std::fabs(in.instrument[0].push_velocity), d.max_push_speed);
    ASSERT_LE(std::fabs(in.instrument[0].roll_rate), d.max_roll_rate);
  }
}

// Two overlapping pushes at 150 mm/s each would move the wire at 300 mm/s: refused, naming the
// later line, before the World sees it.
TEST_F(ScriptPlayerTest, OverlappingMovesAboveTheLimitAreRefused) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert wire wire-035-j-hydro\n"
      "0 push wire 30 mm at 150 mm/s\n"
      "0.1 push wire 30 mm at 150 mm/s\n");
  EXPECT_EQ(Play(p, *w, 1000), "s.txt:3: with the lines overlapping it, 'wire' would move at 300 mm/s, above the World's "
                               "limit of 200 mm/s");
}


// Issue 23: a step costs the lines it plays, not the lines still to come. A million one-step
// holds in a chain (each starts when the one before ends) and a line at an absolute time far
// behind them: the rescan of every pending line each step took past a minute here (1e5 lines:
// 26 s); linear, the million play in about a second.
TEST_F(ScriptPlayerTest, AMillionOneStepHoldsPlayInLinearTime) {
  constexpr int kLines = 1000000;
  std::string text;
  text.reserve(16 * kLines + 64);
  for (int i = 0; i < kLines; ++i) text += "+ hold 0.001 s\n";
  text += "1500 carm LAO 10 CRA 0\n";
  ScriptPlayer p = MakePlayer(text);
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  StepInput in;
  int64_t steps = 0;
  bool carm_seen = false;
  while (!p.done() && steps < 2 * kLines) {
    Status s = p.Advance(*w, in);
    ASSERT_TRUE(s) << s.error().message;
    carm_seen |= in.procedure.carm;
    ++steps;
  }
  ASSERT_TRUE(p.done()) << steps << " steps";
  // each hold takes its step, the next starting in the step after: the chain ends at 1000 s,
  // the C-arm line at its own 1500 s
  EXPECT_EQ(p.started_at(0), 0);
  EXPECT_EQ(p.started_at(kLines - 1), p.ended_at(kLines - 2));
  EXPECT_EQ(p.started_at(kLines), 1500000);
  EXPECT_TRUE(carm_seen);
  EXPECT_EQ(steps, 1500001);
}


// `^DELAY` starts a line after the previous line's start: an injection 0.5 s into a cine, where `+0.5`
// would wait for the cine's end
TEST_F(ScriptPlayerTest, CaretLineStartsAfterThePreviousLinesStart) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ScriptPlayer p = MakePlayer(
      "0 insert cath cath-5f-jl4\n"
      "+ push cath 30 mm at 30 mm/s\n"        // 1: steps 0..999
      "+ cine 2 s\n"                           // 2: steps 1000..2999
      "^0.5 inject cath 2 mL at 4 mL/s\n"      // 3: 500 steps after the cine's start
      "+0.5 hold 0.1 s\n");                    // 4: 500 steps after the injection's end
  ASSERT_EQ(Play(p, *w, 5000), "");
  EXPECT_EQ(p.started_at(2), 1000);
  EXPECT_EQ(p.started_at(3), 1500);
  EXPECT_EQ(p.ended_at(3), 2000);
  EXPECT_EQ(p.started_at(4), 2500);
}

// an exercise's start state: instruments already in the World hold slots 0.. in the given order and
// count as inserted, so a script moves them by name without inserting them; without `placed` the
// same script is refused on its line, and a script may not place a name the start holds
TEST_F(ScriptPlayerTest, PlacedInstrumentsAreMovedByName) {
  auto w = MakeWorld();
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->Insert(0, "cath-5f-jl4"));
  ASSERT_TRUE(w->PlaceTo(0, "ascending aorta", 0.02));
  const Real before = w->instrument(0).depth;
  const std::string text = "+ pull cath 10 mm at 20 mm/s\n+ insert wire wire-035-j-hydro\n";
  auto s = ParseScript(text, "s.txt", {"cath"});
  ASSERT_TRUE(s) << s.error().message;
  auto p = ScriptPlayer::Create(s.value(), catalog_, WorldDesc{}, {{"cath", "cath-5f-jl4"}});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value().SlotOf("cath"), 0);
  EXPECT_EQ(p.value().SlotOf("wire"), 1);
  EXPECT_EQ(Play(p.value(), *w, 2000), "");
  EXPECT_NEAR(w->instrument(0).depth, before - 0.010, 1e-6);
  EXPECT_TRUE(w->instrument(1).present);
  auto unplaced = ParseScript(text, "s.txt");
  ASSERT_FALSE(unplaced);
  EXPECT_NE(unplaced.error().message.find("s.txt:1: instrument 'cath' is not inserted on an earlier line"), std::string::npos)
      << unplaced.error().message;
  auto replace = ParseScript("0 place cath cath-5f-jl4 to \"left main\" 5 mm\n", "s.txt", {"cath"});
  ASSERT_FALSE(replace);
  EXPECT_NE(replace.error().message.find("s.txt:1: place is not allowed: 'cath' is already in place"), std::string::npos)
      << replace.error().message;
}

}  // namespace
