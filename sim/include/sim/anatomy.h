// The compiled anatomy: a validated vessel tree with its lumen query and wall mesh, in SI units.
// Built once when an exercise loads; immutable afterwards and shared read-only by the World.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/anatomy_desc.h"
#include "sim/lumen.h"
#include "sim/mesh.h"
#include "sim/status.h"

namespace sim {

// [SECTION] files ------------------------------------------------------------------------------

/// Parses an anatomy file's text: either an explicit tree ("segments") or a generator recipe
/// ("generator"). `where` names the file in error messages, which give the JSON path and reason.
Result<VesselTreeDesc> ParseAnatomyJson(const std::string& text, const std::string& where);
/// Reads and parses an anatomy file.
Result<VesselTreeDesc> LoadAnatomyFile(const std::string& path);
/// Writes the explicit tree (segments, lesions, presets) as JSON text; ParseAnatomyJson reads it
/// back to an equal VesselTreeDesc.
std::string AnatomyToJson(const VesselTreeDesc& tree);
Status SaveAnatomyFile(const VesselTreeDesc& tree, const std::string& path);

/// Checks names, parents, cycles, radii, points, lesions. `where` prefixes messages.
Status ValidateTree(const VesselTreeDesc& tree, const std::string& where);

/// A copy of the tree with the named preset's lesions added. NotFound if there is no such preset.
Result<VesselTreeDesc> ApplyPreset(const VesselTreeDesc& tree, const std::string& preset);

/// The shared data folder ("..../shared/data", holding real/): $IRSIM_SHARED_DATA when set, else a
/// `shared/data` folder in or above `near` (an anatomy file's folder), else above the working
/// folder; "" when there is none.
std::string FindSharedDataDir(const std::string& near);
/// True when the tree's wall is a file of the shared data folder ("shared:real/...").
bool NeedsSharedData(const VesselTreeDesc& tree);
/// A path written in an anatomy file (its wall, the wall's transform): "shared:REL" in the shared
/// data folder, else relative to the file's folder (`ref.base_dir`). NotFound naming the file,
/// the folder looked in and the variable that sets it, when it does not exist.
Result<std::string> ResolveAnatomyRelative(const WallRef& ref, const std::string& written);
/// The referenced wall: read, scaled from its unit, mapped from its frame, faces turned out and
/// open ends capped (PrepareWall; `report` may be null). Unit: m, the trainer's frame.
Result<TriMesh> LoadWall(const WallRef& ref, WallReport* report);

// [SECTION] compiled anatomy -------------------------------------------------------------------

/// One segment in SI units, with its lesions shaped into the lumen.
struct SegmentGeometry {
  std::vector<Vec3> centerline;   ///< anatomical centreline (unit: m)
  std::vector<Real> radius;       ///< reference (healthy) radius at each point (unit: m)
  std::vector<Vec3> lumen_center; ///< lumen centre after lesions (unit: m), resampled
  std::vector<Real> lumen_radius; ///< lumen radius after lesions (unit: m); <= 0 where occluded
  std::vector<Real> lumen_s;      ///< arc length of each lumen sample along the centreline (unit: m)
  Real length = 0;                ///< centreline arc length (unit: m)
  Real ostium = 0;                ///< arc length to where it leaves its parent's lumen (unit: m; OstiumArcMm)
  int parent = -1;                ///< parent segment index, -1 for the root
  int joins = -1;                 ///< segment the distal end merges into, or -1
  int depth = 0;                  ///< number of ancestors
};

class Anatomy {
 public:
  /// Validates the tree and compiles its analytic lumen; a tree whose file references a wall mesh
  /// (tree.wall: an imported patient) is compiled on that wall instead (LoadWall, FromMesh), and
  /// refused naming the file when the wall cannot be read.
  static Result<std::shared_ptr<const Anatomy>> Build(const VesselTreeDesc& tree);
  /// An imported patient lumen: a closed wall mesh (unit: m) with its centreline tree. Faces that
  /// all point inward are turned out (PrepareWall); refuses a mesh that is not closed, has flipped
  /// faces or non-manifold edges, or whose centreline leaves the lumen.
  static Result<std::shared_ptr<const Anatomy>> FromMesh(TriMesh mesh, const VesselTreeDesc& centreline);

  const VesselTreeDesc& tree() const { return tree_; }
  const std::vector<SegmentGeometry>& segments() const { return segments_; }
  const LumenQuery& lumen() const { return *lumen_; }
  /// True when the lumen comes from an imported mesh.
  bool imported() const { return !imported_mesh_.vertices.empty(); }

  /// The wall mesh: for a generated tree, meshed from its lumen at `resolution` (unit: m, grid
  /// spacing); for an imported one, the mesh it was built from.
  TriMesh WallMesh(Real resolution = 0.4e-3) const;

  /// The access puncture (first point of the root segment) and the direction into the body.
  Vec3 AccessPoint() const;
  Vec3 AccessDirection() const;

  /// Point and unit tangent at arc length s (unit: m) along a segment's centreline.
  Vec3 PointAt(int segment, Real s, Vec3* tangent = nullptr) const;

  Anatomy() = default;

 private:
  VesselTreeDesc tree_;
  std::vector<SegmentGeometry> segments_;
  std::unique_ptr<LumenQuery> lumen_;
  TriMesh imported_mesh_;
  friend struct AnatomyBuilder;
};

// [SECTION] meshing ----------------------------------------------------------------------------

/// Meshes the zero level set of a lumen by marching tetrahedra over a sparse grid of spacing h
/// (unit: m), then coarsens flat parts by edge collapses while the chord error stays below
/// `tolerance` (unit: m; 0 keeps the grid's triangles). Watertight and consistently oriented by
/// construction; segment labels filled.
TriMesh MeshLumen(const LumenQuery& lumen, Real h, Real tolerance = 0.02e-3);

/// The lumen of a closed mesh (see mesh_lumen.cpp). `tree` labels triangles with segments.
Result<std::unique_ptr<LumenQuery>> MakeMeshLumen(const TriMesh& mesh, const VesselTreeDesc& tree);

}  // namespace sim
