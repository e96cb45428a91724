// The patient from a CT: a digitally reconstructed radiograph (DRR) for the C-arm's projection.
// Each detector pixel's ray (the same source-to-pixel ray the vessels' impostors use,
// render/xray_renderer.h) is marched through the CT by Joseph's method (a bilinear sample per
// slice); each sample's HU is
// split into two basis materials, soft-tissue-equivalent and bone-equivalent path length (unit:
// m), so a detector with energy bins can weigh them per bin (L = mu_soft(E) L_soft + mu_bone(E)
// L_bone); today's single 60 keV detector uses kDrrMuSoft / kDrrMuBone.
//
// HU split (a two-material basis decomposition, as in Alvarez & Macovski 1976 and the
// threshold/density split of DeepDRR, Unberath et al. 2018): at or below 0 HU a voxel is soft
// tissue of relative density 1 + HU/1000 (lung, fat, air); above 0 HU a mix of soft tissue (0 HU)
// and cortical bone (kCorticalHu), linear in HU. A CT's iodine is high-Z like bone and falls in
// the bone basis; `CtIodine::Remove` sets voxels from iodine_hu up to kIodineMaxHu to blood.
//
// The pose's image is cached; DrrWorker recomputes on its own thread (coarse while the C-arm
// moves, full size when it stops).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "content/ct_volume.h"
#include "render/xray_renderer.h"
#include "sim/anatomy.h"
#include "sim/anatomy_import.h"
#include "sim/status.h"

namespace app {

constexpr double kCorticalHu = 1500;   ///< a 120 kVp CT's dense cortical bone (GK: 1200-1900)
constexpr double kBloodHu = 40;        ///< unenhanced blood, what removed iodine becomes
constexpr float kDrrMuSoft = 21.7f;    ///< soft tissue at 60 keV (1/m; DOMAIN.md §5)
constexpr float kDrrMuBone = 60.4f;    ///< cortical bone at 60 keV (1/m; DOMAIN.md §5)

/// The CT ready for rays: HU after the iodine option at full and half resolution and the map
/// from the trainer's frame to voxel indices.
class DrrVolume {
 public:
  /// Loads the file and places it. Without a frame: the CT's contrast-filled heart and aortic
  /// root (the centroid of 150-600 HU voxels in the central half of the grid) on the anatomy's
  /// aortic root end, or the grid's centre on the procedure centre when the anatomy has no
  /// aortic root or the CT no enhanced blood; `placement` says which (for the user).
  static sim::Result<std::shared_ptr<const DrrVolume>> Load(const CtSetup& setup, const sim::Anatomy& anatomy,
                                                            std::string* placement = nullptr);
  /// From a read volume with `to_trainer` (CT patient frame -> trainer frame).
  static std::shared_ptr<const DrrVolume> Make(CtVolume ct, const sim::FrameTransform& to_trainer, CtIodine iodine,
                                               double iodine_hu);

  /// The trainer point (m) where the CT's enhanced-blood centroid lies, and whether it has one.
  sim::Vec3 anchor() const { return anchor_; }
  const CtVolume& ct() const { return full_.ct; }

  struct Level {
    CtVolume ct;                 ///< hu after the iodine option
    double to_index[3][4] = {};  ///< trainer point (m) -> voxel index
    double step = 0;             ///< the smallest voxel edge (unit: m)
    float box[2][3] = {};        ///< index-space box of the voxels above air (rays are clipped to it)
    std::vector<float> hu_float; ///< the same HU as floats (the coarse level only), or empty
  };
  const Level& level(bool coarse) const { return coarse ? half_ : full_; }

 private:
  Level full_, half_;
  sim::Vec3 anchor_;
};

/// Path lengths per pixel (unit: m) for a view, rows bottom first (GL's order: row r is the
/// detector's v = (r + 0.5 - height / 2) pixels up).
struct DrrImage {
  int width = 0, height = 0;
  std::vector<float> soft, bone;
  XrayView view;  ///< the view it was made for (its width and height are the picture's)
  /// The 60 keV line integral at pixel (x, y from the bottom).
  float LineIntegral(int x, int y) const {
    const size_t i = size_t(y) * width + x;
    return kDrrMuSoft * soft[i] + kDrrMuBone * bone[i];
  }
};

/// The DRR of `view` at width x height pixels over the same field (the view's own size scaled),
/// from the coarse level or the full one. `abort` (optional) is polled per row: when it turns
/// true the image is left incomplete and false is returned.
bool ComputeDrr(const DrrVolume& volume, const XrayView& view, int width, int height, bool coarse, DrrImage& out,
                const std::atomic<bool>* abort = nullptr);

/// The same C-arm geometry (source, detector, field; sizes ignored).
bool SamePose(const XrayView& a, const XrayView& b);

/// The DRR per C-arm pose on its own thread: Request() the view each frame; while the pose keeps
/// changing it makes `moving_px` images (the longer side), when a pose stays it makes the view's
/// own size, kept in a small cache of poses (the C-arm's presets come back to the same poses).
class DrrWorker {
 public:
  explicit DrrWorker(std::shared_ptr<const DrrVolume> volume, int moving_px = 256, size_t cache_poses = 4);
  ~DrrWorker();
  DrrWorker(const DrrWorker&) = delete;
  DrrWorker& operator=(const DrrWorker&) = delete;

  /// The view wanted now (cheap; never blocks on the work).
  void Request(const XrayView& view);
  /// The newest finished image (null before any); its serial grows with each new one.
  std::shared_ptr<const DrrImage> Latest(uint64_t* serial = nullptr) const;
  /// Requests `view` and blocks until its full-size image is done (headless renders).
  std::shared_ptr<const DrrImage> Wait(const XrayView& view);
  const DrrVolume& volume() const { return *volume_; }

 private:
  void Loop();
  std::shared_ptr<const DrrImage> Cached(const XrayView& view) const;
  void Publish(std::shared_ptr<const DrrImage> img, bool full);

  std::shared_ptr<const DrrVolume> volume_;
  int moving_px_;
  size_t cache_poses_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  XrayView wanted_;
  bool has_request_ = false, stop_ = false;
  uint64_t request_serial_ = 0, serial_ = 0;
  std::atomic<bool> abort_{false};
  std::shared_ptr<const DrrImage> latest_;
  bool latest_full_ = false;
  std::deque<std::shared_ptr<const DrrImage>> cache_;  ///< full-size images, newest first
  std::thread thread_;
};

}  // namespace app
