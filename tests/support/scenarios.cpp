#include "scenarios.h"

#include <cstdio>
#include <cstdlib>

#include "content.h"

namespace simtest {

std::shared_ptr<const sim::Anatomy> ShippedAnatomy(const std::string& name) {
  const size_t colon = name.find(':');
  const std::string base = name.substr(0, colon);
  auto tree = sim::LoadAnatomyFile(AnatomyPath(base));
  if (!tree) {
    std::fprintf(stderr, "%s\n", tree.error().message.c_str());
    std::abort();
  }
  sim::VesselTreeDesc desc = tree.value();
  if (colon != std::string::npos) {
    auto with = sim::ApplyPreset(desc, name.substr(colon + 1));
    if (!with) {
      std::fprintf(stderr, "%s\n", with.error().message.c_str());
      std::abort();
    }
    desc = with.value();
  }
  auto anatomy = sim::Anatomy::Build(desc);
  if (!anatomy) {
    std::fprintf(stderr, "%s\n", anatomy.error().message.c_str());
    std::abort();
  }
  return anatomy.value();
}

}  // namespace simtest
