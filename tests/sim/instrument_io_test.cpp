// The device interface (sim/instrument_io.h): the pure mapping to StepInput, the force feedback
// per instrument, the calibration filters and the settings file's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sim/device.h"
#include "sim/instrument_io.h"

using namespace sim;

namespace {

void Set(InstrumentState& s, const DeviceDesc* d, Real depth, Real roll) {
  s.present = true;
  s.device = d;
  s.depth = depth;
  s.roll = roll;
}

struct Instruments {
  DeviceDesc guide, wire;
  InstrumentState now[kMaxInstruments];
  Instruments() {
    guide.outer_diameter_mm = 2.0;
    wire.outer_diameter_mm = 0.36;
    Set(now[0], &guide, 0.10, 0.5);
    Set(now[1], &wire, 0.15, -1.0);
  }
};

}  // namespace

TEST(InstrumentIo, PositionAxesBecomeTheRateThatReachesTheTargetInOneStepWithinTheLimits) {
  Instruments s;
  MappingDesc d;  // dt 1 ms, 0.2 m/s, 8 pi rad/s
  DeviceInput dev;
  dev.instrument[1] = {.active = true, .axial_mode = AxisMode::Position, .axial = 0.15 + 20e-6,
                       .roll_mode = AxisMode::Position, .roll = -1.0 + 1e-3};
  MapperState st;
  StepInput in;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_NEAR(in.instrument[1].push_velocity, 0.02, 1e-9);  // 20 um in 1 ms
  EXPECT_NEAR(in.instrument[1].roll_rate, 1.0, 1e-9);
  EXPECT_EQ(in.instrument[0].push_velocity, 0);  // inactive: nothing moves

  // a target 10 cm away: clipped to the World's limit; a roll 1 rad away likewise
  dev.instrument[1].axial = 0.25;
  dev.instrument[1].roll = 10;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_DOUBLE_EQ(in.instrument[1].push_velocity, d.max_push_speed);
  EXPECT_DOUBLE_EQ(in.instrument[1].roll_rate, d.max_roll_rate);

  // a depth below the sheath is the sheath; at depth 0 no pull; a non-finite report moves nothing
  s.now[1].depth = 0;
  dev.instrument[1].axial = -0.05;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[1].push_velocity, 0);
  dev.instrument[1].axial = NAN;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[1].push_velocity, 0);
  EXPECT_EQ(in.instrument[1].roll_rate, 0);

  // an absent slot gets nothing even when the device drives it
  dev.instrument[2] = {.active = true, .axial = 0.01, .roll = 1};
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.instrument[2].push_velocity, 0);
  EXPECT_EQ(in.instrument[2].roll_rate, 0);
}

TEST(InstrumentIo, PedalsActOnTheirEdgesAndInjectGoesThroughTheWidestInstrumentInTheBody) {
  Instruments s;
  MappingDesc d;
  d.inject_mL = 6;
  d.inject_rate_mL_s = 3;
  d.pulse_rate = 7.5;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  dev.panel.held = kFluoroPedal | kInjectButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::On);
  EXPECT_EQ(in.procedure.pulse_rate, 7.5);
  ASSERT_TRUE(in.procedure.inject);
  EXPECT_EQ(in.procedure.inject_slot, 0);  // the guide (2 mm) rather than the wire
  EXPECT_EQ(in.procedure.inject_mL, 6);
  EXPECT_EQ(in.procedure.inject_rate_mL_s, 3);
  // held: no new command
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::Keep);
  EXPECT_FALSE(in.procedure.inject);
  // released: fluoro off; cine down then up
  dev.panel.held = kCinePedal;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(in.procedure.fluoro, ProcedureCommand::Pedal::Off);
  EXPECT_TRUE(in.procedure.cine);
  EXPECT_EQ(in.procedure.cine_s, 0);
  dev.panel.held = 0;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_TRUE(in.procedure.stop_cine);
  // inject with nothing in the body: refused and counted
  s.now[0].depth = 0;
  s.now[1].depth = 0;
  dev.panel.held = kInjectButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.inject);
  EXPECT_EQ(st.inject_refused, 1);
  // inflate: counted, nothing commanded (no balloon command in the World yet)
  dev.panel.held = kInflateButton;
  MapDeviceInput(d, dev, s.now, st, in);
  EXPECT_EQ(st.unsupported, 1);
}

TEST(InstrumentIo, CarmPresetsMoveTheCarmOnceAndSelectionSticks) {
  Instruments s;
  DeviceInput dev;
  MapperState st;
  StepInput in;
  dev.panel.carm_preset = 4;  // RAO 30 CAU 20
  dev.panel.select = 1;
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  ASSERT_TRUE(in.procedure.carm);
  EXPECT_EQ(in.procedure.lao_deg, -30);
  EXPECT_EQ(in.procedure.cra_deg, -20);
  EXPECT_EQ(st.selected, 1);
  dev.panel.select = -1;
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.carm);
  EXPECT_EQ(st.selected, 1);
  dev.panel.carm_preset = kCarmPresetCount;  // out of the table: ignored
  MapDeviceInput(MappingDesc{}, dev, s.now, st, in);
  EXPECT_FALSE(in.procedure.carm);
  EXPECT_STREQ(kCarmPresets[3].name, "LAO 45 CRA 20");
}

TEST(InstrumentIo, TheMovingHandFeelsTheSheathForceAndKeepsFeelingItWhenHeldStill) {
  StepInput in;
  StepOutput out;
  out.instrument[0].present = out.instrument[1].present = true;
  out.sheath_force = 0.4;
  out.sheath_torque = 2e-4;
  in.instrument[1].push_velocity = 0.01;
  in.instrument[0].push_velocity = 0.002;
  in.instrument[0].roll_rate = -1.0;
  MapperState st;
  ForceFeedback fb;
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0.4);
  EXPECT_EQ(fb.axial_N[0], 0);
  EXPECT_NEAR(fb.torque_Nmm[0], 0.2, 1e-12);  // N*m -> N*mm
  EXPECT_EQ(fb.torque_Nmm[1], 0);
  in = StepInput{};  // nobody moves: the last movers keep the feedback
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0.4);
  EXPECT_NEAR(fb.torque_Nmm[0], 0.2, 1e-12);
  out.instrument[1].present = false;  // removed: nobody feels it
  FeedbackFrom(in, out, st, fb);
  EXPECT_EQ(fb.axial_N[1], 0);
  EXPECT_EQ(fb.axial_N[0], 0);
}

TEST(InstrumentIo, DeadZonesHoldSmallMotionsAndFollowLargeOnes) {
  AxisFilter f;
  EXPECT_EQ(f.Apply(100, 3), 100);
  EXPECT_EQ(f.Apply(103, 3), 100);  // inside the band
  EXPECT_EQ(f.Apply(97, 3), 100);
  EXPECT_EQ(f.Apply(110, 3), 107);  // follows at the band's edge
  EXPECT_EQ(f.Apply(104, 3), 107);
  EXPECT_EQ(f.Apply(90, 3), 93);
  EXPECT_EQ(StickDeadZone(0.1, 0.15), 0);
  EXPECT_EQ(StickDeadZone(-0.15, 0.15), 0);
  EXPECT_NEAR(StickDeadZone(0.575, 0.15), 0.5, 1e-12);  // continuous at the edge, 1 at full
  EXPECT_EQ(StickDeadZone(-1.0, 0.15), -1.0);
  EXPECT_EQ(StickDeadZone(3.0, 0.15), 1.0);
  EXPECT_EQ(StickDeadZone(NAN, 0.15), 0);
}

TEST(InstrumentIo, SettingsReadEveryPartInItsUnits) {
  auto s = ParseInputSettings(R"({"version": 1,
      "tracker": {"instruments": [{}, {"axial_mm_per_count": 0.005, "roll_deg_per_count": 0.25,
                                       "axial_direction": -1, "axial_dead_zone_counts": 4}]},
      "gamepad": {"dead_zone": 0.2, "push_mm_s": 30, "roll_deg_s": 90, "roll_direction": -1},
      "keyboard": {"push_mm_s": 10, "slow_factor": 0.1, "wheel_mm_per_notch": 0.5},
      "injector": {"volume_mL": 6, "rate_mL_s": 3}, "fluoro_pps": 7.5, "cine_fps": 30})",
                              "settings.json");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_DOUBLE_EQ(s->tracker.axial[0].per_count, 0.01e-3);  // default kept
  EXPECT_DOUBLE_EQ(s->tracker.axial[1].per_count, 0.005e-3);
  EXPECT_DOUBLE_EQ(s->tracker.roll[1].per_count, 0.25 * kDeg);
  EXPECT_EQ(s->tracker.axial[1].direction, -1);
  EXPECT_EQ(s->tracker.axial[1].dead_zone, 4);
  EXPECT_DOUBLE_EQ(s->gamepad.dead_zone, 0.2);
  EXPECT_DOUBLE_EQ(s->gamepad.push_speed, 0.03);
  EXPECT_DOUBLE_EQ(s->gamepad.roll_rate, 90 * kDeg);
  EXPECT_EQ(s->gamepad.roll_direction, -1);
  EXPECT_DOUBLE_EQ(s->keyboard.push_speed, 0.01);
  EXPECT_DOUBLE_EQ(s->keyboard.slow_factor, 0.1);
  EXPECT_DOUBLE_EQ(s->keyboard.wheel_step, 0.5e-3);
  EXPECT_EQ(s->inject_mL, 6);
  EXPECT_EQ(s->pulse_rate, 7.5);
  EXPECT_EQ(s->cine_fps, 30);
  const MappingDesc d = MakeMappingDesc(*s, 1e-3, 0.2, 8 * kPi);
  EXPECT_EQ(d.inject_rate_mL_s, 3);
  EXPECT_EQ(d.cine_fps, 30);
}

TEST(InstrumentIo, SettingsRefusalsNameTheFileThePathAndTheReason) {
  const auto error = [](const std::string& text) {
    auto s = ParseInputSettings(text, "s.json");
    return s ? std::string("(accepted)") : s.error().message;
  };
  EXPECT_EQ(error(R"({"tracker": {"instruments": [{"axial_direction": 0}]}})"),
            "s.json: $.tracker.instruments[0].axial_direction: direction must be 1 or -1, not 0");
  EXPECT_EQ(error(R"({"tracker": {"instruments": [{"axial_mm_per_count": -1}]}})"),
            "s.json: $.tracker.instruments[0].axial_mm_per_count: mm per count -1 mm is out of range (0, 10] mm");
  EXPECT_NE(error(R"({"tracker": {"instruments": [{}, {}, {}, {}]}})").find("s.json: $.tracker.instruments"),
            std::string::npos);
  EXPECT_EQ(error(R"({"gamepad": {"deadzone": 0.1}})").rfind("s.json: $.gamepad.deadzone: unknown field 'deadzone'", 0), 0u);
  EXPECT_EQ(error(R"({"fluoro_pps": 10})"), "s.json: $.fluoro_pps: 10 is not offered (offered: 3.75, 7.5, 15, 30)");
  EXPECT_EQ(error(R"({"version": 2})").rfind("s.json: $.version: ", 0), 0u);
  EXPECT_EQ(error(R"({"gamepad": {"dead_zone": 0.95}})").rfind("s.json: $.gamepad.dead_zone: ", 0), 0u);
  EXPECT_EQ(error("[1]").rfind("s.json: $: ", 0), 0u);
  EXPECT_EQ(error("{").rfind("s.json", 0), 0u);
  auto missing = LoadInputSettings("/nonexistent/irsim-settings.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/irsim-settings.json"), std::string::npos);
  EXPECT_EQ(missing.error().code, ErrorCode::NotFound);
}
