// Tests of sim/src/anatomy/mesh_io.cpp: topology report, STL/OBJ round trips, every refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "files.h"
#include "sim/mesh.h"
#include "test_meshes.h"

namespace {

using sim::Real;
using sim::TriMesh;
using sim::Vec3;

// [SECTION] test meshes (unit: m) -----------------------------------------------------------------

using simtest::FixOrientation;
using simtest::Icosphere;
using simtest::Torus;

TriMesh Merge(const TriMesh& a, const TriMesh& b) {
  TriMesh m = a;
  const int off = static_cast<int>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  return m;
}

std::string TempPath(const std::string& name) { return testing::TempDir() + "/mesh_io_test_" + name; }

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

using simtest::ReadFile;

// [SECTION] inspection ---------------------------------------------------------------------------

TEST(MeshIo, IcosphereIsClosedOrientedGenusZero) {
  const Real r = 1.5e-3;
  const TriMesh m = Icosphere(r, 3);
  const sim::MeshReport rep = sim::InspectMesh(m);
  EXPECT_EQ(rep.vertices, 642);
  EXPECT_EQ(rep.triangles, 1280);
  EXPECT_EQ(rep.edges, 1920);
  EXPECT_TRUE(rep.closed());
  EXPECT_TRUE(rep.oriented());
  EXPECT_EQ(rep.degenerate_triangles, 0);
  EXPECT_EQ(rep.components, 1);
  EXPECT_EQ(rep.euler, 2);
  const Real sphere_volume = 4.0 / 3.0 * sim::kPi * r * r * r;
  EXPECT_GT(rep.volume, 0.97 * sphere_volume);
  EXPECT_LT(rep.volume, sphere_volume);
  EXPECT_NEAR(rep.area, 4 * sim::kPi * r * r, 0.02 * 4 * sim::kPi * r * r);
}

TEST(MeshIo, TorusHasEulerZero) {
  const sim::MeshReport rep = sim::InspectMesh(Torus(10e-3, 3e-3, 40, 20));
  EXPECT_TRUE(rep.closed());
  EXPECT_TRUE(rep.oriented());
  EXPECT_EQ(rep.euler, 0);
  EXPECT_EQ(rep.components, 1);
  EXPECT_GT(rep.volume, 0);
}

TEST(MeshIo, TwoSpheresAreTwoComponents) {
  const TriMesh m = Merge(Icosphere(1e-3, 2), Icosphere(1e-3, 2, {5e-3, 0, 0}));
  const sim::MeshReport rep = sim::InspectMesh(m);
  EXPECT_EQ(rep.components, 2);
  EXPECT_EQ(rep.euler, 4);
  EXPECT_TRUE(rep.closed());
}

TEST(MeshIo, HoleFlipAndInsideOutAreReported) {
  TriMesh hole = Icosphere(1e-3, 2);
  hole.triangles.pop_back();
  const sim::MeshReport h = sim::InspectMesh(hole);
  EXPECT_EQ(h.boundary_edges, 3);
  EXPECT_FALSE(h.closed());

  TriMesh flip = Icosphere(1e-3, 2);
  std::swap(flip.triangles[7][1], flip.triangles[7][2]);
  const sim::MeshReport f = sim::InspectMesh(flip);
  EXPECT_TRUE(f.closed());
  EXPECT_EQ(f.misoriented_edges, 3);
  EXPECT_FALSE(f.oriented());

  TriMesh inv = Icosphere(1e-3, 2);
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  const sim::MeshReport i = sim::InspectMesh(inv);
  EXPECT_TRUE(i.oriented());
  EXPECT_LT(i.volume, 0);

  TriMesh dup = Icosphere(1e-3, 1);
  dup.triangles.push_back(dup.triangles[0]);
  EXPECT_EQ(sim::InspectMesh(dup).nonmanifold_edges, 3);

  TriMesh degenerate = Icosphere(1e-3, 1);
  degenerate.triangles.push_back({0, 0, 1});
  EXPECT_EQ(sim::InspectMesh(degenerate).degenerate_triangles, 1);
}

TEST(MeshIo, VolumeIsExactForACube) {
  TriMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.push_back({Real(i & 1), Real(i >> 1 & 1), Real(i >> 2 & 1)});
  cube.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (Vec3& v : cube.vertices) v = v * 2e-3 + Vec3{0.3, -0.2, 0.1};  // far from the origin
  const sim::MeshReport rep = sim::InspectMesh(cube);
  EXPECT_TRUE(rep.closed());
  EXPECT_TRUE(rep.oriented());
  EXPECT_NEAR(rep.volume, 8e-9, 1e-20);
  EXPECT_NEAR(rep.area, 24e-6, 1e-17);
  EXPECT_EQ(rep.euler, 2);
}

// [SECTION] round trips --------------------------------------------------------------------------

void ExpectSameGeometry(const TriMesh& a, const TriMesh& b, Real tol) {
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (size_t t = 0; t < a.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 pa = a.vertices[a.triangles[t][k]], pb = b.vertices[b.triangles[t][k]];
      ASSERT_LE(sim::Distance(pa, pb), tol) << "triangle " << t << " corner " << k;
    }
  }
}

TEST(MeshIo, BinaryStlRoundTripWeldsVertices) {
  const TriMesh m = Icosphere(1.5e-3, 3, {0.01, 0.02, -0.03});
  const std::string path = TempPath("sphere.stl");
  ASSERT_TRUE(sim::WriteStl(m, path).ok());
  EXPECT_EQ(ReadFile(path).size(), 84u + 50u * m.triangles.size());
  auto r = sim::ReadStl(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertices.size(), m.vertices.size());
  ExpectSameGeometry(m, *r, 1e-8);  // float precision of mm values
  const sim::MeshReport rep = sim::InspectMesh(*r);
  EXPECT_TRUE(rep.closed());
  EXPECT_TRUE(rep.oriented());
  EXPECT_GT(rep.volume, 0);
}

TEST(MeshIo, BinaryStlWhoseHeaderSaysSolidIsStillBinary) {
  const TriMesh m = Icosphere(1e-3, 1);
  const std::string path = TempPath("solid_header.stl");
  ASSERT_TRUE(sim::WriteStl(m, path).ok());
  std::string bytes = ReadFile(path);
  bytes.replace(0, 11, "solid fancy");
  WriteFile(path, bytes);
  auto r = sim::ReadStl(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->triangles.size(), m.triangles.size());
  EXPECT_TRUE(sim::InspectMesh(*r).closed());
}

TEST(MeshIo, AsciiStlIsRead) {
  const TriMesh m = Icosphere(2e-3, 2);
  std::string text = "solid test sphere\n";
  char line[160];
  for (const auto& t : m.triangles) {
    text += "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3 v = m.vertices[t[k]] * 1e3;
      std::snprintf(line, sizeof line, "      vertex %.9e %.9e %.9e\n", v.x, v.y, v.z);
      text += line;
    }
    text += "    endloop\n  endfacet\n";
  }
  text += "endsolid test sphere\n";
  const std::string path = TempPath("ascii.STL");
  WriteFile(path, text);
  auto r = sim::ReadMesh(path);  // by extension, case-insensitive
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertices.size(), m.vertices.size());
  ExpectSameGeometry(m, *r, 1e-11);  // 10 significant digits of mm
  EXPECT_TRUE(sim::InspectMesh(*r).closed());
}

TEST(MeshIo, ObjRoundTripIsExactToRounding) {
  const TriMesh m = Torus(10e-3, 3e-3, 24, 12);
  const std::string path = TempPath("torus.obj");
  ASSERT_TRUE(sim::WriteObj(m, path).ok());
  auto r = sim::ReadMesh(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertices.size(), m.vertices.size());
  EXPECT_EQ(r->triangles, m.triangles);
  ExpectSameGeometry(m, *r, 1e-17);
  EXPECT_EQ(sim::InspectMesh(*r).euler, 0);
}

TEST(MeshIo, ObjFaceFormsNegativeIndicesAndPolygons) {
  const std::string path = TempPath("forms.obj");
  WriteFile(path,
            "# a square and a pentagon\r\n"
            "o thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
            "v 0 0 2\nv 1 0 2\nv 1 1 2\nv 0.5 1.5 2\nv 0 1 2\n"
            "f -5//1 -4//1 -3//1 -2//1 -1//1\n"
            "g tri\nf 1/1 \\\n 2/1 5/1\n");
  auto r = sim::ReadObj(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->vertices.size(), 9u);
  ASSERT_EQ(r->triangles.size(), 2u + 3u + 1u);
  EXPECT_EQ(r->triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(r->triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(r->triangles[2], (std::array<int, 3>{4, 5, 6}));
  EXPECT_EQ(r->triangles[4], (std::array<int, 3>{4, 7, 8}));
  EXPECT_EQ(r->triangles[5], (std::array<int, 3>{0, 1, 4}));
  EXPECT_DOUBLE_EQ(r->vertices[7].x, 0.5e-3);  // mm in the file, m in memory
  EXPECT_DOUBLE_EQ(r->vertices[7].y, 1.5e-3);
}

// [SECTION] refusals -----------------------------------------------------------------------------

TEST(MeshIo, TruncatedBinaryStlIsRefusedWithSizes) {
  std::string bytes(80, ' ');
  const uint32_t n = 100;
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  bytes.resize(3000, '\1');
  const std::string path = TempPath("f.stl");
  WriteFile(path, bytes);
  auto r = sim::ReadStl(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ": truncated binary STL (expected 5084 bytes for 100 triangles, got 3000)");
}

TEST(MeshIo, NotAnStlIsRefused) {
  const std::string path = TempPath("junk.stl");
  WriteFile(path, "hello, world");
  auto r = sim::ReadStl(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ": not an STL file");
  EXPECT_EQ(r.error().code, sim::ErrorCode::Parse);
}

TEST(MeshIo, BadAsciiStlNamesTheLine) {
  const std::string path = TempPath("bad_ascii.stl");
  WriteFile(path,
            "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
            "   vertex 1 one 0\n  endloop\n endfacet\nendsolid x\n");
  auto r = sim::ReadStl(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(path + ":6: bad vertex coordinate"), std::string::npos)
      << r.error().message;

  WriteFile(path, "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
                  "   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid x\n");
  r = sim::ReadStl(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("facet has 4 vertices"), std::string::npos) << r.error().message;

  WriteFile(path, "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n");
  r = sim::ReadStl(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(path + ":"), std::string::npos) << r.error().message;
}

TEST(MeshIo, ObjWithBadIndexNamesLineAndCounts) {
  std::string text;
  for (int i = 0; i < 38; ++i) text += "v " + std::to_string(i) + " 0 0\n";
  text += "f 1 2 3\n";
  text += "f 1 2 40\n";  // line 40
  const std::string path = TempPath("f.obj");
  WriteFile(path, text);
  auto r = sim::ReadObj(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ":40: face refers to vertex 40 but only 38 are defined");

  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n");
  r = sim::ReadObj(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ":4: face refers to vertex -4 but only 3 are defined");

  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n");
  r = sim::ReadObj(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(":4: face refers to vertex 0"), std::string::npos);

  WriteFile(path, "v 0 0\n");
  r = sim::ReadObj(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(path + ":1: vertex needs three finite coordinates"), std::string::npos);

  WriteFile(path, "v 0 0 0\nv 1 0 0\nf 1 2\n");
  r = sim::ReadObj(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(path + ":3: face has 2 vertices"), std::string::npos);
}

TEST(MeshIo, MissingFileAndUnknownExtension) {
  auto r = sim::ReadMesh(TempPath("does_not_exist.obj"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, sim::ErrorCode::NotFound);
  EXPECT_NE(r.error().message.find("does_not_exist.obj"), std::string::npos);
  r = sim::ReadMesh(TempPath("mesh.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("unknown mesh format 'ply'"), std::string::npos);
  const sim::Status s = sim::WriteStl(Icosphere(1e-3, 0), "/nonexistent_dir/x.stl");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, sim::ErrorCode::Io);
  EXPECT_NE(s.error().message.find("/nonexistent_dir/x.stl"), std::string::npos);
}

// [SECTION] third-party check --------------------------------------------------------------------

// the first number after `label` and its colon in admesh's report, or -1
long AdmeshValue(const std::string& report, const std::string& label) {
  const size_t at = report.find(label);
  if (at == std::string::npos) return -1;
  const size_t colon = report.find(':', at);
  return colon == std::string::npos ? -1 : std::strtol(report.c_str() + colon + 1, nullptr, 10);
}

TEST(MeshIo, AdmeshAcceptsOurStlAsClosed) {
  if (std::system("command -v admesh > /dev/null 2>&1") != 0) GTEST_SKIP() << "admesh not installed";
  const std::string path = TempPath("admesh.stl");
  const std::string log = TempPath("admesh.txt");
  ASSERT_TRUE(sim::WriteStl(Torus(10e-3, 3e-3, 40, 20), path).ok());
  // exact edge matching only, and check (not fix) normal directions
  ASSERT_EQ(std::system(("admesh --exact --normal-directions " + path + " > " + log + " 2>&1").c_str()), 0);
  const std::string out = ReadFile(log);
  EXPECT_EQ(AdmeshValue(out, "Number of facets"), 1600) << out;
  EXPECT_EQ(AdmeshValue(out, "Total disconnected facets"), 0) << out;
  EXPECT_EQ(AdmeshValue(out, "Number of parts"), 1) << out;
  EXPECT_EQ(AdmeshValue(out, "Edges fixed"), 0) << out;
  EXPECT_EQ(AdmeshValue(out, "Facets reversed"), 0) << out;
  EXPECT_EQ(AdmeshValue(out, "Backwards edges"), 0) << out;
  EXPECT_EQ(AdmeshValue(out, "Degenerate facets"), 0) << out;
}

}  // namespace

namespace {

// issue 11: a mesh whose triangles all have zero area was reported as "faces point inward"
TEST(MeshIo, AMeshWithNoAreaIsRefusedAsSuch) {
  const std::string path = TempPath("flat.obj");
  // a closed, consistently wound tetrahedron whose four corners lie on one line
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 1 4 2\nf 2 4 3\nf 3 4 1\n");
  auto r = sim::ReadMesh(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ": every one of its 4 triangles has zero area (collinear or repeated corners), so it "
                                      "has no surface; triangle 1 has corners (0, 0, 0), (1, 0, 0), (2, 0, 0) mm");
  // one triangle with area is a surface: the later checks (closed, oriented, volume) judge it
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 1\nf 1 2 3\nf 1 4 2\nf 2 4 3\nf 3 4 1\n");
  EXPECT_TRUE(sim::ReadMesh(path).ok());
}

}  // namespace
