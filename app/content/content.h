// Finding shipped content (content/anatomy, content/devices, content/scripts) by name, for the
// CLI, the run builder and the UI.
#pragma once

#include <string>
#include <vector>

#include "sim/anatomy_desc.h"
#include "sim/status.h"

namespace app {

/// The content folder: --content DIR, else $IRSIM_CONTENT, else the source tree's content/.
const std::string& ContentDir();
void SetContentDir(const std::string& dir);
/// The device catalog folder (CONTENT/devices).
std::string DevicesDir();

/// Names of the anatomies in the content folder (files content/anatomy/*.json), sorted.
std::vector<std::string> AnatomyNames();
/// The file of "NAME", "NAME:PRESET" or a path (the preset's name into `preset`, may be null).
sim::Result<std::string> AnatomyFilePath(const std::string& name, std::string* preset = nullptr);
/// Loads "NAME" or "NAME:PRESET" from the content folder, or a path to an anatomy .json file.
sim::Result<sim::VesselTreeDesc> LoadAnatomyByName(const std::string& name);

}  // namespace app
