// Paths to shipped content for tests and benchmarks.
#pragma once
#include <string>

namespace simtest {
inline std::string ContentDir() { return IRSIM_CONTENT_DIR; }
inline std::string AnatomyPath(const std::string& name) { return ContentDir() + "/anatomy/" + name + ".json"; }
}  // namespace simtest
