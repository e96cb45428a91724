// Closed test meshes shared by the mesh tests and benchmarks.
#include "test_meshes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace simtest {

using sim::Real;
using sim::TriMesh;
using sim::Vec3;


void FixOrientation(TriMesh& m) {
  if (sim::InspectMesh(m).volume < 0) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  }
}

TriMesh Icosphere(Real r, int subdiv, Vec3 centre) {
  const Real t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                       {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdiv; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]) * 0.5);
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f = g;
  }
  TriMesh m;
  for (const Vec3& p : v) m.vertices.push_back(centre + sim::Normalized(p) * r);
  m.triangles = f;
  FixOrientation(m);
  return m;
}

TriMesh Torus(Real big_r, Real small_r, int nu, int nv) {
  TriMesh m;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const Real u = 2 * sim::kPi * i / nu, w = 2 * sim::kPi * j / nv;
      m.vertices.push_back({(big_r + small_r * std::cos(w)) * std::cos(u),
                            (big_r + small_r * std::cos(w)) * std::sin(u), small_r * std::sin(w)});
    }
  }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  FixOrientation(m);
  return m;
}

TriMesh Tube(const std::function<Vec3(Real)>& centreline, Real length, Real r, int n, Real step) {
  const int rings = std::max(2, static_cast<int>(std::ceil(length / step)) + 1);
  TriMesh m;
  Vec3 normal;
  for (int i = 0; i < rings; ++i) {
    const Real s = length * i / (rings - 1);
    const Real h = 1e-6;
    const Vec3 t = sim::Normalized(centreline(std::min(s + h, length)) - centreline(std::max(s - h, Real(0))));
    // parallel transport of the frame
    if (i == 0) {
      normal = sim::AnyPerpendicular(t);
    } else {
      normal = sim::Normalized(normal - t * sim::Dot(normal, t));
    }
    const Vec3 binormal = sim::Cross(t, normal);
    for (int j = 0; j < n; ++j) {
      const Real a = 2 * sim::kPi * (j + 0.5 * (i % 2)) / n;
      m.vertices.push_back(centreline(s) + (normal * std::cos(a) + binormal * std::sin(a)) * r);
    }
  }
  auto id = [&](int i, int j) { return i * n + (j % n); };
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i % 2 == 0) {
        m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
        m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
      } else {
        m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      }
    }
  }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centreline(0));
  m.vertices.push_back(centreline(length));
  for (int j = 0; j < n; ++j) {
    m.triangles.push_back({c0, id(0, j + 1), id(0, j)});
    m.triangles.push_back({c0 + 1, id(rings - 1, j), id(rings - 1, j + 1)});
  }
  FixOrientation(m);
  return m;
}

}  // namespace simtest
