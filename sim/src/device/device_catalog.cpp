// Device catalog loader and SI evaluation of a DeviceDesc.
//
// File format (content/devices/*.json): one device object, or {"devices": [ ... ]}, read with
// JsonReader (sim/json_reader.h): every error names the file, the JSON path
// ("$.devices[3].sections[1].to_mm") and the reason, and every number has a physical range
// ([SECTION] ranges). Numbers are authored in mm / N·mm² / GPa / deg, measured along the device
// from the distal tip.
//
// Stiffness sections: {"from_mm", "to_mm"} plus one of
//   "ei_N_mm2": x | [x_from, x_to]                     bending stiffness directly
//   "E_GPa": e | [e_from, e_to], "core_diameter_mm": d | [d_from, d_to]   solid core wire
//   "E_GPa": e | [e_from, e_to]                         tube with the device's outer/inner diameter
// Values between from and to follow a smoothstep (log space for EI), so tapers start and end with
// zero slope and a catalog of piecewise sections gives a C1 stiffness profile.
//
// [SECTION] ranges   [SECTION] named curves   [SECTION] parse + validate   [SECTION] SI evaluation
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sim/device.h"
#include "sim/json_reader.h"

namespace sim {

const char* DeviceKindName(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::Guidewire: return "guidewire";
    case DeviceKind::Catheter: return "catheter";
    case DeviceKind::GuideCatheter: return "guide_catheter";
    case DeviceKind::Microcatheter: return "microcatheter";
    case DeviceKind::Balloon: return "balloon";
    case DeviceKind::StentDelivery: return "stent_delivery";
  }
  return "?";
}

const char* StentTypeName(StentType type) {
  switch (type) {
    case StentType::None: return "";
    case StentType::BalloonExpandable: return "balloon_expandable";
    case StentType::SelfExpanding: return "self_expanding";
    case StentType::FlowDiverter: return "flow_diverter";
  }
  return "?";
}

const DeviceDesc* DeviceCatalog::Find(const std::string& id) const {
  for (const auto& d : devices)
    if (d.id == id) return &d;
  return nullptr;
}

namespace {

// [SECTION] ranges
// Physical ranges of the authored fields, generous around DOMAIN.md §2 (device.h states them
// with each field): a 0.010" wire to a 30 F sheath, polymer to tungsten moduli, EI from a 0.05 mm
// core to a large sheath. They keep a 1e306 GPa modulus or a 1e300 mm diameter (EI inf, EA nan)
// out of the rod model.
constexpr NumberSpec kOuterDiameter{.what = "outer diameter", .unit = "mm", .min = 0.1, .max = 10};
constexpr NumberSpec kInnerDiameter{.what = "inner diameter", .unit = "mm", .min = 0, .max = 10, .max_open = true};
constexpr NumberSpec kLength{.what = "length", .unit = "mm", .min = 10, .max = 5000};
constexpr NumberSpec kAlong{.what = "distance from the tip", .unit = "mm", .min = 0, .max = 5000};
constexpr NumberSpec kFriction{.what = "friction coefficient", .min = 0, .max = 1};
constexpr NumberSpec kPoisson{.what = "Poisson's ratio", .min = -1, .max = 0.5, .min_open = true, .max_open = true};
constexpr NumberSpec kDensity{.what = "density", .unit = "kg/m^3", .min = 500, .max = 25000};
constexpr NumberSpec kAxialModulus{.what = "axial modulus", .unit = "GPa", .min = 0, .max = 1000};
constexpr NumberSpec kModulus{.what = "Young's modulus", .unit = "GPa", .min = 1e-3, .max = 1000};
constexpr NumberSpec kEI{.what = "bending stiffness", .unit = "N*mm^2", .min = 1e-6, .max = 1e7};
constexpr NumberSpec kCoreDiameter{.what = "core diameter", .unit = "mm", .min = 0.01, .max = 10};
constexpr NumberSpec kJRadius{.what = "J radius", .unit = "mm", .min = 0.1, .max = 50};
constexpr NumberSpec kJArc{.what = "J arc", .unit = "deg", .min = 0, .max = 360, .min_open = true};
constexpr NumberSpec kTipAngle{.what = "tip angle", .unit = "deg", .min = 0, .max = 180, .min_open = true, .max_open = true};
constexpr NumberSpec kTipLength{.what = "tip length", .unit = "mm", .min = 0, .max = 100};
constexpr NumberSpec kArcAngle{.what = "arc angle", .unit = "deg", .min = -720, .max = 720};
constexpr NumberSpec kPlane{.what = "plane angle", .unit = "deg", .min = -360, .max = 360};
constexpr IntegerSpec kBraidWires{.what = "wire count", .min = 2, .max = 64};
constexpr NumberSpec kBraidWire{.what = "braid wire size", .unit = "mm", .min = 0.005, .max = 1};
constexpr NumberSpec kBraidDiameter{.what = "braid diameter", .unit = "mm", .min = 0.1, .max = 10};
constexpr NumberSpec kBraidAngle{.what = "braid angle", .unit = "deg", .min = 0, .max = 90, .min_open = true, .max_open = true};
constexpr NumberSpec kBraidModulus{.what = "wire modulus", .unit = "GPa", .min = 1, .max = 1000};
constexpr NumberSpec kBalloonDiameter{.what = "balloon diameter", .unit = "mm", .min = 0.5, .max = 40};
constexpr NumberSpec kBalloonLength{.what = "balloon length", .unit = "mm", .min = 2, .max = 300};
constexpr NumberSpec kNominal{.what = "nominal pressure", .unit = "atm", .min = 1, .max = 30};
constexpr NumberSpec kBurst{.what = "rated burst pressure", .unit = "atm", .min = 1, .max = 40};
constexpr NumberSpec kCompliance{.what = "compliance", .unit = "mm/atm", .min = 0, .max = 0.5};
constexpr NumberSpec kStentDiameter{.what = "stent diameter", .unit = "mm", .min = 1, .max = 40};
constexpr NumberSpec kStentLength{.what = "stent length", .unit = "mm", .min = 4, .max = 150};
constexpr NumberSpec kPercent{.what = "percentage", .unit = "%", .min = 0, .max = 50};
constexpr NumberSpec kForeshortening{.what = "foreshortening", .unit = "%", .min = 0, .max = 60};
constexpr NumberSpec kCoverage{.what = "metal coverage", .unit = "%", .min = 1, .max = 60};
constexpr NumberSpec kStrut{.what = "strut thickness", .unit = "mm", .min = 0.01, .max = 0.3};
constexpr IntegerSpec kCrowns{.what = "crowns", .min = 0, .max = 32};
constexpr IntegerSpec kStrands{.what = "strands", .min = 0, .max = 128};

// a number or a [from, to] pair of numbers, each in the spec's range
bool Pair(const JsonNode& o, const char* key, const NumberSpec& spec, Real& a, Real& b) {
  const JsonNode v = o.Get(key);
  if (v.IsNumber()) {
    if (!v.AsNumber(spec, a)) return false;
    b = a;
    return true;
  }
  if (v.IsArray() && v.size() == 2) return v.Number(size_t{0}, spec, a) && v.Number(1, spec, b);
  return o.Fail(key, "must be a number or a [from, to] pair of numbers");
}

// an optional array of objects: `each(element)` for each; false at the first bad one
template <class F>
bool Objects(const JsonNode& o, const char* key, F&& each) {
  JsonNode a;
  if (!o.Array(key, a, Need::Optional)) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const JsonNode e = a.At(i);
    if (!e.ExpectObject() || !each(e)) return false;
  }
  return true;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

// [SECTION] named curves
// Rest shapes of catheter curves as arcs from the tip (mm, deg, plane in the material frame).
// The dimensions are approximate (GK) but keep the defining figures of DOMAIN.md §2: a JL# has
// # cm between primary and secondary curve, a JR# a # cm secondary-curve segment [38]; guides
// turn their tip ~110° vs ~90° for diagnostics [39][40]; the Simmons is a reverse curve [43].
bool NamedCurveArcs(const std::string& curve, std::vector<TipArc>& arcs) {
  const std::string c = Lower(curve);
  arcs.clear();
  auto add = [&](Real a, Real b, Real deg, Real plane) { arcs.push_back(TipArc{a, b, deg, plane}); };
  if (c == "jl4" || c == "jl3.5" || c == "jl5") {
    // JL# is the distance between the primary and secondary curves [38]: the straight arm
    // between them is # cm (a 28 mm arm, as here before, makes a JL4 act like a curve too small
    // for a normal root: its tip points up the wall instead of into it [41])
    const Real arm = c == "jl4" ? 40 : (c == "jl5" ? 50 : 35);
    add(5, 17, 90, 0);                      // primary curve: tip turns ~90° [40]
    add(17 + arm, 17 + arm + 60, 180, 0);  // secondary curve
  } else if (c == "jl4-guide") {
    add(4, 16, 110, 0);  // guide: ~110° tip [39]
    add(45, 105, 180, 0);
  } else if (c == "jr4") {
    add(6, 16, 90, 0);   // primary curve
    add(46, 66, 30, 0);  // secondary curve after a 4 cm segment [38]
  } else if (c == "ebu3.5" || c == "ebu" || c == "xb3.5") {
    add(6, 16, 60, 0);     // short primary
    add(51, 111, 150, 0);  // long contralateral-support secondary curve (backup [41])
  } else if (c == "sim2" || c == "simmons2") {
    add(6, 14, 40, 180);   // small tip curve, opposite to the loop
    add(74, 134, 180, 0);  // the reverse loop [43]; Sim 2 limb ~6 cm
  } else if (c == "ber" || c == "berenstein") {
    add(12, 20, 40, 0);  // single gentle angle near the tip (GK)
  } else if (c == "vert" || c == "vertebral") {
    add(10, 16, 45, 0);
  } else if (c == "mpa" || c == "multipurpose") {
    add(25, 40, 45, 0);
  } else {
    return false;
  }
  return true;
}

namespace {

// [SECTION] parse + validate

bool ParseSection(const JsonNode& s, const DeviceDesc& d, StiffnessSection& out) {
  if (!s.ExpectObject() || !s.Number("from_mm", kAlong, out.from_mm) || !s.Number("to_mm", kAlong, out.to_mm)) return false;
  const bool has_ei = s.Has("ei_N_mm2"), has_e = s.Has("E_GPa");
  if (has_ei == has_e) return s.Fail("needs exactly one of ei_N_mm2 or E_GPa");
  if (has_ei) return Pair(s, "ei_N_mm2", kEI, out.ei_from_N_mm2, out.ei_to_N_mm2);
  Real e0 = 0, e1 = 0;
  if (!Pair(s, "E_GPa", kModulus, e0, e1)) return false;
  out.e_gpa = e0;
  // EI = E pi (D^4 - d^4) / 64; E in GPa = 1e3 N/mm²
  auto ei = [](Real e_gpa, Real od, Real id) { return e_gpa * 1e3 * kPi * (std::pow(od, 4) - std::pow(id, 4)) / 64.0; };
  if (s.Has("core_diameter_mm")) {
    if (!Pair(s, "core_diameter_mm", kCoreDiameter, out.core_from_mm, out.core_to_mm)) return false;
    if (out.core_from_mm > d.outer_diameter_mm || out.core_to_mm > d.outer_diameter_mm)
      return s.Fail("core_diameter_mm", "must not exceed outer_diameter_mm");
    out.ei_from_N_mm2 = ei(e0, out.core_from_mm, 0);
    out.ei_to_N_mm2 = ei(e1, out.core_to_mm, 0);
  } else {
    out.ei_from_N_mm2 = ei(e0, d.outer_diameter_mm, d.inner_diameter_mm);
    out.ei_to_N_mm2 = ei(e1, d.outer_diameter_mm, d.inner_diameter_mm);
  }
  return true;
}

bool ParseTip(const JsonNode& t, TipShape& tip) {
  if (!t.ExpectObject() ||
      !t.Enum("shape", {{"straight", TipShapeKind::Straight}, {"j", TipShapeKind::J}, {"angled", TipShapeKind::Angled},
                        {"curve", TipShapeKind::Curve}}, "shape", tip.kind))
    return false;
  switch (tip.kind) {
    case TipShapeKind::Straight: break;
    case TipShapeKind::J:
      if (!t.Number("radius_mm", kJRadius, tip.j_radius_mm) || !t.Number("arc_deg", kJArc, tip.j_arc_deg, Need::Optional))
        return false;
      tip.arcs.push_back(TipArc{0, tip.j_radius_mm * tip.j_arc_deg * kDeg, tip.j_arc_deg, 0});
      break;
    case TipShapeKind::Angled:
      if (!t.Number("angle_deg", kTipAngle, tip.angle_deg) || !t.Number("length_mm", kTipLength, tip.angle_length_mm))
        return false;
      // the bend itself is a short arc (2 mm, GK) so the rest curvature stays finite
      tip.arcs.push_back(TipArc{tip.angle_length_mm, tip.angle_length_mm + 2.0, tip.angle_deg, 0});
      break;
    case TipShapeKind::Curve:
      if (!t.String("curve", tip.curve)) return false;
      if (!NamedCurveArcs(tip.curve, tip.arcs))
        return t.Fail("curve", "unknown curve '" + tip.curve + "' (JL3.5, JL4, JL5, JL4-guide, JR4, EBU3.5, SIM2, BER, VERT, MPA)");
      break;
  }
  // explicit arcs replace the expanded ones (custom shapes)
  if (t.Has("arcs")) tip.arcs.clear();
  const bool arcs_ok = Objects(t, "arcs", [&](const JsonNode& a) {
    TipArc arc;
    if (!a.Number("from_mm", kAlong, arc.from_mm) || !a.Number("to_mm", kAlong, arc.to_mm) ||
        !a.Number("angle_deg", kArcAngle, arc.angle_deg) || !a.Number("plane_deg", kPlane, arc.plane_deg, Need::Optional))
      return false;
    if (!(arc.to_mm > arc.from_mm)) return a.Fail("needs 0 <= from_mm < to_mm");
    if (!tip.arcs.empty() && arc.from_mm < tip.arcs.back().to_mm) return a.Fail("overlaps the previous arc");
    tip.arcs.push_back(arc);
    return true;
  });
  return arcs_ok;
}

bool ParseBraid(const JsonNode& bo, const DeviceDesc& d, BraidDesc& b) {
  std::int64_t wires = 0;
  if (!bo.Number("from_mm", kAlong, b.from_mm) || !bo.Number("to_mm", kAlong, b.to_mm) ||
      !bo.Integer("wires", kBraidWires, wires) || !bo.Number("wire_width_mm", kBraidWire, b.wire_width_mm) ||
      !bo.Number("wire_thickness_mm", kBraidWire, b.wire_thickness_mm) ||
      !bo.Number("diameter_mm", kBraidDiameter, b.diameter_mm) || !bo.Number("angle_deg", kBraidAngle, b.angle_deg) ||
      !bo.Number("E_GPa", kBraidModulus, b.e_gpa, Need::Optional))
    return false;
  b.wires = static_cast<int>(wires);
  if (!(b.diameter_mm > d.inner_diameter_mm && b.diameter_mm < d.outer_diameter_mm))
    return bo.Fail("diameter_mm", "must lie in the wall (between inner_diameter_mm and outer_diameter_mm)");
  const Real a = b.angle_deg * kDeg, rr = 0.5 * b.diameter_mm;
  const Real area = b.wires * b.wire_width_mm * b.wire_thickness_mm;
  b.gj_N_mm2 = b.e_gpa * 1e3 * area * rr * rr * std::sin(a) * std::sin(a) * std::cos(a);
  return true;
}

bool ParseDevice(const JsonNode& o, DeviceDesc& d) {
  if (!o.ExpectObject() || !o.String("id", d.id) || !o.String("name", d.name) ||
      !o.Enum("kind", {{"guidewire", DeviceKind::Guidewire}, {"catheter", DeviceKind::Catheter},
                       {"guide_catheter", DeviceKind::GuideCatheter}, {"microcatheter", DeviceKind::Microcatheter},
                       {"balloon", DeviceKind::Balloon}, {"stent_delivery", DeviceKind::StentDelivery}},
              "kind", d.kind))
    return false;
  if (d.id.empty()) return o.Fail("id", "must not be empty");
  if (!o.Number("outer_diameter_mm", kOuterDiameter, d.outer_diameter_mm) ||
      !o.Number("inner_diameter_mm", kInnerDiameter, d.inner_diameter_mm) || !o.Number("length_mm", kLength, d.length_mm) ||
      !o.Number("friction", kFriction, d.friction) || !o.Bool("closed_tip", d.closed_tip) ||
      !o.Number("poisson", kPoisson, d.poisson, Need::Optional) ||
      !o.Number("density_kg_m3", kDensity, d.density_kg_m3, Need::Optional) ||
      !o.Number("axial_modulus_GPa", kAxialModulus, d.axial_modulus_gpa, Need::Optional) ||
      !o.String("source", d.source, Need::Optional) || !o.String("notes", d.notes, Need::Optional))
    return false;
  // geometry first: E-based sections need the diameters
  if (d.inner_diameter_mm >= d.outer_diameter_mm) return o.Fail("inner_diameter_mm", "must be < outer_diameter_mm");
  JsonNode secs;
  if (!o.Array("sections", secs, Need::Required, 1)) return false;
  for (size_t i = 0; i < secs.size(); ++i) {
    StiffnessSection s;
    if (!ParseSection(secs.At(i), d, s)) return false;
    d.sections.push_back(s);
  }
  JsonNode tip;
  if (!o.Object("tip", tip) || !ParseTip(tip, d.tip)) return false;
  const bool radiopaque_ok = Objects(o, "radiopaque", [&](const JsonNode& ro) {
    RadiopaqueSection s;
    if (!ro.Number("from_mm", kAlong, s.from_mm) || !ro.Number("to_mm", kAlong, s.to_mm) || !ro.String("material", s.material))
      return false;
    d.radiopaque.push_back(s);
    return true;
  });
  if (!radiopaque_ok) return false;
  const bool braid_ok = Objects(o, "braid", [&](const JsonNode& bo) {
    BraidDesc b;
    if (!ParseBraid(bo, d, b)) return false;
    d.braids.push_back(b);
    return true;
  });
  if (!braid_ok) return false;
  JsonNode balloon;
  if (!o.Object("balloon", balloon, Need::Optional)) return false;
  if (balloon.present() &&
      (!balloon.Number("diameter_mm", kBalloonDiameter, d.balloon_diameter_mm) ||
       !balloon.Number("length_mm", kBalloonLength, d.balloon_length_mm) ||
       !balloon.Number("from_mm", kAlong, d.balloon_from_mm, Need::Optional) ||
       !balloon.Number("nominal_atm", kNominal, d.nominal_atm, Need::Optional) ||
       !balloon.Number("rated_burst_atm", kBurst, d.rated_burst_atm, Need::Optional) ||
       !balloon.Number("compliance_mm_per_atm", kCompliance, d.compliance_mm_per_atm, Need::Optional)))
    return false;
  if (balloon.present() && !(d.rated_burst_atm > d.nominal_atm))
    return balloon.Fail("rated_burst_atm", "must be above nominal_atm");
  JsonNode stent;
  if (!o.Object("stent", stent, Need::Optional)) return false;
  if (stent.present()) {
    Real recoil = d.stent_recoil * 100, fs = 0, coverage = d.metal_coverage * 100;
    std::int64_t crowns = 0, strands = 0;
    if (!stent.Enum("type", {{"balloon_expandable", StentType::BalloonExpandable}, {"self_expanding", StentType::SelfExpanding},
                             {"flow_diverter", StentType::FlowDiverter}},
                    "stent type", d.stent_type) ||
        !stent.Number("diameter_mm", kStentDiameter, d.stent_diameter_mm) ||
        !stent.Number("length_mm", kStentLength, d.stent_length_mm) ||
        !stent.Number("from_mm", kAlong, d.stent_from_mm, Need::Optional) ||
        !stent.Number("recoil_pct", kPercent, recoil, Need::Optional) ||
        !stent.Number("foreshortening_pct", kForeshortening, fs, Need::Optional) ||
        !stent.Number("metal_coverage_pct", kCoverage, coverage, Need::Optional) ||
        !stent.Number("strut_mm", kStrut, d.strut_thickness_mm, Need::Optional) ||
        !stent.Integer("crowns", kCrowns, crowns, Need::Optional) ||
        !stent.Integer("strands", kStrands, strands, Need::Optional))
      return false;
    d.stent_recoil = recoil / 100;
    d.stent_foreshortening = fs / 100;
    d.metal_coverage = coverage / 100;
    d.stent_crowns = static_cast<int>(crowns);
    d.stent_strands = static_cast<int>(strands);
  }
  d.definition_json = o.raw().dump(2);
  return true;
}

// one device entry: read, then the semantic rules, both refusing in the reader's format
bool ReadDevice(JsonReader& r, const JsonNode& o, DeviceDesc& d) {
  if (!ParseDevice(o, d)) return false;
  const Status v = ValidateDevice(d, o.path());
  if (v.ok()) return true;
  // ValidateDevice says "$.path.field: reason"
  const std::string& m = v.error().message;
  const size_t colon = m.find(": ");
  return r.Fail(m.substr(0, colon), colon == std::string::npos ? "" : m.substr(colon + 2));
}

}  // namespace

Status ValidateDevice(const DeviceDesc& d, const std::string& where) {
  auto bad = [&](const std::string& field, const std::string& reason) -> Status {
    return MakeError(ErrorCode::Invalid, where + "." + field + ": " + reason);
  };
  if (d.id.empty()) return bad("id", "must not be empty");
  // the loader's ranges, with its messages, for a description built in code
  const std::pair<const char*, std::pair<const NumberSpec*, Real>> ranged[] = {
      {"outer_diameter_mm", {&kOuterDiameter, d.outer_diameter_mm}}, {"inner_diameter_mm", {&kInnerDiameter, d.inner_diameter_mm}},
      {"length_mm", {&kLength, d.length_mm}},                       {"friction", {&kFriction, d.friction}},
      {"poisson", {&kPoisson, d.poisson}},                           {"density_kg_m3", {&kDensity, d.density_kg_m3}},
      {"axial_modulus_GPa", {&kAxialModulus, d.axial_modulus_gpa}}};
  for (const auto& [field, spec_value] : ranged)
    if (!InRange(*spec_value.first, spec_value.second)) return bad(field, OutOfRange(*spec_value.first, spec_value.second));
  if (d.inner_diameter_mm >= d.outer_diameter_mm) return bad("inner_diameter_mm", "must be < outer_diameter_mm");
  const bool is_wire = d.kind == DeviceKind::Guidewire;
  if (is_wire && d.inner_diameter_mm != 0) return bad("inner_diameter_mm", "must be 0 for a guidewire");
  if (!is_wire && d.inner_diameter_mm <= 0) return bad("inner_diameter_mm", "must be > 0 for a catheter or delivery system");
  // a balloon or stent delivery system may be closed (on its own shaft) or ride over the wire
  const bool delivery = d.kind == DeviceKind::Balloon || d.kind == DeviceKind::StentDelivery;
  if (is_wire && !d.closed_tip) return bad("closed_tip", std::string("must be true for a ") + DeviceKindName(d.kind));
  if (!is_wire && !delivery && d.closed_tip)
    return bad("closed_tip", std::string("must be false for a ") + DeviceKindName(d.kind));
  // sections: sorted, contiguous, covering [0, length]
  if (d.sections.empty()) return bad("sections", "must not be empty");
  const Real tol = 1e-9;
  for (size_t i = 0; i < d.sections.size(); ++i) {
    const auto& s = d.sections[i];
    const std::string f = "sections[" + std::to_string(i) + "]";
    if (!(s.to_mm > s.from_mm)) return bad(f + ".to_mm", "must be > from_mm");
    if (!(s.ei_from_N_mm2 > 0 && s.ei_to_N_mm2 > 0)) return bad(f, "stiffness must be > 0");
    if (i == 0 && std::fabs(s.from_mm) > tol) return bad(f + ".from_mm", "the first section must start at the tip (0)");
    if (i > 0) {
      const Real prev = d.sections[i - 1].to_mm;
      if (s.from_mm > prev + tol) return bad(f + ".from_mm", "leaves a gap after " + std::to_string(prev) + " mm");
      if (s.from_mm < prev - tol) return bad(f + ".from_mm", "overlaps the previous section (ends at " + std::to_string(prev) + " mm)");
    }
  }
  if (std::fabs(d.sections.back().to_mm - d.length_mm) > 1e-6)
    return bad("sections", "cover 0.." + std::to_string(d.sections.back().to_mm) + " mm but length_mm is " +
                               std::to_string(d.length_mm));
  for (size_t i = 0; i < d.tip.arcs.size(); ++i)
    if (d.tip.arcs[i].to_mm > d.length_mm) return bad("tip.arcs[" + std::to_string(i) + "]", "extends beyond length_mm");
  for (size_t i = 0; i < d.radiopaque.size(); ++i) {
    const auto& s = d.radiopaque[i];
    if (!(s.from_mm >= 0 && s.to_mm > s.from_mm && s.to_mm <= d.length_mm))
      return bad("radiopaque[" + std::to_string(i) + "]", "needs 0 <= from_mm < to_mm <= length_mm");
  }
  for (size_t i = 0; i < d.braids.size(); ++i) {
    const auto& b = d.braids[i];
    const std::string f = "braid[" + std::to_string(i) + "]";
    if (d.kind == DeviceKind::Guidewire) return bad("braid", "a guidewire has no braid");
    if (!(b.from_mm >= 0 && b.to_mm > b.from_mm && b.to_mm <= d.length_mm))
      return bad(f, "needs 0 <= from_mm < to_mm <= length_mm");
    if (i > 0 && b.from_mm < d.braids[i - 1].to_mm) return bad(f + ".from_mm", "overlaps the previous braid");
  }
  const bool self_expanding = d.stent_type == StentType::SelfExpanding || d.stent_type == StentType::FlowDiverter;
  const bool has_balloon = d.kind == DeviceKind::Balloon || (d.kind == DeviceKind::StentDelivery && !self_expanding);
  if (has_balloon && !(d.balloon_diameter_mm > 0 && d.balloon_length_mm > 0))
    return bad("balloon", "a balloon or stent delivery system needs balloon.diameter_mm and balloon.length_mm > 0");
  if (d.balloon_diameter_mm > 0 && !(d.rated_burst_atm > d.nominal_atm))
    return bad("balloon.rated_burst_atm", "must be above nominal_atm");
  if ((d.kind == DeviceKind::StentDelivery) != (d.stent_type != StentType::None))
    return bad("stent", d.kind == DeviceKind::StentDelivery ? "a stent delivery system needs a stent {type, diameter_mm, length_mm}"
                                                            : "only a stent delivery system carries a stent");
  if (d.stent_type != StentType::None && d.stent_from_mm + d.stent_length_mm > d.length_mm)
    return bad("stent", "extends beyond length_mm");
  return Status(Ok{});
}

Result<std::vector<DeviceDesc>> ParseDeviceFile(const std::string& text, const std::string& file) {
  auto reader = JsonReader::Parse(text, file);
  if (!reader) return reader.error();
  JsonReader& r = reader.value();
  const JsonNode root = r.Root();
  std::vector<DeviceDesc> out;
  JsonNode list;
  if (root.IsObject() && root.Has("devices")) {
    if (!root.Array("devices", list)) return r.error();
    out.resize(list.size());
    for (size_t i = 0; i < list.size(); ++i) {
      out[i].file = file;
      if (!ReadDevice(r, list.At(i), out[i])) return r.error();
    }
  } else {
    out.resize(1);
    out[0].file = file;
    if (!ReadDevice(r, root, out[0])) return r.error();
  }
  return out;
}

Result<DeviceCatalog> LoadDeviceCatalog(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return MakeError(ErrorCode::NotFound, folder + ": no such folder");
  if (!fs::is_directory(folder, ec)) return MakeError(ErrorCode::NotFound, folder + ": is a file, not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  if (ec) return MakeError(ErrorCode::Io, folder + ": " + ec.message());
  std::sort(files.begin(), files.end());
  DeviceCatalog cat;
  for (const auto& f : files) {
    auto text = ReadContentFile(f);  // a folder named x.json is refused as a directory
    if (!text) return text.error();
    auto parsed = ParseDeviceFile(text.value(), f);
    if (!parsed.ok()) return parsed.error();
    for (auto& d : parsed.value()) {
      if (const DeviceDesc* other = cat.Find(d.id))
        return MakeError(ErrorCode::Invalid, f + ": device id '" + d.id + "' is already defined in " + other->file);
      cat.devices.push_back(std::move(d));
    }
  }
  std::sort(cat.devices.begin(), cat.devices.end(), [](const DeviceDesc& a, const DeviceDesc& b) { return a.id < b.id; });
  return cat;
}

// [SECTION] SI evaluation

namespace {
Real Smooth(Real t) { return t * t * (3 - 2 * t); }
Real Pow4(Real x) { return (x * x) * (x * x); }  // std::pow is a tenth of a step when layers slide
Real EIAtMm(const DeviceDesc& d, Real s_mm) {
  if (d.sections.empty()) return 0;
  s_mm = std::clamp(s_mm, 0.0, d.length_mm);
  // sections are few (<10): linear search, last section wins at the exact end
  const StiffnessSection* sec = &d.sections.back();
  for (const auto& s : d.sections)
    if (s_mm <= s.to_mm) {
      sec = &s;
      break;
    }
  if (sec->ei_from_N_mm2 == sec->ei_to_N_mm2 && sec->core_from_mm == sec->core_to_mm) return sec->ei_from_N_mm2;
  const Real t = Smooth(std::clamp((s_mm - sec->from_mm) / (sec->to_mm - sec->from_mm), 0.0, 1.0));
  if (sec->core_from_mm > 0) {
    // tapered core: diameter follows the smoothstep, EI = E pi d^4 / 64
    const Real dia = sec->core_from_mm + (sec->core_to_mm - sec->core_from_mm) * t;
    const Real e_scale = sec->ei_from_N_mm2 / Pow4(sec->core_from_mm);
    const Real e_scale_to = sec->ei_to_N_mm2 / Pow4(sec->core_to_mm);
    return (e_scale + (e_scale_to - e_scale) * t) * Pow4(dia);
  }
  return std::exp(std::log(sec->ei_from_N_mm2) + (std::log(sec->ei_to_N_mm2) - std::log(sec->ei_from_N_mm2)) * t);
}
Real AreaMm2(const DeviceDesc& d) {
  return kPi * 0.25 * (d.outer_diameter_mm * d.outer_diameter_mm - d.inner_diameter_mm * d.inner_diameter_mm);
}
}  // namespace

Real DeviceEI(const DeviceDesc& d, Real s) { return EIAtMm(d, s / kMm) * 1e-6; }  // N·mm² -> N·m²

Real DeviceBraidGJ(const DeviceDesc& d, Real s) {
  const Real mm = s / kMm;
  for (const BraidDesc& b : d.braids)
    if (mm >= b.from_mm && mm <= b.to_mm) return b.gj_N_mm2 * 1e-6;  // N·mm² -> N·m²
  return 0;
}

Real DeviceGJ(const DeviceDesc& d, Real s, Real ei) { return ei / (1.0 + d.poisson) + DeviceBraidGJ(d, s); }
Real DeviceGJ(const DeviceDesc& d, Real s) { return DeviceGJ(d, s, DeviceEI(d, s)); }

Real DeviceEA(const DeviceDesc& d, Real /*s*/) {
  // one axial modulus per device: the core or braid carries the axial load over the whole length
  Real e_gpa = d.axial_modulus_gpa;
  if (e_gpa <= 0) {
    Real ei_max = 0;
    for (const auto& s : d.sections) ei_max = std::max({ei_max, s.ei_from_N_mm2, s.ei_to_N_mm2});
    const Real od2 = d.outer_diameter_mm * d.outer_diameter_mm, id2 = d.inner_diameter_mm * d.inner_diameter_mm;
    const Real i_mm4 = kPi * (od2 * od2 - id2 * id2) / 64.0;
    e_gpa = ei_max / i_mm4 * 1e-3;
  }
  return e_gpa * 1e9 * AreaMm2(d) * 1e-6;
}

Real DeviceMassPerLength(const DeviceDesc& d) { return d.density_kg_m3 * AreaMm2(d) * 1e-6; }

void DeviceRestCurvature(const DeviceDesc& d, Real s, Real& k1, Real& k2) {
  k1 = k2 = 0;
  const Real s_mm = s / kMm;
  for (const auto& a : d.tip.arcs) {
    if (s_mm < a.from_mm || s_mm >= a.to_mm) continue;
    const Real kappa = a.angle_deg * kDeg / ((a.to_mm - a.from_mm) * kMm);
    k1 = kappa * std::cos(a.plane_deg * kDeg);
    k2 = kappa * std::sin(a.plane_deg * kDeg);
    return;
  }
}

void DeviceEIRange(const DeviceDesc& d, Real s0, Real s1, Real& ei_min, Real& ei_max) {
  ei_min = 1e300;
  ei_max = 0;
  const int n = 400;
  for (int i = 0; i <= n; ++i) {
    const Real e = DeviceEI(d, s0 + (s1 - s0) * i / n);
    ei_min = std::min(ei_min, e);
    ei_max = std::max(ei_max, e);
  }
}

}  // namespace sim
