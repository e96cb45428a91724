// An imported anatomy's wall, as its file references it (WallRef, docs/import.md): the path
// resolved against the anatomy file's folder or the shared data folder, the mesh read, brought to
// the trainer's frame in metres and prepared (faces out, open ends capped) as the import did.
#include <cstdlib>
#include <filesystem>

#include "sim/anatomy.h"
#include "sim/anatomy_import.h"

namespace sim {

namespace fs = std::filesystem;

namespace {
constexpr const char* kShared = "shared:";

// "shared/data" (holding "real") in `dir` or a folder above it, or ""
std::string SharedDataAbove(fs::path dir) {
  std::error_code ec;
  for (int up = 0; up < 8 && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::is_directory(dir / "shared" / "data" / "real", ec)) return (dir / "shared" / "data").string();
    if (dir == dir.parent_path()) break;
  }
  return "";
}
}  // namespace

std::string FindSharedDataDir(const std::string& near) {
  if (const char* env = std::getenv("IRSIM_SHARED_DATA"); env && *env) return env;  // given: used as is
  std::error_code ec;
  if (!near.empty())
    if (std::string d = SharedDataAbove(fs::absolute(near, ec)); !d.empty()) return d;
  return SharedDataAbove(fs::current_path(ec));
}

bool NeedsSharedData(const VesselTreeDesc& tree) { return tree.wall.file.rfind(kShared, 0) == 0; }

Result<std::string> ResolveAnatomyRelative(const WallRef& ref, const std::string& written) {
  if (written.rfind(kShared, 0) == 0) {
    const std::string dir = FindSharedDataDir(ref.base_dir);
    const std::string rel = written.substr(std::string(kShared).size());
    if (dir.empty())
      return MakeError(ErrorCode::NotFound,
                       "'" + written + "' is in the shared data folder, which was not found (no shared/data/real above " +
                           (ref.base_dir.empty() ? std::string("the working folder") : ref.base_dir) +
                           "; set IRSIM_SHARED_DATA to the folder holding real/): this anatomy needs the shared real data "
                           "(docs/real_anatomy.md)");
    const std::string path = (fs::path(dir) / rel).string();
    std::error_code ec;
    if (!fs::exists(path, ec))
      return MakeError(ErrorCode::NotFound, "'" + written + "': " + path + " does not exist (shared data folder " + dir +
                                                (std::getenv("IRSIM_SHARED_DATA") ? ", from $IRSIM_SHARED_DATA" : "") +
                                                "): this anatomy needs the shared real data (docs/real_anatomy.md)");
    return path;
  }
  const fs::path p(written);
  const std::string path = p.is_absolute() || ref.base_dir.empty() ? p.string() : (fs::path(ref.base_dir) / p).lexically_normal().string();
  std::error_code ec;
  if (!fs::exists(path, ec))
    return MakeError(ErrorCode::NotFound, "'" + written + "': " + path + " does not exist (paths are relative to the anatomy file's folder)");
  return path;
}

Result<TriMesh> LoadWall(const WallRef& ref, WallReport* report) {
  auto path = ResolveAnatomyRelative(ref, ref.file);
  if (!path) return path.error();
  std::string frame_spec = ref.frame;
  if (frame_spec != "lps" && frame_spec != "ras") {
    auto f = ResolveAnatomyRelative(ref, ref.frame);
    if (!f) return f.error();
    frame_spec = f.value();
  }
  auto frame = LoadFrameTransform(frame_spec);
  if (!frame) return frame.error();
  auto mesh = ReadMesh(path.value());
  if (!mesh) return mesh.error();
  std::vector<ImportedCurve> none;
  const ImportUnits units{ref.units, ref.units == "m" ? 1.0 : ref.units == "cm" ? 1e-2 : 1e-3};
  if (auto s = BringToTrainerFrame(none, &mesh.value(), units, frame.value()); !s) return s.error();
  auto wall = PrepareWall(std::move(mesh.value()), WallOptions{.cap_open_ends = true, .repair = ref.repair}, report);
  if (!wall) return MakeError(wall.error().code, path.value() + ": " + wall.error().message);
  return wall;
}

}  // namespace sim
