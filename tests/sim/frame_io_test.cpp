// Frames of imported anatomy (sim/anatomy_import.h): lps is the trainer's own frame, ras negates
// x and y, an irsim-transform/1 file maps any axes (translation in its units); every malformed
// transform is refused naming the file, the JSON path and the reason.
#include <gtest/gtest.h>

#include <string>

#include <algorithm>
#include <vector>

#include "files.h"
#include "shared_data.h"
#include "sim/anatomy_import.h"
#include "sim/mesh.h"

namespace {

using sim::FrameTransform;
using sim::LoadFrameTransform;
using sim::Vec3;

void ExpectNear(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}

TEST(FrameTransform, LpsIsTheTrainersFrameAndRasNegatesXandY) {
  auto lps = LoadFrameTransform("lps");
  ASSERT_TRUE(lps) << lps.error().message;
  EXPECT_EQ(lps->name, "lps");
  ExpectNear(lps->Apply({0.01, -0.02, 0.03}), {0.01, -0.02, 0.03});
  auto ras = LoadFrameTransform("RAS");  // Slicer writes it in capitals
  ASSERT_TRUE(ras) << ras.error().message;
  EXPECT_EQ(ras->name, "ras");
  // RAS: +x right, +y anterior; the trainer: +x left, +y posterior; cranial is +z in both
  ExpectNear(ras->Apply({0.01, -0.02, 0.03}), {-0.01, 0.02, 0.03});
}

TEST(FrameTransform, TransformFileMapsAxesAndScalesTheTranslation) {
  simtest::TempFolder dir("frame");
  const std::string path = dir.File("t.json");
  // stEVE's modelling axes: file (x, y, z) -> trainer (y, -z, -x), shifted 10 mm cranially
  simtest::WriteFile(path, R"({"format": "irsim-transform/1", "units": "mm", "description": "stEVE",
    "matrix": [[0, 1, 0, 0], [0, 0, -1, 0], [-1, 0, 0, 10], [0, 0, 0, 1]]})");
  auto t = LoadFrameTransform(path);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->name, path);
  ExpectNear(t->Apply({0.001, 0.002, 0.003}), {0.002, -0.003, -0.001 + 0.010});
  simtest::WriteFile(path, R"({"format": "irsim-transform/1", "units": "cm",
    "matrix": [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})");
  auto cm = LoadFrameTransform(path);
  ASSERT_TRUE(cm) << cm.error().message;
  ExpectNear(cm->Apply({0, 0, 0}), {0.01, 0, 0});
}

TEST(FrameTransform, MalformedTransformsAreRefusedWithFilePathAndReason) {
  simtest::TempFolder dir("frame");
  const std::string path = dir.File("bad.json");
  const std::string ok_rows = R"([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])";
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]})",
       "$.matrix: must be 4 rows of 4 numbers (a 4x4 matrix), got 3 rows"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "$.matrix[1]: must be a row of 4 numbers (a 4x4 matrix), got 3"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1]]})",
       "$.matrix[3]: the last row must be [0, 0, 0, 1]"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0], [0, 0, 0, 1]]})",
       "$.matrix: the upper 3x3 is singular"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0], [0, 1, "x", 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "$.matrix[1][2]"},
      {R"({"format": "irsim-transform/1", "units": "inch", "matrix": )" + ok_rows + "}",
       "$.units: 'inch' is not a length unit (mm, cm or m)"},
      {R"({"format": "irsim-transform/2", "units": "mm", "matrix": )" + ok_rows + "}",
       "$.format: 'irsim-transform/2' is not irsim-transform/1"},
      {R"({"format": "irsim-transform/1", "matrix": )" + ok_rows + "}", "$.units"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": )" + ok_rows + R"(, "offset": 1})", "offset"},
      {R"({"format": "irsim-transform/1", "units": "mm", "matrix": [[1, 0, 0, 0]})", "line"},
  };
  for (const Case& c : cases) {
    simtest::WriteFile(path, c.text);
    auto t = LoadFrameTransform(path);
    ASSERT_FALSE(t) << c.text;
    EXPECT_NE(t.error().message.find(path + ": "), std::string::npos) << t.error().message;
    EXPECT_NE(t.error().message.find(c.expect), std::string::npos) << t.error().message;
  }
  auto missing = LoadFrameTransform(dir.File("nope.json"));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("nope.json: no such file (a frame is lps, ras or an irsim-transform/1"),
            std::string::npos)
      << missing.error().message;
  EXPECT_FALSE(LoadFrameTransform(""));
}

}  // namespace

// [SECTION] units, frames and plausibility --------------------------------------------------------

namespace {

using sim::ImportedCurve;
using sim::ImportUnits;

// a straight curve from a to b (file numbers as read with scale `s`), radius r
ImportedCurve Line(const std::string& name, Vec3 a, Vec3 b, double r, double s = 1e-3, int n = 20) {
  ImportedCurve c;
  c.name = name;
  c.source = name + ".vtp: line cell 0";
  for (int i = 0; i < n; ++i) {
    c.points.push_back((a + (b - a) * (double(i) / (n - 1))) * s);
    c.radius.push_back(r * s);
  }
  return c;
}

sim::TriMesh Box(Vec3 lo, Vec3 hi) {  // read as mm (ReadMesh): numbers x 1e-3
  sim::TriMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.push_back(Vec3{k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z} * 1e-3);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ImportUnits, InferredFromTheCalibresGivenOrDeclared) {
  const FrameTransform lps;
  // an aorta of radius 6 over 200: in mm, cm and m files the same vessel
  struct Case {
    double k;
    const char* unit;
  };
  for (const Case& c : {Case{1, "mm"}, Case{0.1, "cm"}, Case{0.001, "m"}}) {
    std::vector<ImportedCurve> curves = {Line("", {0, 0, 0}, {0, 0, -200 * c.k}, 6 * c.k)};
    sim::TriMesh wall = Box(Vec3{-10, -10, -210} * c.k, Vec3{10, 10, 10} * c.k);
    auto rep = sim::BringToTrainerFrame(curves, &wall, ImportUnits{}, lps);
    ASSERT_TRUE(rep) << rep.error().message;
    EXPECT_EQ(rep->unit, c.unit);
    EXPECT_TRUE(Has(rep->how, "inferred from the calibres: median radius")) << rep->how;
    EXPECT_NEAR(curves[0].radius[0], 6e-3, 1e-12) << c.unit;
    EXPECT_NEAR(curves[0].points.back().z, -0.2, 1e-12) << c.unit;
    EXPECT_NEAR(wall.vertices[0].z, -0.21, 1e-12) << c.unit;
    EXPECT_TRUE(sim::CheckImportPlausible(curves, &wall, lps, *rep)) << c.unit;
  }
  // a coronary tree in mm (radius 1.5 over 100) stays mm
  std::vector<ImportedCurve> cor = {Line("", {0, 0, 0}, {60, 0, -80}, 1.5)};
  auto rep = sim::BringToTrainerFrame(cor, nullptr, ImportUnits{}, lps);
  ASSERT_TRUE(rep);
  EXPECT_EQ(rep->unit, "mm");
  // given: the wall follows the given unit too
  std::vector<ImportedCurve> given = {Line("", {0, 0, 0}, {0, 0, -20}, 0.6, 1e-2)};
  sim::TriMesh wall = Box({-1, -1, -21}, {1, 1, 1});
  rep = sim::BringToTrainerFrame(given, &wall, ImportUnits{.given = "cm", .scale = 1e-2}, lps);
  ASSERT_TRUE(rep);
  EXPECT_EQ(rep->unit, "cm");
  EXPECT_EQ(rep->how, "given (--units)");
  EXPECT_NEAR(wall.vertices[0].z, -0.21, 1e-12);
  // declared by every curve file (Slicer's coordinateUnits): the wall is taken in that unit
  std::vector<ImportedCurve> declared = {Line("", {0, 0, 0}, {0, 0, -200}, 6)};
  declared[0].units = "mm";
  sim::TriMesh w2 = Box({-10, -10, -210}, {10, 10, 10});
  rep = sim::BringToTrainerFrame(declared, &w2, ImportUnits{}, lps);
  ASSERT_TRUE(rep);
  EXPECT_EQ(rep->how, "declared by the centreline files");
  EXPECT_NEAR(w2.vertices[0].z, -0.21, 1e-12);
}

TEST(ImportFrame, DeclaredFramesMeetTheWallsAndMirrorsKeepFacesOut) {
  // a curve declared RAS with an LPS wall: brought to LPS (x, y negated), then lps applies
  std::vector<ImportedCurve> curves = {Line("", {10, 20, 0}, {10, 20, -100}, 5)};
  curves[0].frame = "ras";
  auto rep = sim::BringToTrainerFrame(curves, nullptr, ImportUnits{}, FrameTransform{});
  ASSERT_TRUE(rep);
  EXPECT_EQ(rep->curves_reframed, 1);
  ExpectNear(curves[0].points[0], {-0.010, -0.020, 0});
  // --frame ras (a RAS wall): the RAS curve is not converted twice
  curves = {Line("", {10, 20, 0}, {10, 20, -100}, 5)};
  curves[0].frame = "ras";
  sim::TriMesh wall = Box({0, 0, -110}, {20, 30, 10});
  auto ras = LoadFrameTransform("ras");
  rep = sim::BringToTrainerFrame(curves, &wall, ImportUnits{}, *ras);
  ASSERT_TRUE(rep);
  EXPECT_EQ(rep->curves_reframed, 0);
  ExpectNear(curves[0].points[0], {-0.010, -0.020, 0});
  EXPECT_FALSE(rep->mirrored);
  // a mirroring transform (x negated only) turns the wall's triangles so its volume stays positive
  simtest::TempFolder dir("frame");
  simtest::WriteFile(dir.File("mirror.json"), R"({"format": "irsim-transform/1", "units": "mm",
    "matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})");
  auto mirror = LoadFrameTransform(dir.File("mirror.json"));
  ASSERT_TRUE(mirror) << mirror.error().message;
  sim::TriMesh box = Box({0, 0, 0}, {10, 10, 10});
  const double before = sim::InspectMesh(box).volume;
  std::vector<ImportedCurve> none;
  rep = sim::BringToTrainerFrame(none, &box, ImportUnits{.given = "mm", .scale = 1e-3}, *mirror);
  ASSERT_TRUE(rep);
  EXPECT_TRUE(rep->mirrored);
  EXPECT_GT(before, 0);
  EXPECT_NEAR(sim::InspectMesh(box).volume, before, 1e-15);
}

TEST(ImportPlausible, ImplausibleResultsAreRefusedNamingTheOptionThatFixesThem) {
  const FrameTransform lps;
  const sim::UnitsReport mm{.unit = "mm", .how = "given (--units)"};
  // vessels of 0.01 mm: the numbers were metres
  std::vector<ImportedCurve> tiny = {Line("", {0, 0, 0}, {0, 0, -0.2}, 0.01)};
  auto s = sim::CheckImportPlausible(tiny, nullptr, lps, mm);
  ASSERT_FALSE(s);
  EXPECT_TRUE(Has(s.error().message, "the vessels' median radius is 0.01 mm with the unit mm (given): a patient's are 0.2 to 25 mm; give --units m"))
      << s.error().message;
  // vessels of 500 mm
  std::vector<ImportedCurve> huge = {Line("", {0, 0, 0}, {0, 0, -1500}, 500)};
  s = sim::CheckImportPlausible(huge, nullptr, lps, mm);
  ASSERT_FALSE(s);
  EXPECT_TRUE(Has(s.error().message, "median radius is 500 mm")) << s.error().message;
  EXPECT_TRUE(Has(s.error().message, "--units")) << s.error().message;
  // centrelines away from their wall
  std::vector<ImportedCurve> away = {Line("", {300, 0, 0}, {300, 0, -200}, 6)};
  sim::TriMesh wall = Box({-10, -10, -210}, {10, 10, 10});
  s = sim::CheckImportPlausible(away, &wall, lps, mm);
  ASSERT_FALSE(s);
  EXPECT_TRUE(Has(s.error().message, "only 0 % of the centreline points lie in the wall's box")) << s.error().message;
  EXPECT_TRUE(Has(s.error().message, "check --frame")) << s.error().message;
  // a carotid running along x: the files' axes are a modelling tool's
  std::vector<ImportedCurve> sideways = {Line("LCCA", {0, 0, 0}, {-200, 0, 20}, 3)};
  s = sim::CheckImportPlausible(sideways, nullptr, lps, mm);
  ASSERT_FALSE(s);
  EXPECT_TRUE(Has(s.error().message, "'LCCA' (LCCA.vtp: line cell 0) runs 201 mm from its start to its end mostly along the files' -x axis"))
      << s.error().message;
  EXPECT_TRUE(Has(s.error().message, "give --frame TRANSFORM.json whose matrix maps the files' -x to +z")) << s.error().message;
  // the left carotid on the patient's right of the right one
  std::vector<ImportedCurve> swapped = {Line("LCCA", {-30, 0, 0}, {-30, 0, 150}, 3), Line("RCCA", {30, 0, 0}, {30, 0, 150}, 3)};
  s = sim::CheckImportPlausible(swapped, nullptr, lps, mm);
  ASSERT_FALSE(s);
  EXPECT_TRUE(Has(s.error().message, "lies 60 mm to the patient's right of 'RCCA'")) << s.error().message;
  EXPECT_TRUE(Has(s.error().message, "give --frame ras")) << s.error().message;
  swapped[0].points.swap(swapped[1].points);
  EXPECT_TRUE(sim::CheckImportPlausible(swapped, nullptr, lps, mm));
}

TEST(ImportPlausible, ACarotidRunningCaudallyInTheTreeIsRefused) {
  sim::VesselTreeDesc tree;
  sim::SegmentDesc s;
  s.name = "left CCA";
  for (int i = 0; i < 10; ++i) s.points.push_back({{0, 0, -15.0 * i}, 3});
  tree.segments.push_back(s);
  auto bad = sim::CheckCranialDirection(tree, FrameTransform{});
  ASSERT_FALSE(bad);
  EXPECT_TRUE(Has(bad.error().message, "'left CCA' runs caudally: its distal end lies 135 mm below its start")) << bad.error().message;
  EXPECT_TRUE(Has(bad.error().message, "--frame TRANSFORM.json")) << bad.error().message;
  std::reverse(tree.segments[0].points.begin(), tree.segments[0].points.end());
  EXPECT_TRUE(sim::CheckCranialDirection(tree, FrameTransform{}));
  // a builder's name for a branch of RVA, or a part of the ICA that runs across, is not checked
  for (const char* name : {"RVA.1", "left ICA petrous"}) {
    tree.segments[0].name = name;
    std::reverse(tree.segments[0].points.begin(), tree.segments[0].points.end());
    EXPECT_TRUE(sim::CheckCranialDirection(tree, FrameTransform{})) << name;
    std::reverse(tree.segments[0].points.begin(), tree.segments[0].points.end());
  }
}

// stEVE's curves declare LPS but are in a modelling tool's axes: refused as declared, accepted
// with the transform (x, y, z) -> (y, -z, -x)
TEST(ImportPlausible, StEveCurvesNeedTheirTransform) {
  const std::string dir = simtest::RealDataPath("neuro_arch2cow_stEVE_bench/centrelines");
  if (dir.empty()) GTEST_SKIP() << "no shared data";
  auto read = sim::ReadCenterlines(dir, ImportUnits{});
  ASSERT_TRUE(read) << read.error().message;
  auto wall = sim::ReadMesh(simtest::RealDataPath("neuro_arch2cow_stEVE_bench/vessel_architecture_collision.obj"));
  ASSERT_TRUE(wall) << wall.error().message;
  {
    auto curves = *read;
    sim::TriMesh w = *wall;
    auto rep = sim::BringToTrainerFrame(curves, &w, ImportUnits{}, FrameTransform{});
    ASSERT_TRUE(rep);
    EXPECT_EQ(rep->unit, "mm");
    auto s = sim::CheckImportPlausible(curves, &w, FrameTransform{}, *rep);
    ASSERT_FALSE(s);
    EXPECT_TRUE(Has(s.error().message, "mostly along the files' -x axis")) << s.error().message;
  }
  simtest::TempFolder tmp("steve");
  simtest::WriteFile(tmp.File("steve.json"), R"({"format": "irsim-transform/1", "units": "mm",
    "matrix": [[0, 1, 0, 0], [0, 0, -1, 0], [-1, 0, 0, 0], [0, 0, 0, 1]]})");
  auto t = LoadFrameTransform(tmp.File("steve.json"));
  ASSERT_TRUE(t);
  auto curves = *read;
  sim::TriMesh w = *wall;
  auto rep = sim::BringToTrainerFrame(curves, &w, ImportUnits{}, *t);
  ASSERT_TRUE(rep);
  auto s = sim::CheckImportPlausible(curves, &w, *t, *rep);
  EXPECT_TRUE(s) << s.error().message;
}

}  // namespace
