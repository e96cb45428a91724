// Device catalog (sim/src/device/device_catalog.cpp): the shipped catalog loads and holds the
// devices the curricula need; every malformed entry is refused with file, JSON path and reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "content.h"
#include "sim/device.h"

namespace {

using namespace sim;

Result<DeviceCatalog> Shipped() { return LoadDeviceCatalog(simtest::ContentDir() + "/devices"); }

TEST(DeviceCatalog, ShippedCatalogLoads) {
  auto cat = Shipped();
  ASSERT_TRUE(cat.ok()) << cat.error().message;
  EXPECT_GE(cat->devices.size(), 19u);
  for (size_t i = 1; i < cat->devices.size(); ++i) EXPECT_LT(cat->devices[i - 1].id, cat->devices[i].id);
}

TEST(DeviceCatalog, HasTheRequiredDevices) {
  auto cat = Shipped();
  ASSERT_TRUE(cat.ok()) << cat.error().message;
  struct Want {
    const char* id;
    DeviceKind kind;
    Real od_mm;
  };
  const Want want[] = {
      {"wire-035-j-hydro", DeviceKind::Guidewire, 0.89},      {"wire-035-angled-hydro", DeviceKind::Guidewire, 0.89},
      {"wire-035-amplatz-superstiff", DeviceKind::Guidewire, 0.89}, {"wire-014-workhorse", DeviceKind::Guidewire, 0.36},
      {"wire-014-floppy", DeviceKind::Guidewire, 0.36},       {"wire-010-neuro", DeviceKind::Guidewire, 0.254},
      {"wire-014-neuro", DeviceKind::Guidewire, 0.36},        {"cath-5f-jl4", DeviceKind::Catheter, 1.67},
      {"cath-5f-jr4", DeviceKind::Catheter, 1.67},            {"cath-5f-ebu35", DeviceKind::Catheter, 1.67},
      {"cath-5f-sim2", DeviceKind::Catheter, 1.67},           {"cath-5f-ber", DeviceKind::Catheter, 1.67},
      {"cath-5f-mpa", DeviceKind::Catheter, 1.67},            {"guide-6f-jl4", DeviceKind::GuideCatheter, 2.0},
      {"guide-6f-ebu35", DeviceKind::GuideCatheter, 2.0},     {"microcath-24f", DeviceKind::Microcatheter, 0.8},
      {"sheath-6f-90", DeviceKind::GuideCatheter, 2.67},
      {"balloon-30x15", DeviceKind::Balloon, 0.9},            {"stent-30x18", DeviceKind::StentDelivery, 1.05},
  };
  for (const auto& w : want) {
    const DeviceDesc* d = cat->Find(w.id);
    ASSERT_NE(d, nullptr) << w.id;
    EXPECT_EQ(d->kind, w.kind) << w.id;
    EXPECT_NEAR(d->outer_diameter_mm, w.od_mm, 1e-9) << w.id;
    EXPECT_FALSE(d->source.empty()) << w.id;
    EXPECT_FALSE(d->tip.arcs.empty() && d->tip.kind != TipShapeKind::Straight) << w.id;
  }
  // the long sheath carries the carotid stent system (neuro-carotid-stent's start and final shot)
  EXPECT_GE(cat->Find("sheath-6f-90")->inner_diameter_mm, cat->Find("stent-se-carotid-8x40")->outer_diameter_mm);
  // figures from DOMAIN.md §2: super stiff EI ~1850 N*mm^2 [34], J radius 3 mm [30], friction [37]
  const DeviceDesc* ss = cat->Find("wire-035-amplatz-superstiff");
  EXPECT_NEAR(DeviceEI(*ss, 0.5) * 1e6, 1850, 1);
  const DeviceDesc* j = cat->Find("wire-035-j-hydro");
  EXPECT_EQ(j->tip.kind, TipShapeKind::J);
  EXPECT_NEAR(j->tip.j_radius_mm, 3, 1e-12);
  // wet coefficients: hydrophilic ~1/6 and PTFE ~1/2 of steel [37], so hydrophilic = PTFE / 3
  EXPECT_NEAR(j->friction, 0.02, 1e-12);
  EXPECT_NEAR(j->friction / ss->friction, 1.0 / 3.0, 1e-12);
  EXPECT_TRUE(j->closed_tip);
  EXPECT_FALSE(cat->Find("cath-5f-jl4")->closed_tip);
  EXPECT_TRUE(cat->Find("balloon-30x15")->closed_tip);
  EXPECT_NEAR(cat->Find("balloon-30x15")->balloon_diameter_mm, 3.0, 1e-12);
  EXPECT_NEAR(cat->Find("stent-30x18")->balloon_length_mm, 18.0, 1e-12);
}

TEST(DeviceCatalog, StiffnessIsSmoothAndSoftAtTheTip) {
  auto cat = Shipped();
  ASSERT_TRUE(cat.ok());
  for (const auto& d : cat->devices) {
    const Real tip = DeviceEI(d, 0), body = DeviceEI(d, d.length_mm * kMm);
    EXPECT_LT(tip, body) << d.id;
    // the E + core-diameter form: 0.014" workhorse tip core 0.06 mm steel = 0.127 N*mm^2
    if (d.id == "wire-014-workhorse") {
      EXPECT_NEAR(tip * 1e6, 200e3 * kPi * std::pow(0.06, 4) / 64, 1e-6);
    }
    // continuity: no jump bigger than the local taper over 0.1 mm
    for (Real s = 0; s + 1e-4 < d.length_mm * kMm; s += 1e-3) {
      const Real a = DeviceEI(d, s), b = DeviceEI(d, s + 1e-4);
      if (std::fabs(b - a) > 0.2 * std::max(a, b)) {
        // only authored section boundaries may step (the neuro wire's NiTi/steel joint is a taper)
        bool at_boundary = false;
        for (const auto& sec : d.sections) at_boundary |= std::fabs(sec.from_mm * kMm - s) < 2e-4;
        EXPECT_TRUE(at_boundary) << d.id << " at " << s;
      }
    }
  }
}

TEST(DeviceCatalog, NamedCurvesExpand) {
  for (const char* c : {"JL4", "jr4", "EBU3.5", "SIM2", "BER", "VERT", "MPA", "JL3.5", "JL5", "JL4-guide"}) {
    std::vector<TipArc> arcs;
    EXPECT_TRUE(NamedCurveArcs(c, arcs)) << c;
    EXPECT_FALSE(arcs.empty()) << c;
  }
  std::vector<TipArc> arcs;
  EXPECT_FALSE(NamedCurveArcs("hockey-stick", arcs));
  // a Judkins left's number is the straight arm between its primary and secondary curves, in cm
  for (const auto& [name, arm] : std::vector<std::pair<const char*, double>>{{"JL3.5", 35}, {"JL4", 40}, {"JL5", 50}}) {
    ASSERT_TRUE(NamedCurveArcs(name, arcs));
    ASSERT_EQ(arcs.size(), 2u) << name;
    EXPECT_DOUBLE_EQ(arcs[1].from_mm - arcs[0].to_mm, arm) << name;
    EXPECT_DOUBLE_EQ(arcs[0].angle_deg, 90) << name;
    EXPECT_DOUBLE_EQ(arcs[1].angle_deg, 180) << name;
  }
}

// a valid single device, edited by each refusal test
std::string Good() {
  return R"({"id": "t", "name": "test wire", "kind": "guidewire", "outer_diameter_mm": 0.89,
    "inner_diameter_mm": 0, "length_mm": 1000, "friction": 0.05, "closed_tip": true,
    "sections": [{"from_mm": 0, "to_mm": 30, "ei_N_mm2": [3, 290]},
                 {"from_mm": 30, "to_mm": 1000, "ei_N_mm2": 290}],
    "tip": {"shape": "j", "radius_mm": 3}})";
}
std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}
// expects a refusal naming the file, the JSON path and the reason
void ExpectRefused(const std::string& text, const std::string& path, const std::string& reason) {
  auto r = ParseDeviceFile(text, "bad.json");
  ASSERT_FALSE(r.ok()) << "accepted: " << text;
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find(reason), std::string::npos) << m;
}

TEST(DeviceCatalog, GoodEntryParses) {
  auto r = ParseDeviceFile(Good(), "good.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  const DeviceDesc& d = r->front();
  EXPECT_EQ(d.file, "good.json");
  EXPECT_NEAR(DeviceEI(d, 0) * 1e6, 3, 1e-9);
  EXPECT_NEAR(DeviceEI(d, 0.5) * 1e6, 290, 1e-9);
  ASSERT_EQ(d.tip.arcs.size(), 1u);
  EXPECT_NEAR(d.tip.arcs[0].to_mm, 3 * kPi, 1e-9);
  Real k1, k2;
  DeviceRestCurvature(d, 1e-3, k1, k2);
  EXPECT_NEAR(k1, 1 / 3e-3, 1e-6);
}

TEST(DeviceCatalog, RefusesMissingField) {
  ExpectRefused(Replace(Good(), R"("length_mm": 1000,)", ""), "$.length_mm", "missing required field");
  ExpectRefused(Replace(Good(), R"("closed_tip": true,)", ""), "$.closed_tip", "missing required field");
}

TEST(DeviceCatalog, RefusesNegativeDiameter) {
  ExpectRefused(Replace(Good(), R"("outer_diameter_mm": 0.89)", R"("outer_diameter_mm": -0.89)"), "$.outer_diameter_mm",
                "outer diameter -0.89 mm is out of range [0.1, 10] mm");
}

TEST(DeviceCatalog, RefusesInnerNotBelowOuter) {
  std::string s = Replace(Good(), R"("kind": "guidewire")", R"("kind": "catheter")");
  s = Replace(s, R"("inner_diameter_mm": 0)", R"("inner_diameter_mm": 0.89)");
  s = Replace(s, R"("closed_tip": true)", R"("closed_tip": false)");
  ExpectRefused(s, "$.inner_diameter_mm", "must be < outer_diameter_mm");
}

TEST(DeviceCatalog, RefusesUnknownKind) {
  ExpectRefused(Replace(Good(), R"("kind": "guidewire")", R"("kind": "stylet")"), "$.kind", "unknown kind 'stylet'");
}

TEST(DeviceCatalog, RefusesSectionsNotCoveringTheLength) {
  ExpectRefused(Replace(Good(), R"({"from_mm": 30, "to_mm": 1000, "ei_N_mm2": 290})",
                        R"({"from_mm": 30, "to_mm": 900, "ei_N_mm2": 290})"),
                "$.sections", "length_mm is");
  ExpectRefused(Replace(Good(), R"({"from_mm": 30, "to_mm": 1000)", R"({"from_mm": 40, "to_mm": 1000)"),
                "$.sections[1].from_mm", "leaves a gap");
  ExpectRefused(Replace(Good(), R"({"from_mm": 30, "to_mm": 1000)", R"({"from_mm": 20, "to_mm": 1000)"),
                "$.sections[1].from_mm", "overlaps");
  ExpectRefused(Replace(Good(), R"({"from_mm": 0, "to_mm": 30)", R"({"from_mm": 5, "to_mm": 30)"),
                "$.sections[0].from_mm", "must start at the tip");
  ExpectRefused(Replace(Good(), R"("ei_N_mm2": [3, 290])", R"("ei_N_mm2": [3, -290])"), "$.sections[0].ei_N_mm2[1]",
                "bending stiffness -290 N*mm^2 is out of range [1e-06, 1e+07] N*mm^2");
  ExpectRefused(Replace(Good(), R"("ei_N_mm2": [3, 290])", R"("E_GPa": 60, "ei_N_mm2": 3)"), "$.sections[0]",
                "exactly one of");
}

TEST(DeviceCatalog, RefusesBadTip) {
  ExpectRefused(Replace(Good(), R"("shape": "j")", R"("shape": "pigtail")"), "$.tip.shape", "unknown shape");
  ExpectRefused(Replace(Good(), R"({"shape": "j", "radius_mm": 3})", R"({"shape": "curve", "curve": "XYZ"})"),
                "$.tip.curve", "unknown curve 'XYZ'");
  ExpectRefused(Replace(Good(), R"("radius_mm": 3)", R"("radius_mm": 0)"), "$.tip.radius_mm", "J radius 0 mm is out of range [0.1, 50] mm");
}

TEST(DeviceCatalog, RefusesInconsistentKindFields) {
  ExpectRefused(Replace(Good(), R"("inner_diameter_mm": 0)", R"("inner_diameter_mm": 0.2)"), "$.inner_diameter_mm",
                "must be 0 for a guidewire");
  ExpectRefused(Replace(Good(), R"("closed_tip": true)", R"("closed_tip": false)"), "$.closed_tip",
                "must be true for a guidewire");
  ExpectRefused(Replace(Good(), R"("friction": 0.05)", R"("friction": 1.5)"), "$.friction", "friction coefficient 1.5 is out of range [0, 1]");
  ExpectRefused(Replace(Good(), R"("friction": 0.05)", R"("friction": "low")"), "$.friction", "must be a number, not a string");
  std::string b = Replace(Good(), R"("kind": "guidewire")", R"("kind": "balloon")");
  b = Replace(b, R"("inner_diameter_mm": 0)", R"("inner_diameter_mm": 0.4)");
  ExpectRefused(b, "$.balloon", "needs balloon.diameter_mm");
}

// a braided catheter: 0.89 mm outer, 0.5 mm lumen, braid in the wall from 30 mm to the hub
std::string Braided(const std::string& braid = R"({"from_mm": 30, "to_mm": 1000, "wires": 16, "wire_width_mm": 0.076,
    "wire_thickness_mm": 0.025, "diameter_mm": 0.7, "angle_deg": 50})") {
  std::string s = Replace(Good(), R"("kind": "guidewire")", R"("kind": "catheter")");
  s = Replace(s, R"("inner_diameter_mm": 0)", R"("inner_diameter_mm": 0.5)");
  s = Replace(s, R"("closed_tip": true)", R"("closed_tip": false, "braid": [)" + braid + "]");
  return s;
}

TEST(DeviceCatalog, BraidAddsItsTorsionalStiffness) {
  auto r = ParseDeviceFile(Braided(), "braided.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DeviceDesc& d = r->front();
  ASSERT_EQ(d.braids.size(), 1u);
  // E A r^2 sin^2(a) cos(a): 193e3 N/mm^2 * 16 * 0.076 * 0.025 mm^2 * 0.35^2 mm^2 * sin^2 50 cos 50
  const double a = 50 * kDeg;
  const double gj = 193e3 * 16 * 0.076 * 0.025 * 0.35 * 0.35 * std::sin(a) * std::sin(a) * std::cos(a);
  EXPECT_NEAR(d.braids[0].gj_N_mm2, gj, 1e-9 * gj);
  const double wall = 290.0 / 1.33;  // EI / (1 + nu), default nu 0.33
  EXPECT_NEAR(DeviceGJ(d, 0.5) * 1e6, wall + gj, 1e-6);
  EXPECT_NEAR(DeviceGJ(d, 0.01) * 1e6, DeviceEI(d, 0.01) * 1e6 / 1.33, 1e-6);  // the unbraided tip
}

TEST(DeviceCatalog, RefusesBadBraid) {
  const std::string good = R"({"from_mm": 30, "to_mm": 1000, "wires": 16, "wire_width_mm": 0.076,
    "wire_thickness_mm": 0.025, "diameter_mm": 0.7, "angle_deg": 50})";
  auto bad = [&](const std::string& from, const std::string& to) { return Braided(Replace(good, from, to)); };
  ExpectRefused(bad(R"("wires": 16)", R"("wires": 16.5)"), "$.braid[0].wires", "whole number");
  ExpectRefused(bad(R"("wires": 16, )", ""), "$.braid[0].wires", "missing required field");
  ExpectRefused(bad(R"("angle_deg": 50)", R"("angle_deg": 90)"), "$.braid[0].angle_deg", "braid angle 90 deg is out of range (0, 90) deg");
  ExpectRefused(bad(R"("diameter_mm": 0.7)", R"("diameter_mm": 0.95)"), "$.braid[0].diameter_mm", "must lie in the wall");
  ExpectRefused(bad(R"("wire_width_mm": 0.076)", R"("wire_width_mm": 0)"), "$.braid[0].wire_width_mm", "braid wire size 0 mm is out of range [0.005, 1] mm");
  ExpectRefused(bad(R"("to_mm": 1000)", R"("to_mm": 1200)"), "$.braid[0]", "to_mm <= length_mm");
  ExpectRefused(Braided(good + ", " + good), "$.braid[1].from_mm", "overlaps the previous braid");
  ExpectRefused(Replace(Good(), R"("closed_tip": true)", R"("closed_tip": true, "braid": [)" + good + "]"), "$.braid",
                "a guidewire has no braid");
}

TEST(DeviceCatalog, RefusesBadJsonAndPathsInArrays) {
  auto r = ParseDeviceFile("{\"id\": ", "broken.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Parse);
  EXPECT_NE(r.error().message.find("broken.json"), std::string::npos);
  // an error in the third device of a family file names its index
  const std::string fam = "{\"devices\": [" + Good() + "," + Replace(Good(), R"("id": "t")", R"("id": "u")") + "," +
                          Replace(Replace(Good(), R"("id": "t")", R"("id": "v")"), R"("length_mm": 1000,)", "") + "]}";
  ExpectRefused(fam, "$.devices[2].length_mm", "missing required field");
}

TEST(DeviceCatalog, RefusesDuplicateIdsAcrossFiles) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "irsim_device_catalog_test_dup";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "a.json") << Good();
  std::ofstream(dir / "b.json") << Good();
  auto r = LoadDeviceCatalog(dir.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("already defined"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("b.json"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
  auto missing = LoadDeviceCatalog(dir.string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, dir.string() + ": no such folder");
}

// the cases of issue 11: past double range, and absurd finite values, each refused with the file,
// the JSON path, the value and the range
TEST(DeviceCatalog, RefusesNumbersPastDoubleRange) {
  auto r = ParseDeviceFile(Replace(Good(), R"("length_mm": 1000,)", R"("length_mm": 1e400,)"), "bad.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Parse);
  EXPECT_EQ(r.error().message.rfind("bad.json: $.length_mm: the number 1e400 is beyond the range of a double", 0), 0u)
      << r.error().message;
  EXPECT_NE(r.error().message.find("line 2"), std::string::npos) << r.error().message;
  const std::string digits(400, '7');
  auto big = ParseDeviceFile(Replace(Good(), R"("ei_N_mm2": 290)", R"("ei_N_mm2": )" + digits), "bad.json");
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("bad.json: $.sections[1].ei_N_mm2: the number 7777"), std::string::npos)
      << big.error().message;
  EXPECT_NE(big.error().message.find("(400 characters)"), std::string::npos) << big.error().message;
  EXPECT_LT(big.error().message.size(), 250u) << "the token is not echoed whole";
}

TEST(DeviceCatalog, RefusesAbsurdValuesWithTheRange) {
  auto message = [](const std::string& text) {
    auto r = ParseDeviceFile(text, "bad.json");
    return r.ok() ? std::string("(accepted)") : r.error().message;
  };
  EXPECT_EQ(message(Replace(Good(), R"("ei_N_mm2": 290)", R"("E_GPa": 1e306)")),
            "bad.json: $.sections[1].E_GPa: Young's modulus 1e+306 GPa is out of range [0.001, 1000] GPa");
  EXPECT_EQ(message(Replace(Good(), R"("outer_diameter_mm": 0.89)", R"("outer_diameter_mm": 1e300)")),
            "bad.json: $.outer_diameter_mm: outer diameter 1e+300 mm is out of range [0.1, 10] mm");
  EXPECT_EQ(message(Replace(Good(), R"("inner_diameter_mm": 0)", R"("inner_diameter_mm": 1e300)")),
            "bad.json: $.inner_diameter_mm: inner diameter 1e+300 mm is out of range [0, 10) mm");
  EXPECT_EQ(message(Replace(Good(), R"("ei_N_mm2": [3, 290])", R"("ei_N_mm2": [1e-300, 290])")),
            "bad.json: $.sections[0].ei_N_mm2[0]: bending stiffness 1e-300 N*mm^2 is out of range [1e-06, 1e+07] N*mm^2");
  EXPECT_EQ(message(Replace(Good(), R"("length_mm": 1000,)", R"("length_mm": 1e12,)")),
            "bad.json: $.length_mm: length 1e+12 mm is out of range [10, 5000] mm");
  EXPECT_EQ(message(Replace(Good(), R"("friction": 0.05)", R"("friction": 0.05, "density_kg_m3": 1e9)")),
            "bad.json: $.density_kg_m3: density 1e+09 kg/m^3 is out of range [500, 25000] kg/m^3");
  EXPECT_EQ(message(Replace(Good(), R"("radius_mm": 3)",
                            R"("radius_mm": 3, "arcs": [{"from_mm": 0, "to_mm": 5, "angle_deg": 90},
                                                        {"from_mm": 4, "to_mm": 6, "angle_deg": 90}])")),
            "bad.json: $.tip.arcs[1]: overlaps the previous arc");
  EXPECT_EQ(message(Replace(Good(), R"("radius_mm": 3)", R"("radius_mm": 3, "arcs": [{"from_mm": 5, "to_mm": 5, "angle_deg": 9}])")),
            "bad.json: $.tip.arcs[0]: needs 0 <= from_mm < to_mm");
  EXPECT_EQ(message(Replace(Good(), R"("radius_mm": 3)", R"("radius_mm": 3, "arc_deg": 400)")),
            "bad.json: $.tip.arc_deg: J arc 400 deg is out of range (0, 360] deg");
  EXPECT_EQ(message(Replace(Good(), R"("to_mm": 30, )", R"("to_mm": 1e9, )")),
            "bad.json: $.sections[0].to_mm: distance from the tip 1e+09 mm is out of range [0, 5000] mm");
  EXPECT_EQ(message(Replace(Good(), R"("ei_N_mm2": 290)", R"("E_GPa": 200, "core_diameter_mm": [1e-9, 0.3])")),
            "bad.json: $.sections[1].core_diameter_mm[0]: core diameter 1e-09 mm is out of range [0.01, 10] mm");
  // the same range and message for a description built in code
  auto good = ParseDeviceFile(Good(), "good.json");
  ASSERT_TRUE(good.ok());
  DeviceDesc d = good->front();
  d.outer_diameter_mm = 1e300;
  const Status v = ValidateDevice(d, "$");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message, "$.outer_diameter_mm: outer diameter 1e+300 mm is out of range [0.1, 10] mm");
}

TEST(DeviceCatalog, ShippedDevicesAreInsideTheRanges) {
  // every shipped entry loads (ShippedCatalogLoads) and its evaluated stiffnesses are finite
  auto cat = Shipped();
  ASSERT_TRUE(cat.ok()) << cat.error().message;
  for (const auto& d : cat->devices) {
    for (Real s = 0; s <= d.length_mm * kMm; s += 0.01) {
      EXPECT_TRUE(std::isfinite(DeviceEI(d, s)) && DeviceEI(d, s) > 0) << d.id;
      EXPECT_TRUE(std::isfinite(DeviceGJ(d, s))) << d.id;
    }
    EXPECT_TRUE(std::isfinite(DeviceEA(d, 0)) && DeviceEA(d, 0) > 0) << d.id;
  }
}

TEST(DeviceCatalog, RefusesADirectoryOrAFileInPlaceOfAFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "irsim_device_catalog_test_dir";
  fs::remove_all(dir);
  fs::create_directories(dir / "nested.json");  // a folder that looks like a catalog file
  std::ofstream(dir / "a.json") << Good();
  auto r = LoadDeviceCatalog(dir.string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, (dir / "nested.json").string() + ": is a directory, not a file");
  auto file = LoadDeviceCatalog((dir / "a.json").string());
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().message, (dir / "a.json").string() + ": is a file, not a folder");
  fs::remove_all(dir);
}

}  // namespace
