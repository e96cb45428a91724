// Internals of the mesh lumen (mesh_lumen.cpp) that tests and benchmarks inspect: how big the
// narrow band is and whether a point is served by it. Not part of the public API.
#pragma once

#include <cstddef>

#include "sim/lumen.h"

namespace sim {

/// Size of a mesh lumen's acceleration structures.
struct MeshLumenStats {
  int triangles = 0;
  size_t bricks = 0;         ///< 4^3-cell bricks of the narrow band
  size_t band_cells = 0;     ///< cells holding a candidate list
  size_t skipped_cells = 0;  ///< marked cells left to the tree search (too many candidates)
  size_t candidate_ids = 0;  ///< total triangle ids in all cell lists
  int levels = 0;            ///< distinct cell sizes in use
  size_t bytes = 0;          ///< memory held by the query (unit: byte)
};

/// Stats of a lumen made by MakeMeshLumen; zeros for any other LumenQuery.
MeshLumenStats GetMeshLumenStats(const LumenQuery& lumen);

/// Number of candidate triangles of the band cell holding p; 0 outside the band (the exact tree
/// search answers there), -1 if `lumen` is not a mesh lumen.
int MeshLumenBandCandidates(const LumenQuery& lumen, const Vec3& p);

/// The exact nearest-triangle search of a mesh lumen's AABB tree alone (no band, no cache hint),
/// as the query runs it outside the band: the nearest triangle (mesh order; the lowest id among
/// equals) and its squared distance in *dist2; -1 if `lumen` is not a mesh lumen. For comparing
/// the tree with other searches (tests/bench/mesh_fcl_bench.cpp).
int MeshLumenTreeNearest(const LumenQuery& lumen, const Vec3& p, Real* dist2);

/// The signed answer at p from a given nearest triangle: the sign from the closest feature's
/// angle-weighted pseudonormal, as the query gives it. segment -1 if `lumen` is not a mesh lumen.
LumenSample MeshLumenAnswerFrom(const LumenQuery& lumen, const Vec3& p, int triangle);

}  // namespace sim
