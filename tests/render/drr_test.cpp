// The CT behind the anatomy (issue 26, "Real patients behind the vessels"): NIfTI reading and its
// refusals, the DRR of the shared chest CT (the patient's own spine, ribs and heart in the pixels),
// the CT's iodine kept or removed, the per-pose worker, and `irsim render --ct`.
#include <gtest/gtest.h>

#include <nifti1.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <thread>

#include "../app/cli_run.h"
#include <nlohmann/json.hpp>

#include "content/content.h"
#include "content/ct_volume.h"
#include "files.h"
#include "shared_data.h"
#include "platform/backend.h"
#include "render/drr.h"
#include "render/frame.h"
#include "render/projection.h"
#include "scenarios.h"
#include "sim/procedure.h"

namespace {

using sim::Vec3;

const std::string& ChestPath() {
  static const std::string p = simtest::CtDataPath("chest_lidc-idri-0001_256x256x133.nii.gz");
  return p;
}

// the chest read once, placed in its own LPS frame (the trainer's frame is LPS too)
std::shared_ptr<const app::DrrVolume> Chest(app::CtIodine iodine) {
  static std::shared_ptr<const app::DrrVolume> keep, remove;
  auto& slot = iodine == app::CtIodine::Keep ? keep : remove;
  if (!slot) {
    auto ct = app::LoadCtVolume(ChestPath());
    EXPECT_TRUE(ct) << (ct ? "" : ct.error().message);
    if (!ct) return nullptr;
    slot = app::DrrVolume::Make(std::move(ct.value()), sim::FrameTransform{}, iodine, 150);
  }
  return slot;
}

// a C-arm about the CT's centre with a field wide enough for the whole chest
app::XrayView ChestView(const app::DrrVolume& v, double lao, double cra, int px, double field = 0.40) {
  sim::CarmPose pose;
  pose.lao_deg = lao;
  pose.cra_deg = cra;
  pose.field = field;
  app::XrayView view;
  view.frame = sim::MakeCarmFrame(pose, v.ct().Centre(), 0.75);
  view.width = view.height = px;
  return view;
}

// pixel of a patient point in a DrrImage (x right, y up from the bottom)
void PixelOf(const app::DrrImage& img, const Vec3& p, int* x, int* y) {
  const sim::DetectorPoint d = sim::ProjectToDetector(img.view.frame, p, std::min(img.width, img.height));
  *x = int(d.px);
  *y = img.height - 1 - int(d.py);
}

double Mean(const std::vector<float>& a, const app::DrrImage& img, int x0, int x1, int y0, int y1) {
  double s = 0;
  int n = 0;
  for (int y = std::max(0, y0); y <= std::min(img.height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(img.width - 1, x1); ++x, ++n) s += a[size_t(y) * img.width + x];
  return n ? s / n : 0;
}

// [SECTION] reading --------------------------------------------------------------------------------

TEST(CtVolume, ReadsTheSharedChestWithItsPlacement) {
  auto ct = app::LoadCtVolume(ChestPath());
  ASSERT_TRUE(ct) << ct.error().message;
  EXPECT_EQ(ct->nx, 256);
  EXPECT_EQ(ct->ny, 256);
  EXPECT_EQ(ct->nz, 133);
  EXPECT_EQ(ct->affine, "sform");
  const Vec3 sp = ct->Spacing();
  EXPECT_NEAR(sp.x * 1e3, 1.40625, 1e-4);
  EXPECT_NEAR(sp.z * 1e3, 2.5, 1e-4);
  // the README's first voxel centre, LPS (-165.65, -171.35, -340) mm (the RAS affine turned)
  const Vec3 first = ct->ToPatient(0, 0, 0) * 1e3;
  EXPECT_NEAR(first.x, -165.65, 0.5);
  EXPECT_NEAR(first.y, -171.35, 0.5);
  EXPECT_NEAR(first.z, -340, 0.5);
  // i toward the patient's left, k toward superior
  EXPECT_GT(ct->ToPatient(1, 0, 0).x, first.x * 1e-3);
  EXPECT_GT(ct->ToPatient(0, 0, 1).z, first.z * 1e-3);
  const auto [lo, hi] = std::minmax_element(ct->hu.begin(), ct->hu.end());
  EXPECT_EQ(*lo, -1024);
  EXPECT_EQ(*hi, 3071);
}

// a NIfTI-1 header (+ 4 bytes) and int16 voxels, written by hand
struct NiftiFile {
  nifti_1_header h{};
  std::vector<int16_t> voxels;
  NiftiFile(int nx, int ny, int nz, int nt = 1) {
    h.sizeof_hdr = 348;
    h.dim[0] = short(nt > 1 ? 4 : nz > 1 ? 3 : 2);
    h.dim[1] = short(nx);
    h.dim[2] = short(ny);
    h.dim[3] = short(nz);
    h.dim[4] = short(nt);
    for (int k = 5; k < 8; ++k) h.dim[k] = 1;
    h.datatype = DT_INT16;
    h.bitpix = 16;
    for (int k = 0; k < 8; ++k) h.pixdim[k] = 1;
    h.vox_offset = 352;
    h.scl_slope = 1;
    h.xyzt_units = NIFTI_UNITS_MM;
    h.sform_code = 1;
    h.srow_x[0] = -2;
    h.srow_y[1] = -2;
    h.srow_z[2] = 2;
    std::memcpy(h.magic, "n+1\0", 4);
    voxels.assign(size_t(nx) * ny * std::max(1, nz) * nt, 0);
  }
  void Write(const std::string& path, size_t keep_voxels = SIZE_MAX) const {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    const char ext[4] = {0, 0, 0, 0};
    out.write(ext, 4);
    out.write(reinterpret_cast<const char*>(voxels.data()), std::streamsize(std::min(keep_voxels, voxels.size()) * 2));
  }
};

std::string Refusal(const std::string& path) {
  auto ct = app::LoadCtVolume(path);
  EXPECT_FALSE(ct) << path << " was read";
  return ct ? "" : ct.error().message;
}

TEST(CtVolume, RefusesWhatIsNotAPlacedVolume) {
  simtest::TempFolder dir;
  const std::string base = dir.path() + "/";
  // a good one first: the refusals below are each one thing wrong with it
  NiftiFile good(8, 8, 6);
  good.voxels[0] = 1000;
  good.Write(base + "good.nii");
  auto ok = app::LoadCtVolume(base + "good.nii");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->At(0, 0, 0), 1000);
  EXPECT_NEAR(ok->ToPatient(1, 0, 0).x, 2e-3, 1e-9);  // RAS -2 mm per i is LPS +2 mm

  EXPECT_NE(Refusal(base + "missing.nii.gz").find("no such file"), std::string::npos);
  simtest::WriteFile(base + "text.nii", std::string(400, 'x'));
  EXPECT_NE(Refusal(base + "text.nii").find("not a NIfTI"), std::string::npos);

  NiftiFile flat(8, 8, 1);
  flat.Write(base + "flat.nii");
  EXPECT_NE(Refusal(base + "flat.nii").find("dimensions; a CT volume has 3"), std::string::npos);

  NiftiFile series(8, 8, 6, 3);
  series.Write(base + "series.nii");
  EXPECT_NE(Refusal(base + "series.nii").find("3 volumes"), std::string::npos);

  NiftiFile unplaced(8, 8, 6);
  unplaced.h.sform_code = 0;
  unplaced.h.qform_code = 0;
  unplaced.Write(base + "unplaced.nii");
  EXPECT_NE(Refusal(base + "unplaced.nii").find("no affine"), std::string::npos);

  NiftiFile singular(8, 8, 6);
  singular.h.srow_z[2] = 0;
  singular.Write(base + "singular.nii");
  EXPECT_NE(Refusal(base + "singular.nii").find("singular"), std::string::npos);

  // the header alone says 600 M voxels: refused before any data is read
  NiftiFile huge(8, 8, 6);
  huge.h.dim[1] = huge.h.dim[2] = 2048;
  huge.h.dim[3] = 150;
  huge.Write(base + "huge.nii", 0);
  EXPECT_NE(Refusal(base + "huge.nii").find("more than the 160 M"), std::string::npos);

  NiftiFile cut(8, 8, 6);
  cut.Write(base + "cut.nii", 100);
  EXPECT_NE(Refusal(base + "cut.nii").find("cut short"), std::string::npos);

  NiftiFile rgb(8, 8, 6);
  rgb.h.datatype = DT_RGB24;
  rgb.h.bitpix = 24;
  rgb.Write(base + "rgb.nii");
  EXPECT_NE(Refusal(base + "rgb.nii").find("voxels of type"), std::string::npos);

  // every message names the file
  EXPECT_NE(Refusal(base + "unplaced.nii").find(base + "unplaced.nii"), std::string::npos);
}

// [SECTION] the DRR of the chest -------------------------------------------------------------------

constexpr double kMm = 1e-3;

// the rows of the image between two heights about the CT's centre
void Rows(const app::DrrImage& img, const Vec3& c, double lo_mm, double hi_mm, int* y0, int* y1) {
  int x;
  PixelOf(img, c + Vec3{0, 0, hi_mm * kMm}, &x, y1);
  PixelOf(img, c + Vec3{0, 0, lo_mm * kMm}, &x, y0);
}

// local maxima of a profile standing `prominence` above its own +-12-sample moving average
int Bumps(const std::vector<double>& p, double prominence) {
  int n = 0;
  for (size_t i = 12; i + 12 < p.size(); ++i) {
    double avg = 0;
    for (size_t k = i - 12; k <= i + 12; ++k) avg += p[k];
    avg /= 25;
    if (p[i] >= p[i - 1] && p[i] > p[i + 1] && p[i] - avg > prominence) ++n;
  }
  return n;
}

TEST(DrrChest, ShowsThePatientsSpineRibsAndHeart) {
  auto vol = Chest(app::CtIodine::Keep);
  ASSERT_TRUE(vol);
  app::DrrImage img;
  ASSERT_TRUE(app::ComputeDrr(*vol, ChestView(*vol, 0, 0, 256), 256, 256, false, img));
  const Vec3 c = vol->ct().Centre();
  int xm, y, y0, y1;
  PixelOf(img, c, &xm, &y);
  const int px60 = int(60 * kMm / (img.view.frame.field / 256) * img.view.frame.sid / 0.75);  // 60 mm at the isocentre
  // spine: a column of bone path at the midline over the thorax, >2.5x that 60 mm either side
  Rows(img, c, -100, 100, &y0, &y1);
  const double mid = std::max({Mean(img.bone, img, xm - 8, xm - 4, y0, y1), Mean(img.bone, img, xm - 3, xm + 3, y0, y1),
                               Mean(img.bone, img, xm + 4, xm + 8, y0, y1)});
  const double right = Mean(img.bone, img, xm - px60 - 3, xm - px60 + 3, y0, y1);
  const double left = Mean(img.bone, img, xm + px60 - 3, xm + px60 + 3, y0, y1);
  EXPECT_GT(mid, 2.5 * std::max(left, right)) << "midline " << mid << " m bone, 60 mm right " << right << ", left " << left;
  EXPECT_GT(mid, 0.012) << "a thoracic vertebra is ~3 cm of bone";
  // ribs: along a vertical line through each lung field the bone path rises and falls, rib by rib
  Rows(img, c, -20, 130, &y0, &y1);
  for (int side : {-1, 1}) {
    int xs, ys;
    PixelOf(img, c + Vec3{side * 85 * kMm, 0, 0}, &xs, &ys);
    std::vector<double> prof;
    for (int r = y0; r <= y1; ++r) prof.push_back(Mean(img.bone, img, xs - 3, xs + 3, r, r));
    EXPECT_GE(Bumps(prof, 0.0003), 4) << (side < 0 ? "right" : "left") << " lung field: too few ribs";
  }
  // heart: at the height of the CT's blood pool, the patient's left of the spine (the heart)
  // attenuates far more than the right lung
  int xh, yh;
  PixelOf(img, vol->anchor(), &xh, &yh);
  double heart = 0, lung = 0;
  for (int x = xm + px60 / 2; x <= xm + px60; ++x) heart += img.LineIntegral(x, yh);
  for (int x = xm - px60; x <= xm - px60 / 2; ++x) lung += img.LineIntegral(x, yh);
  EXPECT_GT(heart, 1.4 * lung) << "heart " << heart << " lung " << lung;
  // a flat phantom without the patient's own anatomy has none of it: the same tests fail
  EXPECT_EQ(Bumps(std::vector<double>(60, 0.01), 0.0003), 0);
}

TEST(DrrChest, TheIodineOptionTakesTheCtsContrastAway) {
  auto keep = Chest(app::CtIodine::Keep), removed = Chest(app::CtIodine::Remove);
  ASSERT_TRUE(keep && removed);
  // AP: the beam crosses the heart and aorta with the spine behind them
  app::DrrImage a, b;
  const app::XrayView view = ChestView(*keep, 0, 0, 128);
  ASSERT_TRUE(app::ComputeDrr(*keep, view, 128, 128, false, a));
  ASSERT_TRUE(app::ComputeDrr(*removed, view, 128, 128, false, b));
  int xh, yh;
  PixelOf(a, keep->anchor(), &xh, &yh);
  // over the heart and aortic root: the enhanced blood was bone-equivalent path; most of it goes
  const double heart_keep = Mean(a.bone, a, xh - 4, xh + 4, yh - 4, yh + 4);
  const double heart_removed = Mean(b.bone, b, xh - 4, xh + 4, yh - 4, yh + 4);
  EXPECT_LT(heart_removed, 0.7 * heart_keep) << heart_keep << " m bone-equivalent kept, " << heart_removed << " removed";
  double line_keep = 0, line_removed = 0;
  for (int x = xh - 4; x <= xh + 4; ++x) line_keep += a.LineIntegral(x, yh), line_removed += b.LineIntegral(x, yh);
  EXPECT_LT(line_removed, line_keep - 9 * 0.3) << "the attenuation over the heart falls by > 0.3 per pixel";
  // cortical bone stays: the spine's column is still there
  const double spine_removed = Mean(b.bone, b, xh - 12, xh - 4, 10, 118);
  EXPECT_GT(spine_removed, 0.004);
  // the right lung field at the same height barely changes (its vessels are thin)
  int xl, yl;
  PixelOf(a, keep->ct().Centre() + Vec3{-85 * kMm, 0, 0}, &xl, &yl);
  EXPECT_NEAR(b.LineIntegral(xl, yh), a.LineIntegral(xl, yh), 0.05 * a.LineIntegral(xl, yh));
}

// [SECTION] the per-pose worker ---------------------------------------------------------------------

// waits (at most 60 s, a loaded machine) for the worker's newest image to satisfy `ok`
template <class F>
std::shared_ptr<const app::DrrImage> WaitFor(const app::DrrWorker& w, F ok) {
  for (int i = 0; i < 6000; ++i) {
    auto img = w.Latest();
    if (img && ok(*img)) return img;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return nullptr;
}

TEST(DrrWorker, CoarseWhileMovingFullWhenStillCachedPerPose) {
  auto vol = Chest(app::CtIodine::Keep);
  ASSERT_TRUE(vol);
  app::DrrWorker w(vol, 64);
  const app::XrayView a = ChestView(*vol, 0, 0, 192), b = ChestView(*vol, 30, 20, 192);
  w.Request(a);
  // first the coarse image of the pose, then (the pose held) its full size
  auto coarse = WaitFor(w, [&](const app::DrrImage& i) { return app::SamePose(i.view, a); });
  ASSERT_TRUE(coarse);
  EXPECT_EQ(std::max(coarse->width, coarse->height), 64);
  auto full = WaitFor(w, [&](const app::DrrImage& i) { return app::SamePose(i.view, a) && i.width == 192; });
  ASSERT_TRUE(full);
  // a new pose: coarse again; back to the first pose: its full image from the cache at once
  w.Request(b);
  ASSERT_TRUE(WaitFor(w, [&](const app::DrrImage& i) { return app::SamePose(i.view, b); }));
  w.Request(a);
  auto again = WaitFor(w, [&](const app::DrrImage& i) { return app::SamePose(i.view, a); });
  ASSERT_TRUE(again);
  EXPECT_EQ(again.get(), full.get()) << "the pose's cached image, not a recomputation";
  // the same pixels as a direct computation
  app::DrrImage direct;
  ASSERT_TRUE(app::ComputeDrr(*vol, a, 192, 192, false, direct));
  EXPECT_EQ(direct.soft, full->soft);
  EXPECT_EQ(direct.bone, full->bone);
}

// [SECTION] the picture and the command ---------------------------------------------------------------

TEST(DrrRender, TheCtReplacesTheProceduralPatientOnTheMonitor) {
  auto ctx = app::MakeOffscreenContext();
  ASSERT_TRUE(ctx) << ctx.error().message;
  simtest::TempFolder tmp;
  const std::string out = tmp.path() + "/ct.png", plain = tmp.path() + "/plain.png";
  auto r = apptest::Irsim({"render", "--anatomy", "pci_standard", "--carm", "LAO 30 CRA 20", "--size", "256x256",
                              "--ct", ChestPath(), "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("on the anatomy's aortic root"), std::string::npos) << r.err;
  auto p = apptest::Irsim({"render", "--anatomy", "pci_standard", "--carm", "LAO 30 CRA 20", "--size", "256x256",
                              "--out", plain});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(simtest::ReadFile(out), simtest::ReadFile(plain));
  // a transform places it instead: the CT's blood pool centroid, moved onto the tree's aortic root
  simtest::WriteFile(tmp.path() + "/frame.json",
                     R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,400],[0,0,0,1]]})");
  auto f = apptest::Irsim({"render", "--anatomy", "pci_standard", "--carm", "AP", "--size", "64x64", "--ct", ChestPath(),
                           "--ct-frame", tmp.path() + "/frame.json", "--out", tmp.path() + "/f.png"});
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.err.find("the CT placed by " + tmp.path() + "/frame.json"), std::string::npos) << f.err;
  // the refusals: each names what is wrong
  auto bad = [&](std::vector<std::string> extra, const std::string& says, int code) {
    std::vector<std::string> args{"render", "--anatomy", "pci_standard", "--size", "64x64", "--out", tmp.path() + "/x.png"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto b = apptest::Irsim(args);
    EXPECT_EQ(b.code, code) << b.err;
    EXPECT_NE(b.err.find(says), std::string::npos) << b.err;
  };
  bad({"--ct-iodine", "remove"}, "need --ct FILE.nii.gz", 2);
  bad({"--ct", ChestPath(), "--ct-iodine", "strip"}, "--ct-iodine must be keep or remove, not 'strip'", 2);
  bad({"--ct", ChestPath(), "--ct-iodine-hu", "900"}, "--ct-iodine-hu", 2);
  simtest::WriteFile(tmp.path() + "/notct.nii.gz", "hello");
  bad({"--ct", tmp.path() + "/notct.nii.gz"}, "not a NIfTI", 1);
  bad({"--ct", ChestPath(), "--ct-frame", tmp.path() + "/none.json"}, "--ct-frame: " + tmp.path() + "/none.json: no such file", 1);
}

// an anatomy file may name its patient's CT: `irsim render` takes it without --ct
TEST(DrrRender, AnAnatomyFileNamesItsCt) {
  simtest::TempFolder tmp;
  nlohmann::json a = nlohmann::json::parse(simtest::ReadFile(app::ContentDir() + "/anatomy/pci_standard.json"));
  a["ct"] = {{"file", ChestPath()}, {"iodine", "remove"}};
  simtest::WriteFile(tmp.path() + "/patient.json", a.dump());
  auto r = apptest::Irsim({"render", "--anatomy", tmp.path() + "/patient.json", "--size", "64x64", "--out", tmp.path() + "/p.png"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("irsim render: CT " + ChestPath()), std::string::npos) << r.err;
  auto ct = app::LoadAnatomyCt(tmp.path() + "/patient.json");
  ASSERT_TRUE(ct) << ct.error().message;
  EXPECT_EQ(ct->iodine, app::CtIodine::Remove);
  // refusals name the anatomy file and the entry's path
  a["ct"] = {{"file", "missing.nii.gz"}};
  simtest::WriteFile(tmp.path() + "/bad.json", a.dump());
  auto b = apptest::Irsim({"render", "--anatomy", tmp.path() + "/bad.json", "--size", "64x64", "--out", tmp.path() + "/b.png"});
  EXPECT_EQ(b.code, 1);
  EXPECT_NE(b.err.find(tmp.path() + "/bad.json: $.ct.file: no CT volume at " + tmp.path() + "/missing.nii.gz"), std::string::npos)
      << b.err;
  a["ct"] = {{"file", ChestPath()}, {"iodine", "strip"}};
  simtest::WriteFile(tmp.path() + "/bad2.json", a.dump());
  auto c = apptest::Irsim({"render", "--anatomy", tmp.path() + "/bad2.json", "--size", "64x64", "--out", tmp.path() + "/c.png"});
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("$.ct.iodine: unknown iodine option 'strip'"), std::string::npos) << c.err;
  // a shipped anatomy names none
  auto none = app::LoadAnatomyCt("pci_standard");
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_TRUE(none->empty());
}

}  // namespace
