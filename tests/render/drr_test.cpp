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
#include "content/ct_volume.h"
#include "files.h"
#include "platform/backend.h"
#include "render/drr.h"
#include "render/frame.h"
#include "scenarios.h"
#include "sim/procedure.h"

namespace {

using sim::Vec3;

const std::string& ChestPath() {
  static const std::string p = simtest::SharedDataPath("ct/chest_lidc-idri-0001_256x256x133.nii.gz");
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

}  // namespace
