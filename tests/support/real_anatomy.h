// The shared real anatomies (../shared/data/real, see shared_data.h) imported for tests and
// benchmarks with the import's own stages: ReadMesh and ReadCenterlines, PrepareWall,
// BuildTreeFromCurves, Anatomy::FromMesh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/anatomy.h"
#include "sim/anatomy_import.h"

namespace simtest {

/// stEVE's modelling-tool axes to the trainer's patient frame: (x, y, z) -> (y, -z, -x), which
/// puts the circle of Willis cranial (+z) and the left carotid on the patient's left (+x).
sim::Vec3 SteveToTrainer(const sim::Vec3& p);

/// The 25 stEVE Slicer curves (ReadCenterlines of the folder), in the trainer frame.
std::vector<sim::ImportedCurve> ReadSteveCurves();

/// The stEVE wall (OBJ) in the trainer frame, as read (faces still inward).
sim::TriMesh ReadSteveWall();

/// An imported real anatomy and what the import changed.
struct RealImport {
  std::shared_ptr<const sim::Anatomy> anatomy;
  sim::VesselTreeDesc tree;
  sim::CurveTreeReport tree_report;
  sim::WallReport wall_report;
  std::string error;  ///< non-empty when a stage refused
};

/// The stEVE arch-to-Willis anatomy: wall prepared (turned out), tree built (access: `access`,
/// "" for the trunk's proximal end), compiled with Anatomy::FromMesh.
RealImport ImportSteve(const std::string& access = "");

/// The VMTK abdominal aorta: the open STL wall (capped) and its two-polyline .vtp centreline with
/// MaximumInscribedSphereRadius, in the file's frame.
RealImport ImportVmtkAorta();

/// The coronary phantom: the open STL wall (capped) and its legacy .vtk centreline without
/// radii (measured from the wall), in the scanner's frame; region "coronary".
RealImport ImportCoronaryPhantom();

/// The checks of an imported anatomy: every centreline point inside the wall, each
/// branch's first point inside its parent's lumen (and a joining end inside the vessel it joins),
/// each radius within `radius_tolerance` of the wall distance there. "" when all hold, else the
/// first few failures.
std::string CheckImportedAnatomy(const sim::Anatomy& anatomy, double radius_tolerance = 0.1);

}  // namespace simtest
