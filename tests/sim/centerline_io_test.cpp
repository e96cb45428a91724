// Centreline and wall files from the field's tools (sim/src/anatomy/centerline_io.cpp, vtk_io.cpp):
// the shared real files VMTK, ParaView-era VTK and 3D Slicer wrote (../shared/data/real), the same
// curves written here in every encoding a .vtp may use (ascii, binary, appended raw / base64,
// uncompressed / zlib, UInt32 / UInt64 headers, either byte order) and as legacy .vtk, and each
// refusal with its file, place and reason.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "files.h"
#include "shared_data.h"
#include "sim/anatomy_import.h"
#include "sim/mesh.h"
#include "test_meshes.h"

namespace {

using sim::ImportedCurve;
using sim::ImportUnits;
using sim::Vec3;

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::pair<double, double> RadiusRange(const std::vector<ImportedCurve>& curves) {
  double lo = 1e9, hi = -1;
  for (const auto& c : curves)
    for (double r : c.radius) lo = std::min(lo, r), hi = std::max(hi, r);
  return {lo, hi};
}

size_t PointCount(const std::vector<ImportedCurve>& curves) {
  size_t n = 0;
  for (const auto& c : curves) n += c.points.size();
  return n;
}

// [SECTION] the shared real files ----------------------------------------------------------------

TEST(CenterlineIo, VmtkAortaVtpGivesTwoPolylinesWithInscribedSphereRadii) {
  const std::string path = simtest::RealDataPath("abdominal_aorta_vmtk/aorta-centerline.vtp");
  if (path.empty()) GTEST_SKIP() << "no shared data";
  auto curves = sim::ReadCenterlines(path, ImportUnits{});
  ASSERT_TRUE(curves) << curves.error().message;
  ASSERT_EQ(curves->size(), 2u);
  EXPECT_EQ(curves->at(0).points.size(), 211u);  // offsets 211, 409 in the file
  EXPECT_EQ(curves->at(1).points.size(), 198u);
  EXPECT_EQ(PointCount(*curves), 409u);
  for (const auto& c : *curves) {
    EXPECT_EQ(c.radius.size(), c.points.size());
    EXPECT_TRUE(c.name.empty());
    EXPECT_TRUE(c.frame.empty());
    EXPECT_EQ(c.units, "");
    EXPECT_TRUE(Has(c.source, "aorta-centerline.vtp: line cell "));
  }
  // the array's RangeMin / RangeMax attributes, written by VTK: 2.7758680852 .. 7.5780218521 mm
  const auto [lo, hi] = RadiusRange(*curves);
  EXPECT_NEAR(lo, 2.7758680852e-3, 1e-12);
  EXPECT_NEAR(hi, 7.5780218521e-3, 1e-12);
  // both curves start at the inlet (VMTK's layout): the same point
  EXPECT_EQ(curves->at(0).points.front(), curves->at(1).points.front());
}

TEST(CenterlineIo, CoronaryPhantomLegacyVtkGivesElevenPolylinesWithoutRadii) {
  const std::string path = simtest::RealDataPath("coronary_phantom_xray_angio/centerlines.vtk");
  if (path.empty()) GTEST_SKIP() << "no shared data";
  auto curves = sim::ReadCenterlines(path, ImportUnits{});
  ASSERT_TRUE(curves) << curves.error().message;
  ASSERT_EQ(curves->size(), 11u);
  EXPECT_EQ(curves->at(0).points.size(), 38u);
  EXPECT_EQ(curves->at(1).points.size(), 10u);
  size_t n = 0;
  for (const auto& c : *curves) {
    EXPECT_TRUE(c.radius.empty());
    n += c.points.size();
  }
  EXPECT_EQ(n, 464u - 11);  // CELLS 11 464: each cell's count and its points
  // the first point of the file, 36.997 94.531 -583.089 mm
  EXPECT_NEAR(curves->at(0).points[0].x, 36.997e-3, 1e-9);
  EXPECT_NEAR(curves->at(0).points[0].z, -583.089e-3, 1e-9);
}

TEST(CenterlineIo, StEveSlicerFolderGivesTwentyFiveNamedCurvesWithRadius) {
  const std::string dir = simtest::RealDataPath("neuro_arch2cow_stEVE_bench/centrelines");
  if (dir.empty()) GTEST_SKIP() << "no shared data";
  auto curves = sim::ReadCenterlines(dir, ImportUnits{});
  ASSERT_TRUE(curves) << curves.error().message;
  ASSERT_EQ(curves->size(), 25u);
  std::vector<std::string> named;
  for (const auto& c : *curves) {
    EXPECT_EQ(c.frame, "lps");
    EXPECT_EQ(c.units, "mm");
    EXPECT_EQ(c.radius.size(), c.points.size()) << c.source;
    const bool number = !c.name.empty() && std::all_of(c.name.begin(), c.name.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!number) named.push_back(c.name);
  }
  EXPECT_EQ(named, (std::vector<std::string>{"LCCA", "LVA", "RCCA", "RVA"}));
  EXPECT_EQ(curves->front().name, "0");  // cl_0.mrk.json, sorted by file name
  const auto [lo, hi] = RadiusRange(*curves);
  EXPECT_NEAR(lo, 0.55e-3, 0.01e-3);
  EXPECT_NEAR(hi, 16.28e-3, 0.01e-3);
  // one file: the same curve, named from the file
  auto lcca = sim::ReadCenterlines(dir + "/cl_LCCA.mrk.json", ImportUnits{});
  ASSERT_TRUE(lcca) << lcca.error().message;
  ASSERT_EQ(lcca->size(), 1u);
  EXPECT_EQ(lcca->at(0).name, "LCCA");
  EXPECT_EQ(lcca->at(0).points.size(), 252u);
}

TEST(CenterlineIo, TheTrainersOwnAnatomyJsonGivesOneCurvePerSegment) {
  simtest::TempFolder dir("cl");
  simtest::WriteFile(dir.File("t.json"), R"({"format": "irsim-anatomy/1", "name": "t", "segments": [
    {"name": "trunk", "parent": "", "points_mm": [[0, 0, 0, 5], [0, 0, 50, 5]]},
    {"name": "branch", "parent": "trunk", "points_mm": [[0, 0, 25, 2], [20, 0, 40, 2]]}]})");
  auto curves = sim::ReadCenterlines(dir.File("t.json"), ImportUnits{.given = "cm", .scale = 1e-2});
  ASSERT_TRUE(curves) << curves.error().message;
  ASSERT_EQ(curves->size(), 2u);
  EXPECT_EQ(curves->at(1).name, "branch");
  EXPECT_EQ(curves->at(1).frame, "lps");
  EXPECT_EQ(curves->at(1).units, "mm");
  EXPECT_NEAR(curves->at(1).points[1].x, 0.020, 1e-15);  // points_mm stay mm whatever --units says
  EXPECT_NEAR(curves->at(1).radius[0], 0.002, 1e-15);
}

// [SECTION] .vtp written here in every encoding ---------------------------------------------------

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t w = uint32_t(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size()) w |= uint32_t(static_cast<unsigned char>(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) w |= uint32_t(static_cast<unsigned char>(bytes[i + 2]));
    out += k[(w >> 18) & 63];
    out += k[(w >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(w >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[w & 63] : '=';
  }
  return out;
}

struct Encoding {
  std::string format = "ascii";  // ascii, binary, appended
  std::string appended = "raw";  // raw or base64
  bool zlib = false;
  bool header64 = false;
  bool big_endian = false;
  bool separate_header = true;  // base64 of the header apart from the data (VTK's way)
  size_t block = 64;            // zlib block size, small so arrays span several blocks
};

template <class T>
std::string Bytes(const std::vector<T>& v, bool big) {
  std::string out;
  for (const T& x : v) {
    char b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
  }
  return out;
}

std::string Word(uint64_t w, const Encoding& e) {
  if (e.header64) return Bytes(std::vector<uint64_t>{w}, e.big_endian);
  return Bytes(std::vector<uint32_t>{static_cast<uint32_t>(w)}, e.big_endian);
}

// header and data of one array as VTK lays them out (before base64)
std::pair<std::string, std::string> Payload(const std::string& data, const Encoding& e) {
  if (!e.zlib) return {Word(data.size(), e), data};
  const size_t blocks = (data.size() + e.block - 1) / e.block;
  std::string header = Word(blocks, e) + Word(e.block, e) + Word(data.size() % e.block, e), body;
  for (size_t b = 0; b < blocks; ++b) {
    const std::string part = data.substr(b * e.block, e.block);
    uLongf n = compressBound(part.size());
    std::string z(n, '\0');
    compress2(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(part.data()), part.size(), 6);
    z.resize(n);
    header += Word(n, e);
    body += z;
  }
  return {header, body};
}

std::string Encoded(const std::pair<std::string, std::string>& p, const Encoding& e) {
  return e.separate_header ? Base64(p.first) + Base64(p.second) : Base64(p.first + p.second);
}

struct Curves {
  std::vector<Vec3> points;              // mm
  std::vector<std::vector<int>> lines;   // point indices
  std::vector<double> radius;            // mm, or empty
  std::vector<std::vector<int>> polys;
};

// a .vtp as VTK writes one, in encoding e
std::string Vtp(const Curves& c, const Encoding& e, const std::string& radius_name = "MaximumInscribedSphereRadius") {
  std::string appended;
  auto array = [&](const std::string& type, const std::string& name, int comps, const std::string& raw, const std::string& ascii) {
    std::string head = "<DataArray type=\"" + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" + std::to_string(comps) + "\" format=\"" + e.format + "\"";
    if (e.format == "ascii") return head + ">\n" + ascii + "\n</DataArray>\n";
    const auto p = Payload(raw, e);
    if (e.format == "binary") return head + ">\n" + Encoded(p, e) + "\n</DataArray>\n";
    head += " offset=\"" + std::to_string(appended.size()) + "\"/>\n";
    appended += e.appended == "raw" ? p.first + p.second : Encoded(p, e);
    return head;
  };
  std::vector<float> pts;
  std::string pts_ascii;
  for (const Vec3& p : c.points) {
    pts.insert(pts.end(), {float(p.x), float(p.y), float(p.z)});
    pts_ascii += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  }
  auto cells = [&](const std::vector<std::vector<int>>& list) {
    std::vector<int64_t> conn, offs;
    std::string ca, oa;
    for (const auto& l : list) {
      for (int i : l) conn.push_back(i), ca += std::to_string(i) + " ";
      offs.push_back(static_cast<int64_t>(conn.size()));
      oa += std::to_string(conn.size()) + " ";
    }
    return array("Int64", "connectivity", 1, Bytes(conn, e.big_endian), ca) + array("Int64", "offsets", 1, Bytes(offs, e.big_endian), oa);
  };
  std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" +
                  std::string(e.big_endian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" + (e.header64 ? "UInt64" : "UInt32") + "\"" +
                  (e.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") + ">\n  <PolyData>\n    <Piece NumberOfPoints=\"" +
                  std::to_string(c.points.size()) + "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(c.lines.size()) +
                  "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(c.polys.size()) + "\">\n      <PointData Scalars=\"r\">\n";
  if (!c.radius.empty()) {
    std::string ra;
    for (double r : c.radius) ra += std::to_string(r) + " ";
    x += array("Float64", radius_name, 1, Bytes(c.radius, e.big_endian), ra);
  }
  x += "      </PointData>\n      <CellData/>\n      <Points>\n" + array("Float32", "Points", 3, Bytes(pts, e.big_endian), pts_ascii) +
       "      </Points>\n      <Lines>\n" + cells(c.lines) + "      </Lines>\n      <Polys>\n" + cells(c.polys) +
       "      </Polys>\n    </Piece>\n  </PolyData>\n";
  if (e.format == "appended") x += "  <AppendedData encoding=\"" + e.appended + "\">\n   _" + appended + "\n  </AppendedData>\n";
  return x + "</VTKFile>\n";
}

// a small VMTK-like pair: a trunk and two branches, 40 points, radii 2..6 mm
Curves Bifurcation() {
  Curves c;
  for (int i = 0; i < 20; ++i) c.points.push_back({0, 0, -2.0 * i}), c.radius.push_back(6 - 0.1 * i);
  for (int i = 0; i < 10; ++i) c.points.push_back({1.5 * (i + 1), 0, -40 - 1.0 * i}), c.radius.push_back(3 - 0.05 * i);
  for (int i = 0; i < 10; ++i) c.points.push_back({-1.5 * (i + 1), 0.25, -40 - 1.0 * i}), c.radius.push_back(2.5 - 0.05 * i);
  std::vector<int> a, b;
  for (int i = 0; i < 20; ++i) a.push_back(i), b.push_back(i);
  for (int i = 20; i < 30; ++i) a.push_back(i);
  for (int i = 30; i < 40; ++i) b.push_back(i);
  c.lines = {a, b};
  return c;
}

void ExpectSameCurves(const std::vector<ImportedCurve>& got, const Curves& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.lines.size()) << what;
  for (size_t k = 0; k < got.size(); ++k) {
    ASSERT_EQ(got[k].points.size(), want.lines[k].size()) << what;
    ASSERT_EQ(got[k].radius.size(), want.lines[k].size()) << what;
    for (size_t i = 0; i < got[k].points.size(); ++i) {
      const Vec3 p = want.points[static_cast<size_t>(want.lines[k][i])] * 1e-3;
      EXPECT_NEAR(got[k].points[i].x, p.x, 1e-9) << what;
      EXPECT_NEAR(got[k].points[i].y, p.y, 1e-9) << what;
      EXPECT_NEAR(got[k].points[i].z, p.z, 1e-9) << what;
      EXPECT_NEAR(got[k].radius[i], want.radius[static_cast<size_t>(want.lines[k][i])] * 1e-3, 1e-9) << what;
    }
  }
}

TEST(CenterlineIo, EveryVtpEncodingReadsTheSameCurves) {
  simtest::TempFolder dir("vtp");
  const Curves c = Bifurcation();
  std::vector<std::pair<std::string, Encoding>> cases;
  cases.push_back({"ascii", Encoding{}});
  for (const char* fmt : {"binary", "appended"})
    for (bool zlib : {false, true})
      for (bool h64 : {false, true})
        for (bool big : {false, true}) {
          Encoding e;
          e.format = fmt;
          e.zlib = zlib;
          e.header64 = h64;
          e.big_endian = big;
          std::string name = std::string(fmt) + (zlib ? "_zlib" : "_raw") + (h64 ? "_u64" : "_u32") + (big ? "_be" : "_le");
          cases.push_back({name, e});
          if (std::string(fmt) == "appended") {
            e.appended = "base64";
            cases.push_back({name + "_base64", e});
          } else {
            e.separate_header = false;  // header and data in one base64 run (VTK before 6)
            cases.push_back({name + "_joint", e});
          }
        }
  for (const auto& [name, e] : cases) {
    const std::string path = dir.File(name + ".vtp");
    simtest::WriteFile(path, Vtp(c, e));
    auto got = sim::ReadCenterlines(path, ImportUnits{});
    ASSERT_TRUE(got) << name << ": " << got.error().message;
    ExpectSameCurves(*got, c, name);
  }
  EXPECT_EQ(cases.size(), 33u);
  // "Radius" (Slicer's name for it) is the radius array too; cm scales points and radii
  simtest::WriteFile(dir.File("r.vtp"), Vtp(c, Encoding{}, "Radius"));
  auto cm = sim::ReadCenterlines(dir.File("r.vtp"), ImportUnits{.given = "cm", .scale = 1e-2});
  ASSERT_TRUE(cm) << cm.error().message;
  EXPECT_NEAR(cm->at(0).radius[0], 0.06, 1e-12);
  EXPECT_NEAR(cm->at(0).points[19].z, -0.38, 1e-9);
}

// a legacy .vtk of the same curves: ASCII, BINARY (big-endian), and the 5.1 OFFSETS layout
std::string LegacyVtk(const Curves& c, bool binary, bool v51, bool grid) {
  std::string x = std::string("# vtk DataFile Version ") + (v51 ? "5.1" : "3.0") + "\ncurves\n" + (binary ? "BINARY" : "ASCII") +
                  "\nDATASET " + (grid ? "UNSTRUCTURED_GRID" : "POLYDATA") + "\nPOINTS " + std::to_string(c.points.size()) + " float\n";
  std::vector<float> pts;
  for (const Vec3& p : c.points) pts.insert(pts.end(), {float(p.x), float(p.y), float(p.z)});
  auto ints = [&](const std::vector<int32_t>& v) {
    if (binary) return Bytes(v, true) + "\n";
    std::string s;
    for (int32_t i : v) s += std::to_string(i) + " ";
    return s + "\n";
  };
  if (binary) x += Bytes(pts, true) + "\n";
  else
    for (float f : pts) x += std::to_string(f) + " ";
  x += "\n";
  size_t total = 0;
  for (const auto& l : c.lines) total += l.size();
  const std::string kw = grid ? "CELLS" : "LINES";
  if (v51) {
    std::vector<int32_t> offs{0}, conn;
    for (const auto& l : c.lines) {
      conn.insert(conn.end(), l.begin(), l.end());
      offs.push_back(static_cast<int32_t>(conn.size()));
    }
    x += kw + " " + std::to_string(offs.size()) + " " + std::to_string(conn.size()) + "\nOFFSETS int\n" + ints(offs) +
         "CONNECTIVITY int\n" + ints(conn);
  } else {
    std::vector<int32_t> flat;
    for (const auto& l : c.lines) {
      flat.push_back(static_cast<int32_t>(l.size()));
      flat.insert(flat.end(), l.begin(), l.end());
    }
    x += kw + " " + std::to_string(c.lines.size()) + " " + std::to_string(flat.size()) + "\n" + ints(flat);
  }
  if (grid) x += "CELL_TYPES " + std::to_string(c.lines.size()) + "\n" + ints(std::vector<int32_t>(c.lines.size(), 4));
  x += "POINT_DATA " + std::to_string(c.points.size()) + "\nFIELD FieldData 2\nCenterlineIds 1 " + std::to_string(c.points.size()) + " int\n" +
       ints(std::vector<int32_t>(c.points.size(), 1)) + "MaximumInscribedSphereRadius 1 " + std::to_string(c.points.size()) + " double\n";
  if (binary) x += Bytes(c.radius, true) + "\n";
  else
    for (double r : c.radius) x += std::to_string(r) + "\n";
  return x;
}

TEST(CenterlineIo, LegacyVtkAsciiBinaryPolydataAndGridReadTheSameCurves) {
  simtest::TempFolder dir("vtk");
  const Curves c = Bifurcation();
  for (bool binary : {false, true})
    for (bool v51 : {false, true})
      for (bool grid : {false, true}) {
        const std::string name = std::string(binary ? "bin" : "asc") + (v51 ? "_51" : "_30") + (grid ? "_grid" : "_poly");
        simtest::WriteFile(dir.File(name + ".vtk"), LegacyVtk(c, binary, v51, grid));
        auto got = sim::ReadCenterlines(dir.File(name + ".vtk"), ImportUnits{});
        ASSERT_TRUE(got) << name << ": " << got.error().message;
        ExpectSameCurves(*got, c, name);
      }
  // SCALARS with a lookup table carry the radius as well
  std::string s = LegacyVtk(c, false, false, false);
  s = s.substr(0, s.find("POINT_DATA")) + "POINT_DATA 40\nSCALARS Radius double 1\nLOOKUP_TABLE default\n";
  for (double r : c.radius) s += std::to_string(r) + "\n";
  simtest::WriteFile(dir.File("scalars.vtk"), s);
  auto got = sim::ReadCenterlines(dir.File("scalars.vtk"), ImportUnits{});
  ASSERT_TRUE(got) << got.error().message;
  ExpectSameCurves(*got, c, "scalars");
}

TEST(CenterlineIo, AFolderReadsEveryCentrelineFileSortedAndSkipsOthers) {
  simtest::TempFolder dir("cldir");
  const Curves c = Bifurcation();
  simtest::WriteFile(dir.File("b.vtp"), Vtp(c, Encoding{}));
  simtest::WriteFile(dir.File("a.vtk"), LegacyVtk(c, false, false, false));
  simtest::WriteFile(dir.File("names.json"), R"({"0": "LCCA"})");  // a names map beside the curves
  simtest::WriteFile(dir.File("notes.txt"), "not a centreline");
  auto got = sim::ReadCenterlines(dir.path(), ImportUnits{});
  ASSERT_TRUE(got) << got.error().message;
  ASSERT_EQ(got->size(), 4u);
  EXPECT_TRUE(Has(got->at(0).source, "a.vtk")) << got->at(0).source;
  EXPECT_TRUE(Has(got->at(3).source, "b.vtp")) << got->at(3).source;
  simtest::TempFolder empty("cldir");
  auto none = sim::ReadCenterlines(empty.path(), ImportUnits{});
  ASSERT_FALSE(none);
  EXPECT_TRUE(Has(none.error().message, "no centreline files in the folder")) << none.error().message;
}

// [SECTION] Slicer markups written here ----------------------------------------------------------

std::string Markup(const std::string& system, int points, int radii, const std::string& extra = "") {
  std::string x = R"({"@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#",
  "markups": [{"type": "Curve", "coordinateSystem": ")" + system + R"(", "coordinateUnits": "mm",)" + extra + R"( "controlPoints": [)";
  for (int i = 0; i < points; ++i)
    x += std::string(i ? "," : "") + R"({"id": ")" + std::to_string(i + 1) + R"(", "label": "c-)" + std::to_string(i + 1) +
         R"(", "position": [)" + std::to_string(10.0 + i) + ", 20.0, " + std::to_string(30.0 + 2 * i) + R"(], "positionStatus": "defined"})";
  x += R"(], "measurements": [{"name": "length", "enabled": false}, {"name": "Radius", "enabled": true, "units": "mm", "controlPointValues": [)";
  for (int i = 0; i < radii; ++i) x += std::string(i ? "," : "") + std::to_string(1.5 + 0.1 * i);
  return x + "]}]}]}";
}

TEST(CenterlineIo, SlicerMarkupHonoursItsCoordinateSystemAndNamesFromTheFile) {
  simtest::TempFolder dir("mrk");
  simtest::WriteFile(dir.File("cl_LICA.mrk.json"), Markup("RAS", 5, 5));
  auto ras = sim::ReadCenterlines(dir.File("cl_LICA.mrk.json"), ImportUnits{});
  ASSERT_TRUE(ras) << ras.error().message;
  ASSERT_EQ(ras->size(), 1u);
  EXPECT_EQ(ras->at(0).name, "LICA");
  EXPECT_EQ(ras->at(0).frame, "ras");  // the import brings it to the trainer's frame with the others
  EXPECT_NEAR(ras->at(0).points[4].z, 0.038, 1e-12);
  EXPECT_NEAR(ras->at(0).radius[4], 0.0019, 1e-12);
  // the markup's own name wins over the file's
  simtest::WriteFile(dir.File("curve.mrk.json"), Markup("LPS", 3, 3, R"( "name": "basilar",)"));
  auto named = sim::ReadCenterlines(dir.File("curve.mrk.json"), ImportUnits{});
  ASSERT_TRUE(named) << named.error().message;
  EXPECT_EQ(named->at(0).name, "basilar");
  EXPECT_EQ(named->at(0).frame, "lps");
}

// [SECTION] refusals -----------------------------------------------------------------------------

struct Refusal {
  std::string file, text, expect;
};

void ExpectRefusals(const simtest::TempFolder& dir, const std::vector<Refusal>& cases) {
  for (const Refusal& r : cases) {
    const std::string path = dir.File(r.file);
    simtest::WriteFile(path, r.text);
    auto got = sim::ReadCenterlines(path, ImportUnits{});
    ASSERT_FALSE(got) << r.file << " was read";
    EXPECT_TRUE(Has(got.error().message, path)) << got.error().message;
    EXPECT_TRUE(Has(got.error().message, r.expect)) << r.file << ": " << got.error().message;
  }
}

TEST(CenterlineIo, BrokenVtpFilesAreRefusedWithFilePlaceAndReason) {
  simtest::TempFolder dir("vtpbad");
  const Curves c = Bifurcation();
  Curves no_points;
  Curves short_radius = c;
  short_radius.radius.pop_back();
  Curves nan_point = c;
  nan_point.points[7].y = std::nan("");
  Encoding zb;
  zb.format = "binary";
  zb.zlib = true;
  std::string bad_b64 = Vtp(c, zb);
  bad_b64[bad_b64.find("format=\"binary\">\n") + 22] = '*';  // inside the radius array's base64
  // a corrupt zlib stream: a byte inside the first compressed block of the radii, re-encoded
  Encoding raw_app = zb;
  raw_app.format = "appended";
  raw_app.appended = "raw";
  std::string bad_zlib = Vtp(c, raw_app);
  const size_t data = bad_zlib.find("_", bad_zlib.find("<AppendedData")) + 1;
  // the radii (320 bytes) come first: 5 blocks of 64, so a header of 3 + 5 words, then block 0
  bad_zlib[data + 8 * 4 + 2] ^= 0x5a;
  bad_zlib[data + 8 * 4 + 3] ^= 0x5a;
  Encoding bin;
  bin.format = "binary";
  std::string truncated = Vtp(c, bin);
  const size_t pts = truncated.find("Name=\"Points\"");
  const size_t body = truncated.find('\n', pts) + 1;
  truncated.erase(body + 40, truncated.find("\n", body) - body - 40);  // the Points array cut to 40 characters
  std::string wrong_type = Vtp(c, Encoding{});
  wrong_type.replace(wrong_type.find("type=\"PolyData\""), 15, "type=\"UnstructuredGrid\"");
  std::string bad_conn = Vtp(c, Encoding{});
  bad_conn.replace(bad_conn.find("19 20 21"), 8, "19 99 21");
  ExpectRefusals(dir, {
      {"nopoints.vtp", Vtp(no_points, Encoding{}), "has no points"},
      {"short.vtp", Vtp(short_radius, Encoding{}), "holds 39 values for 40 points"},
      {"nan.vtp", Vtp(nan_point, Encoding{}), "point 7 is (0, nan, -14): coordinates must be finite"},
      {"nan_bin.vtp", Vtp(nan_point, bin), "point 7 is (0, nan, -14)"},
      {"b64.vtp", bad_b64, "bad base64 character '*' at line 7"},
      {"zlib.vtp", bad_zlib, "does not inflate"},
      {"cut.vtp", truncated, "Name=\"Points\">: its data end before"},
      {"ug.vtp", wrong_type, "type 'UnstructuredGrid' is not PolyData"},
      {"conn.vtp", bad_conn, "connectivity[20] = 99 (cell 0) is not a point of this piece (it has 40)"},
      {"notxml.vtp", "solid x\n", "not an XML file"},
  });
  // a surface given as centrelines says where it belongs
  Curves surface;
  surface.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  surface.polys = {{0, 1, 2}};
  ExpectRefusals(dir, {{"wall.vtp", Vtp(surface, Encoding{}), "it is a surface; give it as --wall"}});
}

TEST(CenterlineIo, BrokenLegacyAndMarkupFilesAreRefusedWithFilePlaceAndReason) {
  simtest::TempFolder dir("vtkbad");
  const Curves c = Bifurcation();
  std::string out_of_range = LegacyVtk(c, false, false, false);
  out_of_range.replace(out_of_range.find("LINES 2 62\n30 0 1 2"), 19, "LINES 2 62\n30 0 1 77");
  std::string cut = LegacyVtk(c, true, false, false);
  cut.resize(cut.find("LINES") - 100);
  std::string short_field = LegacyVtk(c, false, false, false);
  short_field.replace(short_field.find("MaximumInscribedSphereRadius 1 40"), 33, "MaximumInscribedSphereRadius 1 39");
  ExpectRefusals(dir, {
      {"range.vtk", out_of_range, "LINES: cell 0 refers to point 77 (there are 40)"},
      {"cut.vtk", cut, "bytes of float data"},
      {"field.vtk", short_field, "FIELD array MaximumInscribedSphereRadius has 39 tuples for POINT_DATA 40"},
      {"grid.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n", "is not a surface or centreline"},
      {"word.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n0 zero 0\n", ":6: 'zero' is not a number"},
      {"nan.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 nan 0 0\nLINES 1 3\n2 0 1\n",
       "point 1 is (nan, 0, 0)"},
      {"radii.mrk.json", Markup("LPS", 5, 4), "$.markups[0].measurements[1].controlPointValues: holds 4 radii for 5 control points"},
      {"frame.mrk.json", Markup("XYZ", 5, 5), "$.markups[0].coordinateSystem: 'XYZ' is not LPS or RAS"},
      {"nan.mrk.json", "{\"markups\": [{\"type\": \"Curve\", \"controlPoints\": [{\"position\": [NaN, 0, 0]}]}]}", "nan.mrk.json"},
      {"fid.mrk.json", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": []}]}", "'Fiducial' is not a curve"},
      {"curve.ply", "ply\n", "unknown centreline format"},
  });
}

// [SECTION] walls --------------------------------------------------------------------------------

TEST(CenterlineIo, VtpWallReadsAsTheSameClosedMesh) {
  simtest::TempFolder dir("vtpwall");
  const sim::TriMesh sphere = simtest::Icosphere(5e-3, 2);
  Curves c;
  for (const Vec3& v : sphere.vertices) c.points.push_back(v * 1e3);
  for (const auto& t : sphere.triangles) c.polys.push_back({t[0], t[1], t[2]});
  Encoding e;
  e.format = "appended";
  e.zlib = true;
  simtest::WriteFile(dir.File("wall.vtp"), Vtp(c, e));
  auto wall = sim::ReadMesh(dir.File("wall.vtp"));
  ASSERT_TRUE(wall) << wall.error().message;
  const sim::MeshReport r = sim::InspectMesh(*wall);
  EXPECT_EQ(r.triangles, static_cast<int>(sphere.triangles.size()));
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.oriented());
  EXPECT_NEAR(r.volume, sim::InspectMesh(sphere).volume, 1e-12);
  // a centreline given as the wall says where it belongs
  simtest::WriteFile(dir.File("cl.vtp"), Vtp(Bifurcation(), Encoding{}));
  auto cl = sim::ReadMesh(dir.File("cl.vtp"));
  ASSERT_FALSE(cl);
  EXPECT_TRUE(Has(cl.error().message, "it is a centreline; give it as --centerlines")) << cl.error().message;
}

TEST(CenterlineIo, BinaryStlDeclaringTenMillionTrianglesIsRefusedBySizeBeforeReading) {
  simtest::TempFolder dir("bigstl");
  const std::string path = dir.File("huge.stl");
  const uint64_t n = 10'000'000;
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_TRUE(f);
    char header[84] = "binary STL";
    const uint32_t n32 = static_cast<uint32_t>(n);
    std::memcpy(header + 80, &n32, 4);
    std::fwrite(header, 1, 84, f);
    std::fclose(f);
    // sparse to the size the header declares: 500 MB on paper, no blocks on disk
    std::filesystem::resize_file(path, 84 + 50 * n);
  }
  auto m = sim::ReadMesh(path);
  ASSERT_FALSE(m);
  EXPECT_TRUE(Has(m.error().message, path + ": binary STL header declares 10000000 triangles (476 MiB); a wall may have at most 5000000"))
      << m.error().message;
}

}  // namespace
