// The jigsaw's content: an anatomy's wall mesh, meshed once and kept on disk (the first meshing
// takes 12-24 s; every later game reads it in well under a second), and a region's puzzle cut
// from it. Shared by `irsim jigsaw` and the jigsaw screen.
#pragma once

#include <memory>
#include <string>

#include "sim/jigsaw.h"
#include "sim/mesh.h"
#include "sim/status.h"

namespace app {

/// The wall cache folder: $IRSIM_CACHE, else $XDG_CACHE_HOME/irsim, else $HOME/.cache/irsim.
std::string WallCacheDir();

/// Resolution of the jigsaw's wall mesh (unit: m): the atlas's.
constexpr double kJigsawWallResolution = 0.5e-3;

struct WallMeshInfo {
  bool from_cache = false;  ///< read from disk rather than meshed
  double seconds = 0;       ///< meshing or reading
  std::string path;         ///< the cache file
};

/// The wall mesh (with segment labels) of the anatomy "NAME" at `resolution` (unit: m): from the
/// cache when a file for the same tree and resolution is there (its name carries a hash of the
/// tree), else meshed and written. A cache file that does not read back whole is meshed anew;
/// a cache folder that cannot be written only costs the next game the meshing again.
sim::Result<sim::TriMesh> CachedWallMesh(const std::string& anatomy, double resolution, WallMeshInfo* info = nullptr);

/// The anatomy a region is played on when none is named: pci_standard for the coronary tree,
/// neuro_type1_arch for the arch and the circle of Willis.
std::string DefaultJigsawAnatomy(sim::JigsawRegion region);

struct JigsawLoadInfo {
  WallMeshInfo wall;
  double cut_seconds = 0;
};

/// The region of `anatomy` cut at `level` (the route game is always cut at the finest level).
sim::Result<std::shared_ptr<const sim::JigsawPuzzle>> LoadJigsawPuzzle(const std::string& anatomy,
                                                                      sim::JigsawRegion region, int level,
                                                                      JigsawLoadInfo* info = nullptr);

}  // namespace app
