// Cutting a region's wall mesh into closed pieces.
//
// The wall mesh labels each triangle with its nearest segment. A piece takes the triangles of its
// segments; where a label region meets another, the cut runs along triangle edges, so a piece
// is a surface with holes. Each hole's boundary (the half-edges whose twin lies in another
// piece) is traced into simple loops and closed by a fan around the loop's centroid, wound
// against the boundary so the cap's triangles meet the wall's edges the other way round: every
// edge then lies in exactly two triangles, consistently oriented. Labels by nearest centreline
// leave specks of one segment inside another near junctions; those islands join the piece around
// them first (never a segment outside the region), so pieces are whole and still cover every
// triangle of the region.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "jigsaw/regions.h"

namespace sim {

namespace {

// per triangle of a group (g >= 0), the triangle across each of its edges when that one is in
// a group too, else -1: sorted directed edges, each looked up reversed (no hash table: the
// region is a few hundred thousand half-edges)
std::vector<std::array<int, 3>> Neighbours(const TriMesh& m, const std::vector<int>& g) {
  std::vector<std::pair<uint64_t, int>> half;
  auto key = [](int a, int b) { return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b); };
  for (size_t t = 0; t < m.triangles.size(); ++t)
    if (g[t] >= 0)
      for (int k = 0; k < 3; ++k)
        half.emplace_back(key(m.triangles[t][k], m.triangles[t][(k + 1) % 3]), static_cast<int>(t));
  std::sort(half.begin(), half.end());
  std::vector<std::array<int, 3>> nb(m.triangles.size(), {-1, -1, -1});
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    if (g[t] < 0) continue;
    for (int k = 0; k < 3; ++k) {
      const uint64_t twin = key(m.triangles[t][(k + 1) % 3], m.triangles[t][k]);
      auto it = std::lower_bound(half.begin(), half.end(), std::make_pair(twin, -1));
      if (it != half.end() && it->first == twin) nb[t][k] = it->second;
    }
  }
  return nb;
}

// islands of a group inside another join the group around them (up to three passes); groups
// are piece indices, `frame` the frame's, -1 the rest of the anatomy (never grown into)
void MergeIslands(const std::vector<std::array<int, 3>>& nb, int groups, std::vector<int>& g) {
  const int n = static_cast<int>(g.size());
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<int> comp(n, -1), comp_size, comp_group;
    for (int s = 0; s < n; ++s) {
      if (comp[s] >= 0 || g[s] < 0) continue;
      const int c = static_cast<int>(comp_size.size());
      comp_size.push_back(0);
      comp_group.push_back(g[s]);
      std::vector<int> stack{s};
      comp[s] = c;
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        ++comp_size[c];
        for (int u : nb[t])
          if (u >= 0 && comp[u] < 0 && g[u] == g[t]) comp[u] = c, stack.push_back(u);
      }
    }
    // the largest component of each group
    std::vector<int> largest(groups, -1);
    for (size_t c = 0; c < comp_size.size(); ++c) {
      int& l = largest[comp_group[c]];
      if (l < 0 || comp_size[c] > comp_size[l]) l = static_cast<int>(c);
    }
    // an island: under a tenth of its group's largest part (the frame's four feeding arteries of
    // the circle of Willis are four parts of one group, each kept)
    auto island = [&](int c) { return 10 * comp_size[c] < comp_size[largest[comp_group[c]]]; };
    std::vector<std::vector<int>> votes(comp_size.size());
    for (int t = 0; t < n; ++t) {
      if (comp[t] < 0 || !island(comp[t])) continue;
      for (int u : nb[t])
        if (u >= 0 && g[u] >= 0 && g[u] != g[t]) votes[comp[t]].push_back(g[u]);
    }
    std::vector<int> to(comp_size.size(), -1);
    bool changed = false;
    for (size_t c = 0; c < votes.size(); ++c) {
      if (votes[c].empty()) continue;
      std::sort(votes[c].begin(), votes[c].end());
      int best = votes[c][0], best_n = 0;
      for (size_t i = 0; i < votes[c].size();) {
        size_t j = i;
        while (j < votes[c].size() && votes[c][j] == votes[c][i]) ++j;
        if (static_cast<int>(j - i) > best_n) best = votes[c][i], best_n = static_cast<int>(j - i);
        i = j;
      }
      to[c] = best;
      changed = true;
    }
    for (int t = 0; t < n; ++t)
      if (comp[t] >= 0 && to[comp[t]] >= 0) g[t] = to[comp[t]];
    if (!changed) return;
  }
}

// the piece of group `group`: its wall triangles (local indices), then a cap over every hole
JigsawPiece BuildPiece(const TriMesh& wall, const std::vector<std::array<int, 3>>& nb, const std::vector<int>& g,
                       const std::vector<int>& triangles, int group) {
  JigsawPiece p;
  std::unordered_map<int, int> local;
  auto vertex = [&](int v) {
    auto [it, fresh] = local.emplace(v, static_cast<int>(p.mesh.vertices.size()));
    if (fresh) p.mesh.vertices.push_back(wall.vertices[v]);
    return it->second;
  };
  // boundary half-edges in local vertex ids: from -> list of to
  std::unordered_map<int, std::vector<int>> out;
  for (int t : triangles) {
    const auto& tri = wall.triangles[t];
    p.mesh.triangles.push_back({vertex(tri[0]), vertex(tri[1]), vertex(tri[2])});
    p.wall_source.push_back(t);
    for (int k = 0; k < 3; ++k)
      if (nb[t][k] < 0 || g[nb[t][k]] != group) out[vertex(tri[k])].push_back(vertex(tri[(k + 1) % 3]));
  }
  p.wall_triangles = static_cast<int>(p.mesh.triangles.size());
  // trace loops, splitting at a vertex met twice so each cap is a simple fan
  auto cap = [&](const std::vector<int>& loop) {
    Vec3 c{};
    for (int v : loop) c += p.mesh.vertices[v];
    c = c / static_cast<Real>(loop.size());
    const int ci = static_cast<int>(p.mesh.vertices.size());
    p.mesh.vertices.push_back(c);
    for (size_t i = 0; i < loop.size(); ++i) p.mesh.triangles.push_back({loop[(i + 1) % loop.size()], loop[i], ci});
  };
  std::vector<int> starts;
  for (const auto& [v, list] : out) starts.push_back(v);
  std::sort(starts.begin(), starts.end());  // deterministic, whatever the hash order
  for (int s : starts) {
    while (!out[s].empty()) {
      std::vector<int> path{s};
      std::unordered_map<int, size_t> at{{s, 0}};
      int v = s;
      while (true) {
        auto& list = out[v];
        if (list.empty()) break;  // an open chain cannot happen on a closed wall; stop safely
        const int w = list.back();
        list.pop_back();
        if (auto it = at.find(w); it != at.end()) {
          std::vector<int> loop(path.begin() + static_cast<long>(it->second), path.end());
          for (size_t i = it->second + 1; i < path.size(); ++i) at.erase(path[i]);
          path.resize(it->second + 1);
          if (loop.size() >= 3) cap(loop);
          if (w == s && path.size() == 1) break;
          v = w;
          continue;
        }
        at[w] = path.size();
        path.push_back(w);
        v = w;
      }
    }
  }
  return p;
}

// centres the piece's vertices on its bounds' centre; fills home and bounds
void Centre(JigsawPiece& p) {
  Aabb box;
  for (const Vec3& v : p.mesh.vertices) box.Add(v);
  p.home = (box.lo + box.hi) * 0.5;
  for (Vec3& v : p.mesh.vertices) v -= p.home;
  p.box_lo = box.lo - p.home;
  p.box_hi = box.hi - p.home;
  p.extent = std::max({box.hi.x - box.lo.x, box.hi.y - box.lo.y, box.hi.z - box.lo.z});
}

// piece index of each tree segment at `level`, and the pieces' names (segment order of the table)
Status AssignGroups(const VesselTreeDesc& tree, const JigsawRegionTable& table, int level,
                    std::vector<int>& segment_piece, std::vector<std::string>& names) {
  std::unordered_map<std::string, int> index;
  for (size_t i = 0; i < tree.segments.size(); ++i) index[tree.segments[i].name] = static_cast<int>(i);
  segment_piece.assign(tree.segments.size(), -1);
  std::unordered_map<std::string, int> group_of;
  if (level <= static_cast<int>(table.levels.size()))
    for (size_t k = 0; k < table.levels[level - 1].size(); ++k)
      for (const auto& s : table.levels[level - 1][k].segments) group_of[s] = static_cast<int>(k);
  std::unordered_map<int, int> piece_of_group;
  for (const auto& s : table.pieces) {
    auto it = index.find(s);
    if (it == index.end()) return MakeError(ErrorCode::InvalidArgument, "the anatomy has no segment '" + s + "'");
    auto gi = group_of.find(s);
    if (gi != group_of.end()) {
      auto [pg, fresh] = piece_of_group.emplace(gi->second, static_cast<int>(names.size()));
      if (fresh) names.push_back(table.levels[level - 1][gi->second].name);
      segment_piece[it->second] = pg->second;
    } else {
      segment_piece[it->second] = static_cast<int>(names.size());
      names.push_back(s);
    }
  }
  for (const auto& s : table.frame)
    if (!index.count(s)) return MakeError(ErrorCode::InvalidArgument, "the anatomy has no segment '" + s + "'");
  return Ok{};
}

}  // namespace

Result<JigsawPuzzle> CutJigsaw(const VesselTreeDesc& tree, const TriMesh& wall, JigsawRegion region, int level) {
  const JigsawRegionTable& table = RegionTable(region);
  if (level < 1 || level > JigsawLevels(region))
    return MakeError(ErrorCode::InvalidArgument, std::string("the ") + JigsawRegionName(region) + " jigsaw has levels 1 to " +
                                                     std::to_string(JigsawLevels(region)) + ", not " + std::to_string(level));
  if (wall.triangle_segment.size() != wall.triangles.size())
    return MakeError(ErrorCode::InvalidArgument, "the wall mesh has no segment labels");
  JigsawPuzzle pz;
  pz.region = region;
  pz.level = level;
  std::vector<std::string> names;
  if (Status s = AssignGroups(tree, table, level, pz.segment_piece, names); !s)
    return MakeError(ErrorCode::InvalidArgument, std::string("the ") + JigsawRegionName(region) + " jigsaw: " + s.error().message);
  const int pieces = static_cast<int>(names.size()), frame_group = pieces;
  for (size_t i = 0; i < tree.segments.size(); ++i) {
    pz.segment_names.push_back(tree.segments[i].name);
    int parent = -1;
    for (size_t j = 0; j < tree.segments.size(); ++j)
      if (tree.segments[j].name == tree.segments[i].parent) parent = static_cast<int>(j);
    pz.segment_parent.push_back(parent);
    if (pz.segment_piece[i] >= 0) pz.region_segments.push_back(static_cast<int>(i));
  }
  std::vector<char> in_frame(tree.segments.size(), 0);
  for (const auto& f : table.frame)
    for (size_t i = 0; i < tree.segments.size(); ++i)
      if (tree.segments[i].name == f) in_frame[i] = 1;

  // group of each triangle, islands merged
  std::vector<int> g(wall.triangles.size(), -1);
  for (size_t t = 0; t < g.size(); ++t) {
    const int s = wall.triangle_segment[t];
    if (s < 0 || s >= static_cast<int>(tree.segments.size())) continue;
    g[t] = in_frame[s] ? frame_group : pz.segment_piece[s];
  }
  const auto nb = Neighbours(wall, g);
  MergeIslands(nb, pieces + 1, g);

  // pieces and the frame
  std::vector<std::vector<int>> members(pieces + 1);
  for (size_t t = 0; t < g.size(); ++t)
    if (g[t] >= 0) members[g[t]].push_back(static_cast<int>(t));
  for (int k = 0; k <= pieces; ++k) {
    if (members[k].empty())
      return MakeError(ErrorCode::InvalidArgument, "the wall mesh has no triangles of '" +
                                                       (k < pieces ? names[k] : std::string("the frame")) + "'");
    JigsawPiece p = BuildPiece(wall, nb, g, members[k], k);
    Centre(p);
    if (k == pieces) {
      p.name = "frame";
      pz.frame = std::move(p);
      continue;
    }
    p.name = names[k];
    pz.pieces.push_back(std::move(p));
  }
  // segments, length, thinnest radius and parent piece of each piece
  for (int s : pz.region_segments) {
    JigsawPiece& p = pz.pieces[pz.segment_piece[s]];
    p.segments.push_back(s);
    p.length += SegmentLengthMm(tree.segments[s]) * kMm;
    for (const auto& c : tree.segments[s].points)
      if (p.min_radius == 0 || c.radius_mm * kMm < p.min_radius) p.min_radius = c.radius_mm * kMm;
  }
  for (int k = 0; k < pieces; ++k) {
    JigsawPiece& p = pz.pieces[k];
    for (int s : p.segments) {
      const int parent = pz.segment_parent[s];
      if (parent >= 0 && pz.segment_piece[parent] == k) continue;
      p.parent = parent >= 0 ? pz.segment_piece[parent] : -1;
      break;
    }
  }
  return pz;
}

}  // namespace sim
