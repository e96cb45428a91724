#include "scenarios.h"

#include <cstdio>
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "content.h"
#include "sim/assert.h"

#include <gtest/gtest.h>

namespace {
// every test executable that builds a scenario fails the running test on a SIM_ASSERT instead of
// aborting the whole run (STYLE.md §8: the fixture installs the handlers)
bool FailTheTest(const char* condition, const char* message, const char* file, int line) {
  ADD_FAILURE_AT(file, line) << "SIM_ASSERT(" << condition << "): " << message;
  return true;
}
const sim::AssertHandler g_previous = sim::SetAssertHandler(&FailTheTest);
}  // namespace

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

namespace simtest {

WallPath::WallPath(const sim::Anatomy& anatomy, const std::vector<std::string>& chain, double wall_fraction)
    : fraction_(wall_fraction) {
  for (const auto& name : chain) {
    const int seg = sim::FindSegment(anatomy.tree(), name);
    if (seg < 0) {
      s_.clear();
      return;
    }
    const auto& g = anatomy.segments()[seg];
    for (size_t i = 0; i < g.centerline.size(); ++i) {
      if (!c_.empty() && sim::Distance(c_.back(), g.centerline[i]) < 1e-9) continue;
      s_.push_back(c_.empty() ? 0 : s_.back() + sim::Distance(c_.back(), g.centerline[i]));
      c_.push_back(g.centerline[i]);
      r_.push_back(g.radius[i]);
    }
  }
}

sim::Vec3 WallPath::At(double s) const {
  s = std::clamp(s, 0.0, length());
  size_t i = std::upper_bound(s_.begin(), s_.end(), s) - s_.begin();
  i = std::min(std::max<size_t>(i, 1), s_.size() - 1);
  const double w = (s - s_[i - 1]) / (s_[i] - s_[i - 1]);
  const sim::Vec3 c = c_[i - 1] * (1 - w) + c_[i] * w;
  const double r = r_[i - 1] * (1 - w) + r_[i] * w;
  const sim::Vec3 t = sim::Normalized(c_[i] - c_[i - 1]);
  const sim::Vec3 n = sim::AnyPerpendicular(t), b = sim::Cross(t, n);
  const double ang = s * 200.0;  // one turn around the axis every ~31 mm
  return c + (n * std::cos(ang) + b * std::sin(ang)) * (fraction_ * r);
}

std::vector<std::string> LadChain() { return {"left main", "LAD proximal", "LAD mid", "LAD distal"}; }

}  // namespace simtest

namespace simtest {
const sim::DeviceCatalog& ShippedCatalog() {
  static const sim::DeviceCatalog catalog = [] {
    auto c = sim::LoadDeviceCatalog(ContentDir() + "/devices");
    if (!c) {
      std::fprintf(stderr, "%s\n", c.error().message.c_str());
      std::abort();
    }
    return c.value();
  }();
  return catalog;
}
}  // namespace simtest

namespace simtest {

std::string PlaceWireInGuideToLad(sim::World& world, int nodes) {
  static const std::vector<std::string> kPath = {
      "right common femoral", "right external iliac", "right common iliac", "abdominal aorta",
      "descending thoracic aorta", "aortic arch", "ascending aorta", "aortic root",
      "left main", "LAD proximal", "LAD mid"};
  if (auto s = world.Insert(0, "guide-6f-jl4"); !s) return s.error().message;
  if (auto s = world.Insert(1, "wire-014-workhorse"); !s) return s.error().message;
  // path length to 30 mm into the mid LAD (the chain's centrelines as PlaceOnPath joins them,
  // measured on the exported pci_standard: the left main starts 684.2 mm along, at the root's
  // centre, and leaves the root's wall 17.5 mm further); the guide stops 5 mm into the left main
  const double to_lad = 0.7436 + 0.030;
  const double depths[3] = {0.6842 + 0.0175 + 0.005, to_lad, 0};
  sim::StepInput in;
  sim::StepOutput out;
  double spacing = nodes > 0 ? to_lad / nodes : 0.0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    if (auto placed = world.PlaceOnPath(kPath, depths, spacing); !placed) return placed.error().message;
    for (int i = 0; i < 200; ++i)  // settle
      if (world.Step(in, out) != sim::StepStatus::Ok) return "the wire did not settle in the guide (step " + std::to_string(i) + ")";
    const int have = world.node_count();
    if (nodes <= 0 || std::abs(have - nodes) <= nodes / 50) break;
    spacing *= static_cast<double>(have) / nodes;
  }
  return {};
}

}  // namespace simtest

namespace simtest {

Motion MeasureMotion(sim::World& world, int steps, const std::function<void(int, sim::StepInput&)>& hands,
                     sim::StepOutput& out) {
  Motion m;
  sim::StepInput in;
  std::vector<sim::Vec3> x1, x2;  // positions before this step and before the last one
  double moved = 0, jerk = 0;
  int64_t counted = 0;
  for (int k = 0; k < steps; ++k) {
    x2.swap(x1);
    x1.resize(static_cast<size_t>(world.node_count()));
    for (int j = 0; j < world.node_count(); ++j) x1[static_cast<size_t>(j)] = world.node(j);
    hands(k, in);
    m.ok = world.Step(in, out) == sim::StepStatus::Ok && m.ok;
    const int n = world.node_count();
    if (n != static_cast<int>(x1.size()) || n != static_cast<int>(x2.size())) continue;
    for (int j = 0; j < n; ++j) {
      const size_t q = static_cast<size_t>(j);
      moved += sim::Distance(world.node(j), x1[q]);
      jerk += sim::Length(world.node(j) - x1[q] * 2.0 + x2[q]);
    }
    counted += n;
  }
  if (counted > 0) {
    m.step = moved / static_cast<double>(counted);
    m.jerk = jerk / static_cast<double>(counted);
  }
  return m;
}

}  // namespace simtest
