// Device catalog: immutable descriptions of guidewires, catheters, microcatheters and balloon /
// stent delivery systems, as authored in content/devices/*.json (lengths in mm, stiffness in
// N·mm², angles in degrees, all measured along the device FROM THE DISTAL TIP). The rod model
// (rod.h) reads them through the SI evaluation functions at the bottom of this file.
// "Range" on a field is what a catalog file may hold (sim/src/device/device_catalog.cpp refuses
// the rest with the file, JSON path, value and range); generous around DOMAIN.md §2. Distances
// along the device (from_mm, to_mm) are 0..5000 mm and within length_mm.
//
// [SECTION] DeviceDesc   [SECTION] catalog loading   [SECTION] SI evaluation
#pragma once

#include <string>
#include <vector>

#include "sim/status.h"
#include "sim/types.h"

namespace sim {

// [SECTION] DeviceDesc

enum class DeviceKind { Guidewire, Catheter, GuideCatheter, Microcatheter, Balloon, StentDelivery };

/// What a stent delivery system carries: a balloon-expandable stent (crimped on its balloon), a
/// self-expanding stent or a flow diverter (held in a sheath that is pulled back).
enum class StentType { None, BalloonExpandable, SelfExpanding, FlowDiverter };
/// "", "balloon_expandable", "self_expanding", "flow_diverter".
const char* StentTypeName(StentType type);

/// "guidewire", "catheter", "guide_catheter", "microcatheter", "balloon", "stent_delivery".
const char* DeviceKindName(DeviceKind kind);

/// One stiffness section [from_mm, to_mm] measured from the distal tip. EI varies smoothly from
/// ei_from to ei_to (log-space smoothstep, so tapers join their neighbours with zero slope).
struct StiffnessSection {
  Real from_mm = 0;             ///< start, from the distal tip (unit: mm)
  Real to_mm = 0;               ///< end, from the distal tip (unit: mm), > from_mm
  Real ei_from_N_mm2 = 0;       ///< bending stiffness at from_mm (unit: N·mm²), authored range 1e-6..1e7
  Real ei_to_N_mm2 = 0;         ///< bending stiffness at to_mm (unit: N·mm²), authored range 1e-6..1e7
  /// Young's modulus when authored as E + diameters, else 0 (unit: GPa), range 0.001..1000
  Real e_gpa = 0;
  /// core diameter at from_mm when authored as E + core (unit: mm), else 0; range 0.01..10, <= outer
  Real core_from_mm = 0;
  Real core_to_mm = 0;          ///< core diameter at to_mm (unit: mm)
  bool operator==(const StiffnessSection&) const = default;
};

/// A circular arc of the rest shape: the device turns by angle_deg between from_mm and to_mm
/// (from the tip), curving toward direction plane_deg in its material frame (0 = toward m1).
struct TipArc {
  Real from_mm = 0;      ///< unit: mm from the distal tip
  Real to_mm = 0;        ///< unit: mm from the distal tip, > from_mm
  Real angle_deg = 0;    ///< total turning over the arc (unit: deg), range -720..720
  Real plane_deg = 0;    ///< direction of curving in the material frame (unit: deg), range -360..360
  bool operator==(const TipArc&) const = default;
};

enum class TipShapeKind { Straight, J, Angled, Curve };

/// Rest shape of the distal part. `arcs` is always filled (the loader expands J / angled / named
/// curves into arcs), so the rod model only reads `arcs`.
struct TipShape {
  TipShapeKind kind = TipShapeKind::Straight;
  Real j_radius_mm = 0;        ///< J: bend radius (unit: mm), range 0.1..50
  Real j_arc_deg = 180;        ///< J: how far the J turns (unit: deg), range (0, 360]
  Real angle_deg = 0;          ///< Angled: tip angle (unit: deg), range (0, 180)
  Real angle_length_mm = 0;    ///< Angled: length of the straight tip beyond the bend (unit: mm), range 0..100
  std::string curve;           ///< Curve: "JL4", "JR4", "EBU3.5", "SIM2", "BER", "VERT", "MPA"
  std::vector<TipArc> arcs;    ///< expanded rest curvature, sorted by from_mm, non-overlapping
  bool operator==(const TipShape&) const = default;
};

/// A radiopaque band or coil [from_mm, to_mm] from the distal tip.
struct RadiopaqueSection {
  Real from_mm = 0;
  Real to_mm = 0;
  std::string material;  ///< "platinum", "tungsten", "gold", ...
  bool operator==(const RadiopaqueSection&) const = default;
};

/// Metal braid in a catheter wall, for torque transmission: `wires` flat wires (both senses
/// together) on helices at `angle_deg` to the axis over [from_mm, to_mm] from the distal tip.
/// Its torsional stiffness adds to the polymer wall's (GJ = EI / (1 + nu)); its bending share is
/// taken to be in the sections' effective E.
struct BraidDesc {
  Real from_mm = 0;
  Real to_mm = 0;
  int wires = 0;              ///< range 2..64, whole
  Real wire_width_mm = 0;     ///< range 0.005..1 mm
  Real wire_thickness_mm = 0; ///< range 0.005..1 mm
  Real diameter_mm = 0;       ///< mean braid diameter (unit: mm), range 0.1..10, inside the wall
  Real angle_deg = 45;        ///< helix angle to the catheter axis, range (0, 90) deg
  Real e_gpa = 193;           ///< wire modulus (304 stainless steel), range 1..1000 GPa
  /// Derived: GJ of the braid (unit: N·mm²). A wire at helix angle a on radius r of a tube
  /// twisted at rate tau stretches by r tau sin(a) cos(a) (the shear strain r tau resolved on
  /// the wire's direction); its axial force E A eps has the moment arm r sin(a) about the axis, so
  /// GJ = E A_wires r^2 sin^2(a) cos(a) (wires bonded in the wall, none buckling or scissoring).
  Real gj_N_mm2 = 0;
  bool operator==(const BraidDesc&) const = default;
};

/// Immutable definition of one device.
struct DeviceDesc {
  std::string id;                  ///< unique catalog id, e.g. "wire-035-j-hydro"
  std::string name;                ///< display name
  DeviceKind kind = DeviceKind::Guidewire;
  Real outer_diameter_mm = 0;      ///< unit: mm, range 0.1..10 (a 0.010" wire to a 30 F sheath)
  Real inner_diameter_mm = 0;      ///< lumen (unit: mm); 0 for wires, < outer; range [0, 10)
  Real length_mm = 0;              ///< working length (unit: mm), range 10..5000
  std::vector<StiffnessSection> sections;  ///< cover [0, length_mm] without gaps, sorted
  Real poisson = 0.33;             ///< for GJ = EI / (1 + nu) of a round section, range (-1, 0.5)
  std::vector<BraidDesc> braids;   ///< catheter wall braid (adds torsional stiffness), may be empty
  Real axial_modulus_gpa = 0;      ///< E for EA; 0 = derived from the stiffest section; range 0..1000 GPa
  Real density_kg_m3 = 6450;       ///< mass per volume of the wall / wire (unit: kg/m³), range 500..25000
  TipShape tip;
  Real friction = 0.1;             ///< Coulomb coefficient against the vessel wall, range [0, 1]
  std::vector<RadiopaqueSection> radiopaque;
  bool closed_tip = true;          ///< balloons, stents and wires closed; catheters open
  Real balloon_diameter_mm = 0;    ///< balloon / stent nominal diameter (unit: mm), else 0; range 0.5..40
  Real balloon_length_mm = 0;      ///< balloon / stent length (unit: mm), else 0; range 2..300
  Real balloon_from_mm = 0;        ///< distance of the balloon's distal end from the tip (unit: mm)
  /// Compliance chart (DOMAIN.md §7): the balloon reaches balloon_diameter_mm at nominal_atm and
  /// grows linearly by compliance_mm_per_atm above it (shrinks below it), up to the rated burst
  /// pressure rated_burst_atm. Ranges: nominal 1..30 atm, rated burst > nominal and <= 40 atm,
  /// compliance 0..0.5 mm/atm. Defaults (semi-compliant, DOMAIN.md §4/§7 GK): 8 / 14 atm, 0.056 mm/atm.
  Real nominal_atm = 8;
  Real rated_burst_atm = 14;
  Real compliance_mm_per_atm = 0.056;
  /// The stent of a stent delivery system ("stent" in the catalog; StentType::None otherwise).
  StentType stent_type = StentType::None;
  Real stent_diameter_mm = 0;      ///< nominal (unconstrained) diameter (unit: mm), range 1..40
  Real stent_length_mm = 0;        ///< crimped length (unit: mm), range 4..150
  Real stent_from_mm = 0;          ///< distance of the stent's distal end from the tip (unit: mm)
  Real stent_recoil = 0.05;        ///< acute diameter recoil after deflation, fraction (range 0..0.5; CoCr 5 %, [89])
  Real stent_foreshortening = 0;   ///< length lost at nominal diameter, fraction (range 0..0.6; Wallstent ~0.3, [65])
  int stent_crowns = 0;            ///< strut pattern: crowns (zig-zag peaks) per ring, 0 for a braid; range 0..32
  int stent_strands = 0;           ///< braided: wire strands (flow diverters 48, [67]), 0 for laser cut; range 0..128
  Real strut_thickness_mm = 0.08;  ///< strut / wire thickness (unit: mm), range 0.01..0.3 (Xience 0.081, [95])
  Real metal_coverage = 0.15;      ///< fraction of the wall covered by metal (range 0.01..0.6; FD 0.30-0.35, §7)
  std::string source;              ///< where the numbers come from (DOMAIN.md tags)
  std::string notes;
  std::string file;                ///< file the entry was loaded from
  std::string definition_json;     ///< the authored entry, pretty printed (for `devices show`)
};

// [SECTION] catalog loading

/// All devices of a folder, sorted by id.
struct DeviceCatalog {
  std::vector<DeviceDesc> devices;
  /// nullptr when the id is unknown.
  const DeviceDesc* Find(const std::string& id) const;
};

/// Parses one file's text: either one device object or {"devices": [ ... ]}. `file` names the
/// source in error messages: "file: $.devices[2].sections[1].to_mm: reason" (sim/json_reader.h).
[[nodiscard]] Result<std::vector<DeviceDesc>> ParseDeviceFile(const std::string& text, const std::string& file);
/// Loads every *.json in `folder` (sorted by file name); duplicate ids are an error.
[[nodiscard]] Result<DeviceCatalog> LoadDeviceCatalog(const std::string& folder);
/// Checks the semantic rules (diameters, coverage, kinds); ParseDeviceFile calls it.
[[nodiscard]] Status ValidateDevice(const DeviceDesc& d, const std::string& where);
/// Expands a named catheter curve (case-insensitive) into arcs; false if unknown.
bool NamedCurveArcs(const std::string& curve, std::vector<TipArc>& arcs);

// [SECTION] SI evaluation (s = arc length from the distal tip, unit: m)

/// Bending stiffness at s (unit: N·m²); clamps s to [0, length].
Real DeviceEI(const DeviceDesc& d, Real s);
/// Torsional stiffness GJ = EI / (1 + nu), plus a braid's where there is one (unit: N·m²).
Real DeviceGJ(const DeviceDesc& d, Real s);
/// The same, with the section's EI (DeviceEI(d, s)) already at hand.
Real DeviceGJ(const DeviceDesc& d, Real s, Real ei);
/// The braid's share of GJ at s (unit: N·m²), 0 outside a braid.
Real DeviceBraidGJ(const DeviceDesc& d, Real s);
/// Axial stiffness EA (unit: N).
Real DeviceEA(const DeviceDesc& d, Real s);
/// Mass per length (unit: kg/m).
Real DeviceMassPerLength(const DeviceDesc& d);
/// Rest curvature at s in the material frame (unit: 1/m): curving toward k1*m1 + k2*m2.
void DeviceRestCurvature(const DeviceDesc& d, Real s, Real& k1, Real& k2);
/// Min and max EI over [s0, s1] (unit: N·m²), sampled finely.
void DeviceEIRange(const DeviceDesc& d, Real s0, Real s1, Real& ei_min, Real& ei_max);

}  // namespace sim
