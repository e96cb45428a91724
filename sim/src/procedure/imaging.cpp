// Fluoroscopy pedal, cine runs, an estimated dose, and the C-arm geometry with its projection.
//
// Times and counts are exact: time in integer nanoseconds, pulses and frames counted as the
// instants t0 + k / rate inside each step (a run's first pulse at its start), with the rates in
// quarter pulses per second (3.75 pps = 15), so 4 s of cine at 15 fps is 60 frames, not 59 or 61.
// Cine overrides the fluoroscopy pedal while it runs (fluoroscopy time does not grow then).
//
// Dose (an estimate, calibrated, not a dosimeter). Air kerma at the interventional reference
// point (IRP, 15 cm from the isocentre toward the source, IEC 60601-2-43) per pulse or frame:
//   K = K_ref(mode, rate) x A(t) / A(t_ref) x (SID / SID_ref)^2 x (F_ref / F)^n
//   - K_ref: fluoroscopy 13.9 mGy/min at 15 pps, cine 24.6 mGy per 10 s at 15 fps, the medians
//     of 18 systems on 20 cm acrylic (DOMAIN.md §9 [127]). Per pulse constant from 15 to 30 pps
//     (30 pps doubles the dose rate, [128]); below 15 pps the dose rate goes as rate^0.66, the
//     fit of "51 % of continuous at 12 pps, 20 % at 3 pps" ([130]): systems raise the dose per
//     pulse at low rates. Cine per frame constant.
//   - t: patient thickness along the central ray (an elliptic chest AP x lateral, / cos of the
//     cranio-caudal angle), taken as water-equivalent; automatic exposure control picks kVp for
//     it (sim/xray_beam.h Aec) and the mA that holds the detector's signal: 1 / A(t) is the CsI
//     signal per unit reference-point kerma of that beam through t of water (xray::AecKermaRatio),
//     so the dose follows the technique (kVp up with thickness: less than a fixed beam's exp(mu t)).
//   - SID^2: AEC holds the detector dose, so the source output grows with the square of SID.
//   - F^-n: a smaller field (zoom) needs more dose per area, n = 1 for a flat panel (GK).
// DAP = sum K x beam area at the IRP (the collimated field scaled from the detector to the IRP).
// Check against DOMAIN.md §3 reference levels: 6 min of 15 pps fluoroscopy + 10 cine runs of 4 s
// at AP with the defaults give 83 + 98 mGy and 12 + 14 Gy cm^2, 26 Gy cm^2 before the oblique
// views' thicker paths (x1.5-3) - the DRLs of coronary angiography are 35-57 Gy cm^2 ([54][56]).
//
// C-arm (issue 12 convention): beam direction d = (sin a cos b, -cos a cos b, sin b) for LAO a,
// CRA b (at AP the source is at +y, posterior); image right u = (cos a, sin a, 0), up
// v = (-sin b sin a, sin b cos a, cos b): at AP the patient's left (+x) is on the viewer's right
// and cranial (+z) up. That is R_z(a) R_x(-b) applied to the AP frame: the CRA tilt about the
// C-arm's own lateral axis, the LAO turn about the patient's long axis.
#include <algorithm>
#include <cmath>
#include <string>

#include "sim/procedure.h"
#include "sim/xray_beam.h"

namespace sim {

namespace {
uint64_t Fnv(uint64_t h, const void* p, size_t n) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  return h;
}
// instants k / rate (k >= 0) in [0, e): ceil(e rate), rate in quarter pulses per second
int64_t PulsesBefore(int64_t e_ns, int64_t quarter_rate) {
  if (e_ns <= 0) return 0;
  const int64_t num = e_ns * quarter_rate, den = 4000000000LL;
  return (num + den - 1) / den;
}
int64_t QuarterRate(Real rate) { return static_cast<int64_t>(std::llround(rate * 4)); }
bool ValidPulseRate(Real r) { return r == 3.75 || r == 7.5 || r == 15 || r == 30; }
bool ValidCineRate(Real r) { return r == 15 || r == 30; }
std::string Num(Real v) { return std::to_string(v); }
}  // namespace

CarmFrame MakeCarmFrame(const CarmPose& pose, const Vec3& isocentre, Real source_to_isocentre) {
  const Real a = pose.lao_deg * kDeg, b = pose.cra_deg * kDeg;
  const Real ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  CarmFrame f;
  f.isocentre = isocentre + pose.table;
  f.d = Vec3{sa * cb, -ca * cb, sb};
  f.u = Vec3{ca, sa, 0};
  f.v = Vec3{-sb * sa, sb * ca, cb};
  f.source = f.isocentre - f.d * source_to_isocentre;
  f.detector = f.source + f.d * pose.sid;
  f.sid = pose.sid;
  f.field = pose.field;
  return f;
}

DetectorPoint ProjectToDetector(const CarmFrame& f, const Vec3& p, int image_px) {
  DetectorPoint out;
  const Vec3 rel = p - f.source;
  out.depth = Dot(rel, f.d);
  if (out.depth <= 0) return out;
  out.magnification = f.sid / out.depth;
  out.x = Dot(rel, f.u) * out.magnification;
  out.y = Dot(rel, f.v) * out.magnification;
  out.px = (out.x / f.field + 0.5) * image_px;
  out.py = (0.5 - out.y / f.field) * image_px;
  out.in_front = out.depth < f.sid;
  return out;
}

Vec3 ProcedureCentre(const Anatomy& anatomy) {
  Aabb box, all;
  const auto& segs = anatomy.segments();
  for (size_t i = 0; i < segs.size(); ++i) {
    const std::string& region = anatomy.tree().segments[i].region;
    const bool trunk = region == "access" || region == "aorta";
    for (const Vec3& p : segs[i].centerline) {
      all.Add(p);
      if (!trunk) box.Add(p);
    }
  }
  const Aabb& b = box.Empty() ? all : box;
  return b.Empty() ? Vec3{} : (b.lo + b.hi) * 0.5;
}

Result<Imaging> Imaging::Create(const ImagingDesc& d) {
  // the AEC's kerma tables are built on first use: build them here, so no step allocates
  (void)xray::AecKermaRatio(0.2, 0.2, false);
  (void)xray::AecKermaRatio(0.2, 0.2, true);
  auto bad = [](const char* field, Real v, const char* want) {
    return MakeError(ErrorCode::InvalidArgument, std::string("ImagingDesc.") + field + " = " + Num(v) + ": must be " + want);
  };
  auto pos = [](Real v) { return std::isfinite(v) && v > 0; };
  if (!IsFinite(d.isocentre)) return MakeError(ErrorCode::InvalidArgument, "ImagingDesc.isocentre is not finite");
  if (!pos(d.source_to_isocentre)) return bad("source_to_isocentre", d.source_to_isocentre, "> 0 (m)");
  if (!(std::isfinite(d.reference_point_offset) && d.reference_point_offset >= 0 &&
        d.reference_point_offset < d.source_to_isocentre))
    return bad("reference_point_offset", d.reference_point_offset, "in [0, source_to_isocentre)");
  if (!pos(d.fluoro_mGy_per_min_15pps)) return bad("fluoro_mGy_per_min_15pps", d.fluoro_mGy_per_min_15pps, "> 0");
  if (!pos(d.cine_mGy_per_10s_15fps)) return bad("cine_mGy_per_10s_15fps", d.cine_mGy_per_10s_15fps, "> 0");
  if (!(std::isfinite(d.low_rate_exponent) && d.low_rate_exponent > 0 && d.low_rate_exponent <= 1))
    return bad("low_rate_exponent", d.low_rate_exponent, "in (0, 1]");
  if (!pos(d.reference_thickness)) return bad("reference_thickness", d.reference_thickness, "> 0 (m)");
  if (!pos(d.reference_sid)) return bad("reference_sid", d.reference_sid, "> 0 (m)");
  if (!pos(d.reference_field)) return bad("reference_field", d.reference_field, "> 0 (m)");
  if (!(std::isfinite(d.zoom_exponent) && d.zoom_exponent >= 0 && d.zoom_exponent <= 2))
    return bad("zoom_exponent", d.zoom_exponent, "in [0, 2]");
  if (!pos(d.patient_ap)) return bad("patient_ap", d.patient_ap, "> 0 (m)");
  if (!pos(d.patient_lateral)) return bad("patient_lateral", d.patient_lateral, "> 0 (m)");
  if (!(std::isfinite(d.max_lao_deg) && d.max_lao_deg >= 0 && d.max_lao_deg <= 180)) return bad("max_lao_deg", d.max_lao_deg, "in [0, 180]");
  if (!(std::isfinite(d.max_cra_deg) && d.max_cra_deg >= 0 && d.max_cra_deg < 90)) return bad("max_cra_deg", d.max_cra_deg, "in [0, 90)");
  if (!(pos(d.min_sid) && d.max_sid >= d.min_sid && d.min_sid > d.source_to_isocentre))
    return bad("min_sid", d.min_sid, "> source_to_isocentre and <= max_sid");
  if (!(pos(d.min_field) && d.max_field >= d.min_field)) return bad("min_field", d.min_field, "> 0 and <= max_field");
  if (!(std::isfinite(d.rotation_speed_deg_s) && d.rotation_speed_deg_s >= 0))
    return bad("rotation_speed_deg_s", d.rotation_speed_deg_s, ">= 0 (0 = at once)");
  Imaging im;
  im.desc_ = d;
  im.state_.carm.sid = std::clamp(im.state_.carm.sid, d.min_sid, d.max_sid);
  im.state_.carm.field = std::clamp(im.state_.carm.field, d.min_field, d.max_field);
  im.state_.carm_target = im.state_.carm;
  return im;
}

Refusal Imaging::Check(const ImagingCommand& cmd) const {
  if (cmd.fluoro == ImagingCommand::Pedal::On && !ValidPulseRate(cmd.pulse_rate)) return Refusal::BadPulseRate;
  if (cmd.cine_start) {
    if (!ValidCineRate(cmd.cine_fps)) return Refusal::BadCineRate;
    if (!std::isfinite(cmd.cine_duration) || cmd.cine_duration < 0 || cmd.cine_duration > 3600) return Refusal::BadCineDuration;
  }
  if (cmd.set_carm) {
    const CarmPose& p = cmd.carm;
    const ImagingDesc& d = desc_;
    if (!std::isfinite(p.lao_deg) || std::fabs(p.lao_deg) > d.max_lao_deg) return Refusal::BadCarm;
    if (!std::isfinite(p.cra_deg) || std::fabs(p.cra_deg) > d.max_cra_deg) return Refusal::BadCarm;
    if (!std::isfinite(p.sid) || p.sid < d.min_sid || p.sid > d.max_sid) return Refusal::BadCarm;
    if (!std::isfinite(p.field) || p.field < d.min_field || p.field > d.max_field) return Refusal::BadCarm;
    if (!(p.collimation_x > 0 && p.collimation_x <= 1 && p.collimation_y > 0 && p.collimation_y <= 1)) return Refusal::BadCarm;
    if (!IsFinite(p.table) || Length(p.table) > 1.0) return Refusal::BadCarm;
  }
  return Refusal::None;
}

Real Imaging::Thickness(const CarmPose& pose) const {
  const Real a = pose.lao_deg * kDeg, b = std::min(std::fabs(pose.cra_deg), 80.0) * kDeg;
  const Real ha = 0.5 * desc_.patient_ap, hl = 0.5 * desc_.patient_lateral;
  // chord through the centre of the ellipse along (sin a, -cos a)
  const Real sa = std::sin(a) / hl, ca = std::cos(a) / ha;
  return 2.0 / std::sqrt(sa * sa + ca * ca) / std::cos(b);
}

namespace {
// the AEC holds the detector's signal: the reference point's kerma follows the technique it picks
// for the thickness (sim/xray_beam.h: kVp up with thickness, so less than exp(mu t) would need)
Real Geometry(const ImagingDesc& d, const CarmPose& pose, Real thickness, bool cine) {
  const Real sid = pose.sid / d.reference_sid;
  return xray::AecKermaRatio(thickness, d.reference_thickness, cine) * sid * sid *
         std::pow(d.reference_field / pose.field, d.zoom_exponent);
}
}  // namespace

Real Imaging::PulseKerma(const CarmPose& pose, Real rate) const {
  const Real k15 = desc_.fluoro_mGy_per_min_15pps * 1e-3 / (15.0 * 60.0);
  const Real per_pulse = rate >= 15 ? 1.0 : std::pow(rate / 15.0, desc_.low_rate_exponent - 1.0);
  return k15 * per_pulse * Geometry(desc_, pose, Thickness(pose), false);
}

Real Imaging::FrameKerma(const CarmPose& pose) const {
  const Real k = desc_.cine_mGy_per_10s_15fps * 1e-3 / 150.0;
  return k * Geometry(desc_, pose, Thickness(pose), true);
}

Real Imaging::BeamAreaAtReference(const CarmPose& pose) const {
  const Real scale = (desc_.source_to_isocentre - desc_.reference_point_offset) / pose.sid;
  return (pose.field * pose.collimation_x * scale) * (pose.field * pose.collimation_y * scale);
}

void Imaging::Step(Real dt, const ImagingCommand& cmd, ProcedureEvents& events) {
  ImagingState& s = state_;
  if (!(dt > 0) || !std::isfinite(dt)) return;
  const Refusal r = Check(cmd);
  if (r != Refusal::None) {
    ProcedureEvent e;
    e.kind = ProcedureEventKind::CommandRefused;
    e.time = s.time;
    e.refusal = r;
    events.Add(e);
  } else {
    if (cmd.set_carm) {
      s.carm_target = cmd.carm;
      if (desc_.rotation_speed_deg_s <= 0) s.carm = cmd.carm;
      else {
        // everything but the angles at once
        const Real lao = s.carm.lao_deg, cra = s.carm.cra_deg;
        s.carm = cmd.carm;
        s.carm.lao_deg = lao;
        s.carm.cra_deg = cra;
      }
    }
    if (cmd.fluoro == ImagingCommand::Pedal::On && (!s.fluoro_on || s.pulse_rate != cmd.pulse_rate)) {
      s.fluoro_on = true;
      s.pulse_rate = cmd.pulse_rate;
      s.fluoro_on_ns = 0;
    } else if (cmd.fluoro == ImagingCommand::Pedal::Off) {
      s.fluoro_on = false;
    }
    if ((cmd.cine_stop || cmd.cine_start) && s.cine_on) {
      s.cine_on = false;
      ProcedureEvent e;
      e.kind = ProcedureEventKind::CineEnded;
      e.time = s.time;
      e.value = static_cast<Real>(s.cine_frames);
      events.Add(e);
    }
    if (cmd.cine_start) {
      s.cine_on = true;
      s.cine_fps = cmd.cine_fps;
      s.cine_duration_ns = std::llround(cmd.cine_duration * 1e9);
      s.cine_on_ns = 0;
      ++s.cine_runs;
      ProcedureEvent e;
      e.kind = ProcedureEventKind::CineStarted;
      e.time = s.time;
      events.Add(e);
    }
  }
  // motorised angulation toward the target
  if (desc_.rotation_speed_deg_s > 0) {
    const Real step = desc_.rotation_speed_deg_s * dt;
    s.carm.lao_deg += std::clamp(s.carm_target.lao_deg - s.carm.lao_deg, -step, step);
    s.carm.cra_deg += std::clamp(s.carm_target.cra_deg - s.carm.cra_deg, -step, step);
  }
  const int64_t dt_ns = std::llround(dt * 1e9);
  if (s.cine_on) {
    int64_t run = dt_ns;
    if (s.cine_duration_ns > 0) run = std::min(run, s.cine_duration_ns - s.cine_on_ns);
    const int64_t qr = QuarterRate(s.cine_fps);
    const int64_t frames = PulsesBefore(s.cine_on_ns + run, qr) - PulsesBefore(s.cine_on_ns, qr);
    s.cine_on_ns += run;
    s.cine_ns += run;
    s.cine_frames += frames;
    const Real k = FrameKerma(s.carm);
    s.air_kerma += frames * k;
    s.dap += frames * k * BeamAreaAtReference(s.carm);
    if (s.cine_duration_ns > 0 && s.cine_on_ns >= s.cine_duration_ns) {
      s.cine_on = false;
      ProcedureEvent e;
      e.kind = ProcedureEventKind::CineEnded;
      e.time = s.time + dt;
      e.value = static_cast<Real>(s.cine_frames);
      events.Add(e);
    }
  } else if (s.fluoro_on) {
    const int64_t qr = QuarterRate(s.pulse_rate);
    const int64_t pulses = PulsesBefore(s.fluoro_on_ns + dt_ns, qr) - PulsesBefore(s.fluoro_on_ns, qr);
    s.fluoro_on_ns += dt_ns;
    s.fluoro_ns += dt_ns;
    s.fluoro_pulses += pulses;
    const Real k = PulseKerma(s.carm, s.pulse_rate);
    s.air_kerma += pulses * k;
    s.dap += pulses * k * BeamAreaAtReference(s.carm);
  }
  s.time += dt;
}

uint64_t Imaging::StateHash() const {
  const ImagingState& s = state_;
  uint64_t h = 1469598103934665603ULL;
  const Real reals[] = {s.time, s.pulse_rate, s.cine_fps, s.air_kerma, s.dap,
                        s.carm.lao_deg, s.carm.cra_deg, s.carm.sid, s.carm.field, s.carm.collimation_x,
                        s.carm.collimation_y, s.carm.table.x, s.carm.table.y, s.carm.table.z,
                        s.carm_target.lao_deg, s.carm_target.cra_deg};
  const int64_t ints[] = {s.fluoro_ns, s.fluoro_on_ns, s.fluoro_pulses, s.cine_duration_ns, s.cine_on_ns,
                          s.cine_ns, s.cine_runs, s.cine_frames, s.fluoro_on ? 1 : 0, s.cine_on ? 1 : 0};
  h = Fnv(h, reals, sizeof reals);
  h = Fnv(h, ints, sizeof ints);
  return h;
}

// [SECTION] the procedure stage ----------------------------------------------------------------

const char* ProcedureEventKindName(ProcedureEventKind k) {
  switch (k) {
    case ProcedureEventKind::InjectionStarted: return "InjectionStarted";
    case ProcedureEventKind::InjectionEnded: return "InjectionEnded";
    case ProcedureEventKind::InjectionRefused: return "InjectionRefused";
    case ProcedureEventKind::ContrastWarning: return "ContrastWarning";
    case ProcedureEventKind::ContrastLimit: return "ContrastLimit";
    case ProcedureEventKind::CineStarted: return "CineStarted";
    case ProcedureEventKind::CineEnded: return "CineEnded";
    case ProcedureEventKind::CommandRefused: return "CommandRefused";
    case ProcedureEventKind::BalloonInflated: return "BalloonInflated";
    case ProcedureEventKind::BalloonDeflated: return "BalloonDeflated";
    case ProcedureEventKind::BalloonBurst: return "BalloonBurst";
    case ProcedureEventKind::StentDeployed: return "StentDeployed";
    case ProcedureEventKind::Dissection: return "Dissection";
    case ProcedureEventKind::WirePositionLost: return "WirePositionLost";
    case ProcedureEventKind::Perforation: return "Perforation";
  }
  return "?";
}

const char* RefusalText(Refusal r) {
  switch (r) {
    case Refusal::None: return "accepted";
    case Refusal::BadVolume: return "injection volume must be a finite number of mL > 0";
    case Refusal::BadRate: return "injection rate must be a finite number of mL/s > 0 and within the injector's maximum";
    case Refusal::BadTip: return "the injecting tip is not in a vessel segment";
    case Refusal::Busy: return "an injection is already running";
    case Refusal::VolumeLimit: return "the contrast volume limit has been reached";
    case Refusal::CountLimit: return "the injection count limit has been reached";
    case Refusal::BadPulseRate: return "fluoroscopy pulse rate must be 3.75, 7.5, 15 or 30 pulses/s";
    case Refusal::BadCineRate: return "cine frame rate must be 15 or 30 frames/s";
    case Refusal::BadCineDuration: return "cine duration must be a finite number of seconds in [0, 3600]";
    case Refusal::BadCarm: return "C-arm pose out of range (angles, SID, field, collimation or table)";
  }
  return "?";
}

Result<std::unique_ptr<Procedure>> Procedure::Create(std::shared_ptr<const Anatomy> anatomy, const ProcedureDesc& desc) {
  if (!anatomy) return MakeError(ErrorCode::InvalidArgument, "Procedure::Create: no anatomy");
  auto c = ContrastModel::Create(anatomy, desc.contrast);
  if (!c) return c.error();
  ImagingDesc id = desc.imaging;
  if (desc.isocentre_from_anatomy) id.isocentre = ProcedureCentre(*anatomy);
  auto im = Imaging::Create(id);
  if (!im) return im.error();
  return std::unique_ptr<Procedure>(new Procedure(std::move(c.value()), std::move(im.value())));
}

Refusal Procedure::Check(const ProcedureInput& in) const {
  const Refusal r = contrast_->Check(in.inject);
  return r != Refusal::None ? r : imaging_.Check(in.imaging);
}

void Procedure::Step(Real dt, const ProcedureInput& in, ProcedureOutput& out) {
  out.events.Clear();
  contrast_->Step(dt, in.inject, out.events);
  imaging_.Step(dt, in.imaging, out.events);
}

uint64_t Procedure::StateHash() const { return contrast_->StateHash() ^ (imaging_.StateHash() * 1099511628211ULL); }

}  // namespace sim
