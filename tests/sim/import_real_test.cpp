// The shared real anatomies imported (issue 27): the stEVE arch-to-Willis wall with its 25 Slicer
// curves; checked as the issue asks: every centreline point inside the wall, the segments
// connected, the radii within 10 % of the wall distance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "real_anatomy.h"
#include "shared_data.h"

using namespace sim;

namespace {

TEST(ImportReal, SteveArchToWillis) {
  simtest::RealImport imp = simtest::ImportSteve();
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  const CurveTreeReport& r = imp.tree_report;
  std::printf("%s\nwall: %s\n", r.Summary().c_str(), imp.wall_report.Summary().c_str());
  EXPECT_TRUE(imp.wall_report.turned_out);
  EXPECT_EQ(r.curves, 25);
  EXPECT_EQ(r.segments, 25);
  EXPECT_EQ(imp.tree.segments[0].name, "trunk");
  for (const char* named : {"LCCA", "RCCA", "LVA", "RVA"}) EXPECT_GE(FindSegment(imp.tree, named), 0) << named;
  EXPECT_EQ(imp.tree.segments[FindSegment(imp.tree, "LCCA")].parent, "trunk");
  EXPECT_EQ(r.loops_joined, 1);  // the vertebrals meet in the basilar
  EXPECT_GT(r.points_moved_inside, 0);
  EXPECT_LE(r.max_moved_mm, 3.0);
  EXPECT_EQ(simtest::CheckImportedAnatomy(*imp.anatomy), "");
}

TEST(ImportReal, SteveFromTheRightIliac) {
  simtest::RealImport imp = simtest::ImportSteve("7");
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  std::printf("%s\n", imp.tree_report.Summary().c_str());
  for (const auto& s : imp.tree.segments)
    std::printf("%-20s parent %-16s joins %-8s region %-6s n %3zu first (%.1f %.1f %.1f) r %.2f last (%.1f %.1f %.1f)\n",
                s.name.c_str(), s.parent.c_str(), s.joins.c_str(), s.region.c_str(), s.points.size(), s.points[0].p_mm.x,
                s.points[0].p_mm.y, s.points[0].p_mm.z, s.points[0].radius_mm, s.points.back().p_mm.x, s.points.back().p_mm.y,
                s.points.back().p_mm.z);
  EXPECT_EQ(simtest::CheckImportedAnatomy(*imp.anatomy), "");
}

void PrintTree(const simtest::RealImport& imp) {
  std::printf("%s\nwall: %s\n", imp.tree_report.Summary().c_str(), imp.wall_report.Summary().c_str());
  for (const auto& s : imp.tree.segments)
    std::printf("%-14s parent %-12s joins %-6s region %-8s n %3zu first (%.1f %.1f %.1f) r %.2f last (%.1f %.1f %.1f)\n",
                s.name.c_str(), s.parent.c_str(), s.joins.c_str(), s.region.c_str(), s.points.size(), s.points[0].p_mm.x,
                s.points[0].p_mm.y, s.points[0].p_mm.z, s.points[0].radius_mm, s.points.back().p_mm.x, s.points.back().p_mm.y,
                s.points.back().p_mm.z);
}

// VMTK's two inlet-to-outlet polylines repeat the trunk: merged into a trunk and one branch; the
// open STL's inlet and two outlets capped; the radii are VMTK's inscribed spheres of this very
// surface (median file / wall distance 1.006), so the 10 % check is the file's, barely clipped
TEST(ImportReal, VmtkAorta) {
  simtest::RealImport imp = simtest::ImportVmtkAorta();
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  PrintTree(imp);
  const CurveTreeReport& r = imp.tree_report;
  EXPECT_EQ(imp.wall_report.caps, 3);
  EXPECT_EQ(r.segments, 2);
  EXPECT_EQ(r.trunks_merged, 1);
  EXPECT_EQ(r.radii_from_wall, 0);
  EXPECT_LE(r.radii_raised, 5);
  EXPECT_EQ(imp.tree.segments[1].parent, imp.tree.segments[0].name);
  EXPECT_EQ(simtest::CheckImportedAnatomy(*imp.anatomy), "");
}

// the phantom's 11 line cells stop a few mm short of each junction and carry no radii: the gaps
// are bridged inside the wall, siblings stay siblings, the radii are the wall's; no aorta
TEST(ImportReal, CoronaryPhantom) {
  simtest::RealImport imp = simtest::ImportCoronaryPhantom();
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  PrintTree(imp);
  const CurveTreeReport& r = imp.tree_report;
  EXPECT_EQ(imp.wall_report.caps, 7);
  EXPECT_EQ(r.segments, 11);
  EXPECT_GE(r.radii_from_wall, r.points);  // every point measured (the first few then dropped: the access moved in)
  EXPECT_GT(r.access_moved_mm, 0);
  EXPECT_GE(r.gaps_bridged, 2);
  // five bifurcations: every parent has two children
  for (const SegmentDesc& s : imp.tree.segments) {
    int children = 0;
    for (const SegmentDesc& c : imp.tree.segments) children += c.parent == s.name;
    EXPECT_TRUE(children == 0 || children == 2) << s.name << " has " << children;
    EXPECT_EQ(s.region, "coronary") << s.name;
  }
  EXPECT_EQ(simtest::CheckImportedAnatomy(*imp.anatomy), "");
}

}  // namespace
