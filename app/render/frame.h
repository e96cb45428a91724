// One picture of a World's state: the fluoroscopy pulse, the DSA frame or the 3D view, in an
// offscreen OSMesa context or whatever context is current. Used by `irsim render`, the headless
// run and the image tests, so a frame is made one way everywhere.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/drr.h"
#include "render/view3d.h"
#include "render/xray_renderer.h"
#include "render/xray_scene.h"
#include "sim/world.h"

namespace app {

enum class ViewKind { Fluoro, Dsa, ThreeD };
/// "fluoro", "dsa", "3d" -> the kind; false for anything else.
bool ParseViewKind(const std::string& s, ViewKind* kind);

/// "LAO 30 CRA 20", "RAO 20 CAU 15", "AP", "LAO 90" (pairs in any order) into the pose's
/// angles; an error names the token and the travel limits (ImagingDesc max_lao_deg / max_cra_deg).
sim::Status ParseCarm(const std::string& text, const sim::ImagingDesc& limits, sim::CarmPose* pose);

struct FrameRequest {
  ViewKind kind = ViewKind::Fluoro;
  int width = 1024, height = 1024;
  uint32_t seed = 1;                ///< noise and patient
  std::optional<sim::CarmPose> carm; ///< instead of the World's C-arm
  bool noise = true;                ///< quantum noise from the dose per pulse
  double dose_scale = 1;            ///< times the World's dose per pulse (tests of the noise)
  /// the live monitor's recursive noise filter over the pulses (fluoroscopy and cine, not DSA):
  /// Pulse sets it; a single picture is one pulse as detected
  bool recursive = false;
};

struct Picture {
  int width = 0, height = 0, channels = 0;  ///< 1 grey (X-ray), 4 RGBA (3D)
  std::vector<uint8_t> pixels;              ///< rows top first
};

/// The view a World's C-arm (or `carm`) gives at this size.
XrayView WorldView(const sim::World& world, const std::optional<sim::CarmPose>& carm, int width, int height);

/// The AEC's technique for a pulse (cine frame when `cine`) at a pose: kVp from the patient's
/// thickness along the central ray (sim::Imaging::Thickness, taken as water-equivalent), mA from
/// the pulse's reference-point kerma `kerma` (unit: Gy) over the tube's output at that distance.
sim::xray::Technique PulseTechnique(const sim::Imaging& imaging, const sim::CarmPose& pose, bool cine, double kerma);

/// The AEC's detector dose per pulse behind the patient (unit: Gy): 40 nGy per fluoroscopy pulse
/// at 15 pulses/s (more per pulse at lower rates, as the reference-point kerma), 200 nGy per cine
/// frame, 600 nGy per DSA frame (cardiac flat-panel settings, GK).
double DetectorDose(const sim::Imaging& imaging, const sim::CarmPose& pose, ViewKind kind, bool cine, double pulse_rate);

/// The renderers for one anatomy. Needs a current GL 3.3 context.
class FrameRenderer {
 public:
  /// With `ct` (not empty): the patient is that CT's DRR (render/drr.h) instead of the procedural one.
  static sim::Result<std::unique_ptr<FrameRenderer>> Create(const sim::Anatomy& anatomy, uint32_t seed,
                                                            const CtSetup& ct = {});
  /// The picture of the World now. DSA: a mask exposed from the same state without contrast,
  /// then the live frame, subtracted.
  sim::Result<Picture> Render(const sim::World& world, const FrameRequest& req);
  /// The live monitor, called as often as the screen redraws: a new fluoroscopy pulse or cine
  /// frame of the World (its pulse count moved on since the last call) is exposed into
  /// xray().texture(); otherwise, and whenever the pedal is up, the last image is held (last-image
  /// hold). True when it exposed.
  bool Pulse(const sim::World& world, const FrameRequest& req);
  XrayRenderer& xray() { return *xray_; }
  View3dRenderer& view3d() { return *view3d_; }
  const XrayAnatomy& anatomy() const { return anatomy_; }
  XrayFrame& frame() { return frame_; }
  /// With a CT: the DRR for `view` into the X-ray renderer before an exposure. `wait`: its
  /// full-size image now (headless); else the worker's newest (coarse while the C-arm moves).
  void UpdatePatient(const XrayView& view, bool wait);
  /// How the CT was placed (empty without one).
  const std::string& ct_placement() const { return ct_placement_; }
  DrrWorker* drr() { return drr_.get(); }

 private:
  FrameRenderer() = default;
  XrayAnatomy anatomy_;
  XrayFrame frame_;
  std::unique_ptr<XrayRenderer> xray_;
  std::unique_ptr<View3dRenderer> view3d_;
  int64_t last_pulse_ = -1;
  std::unique_ptr<DrrWorker> drr_;
  std::shared_ptr<const DrrImage> drr_shown_;
  std::string ct_placement_;
};

/// An offscreen GL 3.3 core context (OSMesa), or the reason there is none.
class Backend;
sim::Result<std::unique_ptr<Backend>> MakeOffscreenContext();

/// Writes a picture as PNG; false when it cannot be written.
bool WritePicture(const std::string& path, const Picture& p);

}  // namespace app
