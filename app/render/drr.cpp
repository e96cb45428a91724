#include "render/drr.h"

#include <algorithm>
#include <cmath>

#include "sim/procedure.h"

namespace app {

using sim::Vec3;

namespace {

// 3x4 affine helpers (rows: x, y, z; last column: translation)
using Affine = double[3][4];

void Compose(const Affine a, const Affine b, Affine out) {  // out = a after b
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      double s = c == 3 ? a[r][3] : 0;
      for (int k = 0; k < 3; ++k) s += a[r][k] * b[k][c];
      out[r][c] = s;
    }
}

void Invert(const Affine a, Affine out) {
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      // cofactor of a[c][r]
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
    }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = inv[r][c];
    out[r][3] = -(inv[r][0] * a[0][3] + inv[r][1] * a[1][3] + inv[r][2] * a[2][3]);
  }
}

Vec3 Apply(const Affine m, const Vec3& p) {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3], m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}
Vec3 ApplyLinear(const Affine m, const Vec3& d) {
  return {m[0][0] * d.x + m[0][1] * d.y + m[0][2] * d.z, m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z,
          m[2][0] * d.x + m[2][1] * d.y + m[2][2] * d.z};
}

// every 2 x 2 x 2 block averaged (the last odd plane dropped); voxel index 0 of the half grid is
// the centre of full voxels 0 and 1, so its affine is the full one at 2 i + 0.5
CtVolume Halve(const CtVolume& f) {
  CtVolume h;
  h.nx = std::max(2, f.nx / 2);
  h.ny = std::max(2, f.ny / 2);
  h.nz = std::max(2, f.nz / 2);
  h.hu.resize(size_t(h.nx) * h.ny * h.nz);
  for (int k = 0; k < h.nz; ++k)
    for (int j = 0; j < h.ny; ++j)
      for (int i = 0; i < h.nx; ++i) {
        int sum = 0, n = 0;
        for (int dk = 0; dk < 2; ++dk)
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
              const int a = std::min(2 * i + di, f.nx - 1), b = std::min(2 * j + dj, f.ny - 1), c = std::min(2 * k + dk, f.nz - 1);
              sum += f.At(a, b, c);
              ++n;
            }
        h.hu[(size_t(k) * h.ny + j) * h.nx + i] = int16_t(sum / n);
      }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h.ijk_to_lps[r][c] = 2 * f.ijk_to_lps[r][c];
    h.ijk_to_lps[r][3] = f.ijk_to_lps[r][3] + 0.5 * (f.ijk_to_lps[r][0] + f.ijk_to_lps[r][1] + f.ijk_to_lps[r][2]);
  }
  h.path = f.path;
  h.affine = f.affine;
  return h;
}

// The CT's own enhanced blood pool (heart chambers, aortic root, great vessels): the centroid of
// 150-600 HU voxels in the central half of the grid across (bone's cortex is denser; the
// cancellous spine in range is a small share of the mediastinum's blood). CT patient frame, m.
bool EnhancedBloodCentroid(const CtVolume& ct, Vec3* out) {
  double si = 0, sj = 0, sk = 0;
  int64_t n = 0;
  for (int k = 0; k < ct.nz; ++k)
    for (int j = ct.ny / 4; j < ct.ny * 3 / 4; ++j)
      for (int i = ct.nx / 4; i < ct.nx * 3 / 4; ++i) {
        const int h = ct.At(i, j, k);
        if (h < 150 || h > 600) continue;
        si += i;
        sj += j;
        sk += k;
        ++n;
      }
  // fewer than ~20 mL of it: an unenhanced scan
  const Vec3 sp = ct.Spacing();
  if (double(n) * sp.x * sp.y * sp.z < 20e-6) return false;
  *out = ct.ToPatient(si / n, sj / n, sk / n);
  return true;
}

// The anatomy's aortic root end (where the coronaries leave), as the procedural patient places
// its heart (render/xray_scene.cpp LayOutPatient)
bool AorticRoot(const sim::Anatomy& anatomy, Vec3* out) {
  const auto& tree = anatomy.tree();
  for (size_t i = 0; i < tree.segments.size(); ++i)
    if (tree.segments[i].name == "aortic root" && !anatomy.segments()[i].centerline.empty()) {
      *out = anatomy.segments()[i].centerline.back();
      return true;
    }
  return false;
}

void SetLevel(DrrVolume::Level& L, CtVolume ct, const sim::FrameTransform& t) {
  L.ct = std::move(ct);
  Affine tr, m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) tr[r][c] = t.m[r][c];
  Compose(tr, L.ct.ijk_to_lps, m);
  Invert(m, L.to_index);
  const Vec3 sp = L.ct.Spacing();
  L.step = std::min({sp.x, sp.y, sp.z});
  // the box of the voxels above air (-900 HU: what lies outside adds under 0.1 mm of soft
  // tissue per metre of path), within the grid just inside its last plane
  const CtVolume& v = L.ct;
  int lo[3] = {v.nx, v.ny, v.nz}, hi[3] = {-1, -1, -1};
  for (int k = 0; k < v.nz; ++k)
    for (int j = 0; j < v.ny; ++j) {
      const int16_t* row = &v.hu[(size_t(k) * v.ny + j) * v.nx];
      for (int i = 0; i < v.nx; ++i)
        if (row[i] > -900) {
          lo[0] = std::min(lo[0], i), hi[0] = std::max(hi[0], i);
          lo[1] = std::min(lo[1], j), hi[1] = std::max(hi[1], j);
          lo[2] = std::min(lo[2], k), hi[2] = std::max(hi[2], k);
        }
    }
  const int n[3] = {v.nx, v.ny, v.nz};
  for (int a = 0; a < 3; ++a) {
    if (hi[a] < 0) lo[a] = 0, hi[a] = 0;  // all air: an empty box
    L.box[0][a] = float(std::max(0, lo[a] - 1));
    L.box[1][a] = float(std::min(double(hi[a] + 1), n[a] - 1.001));
  }
}

}  // namespace

std::shared_ptr<const DrrVolume> DrrVolume::Make(CtVolume ct, const sim::FrameTransform& to_trainer, CtIodine iodine,
                                                 double iodine_hu) {
  auto v = std::make_shared<DrrVolume>();
  if (iodine == CtIodine::Remove)
    for (int16_t& h : ct.hu)
      if (h >= iodine_hu && h < kIodineMaxHu) h = int16_t(kBloodHu);
  Vec3 c;
  v->anchor_ = to_trainer.Apply(EnhancedBloodCentroid(ct, &c) ? c : ct.Centre());
  CtVolume half = Halve(ct);
  SetLevel(v->full_, std::move(ct), to_trainer);
  SetLevel(v->half_, std::move(half), to_trainer);
  // the coarse level (1/8 of the voxels) as floats: no conversions in the moving C-arm's rays
  v->half_.hu_float.assign(v->half_.ct.hu.begin(), v->half_.ct.hu.end());
  return v;
}

sim::Result<std::shared_ptr<const DrrVolume>> DrrVolume::Load(const CtSetup& s, const sim::Anatomy& anatomy,
                                                              std::string* placement) {
  if (!(s.iodine_hu >= -1000 && s.iodine_hu < kIodineMaxHu))
    return sim::MakeError(sim::ErrorCode::InvalidArgument,
                          "the CT iodine threshold must be in -1000..699 HU (below the bone kept at 700), not " +
                              std::to_string(s.iodine_hu));
  auto ct = LoadCtVolume(s.file);
  if (!ct) return ct.error();
  sim::FrameTransform t;
  std::string note;
  if (!s.frame.empty()) {
    auto f = sim::LoadFrameTransform(s.frame);
    if (!f) return sim::MakeError(f.error().code, "--ct-frame: " + f.error().message);
    t = f.value();
    note = "the CT placed by " + s.frame;
  } else {
    // found on the CT before the iodine option takes the enhanced blood away
    Vec3 from, to;
    const bool blood = EnhancedBloodCentroid(ct.value(), &from);
    if (!blood) from = ct->Centre();
    const bool root = blood && AorticRoot(anatomy, &to);
    if (!root) to = sim::ProcedureCentre(anatomy);
    t.m[0][3] = to.x - from.x;
    t.m[1][3] = to.y - from.y;
    t.m[2][3] = to.z - from.z;
    t.name = "automatic";
    note = root ? "the CT's enhanced heart and aortic root (150-600 HU centroid) on the anatomy's aortic root"
                : "the CT's grid centre on the anatomy's procedure centre";
  }
  if (placement) *placement = note;
  return Make(std::move(ct.value()), t, s.iodine, s.iodine_hu);
}

bool SamePose(const XrayView& a, const XrayView& b) {
  const sim::CarmFrame &f = a.frame, &g = b.frame;
  return f.source == g.source && f.u == g.u && f.v == g.v && f.d == g.d && f.sid == g.sid && f.field == g.field &&
         f.detector == g.detector;
}

namespace {

// One ray's soft and bone path lengths (unit: m) through a grid of voxels `hu` (int16 or float),
// by Joseph's method (Joseph 1982, IEEE TMI 1:192, eq. 4): one sample per slice across the axis
// the ray runs most along, bilinear within the slice, each sample weighing the path between two
// slices (1 / |d_axis| metres). Half the loads and lerps of trilinear samples at the same
// spacing. The ray is clipped to `box` (index space: the voxels above air, the grid's own edges
// just inside its last plane so a sample's neighbours exist without clamping); air contributes
// nothing to either path.
template <class T>
inline void MarchRay(const T* hu, int nx, int ny, const float box[2][3], const Vec3& o, const Vec3& d, float* soft,
                     float* bone) {
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  double t0 = 0, t1 = 10;  // metres along the ray from the source
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(dd[a]) < 1e-12) {
      if (oo[a] < box[0][a] || oo[a] > box[1][a]) return;
      continue;
    }
    double ta = (box[0][a] - oo[a]) / dd[a], tb = (box[1][a] - oo[a]) / dd[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t1 <= t0) return;
  // the axis the ray crosses most slices of, and the two within its slices
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(dd[k]) > std::fabs(dd[a])) a = k;
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const double ea = oo[a] + dd[a] * t0, eb = oo[a] + dd[a] * t1;
  int k0 = int(std::ceil(std::min(ea, eb))), k1 = int(std::floor(std::max(ea, eb)));
  if (k1 < k0) return;
  const size_t stride[3] = {1, size_t(nx), size_t(nx) * ny};
  const size_t sa = stride[a], sb = stride[b], sc = stride[c];
  // per slice: the in-slice coordinates move by d_b / d_a and d_c / d_a
  const double inv = 1 / dd[a];
  const double db = dd[b] * inv, dc = dd[c] * inv;
  // in double: a float sum over a few hundred slices could drift past the box's last plane
  double x = oo[b] + dd[b] * (k0 - oo[a]) * inv, y = oo[c] + dd[c] * (k0 - oo[a]) * inv;
  constexpr float kInvBone = float(1 / kCorticalHu);
  float acc_soft = 0, acc_bone = 0;
  const T* slice = hu + size_t(k0) * sa;
  for (int k = k0; k <= k1; ++k, x += db, y += dc, slice += sa) {
    // a hair below 0 stays in: int() of a tiny negative is 0 as well
    const int i = int(x), j = int(y);
    const float fx = float(x - i), fy = float(y - j);
    const T* p = slice + size_t(i) * sb + size_t(j) * sc;
    const float c0 = float(p[0]) + fx * (float(p[sb]) - float(p[0]));
    const float c1 = float(p[sc]) + fx * (float(p[sc + sb]) - float(p[sc]));
    const float h = c0 + fy * (c1 - c0);
    // the two-material split (see the header): soft density below 0 HU, a soft/bone mix above
    acc_soft += std::max(0.0f, 1 + std::min(h, 0.0f) * 1e-3f - std::max(h, 0.0f) * kInvBone);
    acc_bone += std::max(h, 0.0f);
  }
  const double per = std::fabs(inv);  // metres between two slices along the ray
  *soft = float(acc_soft * per);
  *bone = float(acc_bone * kInvBone * per);
}

}  // namespace

bool ComputeDrr(const DrrVolume& volume, const XrayView& view, int width, int height, bool coarse, DrrImage& out,
                const std::atomic<bool>* abort) {
  const DrrVolume::Level& L = volume.level(coarse);
  out.width = width;
  out.height = height;
  out.view = view;
  out.soft.assign(size_t(width) * height, 0.0f);
  out.bone.assign(out.soft.size(), 0.0f);
  const sim::CarmFrame& f = view.frame;
  const double pix = f.field / std::min(width, height);
  const Vec3 src = Apply(L.to_index, f.source);
  for (int y = 0; y < height; ++y) {
    if (abort && abort->load(std::memory_order_relaxed)) return false;
    for (int x = 0; x < width; ++x) {
      const Vec3 p = f.detector + f.u * (pix * (x + 0.5 - 0.5 * width)) + f.v * (pix * (y + 0.5 - 0.5 * height));
      const Vec3 dir = ApplyLinear(L.to_index, sim::Normalized(p - f.source));
      const size_t i = size_t(y) * width + x;
      if (!L.hu_float.empty())
        MarchRay(L.hu_float.data(), L.ct.nx, L.ct.ny, L.box, src, dir, &out.soft[i], &out.bone[i]);
      else
        MarchRay(L.ct.hu.data(), L.ct.nx, L.ct.ny, L.box, src, dir, &out.soft[i], &out.bone[i]);
    }
  }
  return true;
}

// [SECTION] the worker

DrrWorker::DrrWorker(std::shared_ptr<const DrrVolume> volume, int moving_px, size_t cache_poses)
    : volume_(std::move(volume)), moving_px_(moving_px), cache_poses_(std::max<size_t>(1, cache_poses)) {
  thread_ = std::thread([this] { Loop(); });
}

DrrWorker::~DrrWorker() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
    abort_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void DrrWorker::Request(const XrayView& view) {
  std::lock_guard<std::mutex> lk(mu_);
  if (has_request_ && SamePose(view, wanted_) && view.width == wanted_.width && view.height == wanted_.height) return;
  wanted_ = view;
  has_request_ = true;
  ++request_serial_;
  abort_ = true;  // a full-size image of the old pose is not worth finishing
  cv_.notify_all();
}

std::shared_ptr<const DrrImage> DrrWorker::Latest(uint64_t* serial) const {
  std::lock_guard<std::mutex> lk(mu_);
  if (serial) *serial = serial_;
  return latest_;
}

std::shared_ptr<const DrrImage> DrrWorker::Cached(const XrayView& v) const {
  for (const auto& img : cache_)
    if (SamePose(img->view, v) && img->width == v.width && img->height == v.height) return img;
  return nullptr;
}

void DrrWorker::Publish(std::shared_ptr<const DrrImage> img, bool full) {
  if (full) {
    cache_.push_front(img);
    if (cache_.size() > cache_poses_) cache_.pop_back();
  }
  latest_ = std::move(img);
  latest_full_ = full;
  ++serial_;
}

std::shared_ptr<const DrrImage> DrrWorker::Wait(const XrayView& view) {
  Request(view);
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (auto c = Cached(view)) {
      if (latest_ != c) Publish(c, false);
      return c;
    }
  }
  // on the caller's thread: a headless render wants this one image now
  auto img = std::make_shared<DrrImage>();
  ComputeDrr(*volume_, view, view.width, view.height, false, *img);
  std::lock_guard<std::mutex> lk(mu_);
  if (!Cached(view)) Publish(img, true);
  return img;
}

void DrrWorker::Loop() {
  std::unique_lock<std::mutex> lk(mu_);
  uint64_t handled = 0;
  XrayView previewed;
  bool have_previewed = false;
  while (true) {
    cv_.wait(lk, [&] { return stop_ || (has_request_ && request_serial_ != handled); });
    if (stop_) return;
    const XrayView v = wanted_;
    const uint64_t rs = request_serial_;
    if (auto c = Cached(v)) {
      if (latest_ != c) Publish(c, true);
      handled = rs;
      continue;
    }
    // a pose not previewed yet: the coarse image first (the C-arm may be moving)
    if (!have_previewed || !SamePose(previewed, v)) {
      abort_ = false;
      lk.unlock();
      const double scale = double(moving_px_) / std::max(v.width, v.height);
      const int w = std::max(16, int(std::lround(v.width * std::min(1.0, scale))));
      const int h = std::max(16, int(std::lround(v.height * std::min(1.0, scale))));
      auto img = std::make_shared<DrrImage>();
      ComputeDrr(*volume_, v, w, h, true, *img);
      lk.lock();
      previewed = v;
      have_previewed = true;
      Publish(img, false);
      if (request_serial_ != rs || stop_) continue;  // moved on: preview the new pose
    }
    // the pose held: the full-size image, abandoned if the C-arm moves again
    abort_ = false;
    lk.unlock();
    auto img = std::make_shared<DrrImage>();
    const bool done = ComputeDrr(*volume_, v, v.width, v.height, false, *img, &abort_);
    lk.lock();
    if (done && request_serial_ == rs) {
      Publish(img, true);
      handled = rs;
    }
  }
}

}  // namespace app
