// Vessel tree description: what content files and generators write, what the anatomy compiler
// reads. Lengths here are in millimetres, as authored (suffix _mm); the compiled Anatomy
// (anatomy.h) is in SI. Keeping the authored form in mm makes the JSON round trip exact.
// "Range" on a field is what an anatomy file may hold (sim/src/anatomy/json_io.cpp refuses the
// rest with the file, JSON path, value and range); generous around DOMAIN.md §1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/types.h"

namespace sim {

/// One centreline point of a segment: position and lumen radius (unit: mm).
struct CenterlinePoint {
  Vec3 p_mm;           ///< range per coordinate -1e6..1e6 mm (finite distances; any point count)
  Real radius_mm = 0;  ///< range 0.1..25 mm (a 0.2 mm branch to an aneurysmal aorta)
  bool operator==(const CenterlinePoint&) const = default;
};

/// A named vessel segment: a centreline polyline from proximal to distal.
struct SegmentDesc {
  std::string name;    ///< unique standard name, e.g. "LAD proximal"
  std::string parent;  ///< parent segment name; "" for the root (the femoral puncture)
  /// Optional name of a segment the distal end merges into, closing a loop (ACom, PCom). Its last
  /// point lies inside that segment's lumen. "" for a free end.
  std::string joins;
  std::string region;  ///< grouping for display and the jigsaw: "access", "aorta", "coronary", "neuro"
  /// Points proximal to distal, at least 2. points[0] lies on or inside the parent's lumen.
  std::vector<CenterlinePoint> points;
  /// sustained normal tip force that perforates the wall (unit: N), range 0.01..1000
  Real rupture_force_N = 1.0;
  /// tip force above which a WallForceWarning is raised (unit: N), range 0.01..1000, <= rupture
  Real warning_force_N = 0.5;
  Real flow_share = 1.0;       ///< fraction of the parent's flow that enters this segment, range (0, 1]
  Real mean_velocity_m_s = 0.1;  ///< mean blood velocity at rest (unit: m/s), range 0..5
  bool operator==(const SegmentDesc&) const = default;
};

enum class LesionKind { Stenosis, Occlusion, Aneurysm };

/// A lesion on one segment. Fields a kind does not use are read as 0. Angles are about the segment's centreline, measured from its
/// reference normal (the parallel-transported frame of SegmentFrame()).
struct LesionDesc {
  std::string id;       ///< unique within the tree, e.g. "lad_prox_70"
  LesionKind kind = LesionKind::Stenosis;
  std::string segment;  ///< segment name
  Real position = 0.5;  ///< lesion centre as a fraction of the segment's arc length, range [0, 1]
  Real length_mm = 10;  ///< stenosis / occlusion length (unit: mm), range 0.1..500, < the segment's length
  Real percent_diameter = 50;  ///< stenosis: lumen diameter reduction in %, range (0, 100); occlusion: 100
  Real eccentricity = 0;  ///< 0 concentric .. 1 plaque wholly on one side (stenosis only), range [0, 1]
  Real angle_deg = 0;     ///< side of an eccentric plaque, or the aneurysm's direction (unit: deg), range -360..360
  Real neck_mm = 0;       ///< aneurysm neck width (unit: mm), range 0.5..30, <= dome
  Real dome_mm = 0;       ///< aneurysm dome diameter (unit: mm), range 1..50 (giant aneurysms reach 25+)
  bool operator==(const LesionDesc&) const = default;
};

/// A named set of lesions that exercises select ("pci_standard:lad_prox_70").
struct LesionPreset {
  std::string name;
  std::string description;
  std::vector<LesionDesc> lesions;
  bool operator==(const LesionPreset&) const = default;
};

/// The wall mesh an imported anatomy's file references (docs/import.md): the contact and lumen
/// queries use it instead of the tree's analytic lumen (Anatomy::Build reads it).
struct WallRef {
  /// As written in the file: a path relative to the anatomy file's folder (or absolute), or
  /// "shared:real/..." for a file of the shared data folder ($IRSIM_SHARED_DATA, else a
  /// `shared/data` folder above the anatomy file or the working folder).
  std::string file;
  std::string frame = "lps";  ///< the wall file's axes: lps, ras, or an irsim-transform/1 file (relative like `file`)
  std::string units = "mm";   ///< the wall file's length unit: mm, cm or m
  bool repair = false;        ///< PrepareWall's repair (the import's --repair)
  std::string base_dir;       ///< the anatomy file's folder, set when it is loaded (not written; not compared)
  bool operator==(const WallRef& o) const {
    return file == o.file && frame == o.frame && units == o.units && repair == o.repair;
  }
};

/// A whole vessel tree from the access puncture.
struct VesselTreeDesc {
  std::string name;
  std::string description;
  /// Where the wall-force numbers come from (DOMAIN.md §3: no published perforation force).
  std::string assumptions;
  std::vector<SegmentDesc> segments;  ///< segments[0] is the root (parent ""), the access vessel
  std::vector<LesionDesc> lesions;    ///< lesions present in this tree
  std::vector<LesionPreset> presets;  ///< named lesion sets, applied with ApplyPreset()
  WallRef wall;                       ///< an imported anatomy's wall mesh; `file` empty for the analytic lumen
  bool operator==(const VesselTreeDesc&) const = default;
};

/// Index of the segment with that name, or -1.
int FindSegment(const VesselTreeDesc& tree, const std::string& name);
/// Arc length of a segment's centreline (unit: mm).
Real SegmentLengthMm(const SegmentDesc& s);
/// Lumen radius statistics along a segment (unit: mm).
Real SegmentMeanRadiusMm(const SegmentDesc& s);
/// The depth convention (docs/content.md): a side branch's centreline starts inside its parent
/// (on the parent's centreline, as generated), so its anatomical part begins at its ostium, where
/// the centreline leaves the parent's lumen. This is that arc length along the segment (unit: mm):
/// 0 for the access vessel and for a continuation (a vessel split into named parts, which starts
/// at its parent's last point).
Real OstiumArcMm(const VesselTreeDesc& tree, int segment);
/// The length of a segment beyond its ostium (unit: mm): SegmentLengthMm - OstiumArcMm.
Real SegmentLengthBeyondOstiumMm(const VesselTreeDesc& tree, int segment);

}  // namespace sim
