#include "content/ct_volume.h"

#include <nifti2_io.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "content/content.h"
#include "curricula/files.h"
#include "sim/json_reader.h"
#include "sim/script.h"

namespace app {

using sim::ErrorCode;
using sim::MakeError;
using sim::Vec3;

Vec3 CtVolume::ToPatient(double i, double j, double k) const {
  const auto& m = ijk_to_lps;
  return {m[0][0] * i + m[0][1] * j + m[0][2] * k + m[0][3], m[1][0] * i + m[1][1] * j + m[1][2] * k + m[1][3],
          m[2][0] * i + m[2][1] * j + m[2][2] * k + m[2][3]};
}

Vec3 CtVolume::Spacing() const {
  auto col = [&](int c) {
    return std::sqrt(ijk_to_lps[0][c] * ijk_to_lps[0][c] + ijk_to_lps[1][c] * ijk_to_lps[1][c] +
                     ijk_to_lps[2][c] * ijk_to_lps[2][c]);
  };
  return {col(0), col(1), col(2)};
}

bool ParseCtIodine(const std::string& s, CtIodine* out) {
  if (s == "keep") *out = CtIodine::Keep;
  else if (s == "remove") *out = CtIodine::Remove;
  else return false;
  return true;
}

namespace {

struct NiftiFree {
  void operator()(nifti_image* n) const { nifti_image_free(n); }
};
using NiftiPtr = std::unique_ptr<nifti_image, NiftiFree>;

sim::Error Refuse(const std::string& path, const std::string& why) {
  return MakeError(ErrorCode::Invalid, "CT volume " + path + ": " + why);
}

// the header's shape: a 3D grid of scalars not larger than we hold
sim::Status CheckShape(const nifti_image& n, const std::string& path) {
  if (n.nifti_type == NIFTI_FTYPE_ANALYZE)
    return Refuse(path, "an ANALYZE 7.5 file, not NIfTI (no orientation); convert it to NIfTI");
  int64_t extra = 1;
  for (int d = 4; d <= 7 && d <= n.dim[0]; ++d) extra *= std::max<int64_t>(1, n.dim[d]);
  if (n.dim[0] < 3 || n.nz < 2)
    return Refuse(path, "has " + std::to_string(n.dim[0] < 3 ? n.dim[0] : 2) +
                            " dimensions; a CT volume has 3 (x, y and at least 2 slices)");
  if (extra > 1)
    return Refuse(path, "has " + std::to_string(extra) +
                            " volumes (dim[4..7] > 1, a time series or vector image); a CT is one 3D volume");
  if (n.nx < 2 || n.ny < 2)
    return Refuse(path, "is " + std::to_string(n.nx) + " x " + std::to_string(n.ny) + " in-plane: not a volume");
  const int64_t voxels = n.nx * n.ny * n.nz;
  if (voxels > kMaxCtVoxels)
    return Refuse(path, "is " + std::to_string(n.nx) + " x " + std::to_string(n.ny) + " x " + std::to_string(n.nz) + " = " +
                            std::to_string(voxels / 1000000) + " M voxels, more than the " +
                            std::to_string(kMaxCtVoxels / 1000000) + " M the trainer holds; resample it (e.g. 512 x 512 in-plane)");
  switch (n.datatype) {
    case DT_UINT8: case DT_INT8: case DT_INT16: case DT_UINT16: case DT_INT32: case DT_UINT32:
    case DT_FLOAT32: case DT_FLOAT64: break;
    default:
      return Refuse(path, std::string("has voxels of type ") + nifti_datatype_string(n.datatype) +
                              "; a CT volume's voxels are one integer or float number (HU)");
  }
  return sim::Ok{};
}

// the affine into LPS metres: the sform if set (it may shear), else the qform (rigid)
sim::Status Place(const nifti_image& n, const std::string& path, CtVolume& ct) {
  const nifti_dmat44* m = nullptr;
  if (n.sform_code > 0) {
    m = &n.sto_xyz;
    ct.affine = "sform";
  } else if (n.qform_code > 0) {
    m = &n.qto_xyz;
    ct.affine = "qform";
  } else {
    return Refuse(path, "has no affine (qform_code and sform_code are both 0): where the voxels lie in the patient is unknown");
  }
  const double unit = n.xyz_units == NIFTI_UNITS_METER ? 1.0 : n.xyz_units == NIFTI_UNITS_MICRON ? 1e-6 : 1e-3;
  // NIfTI's world is RAS+: the trainer's LPS negates x and y
  const double flip[3] = {-1, -1, 1};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) ct.ijk_to_lps[r][c] = flip[r] * m->m[r][c] * unit;
  const auto& a = ct.ijk_to_lps;
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  bool finite = true;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) finite &= std::isfinite(a[r][c]);
  if (!finite || std::fabs(det) < 1e-15)  // (0.1 mm)^3 voxels are 1e-12 m^3
    return Refuse(path, "its " + ct.affine + " is singular or not finite: the voxels have no size or place");
  return sim::Ok{};
}

template <class T>
void ToHu(const void* data, int64_t count, double slope, double inter, std::vector<int16_t>& out) {
  const T* p = static_cast<const T*>(data);
  out.resize(size_t(count));
  for (int64_t i = 0; i < count; ++i) {
    const double hu = double(p[i]) * slope + inter;
    // below air is padding outside the reconstruction circle; int16 covers every CT
    out[size_t(i)] = int16_t(std::clamp(std::isfinite(hu) ? std::lround(hu) : -1024L, -1024L, 32767L));
  }
}

}  // namespace

sim::Result<CtVolume> LoadCtVolume(const std::string& path, bool header_only) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return MakeError(ErrorCode::NotFound, "CT volume " + path + ": no such file");
  nifti_set_debug_level(0);  // our messages, not the library's on stderr
  NiftiPtr n(nifti_image_read(path.c_str(), 0));
  if (!n) return Refuse(path, "not a NIfTI-1 or NIfTI-2 file (.nii or .nii.gz; no valid header)");
  if (auto st = CheckShape(*n, path); !st) return st.error();
  CtVolume ct;
  ct.path = path;
  ct.nx = int(n->nx);
  ct.ny = int(n->ny);
  ct.nz = int(n->nz);
  if (auto st = Place(*n, path, ct); !st) return st.error();
  if (header_only) return ct;
  if (nifti_image_load(n.get()) != 0 || !n->data)
    return Refuse(path, "its voxel data is cut short or unreadable (" + std::to_string(n->nvox) + " voxels expected)");
  const double slope = n->scl_slope != 0 && std::isfinite(n->scl_slope) ? n->scl_slope : 1.0;
  const double inter = std::isfinite(n->scl_inter) ? n->scl_inter : 0.0;
  const int64_t count = n->nx * n->ny * n->nz;
  switch (n->datatype) {
    case DT_UINT8: ToHu<uint8_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_INT8: ToHu<int8_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_INT16: ToHu<int16_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_UINT16: ToHu<uint16_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_INT32: ToHu<int32_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_UINT32: ToHu<uint32_t>(n->data, count, slope, inter, ct.hu); break;
    case DT_FLOAT32: ToHu<float>(n->data, count, slope, inter, ct.hu); break;
    default: ToHu<double>(n->data, count, slope, inter, ct.hu); break;
  }
  return ct;
}

sim::Result<CtSetup> LoadAnatomyCt(const std::string& anatomy) {
  auto path = AnatomyFilePath(anatomy);
  if (!path) return path.error();
  auto text = sim::ReadContentFile(path.value());
  if (!text) return text.error();
  auto reader = sim::JsonReader::Parse(text.value(), path.value());
  if (!reader) return reader.error();
  assess::Exercise::Ct ct;
  if (!curricula::ParseCtEntry(reader.value().Root(), path.value(), ct)) return reader.value().error();
  CtSetup s;
  s.file = ct.file;
  s.frame = ct.transform;
  s.iodine = ct.remove_iodine ? CtIodine::Remove : CtIodine::Keep;
  s.iodine_hu = ct.iodine_hu;
  return s;
}

sim::Status CheckCtSetup(const CtSetup& s) {
  if (auto ct = LoadCtVolume(s.file, true); !ct) return ct.error();
  if (!s.frame.empty())
    if (auto f = sim::LoadFrameTransform(s.frame); !f) return sim::MakeError(f.error().code, "--ct-frame: " + f.error().message);
  return sim::Ok{};
}

}  // namespace app
