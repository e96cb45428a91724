// Cheap jigsaw scenes for tests and benchmarks: a shipped anatomy cut down to one region's
// segments and its frame, so its wall meshes in a second or two instead of the whole anatomy's
// 12-24 s (the game itself cuts the whole anatomy's cached wall mesh).
#pragma once

#include <memory>
#include <string>

#include "sim/anatomy_desc.h"
#include "sim/jigsaw.h"
#include "sim/mesh.h"

namespace simtest {

/// The region's frame and piece segments of a shipped anatomy, as a valid tree whose first frame
/// segment is the root (other frame segments hang from it).
sim::VesselTreeDesc JigsawSubtree(const std::string& anatomy, sim::JigsawRegion region);

/// The subtree and its wall mesh at `resolution` (unit: m), built once per process and region.
struct JigsawScene {
  sim::VesselTreeDesc tree;
  sim::TriMesh wall;
};
const JigsawScene& JigsawSceneFor(sim::JigsawRegion region, double resolution = 0.5e-3);

}  // namespace simtest
