// Anatomy compilation: the validated tree in SI units, its segments' lesion-shaped lumens, and
// the lumen query (analytic for a tree, mesh-based for an imported patient lumen).
#include "sim/anatomy.h"

#include <algorithm>
#include <cmath>

#include "tree_lumen.h"

namespace sim {

struct AnatomyBuilder {
  static std::vector<SegmentGeometry> Geometry(const VesselTreeDesc& tree) {
    const int n = static_cast<int>(tree.segments.size());
    std::vector<SegmentGeometry> segs(n);
    for (int i = 0; i < n; ++i) {
      const SegmentDesc& d = tree.segments[i];
      SegmentGeometry& g = segs[i];
      for (const CenterlinePoint& c : d.points) {
        g.centerline.push_back(c.p_mm * kMm);
        g.radius.push_back(c.radius_mm * kMm);
      }
      for (size_t k = 1; k < g.centerline.size(); ++k) g.length += Distance(g.centerline[k], g.centerline[k - 1]);
      g.parent = d.parent.empty() ? -1 : FindSegment(tree, d.parent);
      g.joins = d.joins.empty() ? -1 : FindSegment(tree, d.joins);
      g.ostium = OstiumArcMm(tree, i) * kMm;
    }
    for (int i = 0; i < n; ++i) {
      int depth = 0;
      for (int p = segs[i].parent; p >= 0; p = segs[p].parent) ++depth;
      segs[i].depth = depth;
    }
    return segs;
  }
};

Result<std::shared_ptr<const Anatomy>> Anatomy::Build(const VesselTreeDesc& tree) {
  if (auto s = ValidateTree(tree, tree.name.empty() ? "anatomy" : tree.name); !s) return s.error();
  if (!tree.wall.file.empty()) {
    const std::string where = "anatomy '" + tree.name + "': its wall (\"wall\": \"" + tree.wall.file + "\")";
    auto wall = LoadWall(tree.wall, nullptr);
    if (!wall) return MakeError(wall.error().code, where + ": " + wall.error().message);
    auto a = FromMesh(std::move(wall.value()), tree);
    if (!a) return MakeError(a.error().code, where + ": " + a.error().message);
    return a;
  }
  auto a = std::make_shared<Anatomy>();
  a->tree_ = tree;
  a->segments_ = AnatomyBuilder::Geometry(tree);
  a->lumen_ = std::make_unique<TreeLumen>(BuildLumenPrimitives(tree, a->segments_));
  return std::shared_ptr<const Anatomy>(std::move(a));
}

Result<std::shared_ptr<const Anatomy>> Anatomy::FromMesh(TriMesh mesh, const VesselTreeDesc& centreline) {
  const std::string where = centreline.name.empty() ? "imported anatomy" : centreline.name;
  if (auto s = ValidateTree(centreline, where); !s) return s.error();
  // faces wound inward are turned out (the stEVE wall); PrepareWall refuses open, non-manifold or
  // inconsistently wound walls naming the first bad edge (the import command caps open ends first)
  WallOptions wall_options;
  wall_options.cap_open_ends = false;
  auto prepared = PrepareWall(std::move(mesh), wall_options, nullptr);
  if (!prepared) return prepared.error();
  mesh = std::move(prepared.value());
  auto lumen = MakeMeshLumen(mesh, centreline);
  if (!lumen) return lumen.error();
  auto a = std::make_shared<Anatomy>();
  a->tree_ = centreline;
  a->segments_ = AnatomyBuilder::Geometry(centreline);
  // the centreline must stay inside the lumen it describes
  for (size_t i = 0; i < a->segments_.size(); ++i) {
    const SegmentGeometry& g = a->segments_[i];
    for (size_t k = 0; k < g.centerline.size(); ++k) {
      const LumenSample q = lumen.value()->Query(g.centerline[k], nullptr);
      if (q.distance >= 0) {
        const Vec3 p = centreline.segments[i].points[k].p_mm;
        return MakeError(ErrorCode::Invalid,
                         where + ": $.segments[" + std::to_string(i) + "] ('" + centreline.segments[i].name +
                             "').points_mm[" + std::to_string(k) + "] at (" + std::to_string(p.x) + ", " +
                             std::to_string(p.y) + ", " + std::to_string(p.z) + ") mm lies " +
                             std::to_string(q.distance / kMm) + " mm outside the lumen mesh");
      }
    }
    // reference radius for physics: the mesh's, measured at the centreline (the file's radius
    // column may be rough); lesion baking does not apply to a patient mesh
    a->segments_[i].lumen_center = g.centerline;
    a->segments_[i].lumen_radius.clear();
    a->segments_[i].lumen_s.clear();
    Real s = 0;
    for (size_t k = 0; k < g.centerline.size(); ++k) {
      if (k > 0) s += Distance(g.centerline[k], g.centerline[k - 1]);
      a->segments_[i].lumen_radius.push_back(-lumen.value()->Query(g.centerline[k], nullptr).distance);
      a->segments_[i].lumen_s.push_back(s);
    }
  }
  a->lumen_ = std::move(lumen.value());
  a->imported_mesh_ = std::move(mesh);
  return std::shared_ptr<const Anatomy>(std::move(a));
}

TriMesh Anatomy::WallMesh(Real resolution) const {
  if (imported()) return imported_mesh_;
  return MeshLumen(*lumen_, resolution);
}

Vec3 Anatomy::AccessPoint() const { return segments_.front().centerline.front(); }

Vec3 Anatomy::AccessDirection() const {
  const auto& c = segments_.front().centerline;
  return Normalized(c[1] - c[0]);
}

Vec3 Anatomy::PointAt(int segment, Real s, Vec3* tangent) const {
  const auto& c = segments_[segment].centerline;
  Real acc = 0;
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    const Real l = Distance(c[i], c[i + 1]);
    if (acc + l >= s || i + 2 == c.size()) {
      const Real w = l > 0 ? std::clamp((s - acc) / l, 0.0, 1.0) : 0;
      if (tangent) *tangent = Normalized(c[i + 1] - c[i]);
      return c[i] * (1 - w) + c[i + 1] * w;
    }
    acc += l;
  }
  if (tangent) *tangent = Vec3{0, 0, 1};
  return c.front();
}

}  // namespace sim
