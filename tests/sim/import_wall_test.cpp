// Imported walls made fit for the lumen query (sim/src/anatomy/mesh_lumen_wall.cpp): inward faces
// turned out, open ends capped, non-manifold edges and inconsistent winding refused naming the
// first bad edge, or repaired under --repair with what changed said.
#include <gtest/gtest.h>

#include <string>

#include "sim/anatomy.h"
#include "sim/mesh.h"
#include "test_meshes.h"

using namespace sim;

namespace {

TriMesh ClosedTube() {
  return simtest::Tube([](Real s) { return Vec3{0, 0, s}; }, 40 * kMm, 2 * kMm, 24, 0.5 * kMm);
}

// the tube without its two end fans (the last two vertices are the fans' centres)
TriMesh OpenTube() {
  TriMesh m = ClosedTube();
  const int c0 = static_cast<int>(m.vertices.size()) - 2;
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : m.triangles)
    if (t[0] < c0 && t[1] < c0 && t[2] < c0) kept.push_back(t);
  m.triangles = kept;
  return m;
}

TEST(ImportWall, InwardFacesAreTurnedOut) {
  TriMesh m = simtest::Icosphere(3 * kMm, 3);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  ASSERT_LT(InspectMesh(m).volume, 0);
  WallReport rep;
  auto w = PrepareWall(m, WallOptions{}, &rep);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_TRUE(rep.turned_out);
  EXPECT_GT(InspectMesh(w.value()).volume, 0);
  EXPECT_EQ(rep.Summary(), "faces pointed inward: turned out");
  // the anatomy takes such a wall as it comes
  VesselTreeDesc tree;
  tree.name = "ball";
  SegmentDesc s;
  s.name = "ball";
  s.points = {{{0, 0, -1}, 1}, {{0, 0, 1}, 1}};
  tree.segments = {s};
  EXPECT_TRUE(Anatomy::FromMesh(m, tree).ok());
}

TEST(ImportWall, OpenEndsAreCapped) {
  const TriMesh open = OpenTube();
  ASSERT_GT(InspectMesh(open).boundary_edges, 0);
  WallReport rep;
  auto w = PrepareWall(open, WallOptions{}, &rep);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(rep.caps, 2);
  EXPECT_EQ(rep.cap_triangles, 48);
  const MeshReport r = InspectMesh(w.value());
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.oriented());
  EXPECT_GT(r.volume, 0);
  EXPECT_EQ(r.euler, 2);
  EXPECT_TRUE(MakeMeshLumen(w.value(), VesselTreeDesc{}).ok());
  EXPECT_EQ(rep.Summary(), "2 open ends capped (48 triangles)");
  // without capping (Anatomy::FromMesh) an open wall is refused
  WallOptions no_caps;
  no_caps.cap_open_ends = false;
  auto refused = PrepareWall(open, no_caps, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("wall mesh is not closed: 48 boundary edges"), std::string::npos)
      << refused.error().message;
}

TEST(ImportWall, NonManifoldEdgeRefusedOrRepaired) {
  TriMesh m = simtest::Icosphere(3 * kMm, 2);
  m.triangles.push_back(m.triangles[7]);  // a duplicated face: its three edges have three faces
  auto refused = PrepareWall(m, WallOptions{}, nullptr);
  ASSERT_FALSE(refused.ok());
  const std::string& msg = refused.error().message;
  EXPECT_NE(msg.find("wall mesh is not one manifold surface: the edge from vertex "), std::string::npos) << msg;
  EXPECT_NE(msg.find(" is shared by 3 triangles ("), std::string::npos) << msg;
  EXPECT_NE(msg.find("7, "), std::string::npos) << msg;
  EXPECT_NE(msg.find("--repair"), std::string::npos) << msg;

  WallOptions repair;
  repair.repair = true;
  WallReport rep;
  auto w = PrepareWall(m, repair, &rep);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(rep.duplicates_removed, 1);
  EXPECT_TRUE(InspectMesh(w.value()).closed());
  EXPECT_EQ(rep.Summary(), "1 duplicated triangles dropped");

  // a fin on an edge is not debris: refused even under repair
  TriMesh fin = simtest::Icosphere(3 * kMm, 2);
  const auto t0 = fin.triangles[0];
  fin.vertices.push_back(Vec3{0, 0, 9 * kMm});
  fin.triangles.push_back({t0[0], t0[1], static_cast<int>(fin.vertices.size()) - 1});
  auto fin_refused = PrepareWall(fin, repair, nullptr);
  ASSERT_FALSE(fin_refused.ok());
  EXPECT_NE(fin_refused.error().message.find("which did not mend it"), std::string::npos) << fin_refused.error().message;
}

TEST(ImportWall, InconsistentWindingRefusedOrRepaired) {
  TriMesh m = ClosedTube();
  std::swap(m.triangles[42][0], m.triangles[42][1]);
  auto refused = PrepareWall(m, WallOptions{}, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("wall mesh faces are wound inconsistently: the edge from vertex "),
            std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("42"), std::string::npos) << refused.error().message;

  WallOptions repair;
  repair.repair = true;
  WallReport rep;
  auto w = PrepareWall(m, repair, &rep);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(rep.faces_reoriented, 1);
  EXPECT_TRUE(InspectMesh(w.value()).oriented());
  EXPECT_GT(InspectMesh(w.value()).volume, 0);
}

TEST(ImportWall, RepairDropsDegenerateFacesAndLoosePieces) {
  TriMesh m = ClosedTube();
  const int big = static_cast<int>(m.triangles.size());
  // a stray speck far away (under 1 % of the triangles) and a zero-area face
  const TriMesh speck = simtest::Icosphere(0.2 * kMm, 0, Vec3{0, 30 * kMm, 0});
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), speck.vertices.begin(), speck.vertices.end());
  for (auto t : speck.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  m.triangles.push_back({m.triangles[0][0], m.triangles[0][0], m.triangles[0][1]});
  WallOptions repair;
  repair.repair = true;
  WallReport rep;
  auto w = PrepareWall(m, repair, &rep);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(rep.degenerate_removed, 1);
  EXPECT_EQ(rep.pieces_removed, 1);
  EXPECT_EQ(rep.pieces_triangles_removed, 20);
  EXPECT_EQ(static_cast<int>(w->triangles.size()), big);
  EXPECT_EQ(rep.Summary(), "1 degenerate triangles dropped; 1 loose pieces (20 triangles) dropped");
}

}  // namespace
