// Frames of imported anatomy (sim/anatomy_import.h): lps is the trainer's own frame, ras negates
// x and y, an irsim-transform/1 file maps any axes (translation in its units); every malformed
// transform is refused naming the file, the JSON path and the reason.
#include <gtest/gtest.h>

#include <string>

#include "files.h"
#include "sim/anatomy_import.h"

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
