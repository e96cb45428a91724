#include "render/frame.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "platform/backend.h"
#include "render/projection.h"
#include "sim/script.h"

namespace app {

bool ParseViewKind(const std::string& s, ViewKind* kind) {
  if (s == "fluoro") *kind = ViewKind::Fluoro;
  else if (s == "dsa") *kind = ViewKind::Dsa;
  else if (s == "3d") *kind = ViewKind::ThreeD;
  else return false;
  return true;
}

sim::Status ParseCarm(const std::string& text, const sim::ImagingDesc& lim, sim::CarmPose* pose) {
  std::istringstream in(text);
  std::string word;
  double lao = 0, cra = 0;
  bool any = false, ap = false, have_lr = false, have_cc = false;
  auto bad = [&](const std::string& why) {
    return sim::MakeError(sim::ErrorCode::InvalidArgument, "--carm " + sim::QuoteToken(text) + ": " + why);
  };
  while (in >> word) {
    for (char& c : word) c = char(std::toupper(static_cast<unsigned char>(c)));
    if (word == "AP" || word == "PA") {
      if (any) return bad(word + " with other angles: give AP alone, or LAO/RAO and CRA/CAU angles");
      any = ap = true;
      continue;
    }
    const bool lr = word == "LAO" || word == "RAO", cc = word == "CRA" || word == "CAU";
    if (!lr && !cc) return bad(sim::QuoteToken(word) + " is not LAO, RAO, CRA, CAU or AP");
    if (ap) return bad(word + " after AP: give AP alone, or LAO/RAO and CRA/CAU angles");
    // each axis once: "LAO 30 LAO 40" names two positions of one axis
    if ((lr && have_lr) || (cc && have_cc))
      return bad(std::string(lr ? "LAO/RAO" : "CRA/CAU") + " given twice: one angle for each axis");
    (lr ? have_lr : have_cc) = true;
    std::string num;
    if (!(in >> num)) return bad(word + " needs an angle in degrees");
    char* end = nullptr;
    const double v = std::strtod(num.c_str(), &end);
    if (end == num.c_str() || *end || !std::isfinite(v) || v < 0) return bad(sim::QuoteToken(num) + " after " + word + " is not an angle >= 0");
    const double lim_deg = lr ? lim.max_lao_deg : lim.max_cra_deg;
    if (v > lim_deg)
      return bad(word + " " + num + " is beyond the C-arm's travel (at most " + std::to_string(int(lim_deg)) + " deg)");
    (lr ? lao : cra) = (word == "RAO" || word == "CAU") ? -v : v;
    any = true;
  }
  if (!any) return bad("give angles such as \"LAO 30 CRA 20\" or \"AP\"");
  pose->lao_deg = lao;
  pose->cra_deg = cra;
  return sim::Ok{};
}

XrayView WorldView(const sim::World& world, const std::optional<sim::CarmPose>& carm, int width, int height) {
  const sim::Imaging& im = world.procedure().imaging();
  XrayView v;
  const sim::CarmPose pose = carm ? *carm : im.state().carm;
  v.frame = sim::MakeCarmFrame(pose, im.desc().isocentre, im.desc().source_to_isocentre);
  v.width = width;
  v.height = height;
  v.collimation_x = pose.collimation_x;
  v.collimation_y = pose.collimation_y;
  return v;
}

sim::xray::Technique PulseTechnique(const sim::Imaging& im, const sim::CarmPose& pose, bool cine, double kerma) {
  sim::xray::Technique t = sim::xray::Aec(im.Thickness(pose), cine);
  const sim::xray::Beam b = sim::xray::MakeBeam(t);
  const double d_irp = im.desc().source_to_isocentre - im.desc().reference_point_offset;
  const double per_mas = b.kerma_per_mas_1m / (d_irp * d_irp);
  if (per_mas > 0) t.ma = kerma / per_mas / (t.pulse_ms * 1e-3);
  return t;
}

double DetectorDose(const sim::Imaging& im, const sim::CarmPose& pose, ViewKind kind, bool cine, double rate) {
  if (kind == ViewKind::Dsa) return 600e-9;
  if (cine) return 200e-9;
  const double k15 = im.PulseKerma(pose, 15);
  return 40e-9 * (k15 > 0 ? im.PulseKerma(pose, rate) / k15 : 1);
}

sim::Result<std::unique_ptr<FrameRenderer>> FrameRenderer::Create(const sim::Anatomy& anatomy, uint32_t seed,
                                                                  const CtSetup& ct) {
  std::unique_ptr<FrameRenderer> r(new FrameRenderer());
  if (!ct.empty()) {
    auto vol = DrrVolume::Load(ct, anatomy, &r->ct_placement_);
    if (!vol) return vol.error();
    r->drr_ = std::make_unique<DrrWorker>(std::move(vol.value()));
  }
  auto x = XrayRenderer::Create();
  if (!x) return x.error();
  auto v = View3dRenderer::Create();
  if (!v) return v.error();
  r->xray_ = std::move(x.value());
  r->view3d_ = std::move(v.value());
  r->anatomy_ = BuildXrayAnatomy(anatomy, seed);
  r->xray_->SetAnatomy(r->anatomy_);
  r->view3d_->SetAnatomy(r->anatomy_);
  return r;
}

sim::Result<Picture> FrameRenderer::Render(const sim::World& world, const FrameRequest& req) {
  FillXrayFrame(world, anatomy_, frame_);
  const XrayView view = WorldView(world, req.carm, req.width, req.height);
  Picture pic;
  pic.width = req.width;
  pic.height = req.height;
  if (req.kind == ViewKind::ThreeD) {
    // far enough back for the procedure region to fill the view (the coronary tree from 0.24 m)
    Camera3d cam;
    cam.distance = std::max(cam.distance, 1.15 * anatomy_.region_radius / std::tan(0.5 * cam.fov_deg * sim::kDeg));
    view3d_->Render(frame_, view, cam, req.width, req.height);
    pic.channels = 4;
    pic.pixels = view3d_->ReadRgba();
    return pic;
  }
  const sim::Imaging& im = world.procedure().imaging();
  const sim::ImagingState& st = im.state();
  const sim::CarmPose pose = req.carm ? *req.carm : st.carm;
  UpdatePatient(view, true);
  XrayChain chain;
  chain.seed = req.seed;
  chain.frame = uint32_t(st.fluoro_pulses + st.cine_frames);
  // fluoroscopy reads the panel binned 2 x 2 (a picture of 768 pixels or more stands for the
  // panel's ~1000 native ones; a smaller one is already coarser than the panel); cine and DSA
  // read every pixel
  chain.binning = req.kind == ViewKind::Fluoro && !st.cine_on && std::min(req.width, req.height) >= 768 ? 2 : 1;
  // a DSA acquisition frame takes about three cine frames' dose (GK), a cine frame ~10 pulses
  const bool cine = req.kind == ViewKind::Dsa || st.cine_on;
  const double kerma = (req.kind == ViewKind::Dsa ? 3 * im.FrameKerma(pose)
                        : st.cine_on                ? im.FrameKerma(pose)
                                                    : im.PulseKerma(pose, st.pulse_rate)) *
                       req.dose_scale;
  chain.technique = PulseTechnique(im, pose, cine, kerma);
  if (req.noise) chain.detector_gy = DetectorDose(im, pose, req.kind, st.cine_on, st.pulse_rate) * req.dose_scale;
  if (req.recursive && req.kind != ViewKind::Dsa) chain.recursive_k = kMonitorRecursiveK;
  if (req.kind == ViewKind::Dsa) {
    // the mask: the same pose and instruments before the contrast, its own pulse's noise
    XrayChain mask = chain;
    mask.frame = chain.frame + 0x9E3779B9u;
    xray_->ExposeMask(frame_, view, mask);
    chain.mode = XrayMode::Dsa;
  }
  xray_->Expose(frame_, view, chain);
  pic.channels = 1;
  pic.pixels = xray_->ReadGrey();
  return pic;
}

void FrameRenderer::UpdatePatient(const XrayView& view, bool wait) {
  if (!drr_) return;
  std::shared_ptr<const DrrImage> img;
  if (wait) {
    img = drr_->Wait(view);
  } else {
    drr_->Request(view);
    img = drr_->Latest();
  }
  if (!img || img == drr_shown_) return;
  drr_shown_ = img;
  xray_->SetPatientPaths(img->soft.data(), img->bone.data(), img->width, img->height);
}

bool FrameRenderer::Pulse(const sim::World& world, const FrameRequest& req) {
  const sim::ImagingState& st = world.procedure().imaging().state();
  const int64_t pulse = st.fluoro_pulses + st.cine_frames;
  if (!(st.fluoro_on || st.cine_on) || pulse == last_pulse_) return false;
  last_pulse_ = pulse;
  FrameRequest r = req;
  if (r.kind == ViewKind::ThreeD) r.kind = ViewKind::Fluoro;
  r.recursive = true;
  return bool(Render(world, r));
}

sim::Result<std::unique_ptr<Backend>> MakeOffscreenContext() {
  std::string error;
  // the renderers draw into their own framebuffers: the context's own buffer stays tiny
  auto b = CreateOffscreenBackend(16, 16, &error);
  if (!b) return sim::MakeError(sim::ErrorCode::NotFound, "no OpenGL context: " + error);
  return b;
}

bool WritePicture(const std::string& path, const Picture& p) {
  return p.channels == 1 ? WritePngGrey(path, p.width, p.height, p.pixels) : WritePngRgba(path, p.width, p.height, p.pixels);
}

}  // namespace app
