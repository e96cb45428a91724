#include "scenarios.h"

#include <cstdio>
#include <cmath>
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

namespace simtest {

sim::VesselTreeDesc MakeTestTree() {
  sim::VesselTreeDesc t;
  t.name = "test_tree";
  sim::SegmentDesc trunk;
  trunk.name = "trunk";
  trunk.region = "coronary";
  for (int i = 0; i <= 60; ++i) trunk.points.push_back({{0, 0, double(i)}, 1.5});
  sim::SegmentDesc branch;
  branch.name = "branch";
  branch.parent = "trunk";
  branch.region = "coronary";
  const double c = std::sqrt(0.5);
  for (int i = 0; i <= 30; ++i) branch.points.push_back({{c * i, 0, 30 + c * i}, 1.0});
  t.segments = {trunk, branch};
  return t;
}

}  // namespace simtest
