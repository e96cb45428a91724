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
#include <unordered_map>

#include "sim/anatomy.h"

namespace sim {

namespace {

constexpr int kBlock = 8;

struct GridKey {
  int64_t x, y, z;
};

// point id on the grid, 20 bits per axis (indices are offset to be non-negative)
inline uint64_t PointId(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x) << 40) | (static_cast<uint64_t>(y) << 20) | static_cast<uint64_t>(z);
}

// the six tetrahedra of the Kuhn split, as cube-corner bit masks (x = 1, y = 2, z = 4)
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

}  // namespace

TriMesh MeshLumen(const LumenQuery& lumen, Real h) {
  TriMesh mesh;
  const Aabb bounds = lumen.Bounds();
  if (bounds.Empty() || !(h > 0)) return mesh;
  // grid origin two cells outside the bounds, so the surface never touches the grid's edge
  const Vec3 origin = bounds.lo - Vec3{2 * h, 2 * h, 2 * h};
  const Vec3 ext = bounds.hi - origin;
  const int64_t nb[3] = {static_cast<int64_t>(std::ceil(ext.x / (kBlock * h))) + 1,
                         static_cast<int64_t>(std::ceil(ext.y / (kBlock * h))) + 1,
                         static_cast<int64_t>(std::ceil(ext.z / (kBlock * h))) + 1};
  auto at = [&](int64_t x, int64_t y, int64_t z) { return origin + Vec3{Real(x), Real(y), Real(z)} * h; };

  // active blocks: test super-blocks of 4^3 blocks first, then the blocks inside the active ones
  std::vector<GridKey> blocks;
  constexpr int kSuper = 4;
  const Real block_reach = 0.5 * std::sqrt(3.0) * kBlock * h + 1e-9;
  const Real super_reach = 0.5 * std::sqrt(3.0) * kSuper * kBlock * h + 1e-9;
  for (int64_t sz = 0; sz < nb[2]; sz += kSuper)
    for (int64_t sy = 0; sy < nb[1]; sy += kSuper)
      for (int64_t sx = 0; sx < nb[0]; sx += kSuper) {
        const Vec3 c = at(sx * kBlock, sy * kBlock, sz * kBlock) + Vec3{1, 1, 1} * (0.5 * kSuper * kBlock * h);
        if (std::fabs(lumen.Query(c, nullptr).distance) > super_reach) continue;
        for (int64_t bz = sz; bz < std::min(sz + kSuper, nb[2]); ++bz)
          for (int64_t by = sy; by < std::min(sy + kSuper, nb[1]); ++by)
            for (int64_t bx = sx; bx < std::min(sx + kSuper, nb[0]); ++bx) {
              const Vec3 bc = at(bx * kBlock, by * kBlock, bz * kBlock) + Vec3{1, 1, 1} * (0.5 * kBlock * h);
              if (std::fabs(lumen.Query(bc, nullptr).distance) <= block_reach) blocks.push_back({bx, by, bz});
            }
      }

  std::unordered_map<uint64_t, int> edge_vertex;
  edge_vertex.reserve(blocks.size() * 400);
  std::vector<int> vertex_segment;
  constexpr int kS = kBlock + 1;
  std::vector<Real> value(kS * kS * kS);
  LumenCache cache;
  auto vertex_on_edge = [&](const int64_t* pa, Real fa, const int64_t* pb, Real fb) -> int {
    // key: lower corner and direction of the edge (all Kuhn edges are monotone in x, y and z)
    const bool a_low = pa[0] <= pb[0] && pa[1] <= pb[1] && pa[2] <= pb[2];
    const int64_t* lo = a_low ? pa : pb;
    const int64_t* hi = a_low ? pb : pa;
    const uint64_t dir = static_cast<uint64_t>((hi[0] - lo[0]) + 2 * (hi[1] - lo[1]) + 4 * (hi[2] - lo[2]));
    const uint64_t key = (PointId(lo[0], lo[1], lo[2]) << 3) | dir;
    auto [it, inserted] = edge_vertex.emplace(key, static_cast<int>(mesh.vertices.size()));
    if (!inserted) return it->second;
    const Real t = fa / (fa - fb);
    Vec3 p = at(pa[0], pa[1], pa[2]) * (1 - t) + at(pb[0], pb[1], pb[2]) * t;
    // Newton steps onto the exact surface (each step is at most about one cell; in a fillet the
    // gradient is shorter than 1, so a few more steps converge linearly)
    LumenSample q = lumen.Query(p, &cache);
    for (int it = 0; it < 8 && std::fabs(q.distance) > 1e-8 && std::fabs(q.distance) < h; ++it) {
      p -= q.normal * q.distance;
      q = lumen.Query(p, &cache);
    }
    mesh.vertices.push_back(p);
    vertex_segment.push_back(q.segment);
    return it->second;
  };

  for (const GridKey& b : blocks) {
    // samples of the block (shared faces are sampled again by the neighbour: same values)
    const int64_t x0 = b.x * kBlock, y0 = b.y * kBlock, z0 = b.z * kBlock;
    // one candidate set for the whole block (samples and the vertices placed in it)
    lumen.Prepare(at(x0, y0, z0) + Vec3{1, 1, 1} * (0.5 * kBlock * h), block_reach + h, &cache);
    for (int k = 0; k < kS; ++k)
      for (int j = 0; j < kS; ++j)
        for (int i = 0; i < kS; ++i) {
          Real f = lumen.Query(at(x0 + i, y0 + j, z0 + k), &cache).distance;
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
          for (const auto& tet : kTets) {
            int in[4], out[4], ni = 0, no = 0;
            for (int c : tet) (f[c] < 0 ? in[ni++] : out[no++]) = c;
            if (ni == 0 || no == 0) continue;
            // orientation: the normal must point from the inside corners to the outside ones
            Vec3 cin, cout;
            for (int a = 0; a < ni; ++a) cin += at(p[in[a]][0], p[in[a]][1], p[in[a]][2]);
            for (int a = 0; a < no; ++a) cout += at(p[out[a]][0], p[out[a]][1], p[out[a]][2]);
            const Vec3 outward = cout / Real(no) - cin / Real(ni);
            auto emit = [&](int va, int vb, int vc, const Vec3& pa, const Vec3& pb, const Vec3& pc) {
              if (Dot(Cross(pb - pa, pc - pa), outward) < 0) std::swap(vb, vc);
              mesh.triangles.push_back({va, vb, vc});
            };
            auto edge_point = [&](int ca, int cb) {
              const Real t = f[ca] / (f[ca] - f[cb]);
              return at(p[ca][0], p[ca][1], p[ca][2]) * (1 - t) + at(p[cb][0], p[cb][1], p[cb][2]) * t;
            };
            if (ni == 1 || no == 1) {
              // one corner alone on its side: a triangle around it
              const int lone = ni == 1 ? in[0] : out[0];
              const int* others = ni == 1 ? out : in;
              int v[3];
              Vec3 q[3];
              for (int a = 0; a < 3; ++a) {
                v[a] = vertex_on_edge(p[lone], f[lone], p[others[a]], f[others[a]]);
                q[a] = edge_point(lone, others[a]);
              }
              emit(v[0], v[1], v[2], q[0], q[1], q[2]);
            } else {
              // two and two: the quad in0-out0, in0-out1, in1-out1, in1-out0
              const int e[4][2] = {{in[0], out[0]}, {in[0], out[1]}, {in[1], out[1]}, {in[1], out[0]}};
              int v[4];
              Vec3 q[4];
              for (int a = 0; a < 4; ++a) {
                v[a] = vertex_on_edge(p[e[a][0]], f[e[a][0]], p[e[a][1]], f[e[a][1]]);
                q[a] = edge_point(e[a][0], e[a][1]);
              }
              emit(v[0], v[1], v[2], q[0], q[1], q[2]);
              emit(v[0], v[2], v[3], q[0], q[2], q[3]);
            }
          }
        }
  }
  mesh.triangle_segment.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) mesh.triangle_segment.push_back(vertex_segment[t[0]]);
  return mesh;
}

}  // namespace sim
