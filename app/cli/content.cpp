#include "cli/content.h"

#include <algorithm>
#include <filesystem>

#include "cli/command.h"
#include "sim/anatomy.h"

namespace app {

namespace fs = std::filesystem;

std::vector<std::string> AnatomyNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(ContentDir() + "/anatomy", ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

sim::Result<sim::VesselTreeDesc> LoadAnatomyByName(const std::string& name) {
  std::string base = name, preset;
  const size_t colon = name.rfind(':');
  if (colon != std::string::npos) {
    base = name.substr(0, colon);
    preset = name.substr(colon + 1);
  }
  std::string path = base;
  if (base.find('/') == std::string::npos && fs::path(base).extension() != ".json") {
    path = ContentDir() + "/anatomy/" + base + ".json";
    if (!fs::exists(path)) {
      std::string known;
      for (const auto& n : AnatomyNames()) known += (known.empty() ? "" : ", ") + n;
      return sim::MakeError(sim::ErrorCode::NotFound,
                            "no anatomy named '" + base + "' (known: " + (known.empty() ? "none" : known) + ")");
    }
  }
  auto tree = sim::LoadAnatomyFile(path);
  if (!tree || preset.empty()) return tree;
  return sim::ApplyPreset(tree.value(), preset);
}

}  // namespace app
