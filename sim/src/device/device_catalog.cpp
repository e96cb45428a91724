// Device catalog loader and SI evaluation of a DeviceDesc.
//
// File format (content/devices/*.json): one device object, or {"devices": [ ... ]}. Every error
// names the file, the JSON path ("$.devices[3].sections[1].to_mm") and the reason. Numbers are
// authored in mm / N·mm² / GPa / deg, measured along the device from the distal tip.
//
// Stiffness sections: {"from_mm", "to_mm"} plus one of
//   "ei_N_mm2": x | [x_from, x_to]                     bending stiffness directly
//   "E_GPa": e | [e_from, e_to], "core_diameter_mm": d | [d_from, d_to]   solid core wire
//   "E_GPa": e | [e_from, e_to]                         tube with the device's outer/inner diameter
// Values between from and to follow a smoothstep (log space for EI), so tapers start and end with
// zero slope and a catalog of piecewise sections gives a C1 stiffness profile.
//
// [SECTION] JSON reader   [SECTION] named curves   [SECTION] parse + validate   [SECTION] SI evaluation
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sim/device.h"
#include "text_file.h"

namespace sim {

using json = nlohmann::json;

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

const DeviceDesc* DeviceCatalog::Find(const std::string& id) const {
  for (const auto& d : devices)
    if (d.id == id) return &d;
  return nullptr;
}

namespace {

// [SECTION] JSON reader: typed access that records the first error with its path

struct Reader {
  std::string file;
  std::string error;

  bool Fail(const std::string& path, const std::string& reason) {
    if (error.empty()) error = file + ": " + path + ": " + reason;
    return false;
  }
  bool Number(const json& o, const char* key, const std::string& path, Real& out, bool required) {
    if (!o.contains(key)) return required ? Fail(path + "." + key, "missing required field") : true;
    const json& v = o[key];
    if (!v.is_number()) return Fail(path + "." + key, "must be a number");
    out = v.get<double>();
    if (!std::isfinite(out)) return Fail(path + "." + key, "must be finite");
    return true;
  }
  // a number or a [from, to] pair
  bool Pair(const json& o, const char* key, const std::string& path, Real& a, Real& b) {
    const json& v = o[key];
    if (v.is_number()) {
      a = b = v.get<double>();
      return true;
    }
    if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number()) {
      a = v[0].get<double>();
      b = v[1].get<double>();
      return true;
    }
    return Fail(path + "." + key, "must be a number or a [from, to] pair of numbers");
  }
  bool String(const json& o, const char* key, const std::string& path, std::string& out, bool required) {
    if (!o.contains(key)) return required ? Fail(path + "." + key, "missing required field") : true;
    if (!o[key].is_string()) return Fail(path + "." + key, "must be a string");
    out = o[key].get<std::string>();
    return true;
  }
  // an optional array of objects: `each(element, its path)` for each; false at the first bad one
  template <class F>
  bool Objects(const json& o, const char* key, const std::string& path, F&& each) {
    if (!o.contains(key)) return true;
    const json& a = o[key];
    if (!a.is_array()) return Fail(path + "." + key, "must be an array");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string p = path + "." + key + "[" + std::to_string(i) + "]";
      if (!a[i].is_object()) return Fail(p, "must be an object");
      if (!each(a[i], p)) return false;
    }
    return true;
  }
  bool Bool(const json& o, const char* key, const std::string& path, bool& out, bool required) {
    if (!o.contains(key)) return required ? Fail(path + "." + key, "missing required field") : true;
    if (!o[key].is_boolean()) return Fail(path + "." + key, "must be true or false");
    out = o[key].get<bool>();
    return true;
  }
};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ParseKind(const std::string& s, DeviceKind& k) {
  static const std::pair<const char*, DeviceKind> kinds[] = {
      {"guidewire", DeviceKind::Guidewire},         {"catheter", DeviceKind::Catheter},
      {"guide_catheter", DeviceKind::GuideCatheter}, {"microcatheter", DeviceKind::Microcatheter},
      {"balloon", DeviceKind::Balloon},             {"stent_delivery", DeviceKind::StentDelivery}};
  for (const auto& [name, kind] : kinds)
    if (s == name) {
      k = kind;
      return true;
    }
  return false;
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

bool ParseSection(Reader& r, const json& s, const std::string& path, const DeviceDesc& d, StiffnessSection& out) {
  if (!s.is_object()) return r.Fail(path, "must be an object");
  if (!r.Number(s, "from_mm", path, out.from_mm, true) || !r.Number(s, "to_mm", path, out.to_mm, true)) return false;
  const bool has_ei = s.contains("ei_N_mm2"), has_e = s.contains("E_GPa");
  if (has_ei == has_e) return r.Fail(path, "needs exactly one of ei_N_mm2 or E_GPa");
  if (has_ei) {
    if (!r.Pair(s, "ei_N_mm2", path, out.ei_from_N_mm2, out.ei_to_N_mm2)) return false;
    if (!(out.ei_from_N_mm2 > 0) || !(out.ei_to_N_mm2 > 0)) return r.Fail(path + ".ei_N_mm2", "must be > 0");
    return true;
  }
  Real e0 = 0, e1 = 0;
  if (!r.Pair(s, "E_GPa", path, e0, e1)) return false;
  if (!(e0 > 0) || !(e1 > 0)) return r.Fail(path + ".E_GPa", "must be > 0");
  out.e_gpa = e0;
  // EI = E pi (D^4 - d^4) / 64; E in GPa = 1e3 N/mm²
  auto ei = [](Real e_gpa, Real od, Real id) { return e_gpa * 1e3 * kPi * (std::pow(od, 4) - std::pow(id, 4)) / 64.0; };
  if (s.contains("core_diameter_mm")) {
    if (!r.Pair(s, "core_diameter_mm", path, out.core_from_mm, out.core_to_mm)) return false;
    if (!(out.core_from_mm > 0) || !(out.core_to_mm > 0)) return r.Fail(path + ".core_diameter_mm", "must be > 0");
    if (out.core_from_mm > d.outer_diameter_mm || out.core_to_mm > d.outer_diameter_mm)
      return r.Fail(path + ".core_diameter_mm", "must not exceed outer_diameter_mm");
    out.ei_from_N_mm2 = ei(e0, out.core_from_mm, 0);
    out.ei_to_N_mm2 = ei(e1, out.core_to_mm, 0);
  } else {
    out.ei_from_N_mm2 = ei(e0, d.outer_diameter_mm, d.inner_diameter_mm);
    out.ei_to_N_mm2 = ei(e1, d.outer_diameter_mm, d.inner_diameter_mm);
  }
  return true;
}

bool ParseTip(Reader& r, const json& t, const std::string& path, TipShape& tip) {
  if (!t.is_object()) return r.Fail(path, "must be an object");
  std::string shape;
  if (!r.String(t, "shape", path, shape, true)) return false;
  if (shape == "straight") {
    tip.kind = TipShapeKind::Straight;
  } else if (shape == "j") {
    tip.kind = TipShapeKind::J;
    if (!r.Number(t, "radius_mm", path, tip.j_radius_mm, true) || !r.Number(t, "arc_deg", path, tip.j_arc_deg, false))
      return false;
    if (!(tip.j_radius_mm > 0)) return r.Fail(path + ".radius_mm", "must be > 0");
    if (!(tip.j_arc_deg > 0 && tip.j_arc_deg <= 360)) return r.Fail(path + ".arc_deg", "must be in (0, 360]");
    tip.arcs.push_back(TipArc{0, tip.j_radius_mm * tip.j_arc_deg * kDeg, tip.j_arc_deg, 0});
  } else if (shape == "angled") {
    tip.kind = TipShapeKind::Angled;
    if (!r.Number(t, "angle_deg", path, tip.angle_deg, true) || !r.Number(t, "length_mm", path, tip.angle_length_mm, true))
      return false;
    if (!(tip.angle_deg > 0 && tip.angle_deg < 180)) return r.Fail(path + ".angle_deg", "must be in (0, 180)");
    if (!(tip.angle_length_mm >= 0)) return r.Fail(path + ".length_mm", "must be >= 0");
    // the bend itself is a short arc (2 mm, GK) so the rest curvature stays finite
    tip.arcs.push_back(TipArc{tip.angle_length_mm, tip.angle_length_mm + 2.0, tip.angle_deg, 0});
  } else if (shape == "curve") {
    tip.kind = TipShapeKind::Curve;
    if (!r.String(t, "curve", path, tip.curve, true)) return false;
    if (!NamedCurveArcs(tip.curve, tip.arcs))
      return r.Fail(path + ".curve", "unknown curve '" + tip.curve + "' (JL3.5, JL4, JL5, JL4-guide, JR4, EBU3.5, SIM2, BER, VERT, MPA)");
  } else {
    return r.Fail(path + ".shape", "unknown shape '" + shape + "' (straight, j, angled, curve)");
  }
  // explicit arcs replace the expanded ones (custom shapes)
  if (t.contains("arcs")) tip.arcs.clear();
  const bool arcs_ok = r.Objects(t, "arcs", path, [&](const json& a, const std::string& p) {
    TipArc arc;
    if (!r.Number(a, "from_mm", p, arc.from_mm, true) || !r.Number(a, "to_mm", p, arc.to_mm, true) ||
        !r.Number(a, "angle_deg", p, arc.angle_deg, true) || !r.Number(a, "plane_deg", p, arc.plane_deg, false))
      return false;
    tip.arcs.push_back(arc);
    return true;
  });
  if (!arcs_ok) return false;
  for (size_t i = 0; i < tip.arcs.size(); ++i) {
    const std::string p = path + ".arcs[" + std::to_string(i) + "]";
    if (!(tip.arcs[i].from_mm >= 0) || !(tip.arcs[i].to_mm > tip.arcs[i].from_mm))
      return r.Fail(p, "needs 0 <= from_mm < to_mm");
    if (i > 0 && tip.arcs[i].from_mm < tip.arcs[i - 1].to_mm) return r.Fail(p, "overlaps the previous arc");
  }
  return true;
}

bool ParseDevice(Reader& r, const json& o, const std::string& path, DeviceDesc& d) {
  if (!o.is_object()) return r.Fail(path, "a device must be a JSON object");
  std::string kind;
  if (!r.String(o, "id", path, d.id, true) || !r.String(o, "name", path, d.name, true) ||
      !r.String(o, "kind", path, kind, true))
    return false;
  if (d.id.empty()) return r.Fail(path + ".id", "must not be empty");
  if (!ParseKind(kind, d.kind))
    return r.Fail(path + ".kind",
                  "unknown kind '" + kind + "' (guidewire, catheter, guide_catheter, microcatheter, balloon, stent_delivery)");
  if (!r.Number(o, "outer_diameter_mm", path, d.outer_diameter_mm, true) ||
      !r.Number(o, "inner_diameter_mm", path, d.inner_diameter_mm, true) ||
      !r.Number(o, "length_mm", path, d.length_mm, true) || !r.Number(o, "friction", path, d.friction, true) ||
      !r.Bool(o, "closed_tip", path, d.closed_tip, true) || !r.Number(o, "poisson", path, d.poisson, false) ||
      !r.Number(o, "density_kg_m3", path, d.density_kg_m3, false) ||
      !r.Number(o, "axial_modulus_GPa", path, d.axial_modulus_gpa, false) ||
      !r.String(o, "source", path, d.source, false) || !r.String(o, "notes", path, d.notes, false))
    return false;
  // geometry first: E-based sections need the diameters
  if (!(d.outer_diameter_mm > 0)) return r.Fail(path + ".outer_diameter_mm", "must be > 0");
  if (d.inner_diameter_mm < 0) return r.Fail(path + ".inner_diameter_mm", "must be >= 0");
  if (d.inner_diameter_mm >= d.outer_diameter_mm) return r.Fail(path + ".inner_diameter_mm", "must be < outer_diameter_mm");
  if (!(d.length_mm > 0)) return r.Fail(path + ".length_mm", "must be > 0");
  if (!o.contains("sections")) return r.Fail(path + ".sections", "missing required field");
  const json& secs = o["sections"];
  if (!secs.is_array() || secs.empty()) return r.Fail(path + ".sections", "must be a non-empty array");
  for (size_t i = 0; i < secs.size(); ++i) {
    StiffnessSection s;
    if (!ParseSection(r, secs[i], path + ".sections[" + std::to_string(i) + "]", d, s)) return false;
    d.sections.push_back(s);
  }
  if (!o.contains("tip")) return r.Fail(path + ".tip", "missing required field");
  if (!ParseTip(r, o["tip"], path + ".tip", d.tip)) return false;
  const bool radiopaque_ok = r.Objects(o, "radiopaque", path, [&](const json& ro, const std::string& p) {
    RadiopaqueSection s;
    if (!r.Number(ro, "from_mm", p, s.from_mm, true) || !r.Number(ro, "to_mm", p, s.to_mm, true) ||
        !r.String(ro, "material", p, s.material, true))
      return false;
    d.radiopaque.push_back(s);
    return true;
  });
  if (!radiopaque_ok) return false;
  const bool braid_ok = r.Objects(o, "braid", path, [&](const json& bo, const std::string& p) {
    BraidDesc b;
    Real wires = 0;
    if (!r.Number(bo, "from_mm", p, b.from_mm, true) || !r.Number(bo, "to_mm", p, b.to_mm, true) ||
        !r.Number(bo, "wires", p, wires, true) || !r.Number(bo, "wire_width_mm", p, b.wire_width_mm, true) ||
        !r.Number(bo, "wire_thickness_mm", p, b.wire_thickness_mm, true) ||
        !r.Number(bo, "diameter_mm", p, b.diameter_mm, true) || !r.Number(bo, "angle_deg", p, b.angle_deg, true) ||
        !r.Number(bo, "E_GPa", p, b.e_gpa, false))
      return false;
    if (!(wires >= 2 && wires <= 64 && wires == std::floor(wires))) return r.Fail(p + ".wires", "must be a whole number in [2, 64]");
    b.wires = static_cast<int>(wires);
    if (!(b.wire_width_mm > 0)) return r.Fail(p + ".wire_width_mm", "must be > 0");
    if (!(b.wire_thickness_mm > 0)) return r.Fail(p + ".wire_thickness_mm", "must be > 0");
    if (!(b.angle_deg > 0 && b.angle_deg < 90)) return r.Fail(p + ".angle_deg", "must be in (0, 90)");
    if (!(b.e_gpa > 0)) return r.Fail(p + ".E_GPa", "must be > 0");
    if (!(b.diameter_mm > d.inner_diameter_mm && b.diameter_mm < d.outer_diameter_mm))
      return r.Fail(p + ".diameter_mm", "must lie in the wall (between inner_diameter_mm and outer_diameter_mm)");
    const Real a = b.angle_deg * kDeg, rr = 0.5 * b.diameter_mm;
    const Real area = b.wires * b.wire_width_mm * b.wire_thickness_mm;
    b.gj_N_mm2 = b.e_gpa * 1e3 * area * rr * rr * std::sin(a) * std::sin(a) * std::cos(a);
    d.braids.push_back(b);
    return true;
  });
  if (!braid_ok) return false;
  if (o.contains("balloon")) {
    const json& b = o["balloon"];
    const std::string p = path + ".balloon";
    if (!b.is_object()) return r.Fail(p, "must be an object");
    if (!r.Number(b, "diameter_mm", p, d.balloon_diameter_mm, true) || !r.Number(b, "length_mm", p, d.balloon_length_mm, true) ||
        !r.Number(b, "from_mm", p, d.balloon_from_mm, false))
      return false;
  }
  d.definition_json = o.dump(2);
  const Status v = ValidateDevice(d, r.file + ": " + path);
  if (!v.ok()) {
    if (r.error.empty()) r.error = v.error().message;
    return false;
  }
  return true;
}

}  // namespace

Status ValidateDevice(const DeviceDesc& d, const std::string& where) {
  auto bad = [&](const std::string& field, const std::string& reason) -> Status {
    return MakeError(ErrorCode::Invalid, where + "." + field + ": " + reason);
  };
  if (d.id.empty()) return bad("id", "must not be empty");
  if (!(d.outer_diameter_mm > 0)) return bad("outer_diameter_mm", "must be > 0");
  if (d.inner_diameter_mm < 0) return bad("inner_diameter_mm", "must be >= 0");
  if (d.inner_diameter_mm >= d.outer_diameter_mm) return bad("inner_diameter_mm", "must be < outer_diameter_mm");
  if (!(d.length_mm > 0)) return bad("length_mm", "must be > 0");
  const bool is_wire = d.kind == DeviceKind::Guidewire;
  if (is_wire && d.inner_diameter_mm != 0) return bad("inner_diameter_mm", "must be 0 for a guidewire");
  if (!is_wire && d.inner_diameter_mm <= 0) return bad("inner_diameter_mm", "must be > 0 for a catheter or delivery system");
  const bool must_close = is_wire || d.kind == DeviceKind::Balloon || d.kind == DeviceKind::StentDelivery;
  if (must_close && !d.closed_tip) return bad("closed_tip", std::string("must be true for a ") + DeviceKindName(d.kind));
  if (!must_close && d.closed_tip) return bad("closed_tip", std::string("must be false for a ") + DeviceKindName(d.kind));
  if (!(d.friction >= 0 && d.friction <= 1)) return bad("friction", "must be in [0, 1]");
  if (!(d.poisson > -1 && d.poisson < 0.5)) return bad("poisson", "must be in (-1, 0.5)");
  if (!(d.density_kg_m3 > 0)) return bad("density_kg_m3", "must be > 0");
  if (d.axial_modulus_gpa < 0) return bad("axial_modulus_GPa", "must be >= 0");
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
  const bool has_balloon = d.kind == DeviceKind::Balloon || d.kind == DeviceKind::StentDelivery;
  if (has_balloon && !(d.balloon_diameter_mm > 0 && d.balloon_length_mm > 0))
    return bad("balloon", "a balloon or stent delivery system needs balloon.diameter_mm and balloon.length_mm > 0");
  return Status(Ok{});
}

Result<std::vector<DeviceDesc>> ParseDeviceFile(const std::string& text, const std::string& file) {
  auto parsed = ParseJsonText(text, file);
  if (!parsed) return parsed.error();
  const json& root = parsed.value();
  Reader r{file, {}};
  std::vector<DeviceDesc> out;
  if (root.is_object() && root.contains("devices")) {
    const json& arr = root["devices"];
    if (!arr.is_array()) return MakeError(ErrorCode::Invalid, file + ": $.devices: must be an array");
    for (size_t i = 0; i < arr.size(); ++i) {
      DeviceDesc d;
      d.file = file;
      if (!ParseDevice(r, arr[i], "$.devices[" + std::to_string(i) + "]", d)) return MakeError(ErrorCode::Invalid, r.error);
      out.push_back(std::move(d));
    }
  } else {
    DeviceDesc d;
    d.file = file;
    if (!ParseDevice(r, root, "$", d)) return MakeError(ErrorCode::Invalid, r.error);
    out.push_back(std::move(d));
  }
  return out;
}

Result<DeviceCatalog> LoadDeviceCatalog(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return MakeError(ErrorCode::NotFound, folder + ": not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  if (ec) return MakeError(ErrorCode::Io, folder + ": " + ec.message());
  std::sort(files.begin(), files.end());
  DeviceCatalog cat;
  for (const auto& f : files) {
    auto text = ReadTextFile(f);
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
