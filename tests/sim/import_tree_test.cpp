// The vessel tree built from imported centreline curves (sim/src/anatomy/curve_tree.cpp): VMTK's
// shared trunks merged, Slicer's branches joined where they start, names, renames, the access
// and re-rooting, the wall fit (points moved in, radii clipped or measured) and each refusal with
// its file, place and reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "files.h"
#include "sim/anatomy.h"
#include "sim/anatomy_import.h"
#include "test_meshes.h"

using namespace sim;

namespace {

// a straight curve from a to b, points every `step` mm, radius r mm (0: no radius array)
ImportedCurve Straight(const std::string& name, Vec3 a_mm, Vec3 b_mm, Real r_mm, Real step_mm = 1) {
  ImportedCurve c;
  c.name = name;
  c.source = "test/" + (name.empty() ? std::string("unnamed") : name) + ".vtp";
  const int n = std::max(1, static_cast<int>(std::ceil(Distance(a_mm, b_mm) / step_mm)));
  for (int i = 0; i <= n; ++i) {
    c.points.push_back((a_mm + (b_mm - a_mm) * (Real(i) / n)) * kMm);
    if (r_mm > 0) c.radius.push_back(r_mm * kMm);
  }
  return c;
}

// VMTK's way: every curve from the inlet to one outlet, repeating the trunk point for point
std::vector<ImportedCurve> VmtkPair() {
  ImportedCurve a = Straight("", {0, 0, 0}, {0, 0, 60}, 9);
  ImportedCurve b = a;
  ImportedCurve ba = Straight("", {0, 0, 60}, {20, 0, 90}, 3), bb = Straight("", {0, 0, 60}, {-20, 0, 90}, 3);
  a.points.insert(a.points.end(), ba.points.begin() + 1, ba.points.end());
  a.radius.insert(a.radius.end(), ba.radius.begin() + 1, ba.radius.end());
  b.points.insert(b.points.end(), bb.points.begin() + 1, bb.points.end());
  b.radius.insert(b.radius.end(), bb.radius.begin() + 1, bb.radius.end());
  a.source = "aorta.vtp (cell 0)";
  b.source = "aorta.vtp (cell 1)";
  return {a, b};
}

// Slicer's way: one curve per branch, starting on a point of its parent (or inside its lumen)
std::vector<ImportedCurve> SlicerSet() {
  return {Straight("", {0, 0, 0}, {0, 0, 100}, 10),                   // the aorta: unnamed
          Straight("LCCA", {0, 0, 40}, {30, 0, 120}, 3),              // on a parent point
          Straight("7", {3, 2, 70}, {-30, 0, 140}, 3),                // inside the parent, a number
          Straight("ICA", Vec3{30, 0, 120}, Vec3{35, 0, 160}, 2)};  // at LCCA's end
}

TEST(CurveTree, VmtkDuplicatedTrunkIsMerged) {
  CurveTreeReport rep;
  auto t = BuildTreeFromCurves(VmtkPair(), CurveTreeOptions{}, &rep);
  ASSERT_TRUE(t.ok()) << t.error().message;
  ASSERT_EQ(t->segments.size(), 2u);
  EXPECT_EQ(rep.trunks_merged, 1);
  EXPECT_EQ(t->segments[0].name, "trunk");
  EXPECT_EQ(t->segments[1].name, "trunk.1");
  EXPECT_EQ(t->segments[1].parent, "trunk");
  // the second curve now starts where it leaves the first, not at the inlet
  EXPECT_NEAR(t->segments[1].points.front().p_mm.z, 60, 1.01);
  EXPECT_EQ(rep.access, "trunk");
  EXPECT_EQ(t->segments[0].points.front().p_mm, (Vec3{0, 0, 0}));
  EXPECT_EQ(t->segments[0].region, "aorta");
  EXPECT_EQ(t->segments[1].region, "neuro");
}

TEST(CurveTree, SlicerBranchesJoinTheirParents) {
  std::vector<ImportedCurve> set = SlicerSet();
  set[1].points.insert(set[1].points.begin() + 5, set[1].points[4]);  // a repeated point
  set[1].radius.insert(set[1].radius.begin() + 5, set[1].radius[4]);
  CurveTreeReport rep;
  auto t = BuildTreeFromCurves(set, CurveTreeOptions{}, &rep);
  ASSERT_TRUE(t.ok()) << t.error().message;
  ASSERT_EQ(t->segments.size(), 4u);
  EXPECT_EQ(rep.repeated_points_dropped, 1);
  EXPECT_EQ(rep.trunks_merged, 0);
  EXPECT_EQ(t->segments[0].name, "trunk");
  EXPECT_EQ(t->segments[FindSegment(*t, "LCCA")].parent, "trunk");
  EXPECT_EQ(t->segments[FindSegment(*t, "ICA")].parent, "LCCA");
  // "7" is an order, not a vessel's name: named from its parent and its place along it
  ASSERT_GE(FindSegment(*t, "trunk.1"), 0);
  EXPECT_EQ(t->segments[FindSegment(*t, "trunk.1")].points.front().p_mm, (Vec3{3, 2, 70}));
  EXPECT_EQ(rep.Summary().find("4 curves -> 4 segments"), 0u) << rep.Summary();
}

TEST(CurveTree, NamesFileRenamesSegments) {
  CurveTreeOptions opt;
  opt.names = {{"trunk", "aorta"}, {"test/7.vtp", "RCCA"}};  // by the given name, and by the curve's source
  auto t = BuildTreeFromCurves(SlicerSet(), opt, nullptr);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(t->segments[0].name, "aorta");
  EXPECT_EQ(t->segments[FindSegment(*t, "RCCA")].parent, "aorta");
  EXPECT_EQ(t->segments[FindSegment(*t, "LCCA")].parent, "aorta");

  opt.names = {{"subclavian", "x"}};
  auto unknown = BuildTreeFromCurves(SlicerSet(), opt, nullptr);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("names: 'subclavian' is not a segment of the tree (segments: trunk, "),
            std::string::npos) << unknown.error().message;
  opt.names = {{"trunk.1", "LCCA"}};
  auto twice = BuildTreeFromCurves(SlicerSet(), opt, nullptr);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("which another segment has"), std::string::npos) << twice.error().message;

  simtest::TempFolder dir;
  simtest::WriteFile(dir.File("names.json"), R"({"trunk": "aorta", "trunk.1": "RCCA"})");
  auto names = LoadCurveNames(dir.File("names.json"));
  ASSERT_TRUE(names.ok()) << names.error().message;
  ASSERT_EQ(names->size(), 2u);
  EXPECT_EQ((*names)[1], (std::pair<std::string, std::string>{"trunk.1", "RCCA"}));
  simtest::WriteFile(dir.File("bad.json"), R"({"trunk": 3})");
  auto bad = LoadCurveNames(dir.File("bad.json"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bad.json: $.trunk"), std::string::npos) << bad.error().message;
}

TEST(CurveTree, AccessAtABranchReroots) {
  CurveTreeOptions opt;
  opt.access = "7";  // the curve's own name finds it
  CurveTreeReport rep;
  auto t = BuildTreeFromCurves(SlicerSet(), opt, &rep);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(rep.access, "trunk.1");
  EXPECT_EQ(t->segments[0].name, "trunk.1");
  EXPECT_EQ(t->segments[0].points.front().p_mm, (Vec3{-30, 0, 140}));  // its free end is the puncture
  EXPECT_TRUE(t->segments[0].parent.empty());
  // the old trunk is split where the branch left it: back to the old start, and on beyond
  const int back = FindSegment(*t, "trunk"), on = FindSegment(*t, "trunk distal");
  ASSERT_GE(back, 0);
  ASSERT_GE(on, 0);
  EXPECT_NEAR(t->segments[back].points.back().p_mm.z, 0, 1e-9);
  EXPECT_NEAR(t->segments[on].points.back().p_mm.z, 100, 1e-9);
  EXPECT_EQ(t->segments[back].parent, "trunk.1");
  // LCCA leaves the old trunk at z = 40: on the piece back toward the old start
  EXPECT_EQ(t->segments[FindSegment(*t, "LCCA")].parent, "trunk");
  EXPECT_TRUE(ValidateTree(*t, "rerooted").ok());

  opt.access = "LCCA";
  auto branched = BuildTreeFromCurves(SlicerSet(), opt, nullptr);
  ASSERT_FALSE(branched.ok());
  EXPECT_NE(branched.error().message.find("access: 'LCCA' has branches (ICA)"), std::string::npos)
      << branched.error().message;
  opt.access = "femoral";
  auto none = BuildTreeFromCurves(SlicerSet(), opt, nullptr);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("access: 'femoral' is not a segment"), std::string::npos) << none.error().message;
}

// each refusal names the file (curve), the place and the reason
TEST(CurveTree, RefusesBadCurves) {
  auto refuse = [](std::vector<ImportedCurve> set, const std::string& expect) {
    auto t = BuildTreeFromCurves(set, CurveTreeOptions{}, nullptr);
    ASSERT_FALSE(t.ok()) << expect;
    EXPECT_EQ(t.error().code, ErrorCode::Invalid);
    EXPECT_NE(t.error().message.find(expect), std::string::npos) << t.error().message;
  };
  std::vector<ImportedCurve> apart = SlicerSet();
  apart.push_back(Straight("RVA", {80, 0, 0}, {80, 0, 50}, 2));
  refuse(apart, "test/RVA.vtp ('RVA'): the curve starts at (80.00, 0.00, 0.00) mm, 80.00 mm from the nearest "
                "centreline of the tree (test/unnamed.vtp) and outside its lumen: the curves never meet");
  std::vector<ImportedCurve> nan = SlicerSet();
  nan[1].points[3].y = std::numeric_limits<Real>::quiet_NaN();
  refuse(nan, "test/LCCA.vtp ('LCCA'): point 3: a coordinate is not a finite number");
  std::vector<ImportedCurve> one = SlicerSet();
  one[3].points.assign(3, one[3].points[0]);
  one[3].radius.assign(3, one[3].radius[0]);
  refuse(one, "test/ICA.vtp ('ICA'): the curve has 1 distinct point (of 3); a centreline needs at least 2");
  std::vector<ImportedCurve> length = SlicerSet();
  length[2].radius.pop_back();
  refuse(length, "test/7.vtp ('7'): the radius array has 78 values for 79 points");
  std::vector<ImportedCurve> no_radius = SlicerSet();
  no_radius[0].radius.clear();
  refuse(no_radius, "test/unnamed.vtp: the curve has no radius array and no wall was given");
  std::vector<ImportedCurve> negative = SlicerSet();
  negative[1].radius[2] = -1e-3;
  refuse(negative, "test/LCCA.vtp ('LCCA'): point 2: radius -1.000000 mm is not a positive number");
  refuse({}, "no centreline curves");
}

// [SECTION] the wall -------------------------------------------------------------------------------

// a closed straight tube of radius 2 mm from z = 0 to 80 mm
TriMesh StraightTube() {
  return simtest::Tube([](Real s) { return Vec3{0, 0, s}; }, 80 * kMm, 2 * kMm, 24, 2 * kMm);
}

TEST(CurveTree, WallMovesStrayPointsAndSetsRadii) {
  const TriMesh wall = StraightTube();
  CurveTreeOptions opt;
  opt.wall = &wall;
  // radii from the wall where the file has none
  {
    CurveTreeReport rep;
    auto t = BuildTreeFromCurves({Straight("", {0, 0, 5}, {0, 0, 75}, 0)}, opt, &rep);
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(rep.radii_from_wall, 71);
    for (const CenterlinePoint& c : t->segments[0].points) EXPECT_NEAR(c.radius_mm, 2.0, 0.05);
  }
  // one point 0.5 mm outside: moved onto the lumen; radii 3 mm clipped to the wall's 2 mm
  {
    ImportedCurve c = Straight("", {0, 0, 5}, {0, 0, 75}, 3);
    c.points[30].x = 2.5 * kMm;
    CurveTreeReport rep;
    auto t = BuildTreeFromCurves({c}, opt, &rep);
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(rep.points_moved_inside, 1);
    EXPECT_NEAR(rep.max_moved_mm, 0.5, 0.02);
    EXPECT_LT(std::fabs(t->segments[0].points[30].p_mm.x), 1.0);  // toward the middle, not just inside
    EXPECT_EQ(rep.radii_clipped, 71);
    EXPECT_NE(rep.Summary().find("1 points outside the wall (up to 0.51 mm) moved onto the lumen"), std::string::npos)
        << rep.Summary();
  }
  // radii 1 mm in a 2 mm tube: raised to the wall distance
  {
    CurveTreeReport rep;
    auto t = BuildTreeFromCurves({Straight("", {0, 0, 5}, {0, 0, 75}, 1)}, opt, &rep);
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(rep.radii_raised, 71);
  }
  // a point 5 mm out mid-curve: not a little outside
  {
    ImportedCurve c = Straight("", {0, 0, 5}, {0, 0, 75}, 2);
    c.points[30].x = 7 * kMm;
    auto t = BuildTreeFromCurves({c}, opt, nullptr);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("test/unnamed.vtp: point 30 at (7.00, 0.00, 35.00) mm lies 5.01 mm outside the "
                                     "wall, more than the 3 mm a point may be moved"),
              std::string::npos)
        << t.error().message;
  }
  // a curve beside the vessel: most points outside, refused by the share limit
  {
    ImportedCurve c = Straight("", {2.6, 0, 5}, {2.6, 0, 75}, 2);
    auto t = BuildTreeFromCurves({c}, opt, nullptr);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("71 of 71 centreline points (100.0 %) lie outside the wall, more than the 10 %"),
              std::string::npos)
        << t.error().message;
  }
  // a tail running on past the wall's closed end is trimmed
  {
    CurveTreeReport rep;
    auto t = BuildTreeFromCurves({Straight("", {0, 0, 5}, {0, 0, 84}, 2)}, opt, &rep);
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(rep.points_trimmed, 5);  // z = 80 .. 84
    EXPECT_LT(t->segments[0].points.back().p_mm.z, 80);
    // ... but counts among the points outside
    auto far = BuildTreeFromCurves({Straight("", {0, 0, 5}, {0, 0, 95}, 2)}, opt, nullptr);
    ASSERT_FALSE(far.ok());
    EXPECT_NE(far.error().message.find("(first: test/unnamed.vtp from point 75 on, up to 15.00 mm outside (trimmed))"),
              std::string::npos)
        << far.error().message;
  }
}

// the coronary phantom's way: a curve stopping short of the junction (bridged inside the wall),
// a curve running toward its parent (turned round)
TEST(CurveTree, GapsBridgedAndCurvesTurnedRound) {
  const TriMesh wall = StraightTube();
  CurveTreeOptions opt;
  opt.wall = &wall;
  CurveTreeReport rep;
  auto t = BuildTreeFromCurves({Straight("", {0, 0, 5}, {0, 0, 40}, 0), Straight("", {0, 0, 75}, {0, 0, 44}, 0)}, opt, &rep);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(rep.curves_reversed, 1);
  EXPECT_EQ(rep.gaps_bridged, 1);
  ASSERT_EQ(t->segments.size(), 2u);
  EXPECT_EQ(t->segments[1].parent, "trunk");
  EXPECT_EQ(t->segments[1].points.front().p_mm, (Vec3{0, 0, 40}));  // from the parent's end
  EXPECT_NEAR(t->segments[1].points[1].p_mm.z, 44, 1e-9);
  EXPECT_NEAR(t->segments[1].points.back().p_mm.z, 75, 1e-9);
  // without a wall nothing says the gap is inside a vessel
  ImportedCurve a = Straight("", {0, 0, 5}, {0, 0, 40}, 2), b = Straight("", {0, 0, 75}, {0, 0, 44}, 2);
  auto apart = BuildTreeFromCurves({a, b}, CurveTreeOptions{}, nullptr);
  ASSERT_FALSE(apart.ok());
  EXPECT_NE(apart.error().message.find("the curves never meet"), std::string::npos) << apart.error().message;
}

}  // namespace
