// Triangle meshes of the lumen wall: generation from a tree, STL/OBJ in and out, and the checks
// an imported mesh must pass (closed, consistently oriented, outward facing).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sim/status.h"
#include "sim/types.h"

namespace sim {

/// An indexed triangle mesh (unit: m). Triangles wind counter-clockwise seen from outside the
/// lumen, so normals point out of the blood into the wall.
struct TriMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  /// Optional: nearest segment of each triangle (same size as triangles, or empty).
  std::vector<int> triangle_segment;
};

/// Topology and orientation of a mesh.
struct MeshReport {
  int vertices = 0;
  int triangles = 0;
  int edges = 0;               ///< undirected edges
  int boundary_edges = 0;      ///< edges with one triangle: the mesh has a hole
  int nonmanifold_edges = 0;   ///< edges with more than two triangles
  int misoriented_edges = 0;   ///< edges whose two triangles traverse them the same way
  int degenerate_triangles = 0;  ///< zero area or repeated vertex
  int components = 0;          ///< connected pieces (by shared edges)
  int euler = 0;               ///< V - E + F
  Real volume = 0;             ///< signed enclosed volume (unit: m^3); negative: faces point inward
  Real area = 0;               ///< unit: m^2
  bool closed() const { return boundary_edges == 0 && nonmanifold_edges == 0; }
  bool oriented() const { return misoriented_edges == 0; }
};

/// Counts edges, components, Euler characteristic, enclosed volume.
MeshReport InspectMesh(const TriMesh& mesh);

/// Binary STL (unit in file: mm). Vertices shared by position on reading.
Status WriteStl(const TriMesh& mesh, const std::string& path);
/// Wavefront OBJ with `v` and `f` lines (unit in file: mm).
Status WriteObj(const TriMesh& mesh, const std::string& path);
/// Reads binary or ASCII STL (unit in file: mm) into an indexed mesh; vertices welded exactly. A
/// binary header declaring more than 5 million triangles is refused before they are read.
Result<TriMesh> ReadStl(const std::string& path);
/// Reads an OBJ (v and f lines; polygons fanned into triangles; unit in file: mm).
Result<TriMesh> ReadObj(const std::string& path);
/// ReadStl, ReadObj, or the polygons of VTK PolyData (.vtp XML, legacy .vtk) by the file's
/// extension (unit in file: mm).
Result<TriMesh> ReadMesh(const std::string& path);

}  // namespace sim

namespace sim {

/// What PrepareWall may change in an imported wall.
struct WallOptions {
  /// Close each boundary loop (a vessel's open inlet or outlet) with a fan of triangles about its
  /// centroid, so the lumen query sees a closed surface; otherwise an open wall is refused.
  bool cap_open_ends = true;
  /// `--repair`: drop degenerate and duplicated triangles and small loose pieces, and turn faces
  /// wound against their neighbours; otherwise these are refused naming the first bad edge.
  bool repair = false;
};

/// What PrepareWall changed, for the import's output.
struct WallReport {
  bool turned_out = false;      ///< every face pointed inward and was turned out
  int caps = 0;                 ///< open ends capped
  int cap_triangles = 0;
  int degenerate_removed = 0;   ///< repair: zero-area or repeated-corner triangles dropped
  int duplicates_removed = 0;   ///< repair: triangles repeating another's corners dropped
  int pieces_removed = 0;       ///< repair: loose pieces (< 1 % of the triangles) dropped
  int pieces_triangles_removed = 0;
  int faces_reoriented = 0;     ///< repair: faces turned to agree with their neighbours
  /// "" when nothing changed, else one line ("faces turned out; 3 open ends capped (96 triangles)").
  std::string Summary() const;
};

/// Makes an imported wall (unit: m) one closed, consistently wound surface facing out of the
/// blood: faces turned out when they all point inward, open ends capped (WallOptions), defects
/// repaired when asked. Refuses, naming the first bad edge by its vertices (mm) and triangles: an
/// edge shared by more than two triangles, faces wound against their neighbours, an open wall
/// when capping is off, a boundary that is not a set of simple loops.
Result<TriMesh> PrepareWall(TriMesh mesh, const WallOptions& options, WallReport* report);

}  // namespace sim
