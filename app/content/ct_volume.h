// A patient's CT volume read from NIfTI-1 / NIfTI-2 (.nii, .nii.gz) with Debian's libnifti2:
// the voxel grid in Hounsfield units and the map from a voxel's index to the patient's position
// (the file's sform, else its qform; NIfTI's RAS+ millimetres turned into the trainer's LPS
// metres: +x patient left, +y posterior, +z cranial). The DRR (render/drr.h) rays through it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/anatomy_import.h"
#include "sim/status.h"
#include "sim/types.h"

namespace app {

/// More voxels than this is refused (2 bytes each in memory, twice with the DRR's coarse copy):
/// a 512 x 512 x 600 chest is 157 M; resample a larger one first.
constexpr int64_t kMaxCtVoxels = 160'000'000;

struct CtVolume {
  int nx = 0, ny = 0, nz = 0;
  std::vector<int16_t> hu;     ///< x fastest, then y, then z (HU; scl_slope / scl_inter applied)
  double ijk_to_lps[3][4] = {};  ///< p = M [i j k 1]: voxel centre in the file's patient frame, LPS (unit: m)
  std::string path;
  std::string affine;          ///< "sform" or "qform": which the file's placement came from

  int16_t At(int i, int j, int k) const { return hu[(size_t(k) * ny + j) * nx + i]; }
  sim::Vec3 ToPatient(double i, double j, double k) const;
  /// The centre of the grid in the patient frame (unit: m).
  sim::Vec3 Centre() const { return ToPatient(0.5 * (nx - 1), 0.5 * (ny - 1), 0.5 * (nz - 1)); }
  /// The voxel's edge lengths (unit: m): the affine's column norms.
  sim::Vec3 Spacing() const;
};

/// Above this a voxel is kept as bone even when the CT's iodine is removed (HU).
constexpr double kIodineMaxHu = 700;

enum class CtIodine { Keep, Remove };

/// A CT behind the anatomy: what `--ct`, `--ct-frame`, `--ct-iodine` or a file's `ct` entry say.
struct CtSetup {
  std::string file;   ///< .nii or .nii.gz
  /// LoadFrameTransform spec (lps, ras or an irsim-transform/1 file) from the CT's patient frame
  /// (LPS, as the NIfTI affine gives it) to the trainer's; empty: placed automatically (below)
  std::string frame;
  CtIodine iodine = CtIodine::Keep;
  double iodine_hu = 150;  ///< with Remove: voxels from here up to kIodineMaxHu become blood
  bool empty() const { return file.empty(); }
};

/// "keep" / "remove" into `*out`; false otherwise.
bool ParseCtIodine(const std::string& s, CtIodine* out);

/// Reads `path`. Refusals name the file and what is wrong: not NIfTI (an ANALYZE or other
/// file), not a 3D scalar volume (2D, a time series, complex or RGB voxels), no placement in the
/// patient (qform_code and sform_code both 0, or a singular affine), more than kMaxCtVoxels, or
/// data cut short.
/// `header_only`: the checks without reading the voxels (hu stays empty), for a command to refuse
/// a bad file before it opens a window.
sim::Result<CtVolume> LoadCtVolume(const std::string& path, bool header_only = false);
/// The `ct` entry of anatomy "NAME[:PRESET]"'s file (or a path), as an exercise file's
/// (curricula::ParseCtEntry: relative paths from the anatomy file's folder); an empty setup when
/// it names none. Refusals name the file and the entry's JSON path.
sim::Result<CtSetup> LoadAnatomyCt(const std::string& anatomy);
/// The setup's file (its header) and its frame transform, checked: the first refusal.
sim::Status CheckCtSetup(const CtSetup& setup);

}  // namespace app
