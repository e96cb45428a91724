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
