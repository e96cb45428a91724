// Wall mesh of a lumen by marching tetrahedra over a sparse grid.
//
// Why this route: sweeping tubes and stitching junctions by hand is fragile; the zero set of the
// lumen's signed distance, with smooth unions at junctions, is watertight by construction. Marching
// tetrahedra (Doi and Koide 1991, "An efficient method of triangulating equi-valued surfaces by
// using tetrahedral cells", IEICE Trans. E74(1)) on the Kuhn (Freudenthal) split of each cube
// into six tetrahedra around the main diagonal has no ambiguous cases, and neighbouring cubes cut
// their shared faces along the same diagonal, so the surface is a closed, consistently oriented
// 2-manifold for any sample values: no case table to get wrong. Vertices are shared through a
// key on the grid edge they lie on, then moved onto the exact surface by one Newton step along
// the lumen's gradient. Only 8^3-cell blocks whose centre lies within a half-diagonal of the wall
// are sampled (the distance is 1-Lipschitz), so a 30 mm aorta costs only its surface.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "sim/anatomy.h"

namespace sim {

namespace {

constexpr int kBlock = 4;

struct GridKey {
  int64_t x, y, z;
};

// point id on the grid, 20 bits per axis (indices are offset to be non-negative)
inline uint64_t PointId(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x) << 40) | (static_cast<uint64_t>(y) << 20) | static_cast<uint64_t>(z);
}

// the six tetrahedra of the Kuhn split, as cube-corner bit masks (x = 1, y = 2, z = 4)
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

// Newton steps of p onto the exact surface while the distance is above 1e-8 and below `reach`
LumenSample SnapToSurface(const LumenQuery& lumen, Vec3& p, Real reach, LumenCache& cache) {
  LumenSample q = lumen.Query(p, &cache);
  for (int it = 0; it < 8 && std::fabs(q.distance) > 1e-8 && std::fabs(q.distance) < reach; ++it) {
    p -= q.normal * q.distance;
    q = lumen.Query(p, &cache);
  }
  return q;
}

// [SECTION] decimation ---------------------------------------------------------------------------
//
// The grid is as fine as the smallest vessel needs, which is far finer than a 30 mm aorta needs.
// Edge collapses coarsen the flat parts: an edge collapses to its midpoint (moved back onto the
// exact surface) when the new edges' chord error, estimated from the vertex normals as
// |e| |n_a - n_b| / 8 (sag of a circular arc of chord |e| turning by the normals' angle), stays
// below the tolerance, no triangle flips or degenerates, and the link condition holds (the two
// end vertices share exactly the two opposite vertices; Dey et al. 1999, "Topology preserving
// edge contraction"), so the mesh stays a closed, consistently oriented manifold.

// the live triangles around each vertex: list[first[v] .. first[v + 1])
struct VertexTriangles {
  std::vector<int> first, list;

  void Build(const TriMesh& mesh, const std::vector<char>& tri_dead, int nv) {
    first.assign(nv + 1, 0);
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!tri_dead[t])
        for (int k = 0; k < 3; ++k) ++first[mesh.triangles[t][k] + 1];
    for (int v = 0; v < nv; ++v) first[v + 1] += first[v];
    list.assign(first[nv], 0);
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!tri_dead[t])
        for (int k = 0; k < 3; ++k) list[fill[mesh.triangles[t][k]]++] = static_cast<int>(t);
  }
  // the vertices sharing a triangle with v
  void Neighbours(const TriMesh& mesh, int v, std::vector<int>& out) const {
    out.clear();
    for (int i = first[v]; i < first[v + 1]; ++i)
      for (int w : mesh.triangles[list[i]])
        if (w != v && std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
  }
};

inline bool HasVertex(const std::array<int, 3>& tri, int v) { return tri[0] == v || tri[1] == v || tri[2] == v; }

// whether u and v may merge at p (normal pn): every surviving triangle keeps its chord error
// below the tolerance, does not flip, does not become a sliver and faces the way the surface does
bool CollapseKeepsShape(const TriMesh& mesh, const std::vector<Vec3>& normal, const std::vector<int>& tris, int u,
                        int v, const Vec3& p, const Vec3& pn, Real tolerance) {
  bool ok = true;
  for (int t : tris) {
    const auto& tri = mesh.triangles[t];
    if (HasVertex(tri, u) && HasVertex(tri, v)) continue;  // one of the two that vanish
    Vec3 a[3];
    Vec3 na[3];
    for (int k = 0; k < 3; ++k) {
      const int w = tri[k];
      a[k] = (w == u || w == v) ? p : mesh.vertices[w];
      na[k] = (w == u || w == v) ? pn : normal[w];
    }
    const Vec3 old_n = Cross(mesh.vertices[tri[1]] - mesh.vertices[tri[0]], mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    const Vec3 new_n = Cross(a[1] - a[0], a[2] - a[0]);
    const Real area2 = Length(new_n);
    Real old_longest = 0;
    for (int k = 0; k < 3; ++k)
      old_longest = std::max(old_longest, Distance(mesh.vertices[tri[k]], mesh.vertices[tri[(k + 1) % 3]]));
    const Real old_quality = Length(old_n) / (old_longest * old_longest);
    Real longest = 0;
    for (int k = 0; k < 3; ++k) {
      const Real e = Distance(a[k], a[(k + 1) % 3]);
      longest = std::max(longest, e);
      // chord error of each edge
      if (e * Length(na[k] - na[(k + 1) % 3]) / 8 > tolerance) ok = false;
    }
    // no flip, no sliver, facing the way the surface does
    const Vec3 surface_n = (na[0] + na[1] + na[2]) / 3;
    // quality 2A / L^2 (0.87 for an equilateral triangle) may not sink below 0.1 unless it
    // was already lower (marching tetrahedra leaves slivers; collapses mostly remove them)
    const Real quality = area2 / (longest * longest);
    if (!ok || Dot(new_n, old_n) <= 0 || quality < std::min(0.1, 0.9 * old_quality) ||
        Dot(new_n / area2, surface_n) < 0.9 * Length(surface_n))
      return false;
  }
  return true;
}

// u merges into v at p: the two triangles on the edge die, the others take v for u
void CollapseEdge(TriMesh& mesh, std::vector<char>& tri_dead, const std::vector<int>& tris, int u, int v) {
  for (int t : tris) {
    auto& tri = mesh.triangles[t];
    if (HasVertex(tri, u) && HasVertex(tri, v)) {
      tri_dead[t] = 1;
      continue;
    }
    for (int k = 0; k < 3; ++k)
      if (tri[k] == u) tri[k] = v;
  }
}

// drop the dead vertices and triangles, renumbering the rest in order
void Compact(const std::vector<char>& vertex_dead, const std::vector<char>& tri_dead, TriMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<int> remap(nv, -1);
  std::vector<Vec3> vertices;
  for (int v = 0; v < nv; ++v)
    if (!vertex_dead[v]) {
      remap[v] = static_cast<int>(vertices.size());
      vertices.push_back(mesh.vertices[v]);
    }
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> labels;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (tri_dead[t]) continue;
    const auto& tri = mesh.triangles[t];
    triangles.push_back({remap[tri[0]], remap[tri[1]], remap[tri[2]]});
    labels.push_back(mesh.triangle_segment[t]);
  }
  mesh.vertices = std::move(vertices);
  mesh.triangles = std::move(triangles);
  mesh.triangle_segment = std::move(labels);
}

void Decimate(const LumenQuery& lumen, Real tolerance, Real max_edge, std::vector<Vec3>& normal, TriMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<char> vertex_dead(nv, 0), tri_dead(mesh.triangles.size(), 0), touched(nv, 0);
  VertexTriangles around;
  std::vector<int> nbr_u, nbr_v, tris;
  LumenCache cache;
  for (int pass = 0; pass < 20; ++pass) {
    around.Build(mesh, tri_dead, nv);
    std::fill(touched.begin(), touched.end(), 0);
    int collapsed = 0;
    for (int v = 0; v < nv; ++v) {
      if (vertex_dead[v] || touched[v]) continue;
      around.Neighbours(mesh, v, nbr_v);
      // the shortest edge from v to a vertex free in this pass
      int u = -1;
      Real best = max_edge;
      for (int w : nbr_v)
        if (!touched[w] && !vertex_dead[w] && Distance(mesh.vertices[v], mesh.vertices[w]) < best) {
          best = Distance(mesh.vertices[v], mesh.vertices[w]);
          u = w;
        }
      if (u < 0) continue;
      // link condition
      around.Neighbours(mesh, u, nbr_u);
      int shared = 0;
      for (int w : nbr_u)
        if (std::find(nbr_v.begin(), nbr_v.end(), w) != nbr_v.end()) ++shared;
      if (shared != 2) continue;
      // the new vertex, on the surface
      Vec3 p = (mesh.vertices[v] + mesh.vertices[u]) * 0.5;
      const LumenSample q = SnapToSurface(lumen, p, std::numeric_limits<Real>::infinity(), cache);
      // every triangle around u or v; a micron-short edge (two grid-edge vertices next to one
      // grid point) always goes: it would make a degenerate facet in a float STL
      tris.clear();
      for (int i = around.first[v]; i < around.first[v + 1]; ++i) tris.push_back(around.list[i]);
      for (int i = around.first[u]; i < around.first[u + 1]; ++i) tris.push_back(around.list[i]);
      if (!(best < 1e-6) && !CollapseKeepsShape(mesh, normal, tris, u, v, p, q.normal, tolerance)) continue;
      // collapse u into v
      mesh.vertices[v] = p;
      normal[v] = q.normal;
      CollapseEdge(mesh, tri_dead, tris, u, v);
      vertex_dead[u] = 1;
      touched[v] = touched[u] = 1;
      for (int w : nbr_v) touched[w] = 1;
      for (int w : nbr_u) touched[w] = 1;
      ++collapsed;
    }
    if (collapsed == 0) break;
  }
  Compact(vertex_dead, tri_dead, mesh);
}

// [SECTION] marching tetrahedra ------------------------------------------------------------------

// the sample grid: point (x, y, z) at origin + (x, y, z) h
struct Grid {
  Vec3 origin;
  Real h = 0;
  Vec3 At(int64_t x, int64_t y, int64_t z) const { return origin + Vec3{Real(x), Real(y), Real(z)} * h; }
};

// blocks within a half-diagonal of the wall: super-blocks of 8^3 blocks first, then the blocks
// inside the active ones
std::vector<GridKey> ActiveBlocks(const LumenQuery& lumen, const Grid& g, const int64_t nb[3], Real block_reach) {
  std::vector<GridKey> blocks;
  constexpr int kSuper = 8;
  const Real h = g.h;
  const Real super_reach = 0.5 * std::sqrt(3.0) * kSuper * kBlock * h + 1e-9;
  for (int64_t sz = 0; sz < nb[2]; sz += kSuper)
    for (int64_t sy = 0; sy < nb[1]; sy += kSuper)
      for (int64_t sx = 0; sx < nb[0]; sx += kSuper) {
        const Vec3 c = g.At(sx * kBlock, sy * kBlock, sz * kBlock) + Vec3{1, 1, 1} * (0.5 * kSuper * kBlock * h);
        if (std::fabs(lumen.Query(c, nullptr).distance) > super_reach) continue;
        for (int64_t bz = sz; bz < std::min(sz + kSuper, nb[2]); ++bz)
          for (int64_t by = sy; by < std::min(sy + kSuper, nb[1]); ++by)
            for (int64_t bx = sx; bx < std::min(sx + kSuper, nb[0]); ++bx) {
              const Vec3 bc = g.At(bx * kBlock, by * kBlock, bz * kBlock) + Vec3{1, 1, 1} * (0.5 * kBlock * h);
              if (std::fabs(lumen.Query(bc, nullptr).distance) <= block_reach) blocks.push_back({bx, by, bz});
            }
      }
  return blocks;
}

// the mesh being built: one vertex per cut grid edge, snapped onto the surface
struct MeshBuilder {
  const LumenQuery& lumen;
  const Grid& grid;
  TriMesh& mesh;
  std::unordered_map<uint64_t, int> edge_vertex;
  std::vector<int> vertex_segment;
  std::vector<Vec3> vertex_normal;
  LumenCache cache;

  int VertexOnEdge(const int64_t* pa, Real fa, const int64_t* pb, Real fb) {
    // key: lower corner and direction of the edge (all Kuhn edges are monotone in x, y and z)
    const bool a_low = pa[0] <= pb[0] && pa[1] <= pb[1] && pa[2] <= pb[2];
    const int64_t* lo = a_low ? pa : pb;
    const int64_t* hi = a_low ? pb : pa;
    const uint64_t dir = static_cast<uint64_t>((hi[0] - lo[0]) + 2 * (hi[1] - lo[1]) + 4 * (hi[2] - lo[2]));
    const uint64_t key = (PointId(lo[0], lo[1], lo[2]) << 3) | dir;
    auto [it, inserted] = edge_vertex.emplace(key, static_cast<int>(mesh.vertices.size()));
    if (!inserted) return it->second;
    const Real t = fa / (fa - fb);
    Vec3 p = grid.At(pa[0], pa[1], pa[2]) * (1 - t) + grid.At(pb[0], pb[1], pb[2]) * t;
    // Newton steps onto the exact surface (each step is at most about one cell; in a fillet the
    // gradient is shorter than 1, so a few more steps converge linearly)
    const LumenSample q = SnapToSurface(lumen, p, grid.h, cache);
    mesh.vertices.push_back(p);
    vertex_normal.push_back(q.normal);
    vertex_segment.push_back(q.segment);
    return it->second;
  }

  // the surface in one cube of corner values f at grid points p, tetrahedron by tetrahedron
  void Cube(const Real f[8], const int64_t p[8][3]) {
    for (const auto& tet : kTets) {
      int in[4], out[4], ni = 0, no = 0;
      for (int c : tet) (f[c] < 0 ? in[ni++] : out[no++]) = c;
      if (ni == 0 || no == 0) continue;
      // orientation: the normal must point from the inside corners to the outside ones
      Vec3 cin, cout;
      for (int a = 0; a < ni; ++a) cin += grid.At(p[in[a]][0], p[in[a]][1], p[in[a]][2]);
      for (int a = 0; a < no; ++a) cout += grid.At(p[out[a]][0], p[out[a]][1], p[out[a]][2]);
      const Vec3 outward = cout / Real(no) - cin / Real(ni);
      auto emit = [&](int va, int vb, int vc, const Vec3& pa, const Vec3& pb, const Vec3& pc) {
        if (Dot(Cross(pb - pa, pc - pa), outward) < 0) std::swap(vb, vc);
        mesh.triangles.push_back({va, vb, vc});
      };
      auto edge_point = [&](int ca, int cb) {
        const Real t = f[ca] / (f[ca] - f[cb]);
        return grid.At(p[ca][0], p[ca][1], p[ca][2]) * (1 - t) + grid.At(p[cb][0], p[cb][1], p[cb][2]) * t;
      };
      if (ni == 1 || no == 1) {
        // one corner alone on its side: a triangle around it
        const int lone = ni == 1 ? in[0] : out[0];
        const int* others = ni == 1 ? out : in;
        int v[3];
        Vec3 q[3];
        for (int a = 0; a < 3; ++a) {
          v[a] = VertexOnEdge(p[lone], f[lone], p[others[a]], f[others[a]]);
          q[a] = edge_point(lone, others[a]);
        }
        emit(v[0], v[1], v[2], q[0], q[1], q[2]);
      } else {
        // two and two: the quad in0-out0, in0-out1, in1-out1, in1-out0
        const int e[4][2] = {{in[0], out[0]}, {in[0], out[1]}, {in[1], out[1]}, {in[1], out[0]}};
        int v[4];
        Vec3 q[4];
        for (int a = 0; a < 4; ++a) {
          v[a] = VertexOnEdge(p[e[a][0]], f[e[a][0]], p[e[a][1]], f[e[a][1]]);
          q[a] = edge_point(e[a][0], e[a][1]);
        }
        emit(v[0], v[1], v[2], q[0], q[1], q[2]);
        emit(v[0], v[2], v[3], q[0], q[2], q[3]);
      }
    }
  }

  // one block: its (kBlock + 1)^3 samples (shared faces are sampled again by the neighbour: same
  // values), then each cube the surface crosses
  void Block(const GridKey& b, Real block_reach, std::vector<Real>& value) {
    constexpr int kS = kBlock + 1;
    const Real h = grid.h;
    const int64_t x0 = b.x * kBlock, y0 = b.y * kBlock, z0 = b.z * kBlock;
    // one candidate set for the whole block (samples and the vertices placed in it)
    lumen.Prepare(grid.At(x0, y0, z0) + Vec3{1, 1, 1} * (0.5 * kBlock * h), block_reach + h, &cache);
    for (int k = 0; k < kS; ++k)
      for (int j = 0; j < kS; ++j)
        for (int i = 0; i < kS; ++i) {
          Real f = lumen.Query(grid.At(x0 + i, y0 + j, z0 + k), &cache).distance;
          // no sample exactly on the surface: zero counts as outside
          if (std::fabs(f) < 1e-12) f = 1e-12;
          value[(k * kS + j) * kS + i] = f;
        }
    for (int k = 0; k < kBlock; ++k)
      for (int j = 0; j < kBlock; ++j)
        for (int i = 0; i < kBlock; ++i) {
          Real f[8];
          int64_t p[8][3];
          int inside = 0;
          for (int c = 0; c < 8; ++c) {
            const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
            f[c] = value[((k + dk) * kS + (j + dj)) * kS + (i + di)];
            p[c][0] = x0 + i + di;
            p[c][1] = y0 + j + dj;
            p[c][2] = z0 + k + dk;
            inside += f[c] < 0;
          }
          if (inside == 0 || inside == 8) continue;
          Cube(f, p);
        }
  }
};

}  // namespace

TriMesh MeshLumen(const LumenQuery& lumen, Real h, Real tolerance) {
  TriMesh mesh;
  const Aabb bounds = lumen.Bounds();
  if (bounds.Empty() || !(h > 0)) return mesh;
  // grid origin two cells outside the bounds, so the surface never touches the grid's edge
  Grid grid;
  grid.origin = bounds.lo - Vec3{2 * h, 2 * h, 2 * h};
  grid.h = h;
  const Vec3 ext = bounds.hi - grid.origin;
  const int64_t nb[3] = {static_cast<int64_t>(std::ceil(ext.x / (kBlock * h))) + 1,
                         static_cast<int64_t>(std::ceil(ext.y / (kBlock * h))) + 1,
                         static_cast<int64_t>(std::ceil(ext.z / (kBlock * h))) + 1};
  const Real block_reach = 0.5 * std::sqrt(3.0) * kBlock * h + 1e-9;
  const std::vector<GridKey> blocks = ActiveBlocks(lumen, grid, nb, block_reach);

  // the surface block by block, then each triangle labelled with its first vertex's segment
  MeshBuilder build{lumen, grid, mesh, {}, {}, {}, {}};
  build.edge_vertex.reserve(blocks.size() * 400);
  std::vector<Real> value((kBlock + 1) * (kBlock + 1) * (kBlock + 1));
  for (const GridKey& b : blocks) build.Block(b, block_reach, value);
  mesh.triangle_segment.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) mesh.triangle_segment.push_back(build.vertex_segment[t[0]]);
  if (tolerance > 0) Decimate(lumen, tolerance, 4 * h, build.vertex_normal, mesh);
  return mesh;
}

}  // namespace sim
