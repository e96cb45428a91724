// Paths to shipped content for tests and benchmarks.
#pragma once
#include <string>

namespace simtest {
/// The source tree's content/ (defined in content.cpp, the one file compiled with the path, so
/// every other test file's object is the same in every clone and ccache hits).
std::string ContentDir();
inline std::string AnatomyPath(const std::string& name) { return ContentDir() + "/anatomy/" + name + ".json"; }
}  // namespace simtest
