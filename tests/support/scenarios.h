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
