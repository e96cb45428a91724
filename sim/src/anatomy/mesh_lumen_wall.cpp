// An imported wall made fit for the mesh lumen (mesh_lumen.cpp needs one closed, consistently
// wound surface facing out of the blood). Real walls arrive otherwise: the stEVE collision mesh
// is closed but wound inward, VMTK's and the coronary phantom's surfaces are open at the inlet and
// outlets, exporters leave duplicated or degenerate triangles and loose pieces.
//
// Stages: check (or, with repair, drop degenerate and duplicated triangles and small pieces),
// edges (non-manifold edges refused; faces wound against their neighbours refused or turned),
// caps (each boundary loop closed by a fan about its centroid, wound as its neighbours), sign
// (every face turned when the enclosed volume is negative).
//
// [SECTION] edges
// [SECTION] repair
// [SECTION] caps
// [SECTION] prepare

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "sim/mesh.h"

namespace sim {
namespace {

std::string Mm(const Vec3& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3f, %.3f, %.3f) mm", p.x * 1e3, p.y * 1e3, p.z * 1e3);
  return b;
}

std::string EdgeText(const TriMesh& m, int u, int v) {
  return "the edge from vertex " + std::to_string(u) + " " + Mm(m.vertices[u]) + " to vertex " + std::to_string(v) +
         " " + Mm(m.vertices[v]);
}

// [SECTION] edges ----------------------------------------------------------------------------------

struct Half {
  uint64_t key;  // sorted vertex pair
  int tri, slot;
  bool forward;  // traversed from the smaller vertex to the larger
};

std::vector<Half> HalfEdges(const TriMesh& m) {
  std::vector<Half> h;
  h.reserve(m.triangles.size() * 3);
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int u = m.triangles[t][k], v = m.triangles[t][(k + 1) % 3];
      const uint64_t lo = static_cast<uint32_t>(std::min(u, v)), hi = static_cast<uint32_t>(std::max(u, v));
      h.push_back({(lo << 32) | hi, t, k, u < v});
    }
  }
  std::sort(h.begin(), h.end(), [](const Half& a, const Half& b) {
    return a.key < b.key || (a.key == b.key && (a.tri < b.tri || (a.tri == b.tri && a.slot < b.slot)));
  });
  return h;
}

int KeyLo(uint64_t key) { return static_cast<int>(key >> 32); }
int KeyHi(uint64_t key) { return static_cast<int>(key & 0xffffffffu); }

// the first edge (in vertex order) shared by more than two triangles
Status CheckManifold(const TriMesh& m, const std::vector<Half>& h, bool repair) {
  for (size_t i = 0; i < h.size();) {
    size_t j = i + 1;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    if (j - i > 2) {
      std::string tris;
      for (size_t k = i; k < j; ++k) tris += (k > i ? ", " : "") + std::to_string(h[k].tri);
      return MakeError(ErrorCode::Invalid,
                       "wall mesh is not one manifold surface: " + EdgeText(m, KeyLo(h[i].key), KeyHi(h[i].key)) +
                           " is shared by " + std::to_string(j - i) + " triangles (" + tris + ")" +
                           (repair ? "; --repair drops duplicated triangles and loose pieces, which did not mend it"
                                   : "; --repair drops duplicated triangles and loose pieces"));
    }
    i = j;
  }
  return Ok{};
}

// faces wound against a neighbour: refused naming the first edge, or (repair) every piece turned
// to agree with its first face by a walk over shared edges
Status Orient(TriMesh& m, const std::vector<Half>& h, bool repair, int* turned) {
  const int nt = static_cast<int>(m.triangles.size());
  // neighbours across each edge
  std::vector<std::array<int, 3>> across(nt, {-1, -1, -1});
  std::vector<std::array<char, 3>> same(nt, {0, 0, 0});  // both traverse the edge the same way
  size_t first_bad = h.size();
  for (size_t i = 0; i + 1 < h.size(); ++i) {
    if (h[i].key != h[i + 1].key) continue;
    const Half &a = h[i], &b = h[i + 1];
    across[a.tri][a.slot] = b.tri;
    across[b.tri][b.slot] = a.tri;
    const bool s = a.forward == b.forward;
    same[a.tri][a.slot] = same[b.tri][b.slot] = s;
    if (s && first_bad == h.size()) first_bad = i;
  }
  if (first_bad == h.size()) return Ok{};
  if (!repair)
    return MakeError(ErrorCode::Invalid,
                     "wall mesh faces are wound inconsistently: " +
                         EdgeText(m, KeyLo(h[first_bad].key), KeyHi(h[first_bad].key)) + " is traversed the same way by "
                         "triangles " + std::to_string(h[first_bad].tri) + " and " + std::to_string(h[first_bad + 1].tri) +
                         " (--repair turns faces to agree with their neighbours)");
  std::vector<int> flip(nt, -1);
  std::vector<int> stack;
  for (int seed = 0; seed < nt; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int o = across[t][k];
        if (o < 0 || flip[o] >= 0) continue;
        flip[o] = flip[t] ^ (same[t][k] ? 1 : 0);
        stack.push_back(o);
      }
    }
  }
  for (int t = 0; t < nt; ++t) {
    if (!flip[t]) continue;
    std::swap(m.triangles[t][1], m.triangles[t][2]);
    ++*turned;
  }
  // a piece that cannot be wound consistently (a Moebius strip) still has a bad edge
  const std::vector<Half> again = HalfEdges(m);
  for (size_t i = 0; i + 1 < again.size(); ++i)
    if (again[i].key == again[i + 1].key && again[i].forward == again[i + 1].forward)
      return MakeError(ErrorCode::Invalid, "wall mesh cannot be wound consistently (a one-sided surface): " +
                                               EdgeText(m, KeyLo(again[i].key), KeyHi(again[i].key)));
  return Ok{};
}

// [SECTION] repair ---------------------------------------------------------------------------------

void DropBadTriangles(TriMesh& m, WallReport& rep) {
  std::vector<std::array<int, 3>> kept;
  std::vector<int> kept_seg;
  std::map<std::array<int, 3>, int> seen;
  const bool seg = m.triangle_segment.size() == m.triangles.size();
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 n = Cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] || !(LengthSq(n) > 0)) {
      ++rep.degenerate_removed;
      continue;
    }
    std::array<int, 3> key = tri;
    std::sort(key.begin(), key.end());
    if (!seen.emplace(key, static_cast<int>(t)).second) {
      ++rep.duplicates_removed;
      continue;
    }
    kept.push_back(tri);
    if (seg) kept_seg.push_back(m.triangle_segment[t]);
  }
  m.triangles = std::move(kept);
  if (seg) m.triangle_segment = std::move(kept_seg);
}

// pieces joined by shared edges; those under 1 % of the triangles (and under 200) are debris
void DropLoosePieces(TriMesh& m, WallReport& rep) {
  const int nt = static_cast<int>(m.triangles.size());
  std::vector<int> parent(nt);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const std::vector<Half> h = HalfEdges(m);
  for (size_t i = 0; i + 1 < h.size(); ++i)
    if (h[i].key == h[i + 1].key) parent[find(h[i].tri)] = find(h[i + 1].tri);
  std::map<int, int> size;
  for (int t = 0; t < nt; ++t) ++size[find(t)];
  if (size.size() < 2) return;
  const int limit = std::min(200, nt / 100);
  std::vector<std::array<int, 3>> kept;
  std::vector<int> kept_seg;
  const bool seg = m.triangle_segment.size() == m.triangles.size();
  for (const auto& [root, n] : size)
    if (n < limit) ++rep.pieces_removed, rep.pieces_triangles_removed += n;
  for (int t = 0; t < nt; ++t) {
    if (size[find(t)] < limit) continue;
    kept.push_back(m.triangles[t]);
    if (seg) kept_seg.push_back(m.triangle_segment[t]);
  }
  m.triangles = std::move(kept);
  if (seg) m.triangle_segment = std::move(kept_seg);
}

// [SECTION] caps -----------------------------------------------------------------------------------

// boundary half-edges u -> v (as their one triangle winds them) chained into loops; each loop
// closed by triangles (v, u, centroid), which wind the edge the other way, as a neighbour must
Status CapOpenEnds(TriMesh& m, const std::vector<Half>& h, bool cap, WallReport& rep) {
  std::multimap<int, int> next;  // u -> v
  int boundary = 0;
  for (size_t i = 0; i < h.size();) {
    size_t j = i + 1;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    if (j - i == 1) {
      const auto& tri = m.triangles[h[i].tri];
      next.emplace(tri[h[i].slot], tri[(h[i].slot + 1) % 3]);
      ++boundary;
    }
    i = j;
  }
  if (boundary == 0) return Ok{};
  if (!cap)
    return MakeError(ErrorCode::Invalid, "wall mesh is not closed: " + std::to_string(boundary) +
                                             " boundary edges (holes or open ends; the import caps open ends)");
  const bool seg = m.triangle_segment.size() == m.triangles.size();
  while (!next.empty()) {
    std::vector<int> loop;
    auto it = next.begin();
    const int start = it->first;
    int u = start;
    for (;;) {
      auto e = next.find(u);
      if (e == next.end())
        return MakeError(ErrorCode::Invalid, "wall mesh boundary is not a set of loops: it ends at vertex " +
                                                 std::to_string(u) + " " + Mm(m.vertices[u]));
      const int v = e->second;
      next.erase(e);
      loop.push_back(u);
      u = v;
      if (u == start) break;
    }
    Vec3 c{};
    for (int v : loop) c += m.vertices[v];
    c = c / static_cast<Real>(loop.size());
    const int ci = static_cast<int>(m.vertices.size());
    m.vertices.push_back(c);
    for (size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      m.triangles.push_back({b, a, ci});
      if (seg) m.triangle_segment.push_back(-1);
      ++rep.cap_triangles;
    }
    ++rep.caps;
  }
  return Ok{};
}

}  // namespace

// [SECTION] prepare --------------------------------------------------------------------------------

std::string WallReport::Summary() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : "; ") + part; };
  if (degenerate_removed) add(std::to_string(degenerate_removed) + " degenerate triangles dropped");
  if (duplicates_removed) add(std::to_string(duplicates_removed) + " duplicated triangles dropped");
  if (pieces_removed)
    add(std::to_string(pieces_removed) + " loose pieces (" + std::to_string(pieces_triangles_removed) + " triangles) dropped");
  if (faces_reoriented) add(std::to_string(faces_reoriented) + " faces turned to agree with their neighbours");
  if (caps) add(std::to_string(caps) + " open ends capped (" + std::to_string(cap_triangles) + " triangles)");
  if (turned_out) add("faces pointed inward: turned out");
  return s;
}

Result<TriMesh> PrepareWall(TriMesh mesh, const WallOptions& options, WallReport* report) {
  WallReport rep;
  const int nv = static_cast<int>(mesh.vertices.size());
  if (mesh.triangles.empty()) return MakeError(ErrorCode::Invalid, "wall mesh has no triangles");
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= nv)
        return MakeError(ErrorCode::Invalid, "wall mesh triangle " + std::to_string(t) + " refers to vertex " +
                                                 std::to_string(mesh.triangles[t][k]) + " but the mesh has " +
                                                 std::to_string(nv) + " vertices");
  if (options.repair) {
    DropBadTriangles(mesh, rep);
    DropLoosePieces(mesh, rep);
  }
  std::vector<Half> h = HalfEdges(mesh);
  if (auto s = CheckManifold(mesh, h, options.repair); !s) return s.error();
  if (auto s = Orient(mesh, h, options.repair, &rep.faces_reoriented); !s) return s.error();
  if (rep.faces_reoriented) h = HalfEdges(mesh);
  if (auto s = CapOpenEnds(mesh, h, options.cap_open_ends, rep); !s) return s.error();
  // each closed piece faces out when the whole encloses positive volume (pieces nested inside one
  // another are not a lumen the trainer models)
  if (InspectMesh(mesh).volume < 0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    rep.turned_out = true;
  }
  if (report) *report = rep;
  return mesh;
}

}  // namespace sim
