// Scenario builders shared by tests and benchmarks (STYLE.md §8).
#pragma once
#include <memory>
#include <string>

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
