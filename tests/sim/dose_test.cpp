// Fluoroscopy, cine, the dose estimate and the C-arm (sim/src/procedure/imaging.cpp): exact
// time and frame accounting, dose ratios as the model states them, the calibration point of
// DOMAIN.md §9, the projection convention of issue 12, refusals, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenarios.h"
#include "sim/procedure.h"
#include "sim/xray_beam.h"

using namespace sim;

namespace {

Imaging Make(ImagingDesc d = {}) {
  auto im = Imaging::Create(d);
  EXPECT_TRUE(im) << (im ? "" : im.error().message);
  return im.value();
}

void Advance(Imaging& im, int steps, const ImagingCommand& first = {}, ProcedureEvents* events = nullptr) {
  ProcedureEvents ev;
  for (int i = 0; i < steps; ++i) {
    ev.Clear();
    im.Step(1e-3, i == 0 ? first : ImagingCommand{}, ev);
    if (events)
      for (int k = 0; k < ev.count; ++k) events->Add(ev.events[k]);
  }
}

ImagingCommand Fluoro(Real pps) {
  ImagingCommand c;
  c.fluoro = ImagingCommand::Pedal::On;
  c.pulse_rate = pps;
  return c;
}
ImagingCommand Off() {
  ImagingCommand c;
  c.fluoro = ImagingCommand::Pedal::Off;
  return c;
}
ImagingCommand Cine(Real fps, Real seconds) {
  ImagingCommand c;
  c.cine_start = true;
  c.cine_fps = fps;
  c.cine_duration = seconds;
  return c;
}
ImagingCommand Carm(CarmPose p) {
  ImagingCommand c;
  c.set_carm = true;
  c.carm = p;
  return c;
}

}  // namespace

TEST(Dose, FluoroTimeAndPulsesAccumulateExactly) {
  Imaging im = Make();
  Advance(im, 1500, Fluoro(15));
  EXPECT_EQ(im.state().fluoro_s(), 1.5);
  EXPECT_EQ(im.state().fluoro_pulses, 23);  // at 0, 1/15, ..., 22/15 s
  Advance(im, 500, Off());
  EXPECT_EQ(im.state().fluoro_s(), 1.5);
  Advance(im, 500, Fluoro(7.5));
  EXPECT_EQ(im.state().fluoro_s(), 2.0);
  EXPECT_EQ(im.state().fluoro_pulses, 23 + 4);  // 0, 0.133, 0.267, 0.4 s
  Advance(im, 60000, Fluoro(3.75));
  EXPECT_EQ(im.state().fluoro_s(), 62.0);
  EXPECT_EQ(im.state().fluoro_pulses, 23 + 4 + 225);
}

TEST(Dose, CineRunsAndFramesAccumulateExactly) {
  Imaging im = Make();
  ProcedureEvents ev;
  Advance(im, 5000, Cine(15, 4), &ev);
  EXPECT_EQ(im.state().cine_runs, 1);
  EXPECT_EQ(im.state().cine_frames, 60);
  EXPECT_EQ(im.state().cine_s(), 4.0);
  EXPECT_FALSE(im.state().cine_on);
  ASSERT_EQ(ev.count, 2);
  EXPECT_EQ(ev.events[0].kind, ProcedureEventKind::CineStarted);
  EXPECT_EQ(ev.events[1].kind, ProcedureEventKind::CineEnded);
  EXPECT_NEAR(ev.events[1].time, 4.0, 1e-9);
  Advance(im, 3000, Cine(30, 2));
  EXPECT_EQ(im.state().cine_runs, 2);
  EXPECT_EQ(im.state().cine_frames, 120);
  // a run until stopped; fluoroscopy does not count while cine runs
  Advance(im, 1000, Cine(15, 0));
  Advance(im, 10, Fluoro(15));
  EXPECT_EQ(im.state().fluoro_s(), 0.0);
  ImagingCommand stop;
  stop.cine_stop = true;
  Advance(im, 1, stop);
  EXPECT_EQ(im.state().cine_runs, 3);
  EXPECT_EQ(im.state().cine_frames, 120 + 16);  // 1.010 s at 15 fps: frames at 0 .. 15/15 s
  EXPECT_EQ(im.state().cine_s(), 7.01);
  Advance(im, 1000);
  EXPECT_EQ(im.state().fluoro_s(), 1.001);  // the pedal still down, from the stop step on
}

TEST(Dose, CalibratedToTheDomainReferenceAtAp) {
  // DOMAIN.md §9 [127]: 13.9 mGy/min at 15 pps, 24.6 mGy per 10 s of cine (20 cm, AP)
  Imaging im = Make();
  Advance(im, 60000, Fluoro(15));
  EXPECT_NEAR(im.state().air_kerma_mGy(), 13.9, 1e-9);
  Imaging cine = Make();
  Advance(cine, 10000, Cine(15, 10));
  EXPECT_NEAR(cine.state().air_kerma_mGy(), 24.6, 1e-9);
}

TEST(Dose, GrowsWithPulseRateAsTheModelSays) {
  const ImagingDesc d;
  auto kerma = [&](Real pps) {
    Imaging im = Make(d);
    Advance(im, 60000, Fluoro(pps));
    return im.state().air_kerma;
  };
  const Real k15 = kerma(15);
  EXPECT_NEAR(kerma(30) / k15, 2.0, 1e-12);  // per pulse constant above 15 pps
  EXPECT_NEAR(kerma(7.5) / k15, std::pow(0.5, d.low_rate_exponent), 1e-12);
  EXPECT_NEAR(kerma(3.75) / k15, std::pow(0.25, d.low_rate_exponent), 1e-12);
  // DOMAIN.md §9 [130]: dropping from 12 to 3 pps cut the dose to 20 / 51 = 0.39; the model: 0.40
  EXPECT_NEAR(std::pow(0.25, d.low_rate_exponent), 0.39, 0.02);
  // cine is about 10x fluoroscopy per unit time (DOMAIN.md §9, Derived)
  Imaging cine = Make(d);
  Advance(cine, 60000, Cine(15, 60));
  EXPECT_NEAR(cine.state().air_kerma / k15, 24.6 * 6 / 13.9, 1e-9);
}

TEST(Dose, FieldSizeCollimationSidAndAngulation) {
  const ImagingDesc d;
  auto run = [&](CarmPose p) {
    Imaging im = Make(d);
    Advance(im, 1, Carm(p));
    Advance(im, 10000, Fluoro(15));
    return im.state();
  };
  CarmPose ref;
  const ImagingState a = run(ref);
  CarmPose big = ref;
  big.field = 0.25;
  const ImagingState b = run(big);
  // a larger field: less kerma per area (zoom^-1), more area (^2): DAP grows as field^(2 - n)
  EXPECT_NEAR(b.air_kerma / a.air_kerma, std::pow(0.20 / 0.25, d.zoom_exponent), 1e-12);
  EXPECT_NEAR(b.dap / a.dap, std::pow(0.25 / 0.20, 2 - d.zoom_exponent), 1e-12);
  EXPECT_GT(b.dap, a.dap);
  CarmPose coll = ref;
  coll.collimation_x = 0.5;
  const ImagingState c = run(coll);
  EXPECT_NEAR(c.air_kerma, a.air_kerma, 1e-15);
  EXPECT_NEAR(c.dap / a.dap, 0.5, 1e-12);
  CarmPose far = ref;
  far.sid = 1.2;
  EXPECT_NEAR(run(far).air_kerma / a.air_kerma, 1.44, 1e-12);
  // LAO 90: the beam crosses the 30 cm width instead of the 20 cm depth
  CarmPose lat = ref;
  lat.lao_deg = 90;
  // the AEC's technique for 10 cm more: more kerma, but less than a fixed 60 keV beam's exp(mu t)
  const double lat_ratio = run(lat).air_kerma / a.air_kerma;
  EXPECT_NEAR(lat_ratio, xray::AecKermaRatio(0.30, 0.20, false), 1e-9);
  EXPECT_GT(lat_ratio, 2.0);
  EXPECT_LT(lat_ratio, std::exp(20.0 * 0.10));
  CarmPose cra = ref;
  cra.cra_deg = 30;
  Imaging probe = Make(d);
  EXPECT_NEAR(probe.Thickness(cra), 0.20 / std::cos(30 * kDeg), 1e-12);
  EXPECT_GT(run(cra).air_kerma, a.air_kerma);
  // DAP = kerma x beam area at the reference point: (0.20 m x 0.60 / 1.0)^2 = 144 cm^2
  EXPECT_NEAR(a.dap / a.air_kerma, 0.0144, 1e-12);
}

TEST(Dose, ProjectionFollowsTheIssueConvention) {
  const Vec3 iso{0.01, -0.02, 0.27};
  const int px = 512;
  CarmPose ap;
  const CarmFrame f = MakeCarmFrame(ap, iso, 0.75);
  // AP: source posterior (+y), detector anterior
  EXPECT_GT(f.source.y, iso.y);
  EXPECT_LT(f.detector.y, iso.y);
  const DetectorPoint c = ProjectToDetector(f, iso, px);
  EXPECT_NEAR(c.px, 256, 1e-9);
  EXPECT_NEAR(c.py, 256, 1e-9);
  EXPECT_NEAR(c.magnification, 1.0 / 0.75, 1e-12);
  EXPECT_TRUE(c.in_front);
  // the patient's left on the viewer's right, cranial up
  EXPECT_GT(ProjectToDetector(f, iso + Vec3{0.02, 0, 0}, px).px, 256);
  EXPECT_LT(ProjectToDetector(f, iso + Vec3{0, 0, 0.02}, px).py, 256);
  // 10 mm at the isocentre spans 10 mm x magnification on the detector
  EXPECT_NEAR(ProjectToDetector(f, iso + Vec3{0.01, 0, 0}, px).x, 0.01 / 0.75, 1e-12);
  // LAO 90: detector at the patient's left, the spine (posterior) on the viewer's right
  CarmPose lao = ap;
  lao.lao_deg = 90;
  const CarmFrame fl = MakeCarmFrame(lao, iso, 0.75);
  EXPECT_GT(fl.detector.x, iso.x + 0.2);
  EXPECT_LT(fl.source.x, iso.x - 0.7);
  EXPECT_GT(ProjectToDetector(fl, iso + Vec3{0, 0.02, 0}, px).px, 256);
  // RAO 30 turns it the other way; CRA 30 tilts the detector toward the head
  CarmPose rao = ap;
  rao.lao_deg = -30;
  EXPECT_LT(MakeCarmFrame(rao, iso, 0.75).detector.x, iso.x);
  CarmPose cra = ap;
  cra.cra_deg = 30;
  const CarmFrame fc = MakeCarmFrame(cra, iso, 0.75);
  EXPECT_GT(fc.detector.z, iso.z);
  EXPECT_LT(fc.source.z, iso.z);
  // an orthonormal right-handed frame at any pose: u x v = d
  CarmPose any = ap;
  any.lao_deg = 37;
  any.cra_deg = -22;
  const CarmFrame fa = MakeCarmFrame(any, iso, 0.75);
  EXPECT_NEAR(Dot(fa.u, fa.v), 0, 1e-12);
  EXPECT_NEAR(Dot(fa.u, fa.d), 0, 1e-12);
  EXPECT_NEAR(Length(Cross(fa.u, fa.v) - fa.d), 0, 1e-12);
  // the table moves the isocentre in the patient
  CarmPose pan = ap;
  pan.table = Vec3{0.03, 0, 0};
  EXPECT_NEAR(ProjectToDetector(MakeCarmFrame(pan, iso, 0.75), iso + Vec3{0.03, 0, 0}, px).px, 256, 1e-9);
}

TEST(Dose, ProcedureCentreIsTheCoronaryTree) {
  auto a = simtest::ShippedAnatomy("pci_standard");
  const Vec3 c = ProcedureCentre(*a);
  const Vec3 lm = a->segments()[FindSegment(a->tree(), "left main")].centerline.front();
  EXPECT_LT(Distance(c, lm), 0.08);
}

TEST(Dose, BadCommandsAreRefusedAndChangeNothing) {
  Imaging im = Make();
  EXPECT_EQ(im.Check(Fluoro(10)), Refusal::BadPulseRate);
  EXPECT_EQ(im.Check(Cine(20, 4)), Refusal::BadCineRate);
  EXPECT_EQ(im.Check(Cine(15, -1)), Refusal::BadCineDuration);
  CarmPose p;
  p.lao_deg = 200;
  EXPECT_EQ(im.Check(Carm(p)), Refusal::BadCarm);
  p = CarmPose{};
  p.field = std::nan("");
  EXPECT_EQ(im.Check(Carm(p)), Refusal::BadCarm);
  EXPECT_NE(std::string(RefusalText(Refusal::BadPulseRate)).find("3.75"), std::string::npos);
  const uint64_t before = im.StateHash();
  ProcedureEvents ev;
  im.Step(1e-3, Fluoro(10), ev);
  ASSERT_EQ(ev.count, 1);
  EXPECT_EQ(ev.events[0].kind, ProcedureEventKind::CommandRefused);
  EXPECT_EQ(ev.events[0].refusal, Refusal::BadPulseRate);
  EXPECT_FALSE(im.state().fluoro_on);
  EXPECT_EQ(im.state().fluoro_pulses, 0);
  EXPECT_NE(im.StateHash(), before);  // only the clock moved
  ImagingDesc d;
  d.min_sid = 0.5;
  auto bad = Imaging::Create(d);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("min_sid"), std::string::npos);
}

TEST(Dose, MotorisedCarmMovesAtItsSpeed) {
  ImagingDesc d;
  d.rotation_speed_deg_s = 20;
  Imaging im = Make(d);
  CarmPose p;
  p.lao_deg = 30;
  p.cra_deg = -20;
  Advance(im, 1000, Carm(p));
  EXPECT_NEAR(im.state().carm.lao_deg, 20, 1e-9);
  EXPECT_NEAR(im.state().carm.cra_deg, -20, 1e-9);
  Advance(im, 1000);
  EXPECT_NEAR(im.state().carm.lao_deg, 30, 1e-9);
}

TEST(Dose, ProcedureStageIsDeterministic) {
  auto a = simtest::ShippedAnatomy("pci_standard:lad_prox_70");
  auto run = [&]() {
    auto p = Procedure::Create(a, ProcedureDesc{});
    EXPECT_TRUE(p);
    Procedure& pr = *p.value();
    ProcedureInput in;
    ProcedureOutput out;
    const int lm = FindSegment(a->tree(), "left main");
    for (int i = 0; i < 3000; ++i) {
      in = ProcedureInput{};
      if (i == 5) in.imaging = Fluoro(15);
      if (i == 100) {
        in.inject.start = true;
        in.inject.segment = lm;
        in.inject.s = 5e-3;
        in.inject.volume_mL = 6;
        in.inject.rate_mL_s = 3;
        CarmPose pose;
        pose.lao_deg = 30;
        pose.cra_deg = 20;
        in.imaging = Carm(pose);
      }
      if (i == 2000) in.imaging = Cine(15, 0.5);
      pr.Step(1e-3, in, out);
    }
    EXPECT_GT(pr.imaging().state().air_kerma, 0);
    EXPECT_GT(pr.contrast().state().total_mL, 5.99);
    return pr.StateHash();
  };
  EXPECT_EQ(run(), run());
}
