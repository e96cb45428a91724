// Scenario builders shared by tests and benchmarks (STYLE.md §8).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "sim/anatomy.h"

namespace simtest {
/// The shipped anatomy `name` (optionally "name:preset"), compiled; aborts the test run with the
/// loader's message if it fails, since every later check would be meaningless.
std::shared_ptr<const sim::Anatomy> ShippedAnatomy(const std::string& name);
}  // namespace simtest

namespace simtest {
/// A small coronary-size tree for unit tests: a straight 60 mm trunk of radius 1.5 mm along +z
/// ("trunk"), and a 30 mm branch of radius 1.0 mm ("branch") leaving it at z = 30 mm at 45
/// degrees toward +x. Points every 1 mm.
sim::VesselTreeDesc MakeTestTree();
}  // namespace simtest

namespace simtest {
/// A path through the tree: the centrelines of `chain` (segment names, each the child of the one
/// before) joined end to end, offset toward the wall by `wall_fraction` of the local radius (the
/// offset direction turns slowly around the axis so every side of the wall is visited).
/// Returns positions (m) at arc length s along the path; s is clamped to the path.
class WallPath {
 public:
  WallPath(const sim::Anatomy& anatomy, const std::vector<std::string>& chain, double wall_fraction);
  sim::Vec3 At(double s) const;
  double length() const { return s_.empty() ? 0 : s_.back(); }
  bool ok() const { return !s_.empty(); }

 private:
  std::vector<sim::Vec3> c_;
  std::vector<double> r_, s_;
  double fraction_;
};

/// The wire path used by lumen benchmarks in pci_standard: left main -> LAD proximal/mid/distal.
std::vector<std::string> LadChain();
}  // namespace simtest

#include "sim/device.h"
namespace simtest {
/// The shipped device catalog (aborts with the loader's message if it does not load).
const sim::DeviceCatalog& ShippedCatalog();
}  // namespace simtest

#include "sim/world.h"
namespace simtest {
/// world_bench's scene in pci_standard: a 6 F JL4 guide (slot 0) engaged 5 mm into the left main
/// and a 0.014" workhorse wire (slot 1) inside it with its tip 30 mm into the mid LAD, laid on
/// the path and settled 200 steps. `nodes` > 0: the uniform spacing is shrunk until the settled
/// rod has that many nodes (within 2 %; the bends refine it beyond the uniform spacing);
/// 0: the trainer's adaptive spacing. Returns an empty string or what failed.
std::string PlaceWireInGuideToLad(sim::World& world, int nodes);
/// world_bench's hands in that scene before step k: the wire (slot 1) pushed back and forth at
/// 10 mm/s, reversing every 500 steps, and rolled at 2 rad/s.
inline void WireInGuideHands(int64_t k, sim::StepInput& in) {
  in.instrument[1].push_velocity = (k / 500) % 2 ? -0.01 : 0.01;
  in.instrument[1].roll_rate = 2.0;
}
}  // namespace simtest

#include <functional>
namespace simtest {
/// How a rod moves over some steps: the mean over nodes and steps of the node displacement per
/// step, |x(t+1) - x(t)|, and of its change from one step to the next, |x(t+1) - 2 x(t) + x(t-1)|
/// (the jitter; unit: m). Steps that add or remove nodes are skipped.
struct Motion {
  double step = 0, jerk = 0;
  bool ok = true;  ///< every step returned StepStatus::Ok
};
/// Steps `world` `steps` times, `hands(k, in)` setting the input before step k; `out` is the
/// last step's output.
Motion MeasureMotion(sim::World& world, int steps, const std::function<void(int, sim::StepInput&)>& hands,
                     sim::StepOutput& out);
}  // namespace simtest
