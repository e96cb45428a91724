#include "content/content.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "sim/anatomy.h"
#include "sim/script.h"

namespace app {

namespace fs = std::filesystem;

static std::string& ContentDirRef() {
  static std::string dir = [] {
    const char* env = std::getenv("IRSIM_CONTENT");
    return std::string(env && *env ? env : IRSIM_CONTENT_DIR);
  }();
  return dir;
}
const std::string& ContentDir() { return ContentDirRef(); }
void SetContentDir(const std::string& dir) { ContentDirRef() = dir; }
std::string DevicesDir() { return ContentDir() + "/devices"; }

std::vector<std::string> AnatomyNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(ContentDir() + "/anatomy", ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

sim::Result<std::string> AnatomyFilePath(const std::string& name, std::string* preset_out) {
  std::string base = name, preset;
  const size_t colon = name.rfind(':');
  if (colon != std::string::npos) {
    base = name.substr(0, colon);
    preset = name.substr(colon + 1);
  }
  if (preset_out) *preset_out = preset;
  std::string path = base;
  // a name (no .json) is a file of the content folder: "pci_standard", or in a subfolder
  // "real/steve-arch" (the imported anatomies that need the shared data: out of the listing)
  if (fs::path(base).extension() != ".json") {
    path = ContentDir() + "/anatomy/" + base + ".json";
    if (!fs::exists(path)) {
      std::string known;
      for (const auto& n : AnatomyNames()) known += (known.empty() ? "" : ", ") + n;
      return sim::MakeError(sim::ErrorCode::NotFound, "no anatomy named " + sim::QuoteToken(base) + " (known: " +
                                                          (known.empty() ? "none" : known) + ")");
    }
  }
  return path;
}

sim::Result<sim::VesselTreeDesc> LoadAnatomyByName(const std::string& name) {
  std::string preset;
  auto path = AnatomyFilePath(name, &preset);
  if (!path) return path.error();
  auto tree = sim::LoadAnatomyFile(path.value());
  if (!tree || preset.empty()) return tree;
  return sim::ApplyPreset(tree.value(), preset);
}

}  // namespace app
