// The shared real data (../shared/data from the project, not in the repository: its README says
// what each file is): found by walking up from the source tree, or at IRSIM_SHARED_DATA.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "content.h"

namespace simtest {

/// The shared data folder (".../shared/data"), or "" when there is none.
inline std::string SharedDataDir() {
  if (const char* env = std::getenv("IRSIM_SHARED_DATA"); env && *env) return env;
  std::filesystem::path dir = std::filesystem::path(ContentDir()).parent_path();
  for (int up = 0; up < 6 && !dir.empty(); ++up, dir = dir.parent_path()) {
    const std::filesystem::path candidate = dir / "shared" / "data";
    if (std::filesystem::is_directory(candidate / "real")) return candidate.string();
    if (dir == dir.parent_path()) break;
  }
  return "";
}

/// A file under the shared real anatomies ("neuro_arch2cow_stEVE_bench/..."), or "" without them.
inline std::string RealDataPath(const std::string& relative) {
  const std::string d = SharedDataDir();
  return d.empty() ? "" : d + "/real/" + relative;
}

}  // namespace simtest
