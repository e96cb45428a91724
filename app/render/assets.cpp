#include "render/assets.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace app {

namespace fs = std::filesystem;

sim::Result<std::string> FindAssetsDir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("IRSIM_ASSETS"); env && *env) tried.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      tried.push_back(dir / "assets");
      if (dir == dir.root_path()) break;
    }
  tried.emplace_back(IRSIM_SOURCE_DIR "/assets");
  std::string list;
  for (const fs::path& p : tried) {
    // a folder counts only with the shaders in it (a stray "assets" elsewhere does not)
    if (fs::exists(p / "shaders" / "xray_tube.frag", ec)) return p.string();
    list += (list.empty() ? "" : ", ") + p.string();
  }
  return sim::MakeError(sim::ErrorCode::NotFound,
                        "the assets folder (shaders) was not found; looked in " + list + " (set IRSIM_ASSETS=DIR)");
}

sim::Result<std::string> ReadAsset(const std::string& rel) {
  auto dir = FindAssetsDir();
  if (!dir) return dir.error();
  const std::string path = dir.value() + "/" + rel;
  std::ifstream f(path, std::ios::binary);
  if (!f) return sim::MakeError(sim::ErrorCode::NotFound, path + ": cannot read this asset");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace app
