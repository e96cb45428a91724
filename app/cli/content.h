// Finding shipped content by name for the CLI.
#pragma once

#include <string>
#include <vector>

#include "sim/anatomy_desc.h"
#include "sim/status.h"

namespace app {

/// Names of the anatomies in the content folder (files content/anatomy/*.json), sorted.
std::vector<std::string> AnatomyNames();
/// Loads "NAME" or "NAME:PRESET" from the content folder, or a path to an anatomy .json file.
sim::Result<sim::VesselTreeDesc> LoadAnatomyByName(const std::string& name);

}  // namespace app
