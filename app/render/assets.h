// Where the run-time assets (shaders; fonts and icons later) are: `assets/` next to the
// executable (an installed tree), the executable's parent folders (a build tree under the
// source), then the source tree the binary was built from. IRSIM_ASSETS overrides all three.
#pragma once

#include <string>

#include "sim/status.h"

namespace app {

/// The assets folder, or NotFound naming every place looked in.
sim::Result<std::string> FindAssetsDir();
/// The text of assets/REL (e.g. "shaders/xray_tube.frag"), or an error naming the path.
sim::Result<std::string> ReadAsset(const std::string& rel);

}  // namespace app
