// Private to sim/src/jigsaw: the region tables behind JigsawLevels and CutJigsaw.
#pragma once

#include <string>
#include <vector>

#include "sim/jigsaw.h"

namespace sim {

/// A named group of segments: one piece at a coarse level.
struct JigsawGroup {
  std::string name;
  std::vector<std::string> segments;
};

struct JigsawRegionTable {
  std::vector<std::string> frame;   ///< segments that stay in place (the trunk)
  std::vector<std::string> pieces;  ///< the region's segments
  /// levels[0] is level 1; segments in no group of a level are pieces of their own there
  std::vector<std::vector<JigsawGroup>> levels;
};

const JigsawRegionTable& RegionTable(JigsawRegion region);

}  // namespace sim
