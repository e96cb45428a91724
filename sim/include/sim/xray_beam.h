// The X-ray beam as physics: a tungsten-anode tube spectrum for a kVp and its filtration, the
// attenuation of the materials patients and devices are made of, tabulated against energy (NIST
// mass attenuation coefficients, Hubbell & Seltzer 2004), averaged into a few energy bins, the
// CsI detector's energy response, and the automatic exposure control that picks kVp and mA per
// pulse from the patient's water-equivalent thickness. Used by the dose figures (Imaging) and
// the X-ray renderer (app/render), so both follow the same technique. docs/xray.md.
#pragma once

#include <array>
#include <cstdint>

#include "sim/types.h"

namespace sim::xray {

/// Energy bins the image is computed in (4: one RGBA32F target holds a line integral per bin).
constexpr int kBins = 4;
using BinVec = std::array<float, kBins>;

/// Materials with a tabulated attenuation (xray_beam.cpp's tables). Devices and contrast are
/// counted as their excess over the blood or tissue they displace; SoftTissue and Bone are
/// absolute (the background's two classes, as a CT's DRR gives them).
enum class Material : uint8_t {
  SoftTissue = 0,   ///< ICRU-44 soft tissue, 1.06 g/mL (blood and the body; also plain polymer)
  CorticalBone,     ///< ICRU-44 cortical bone, 1.92 g/mL, as its excess over the soft tissue it replaces
  Iodine350,        ///< contrast medium 350 mgI/mL (its excess over blood: the iodine)
  Nitinol,          ///< 55.9 wt% Ni, 44.1 % Ti, 6.45 g/mL
  StainlessSteel,   ///< 304/316: 70 % Fe, 18 % Cr, 10 % Ni (+2 % Mo as Fe), 7.9 g/mL
  PlatinumIridium,  ///< Pt-Ir 90/10, 21.55 g/mL
  CobaltChromium,   ///< L605: 51 % Co, 20 % Cr, 15 % W, 10 % Ni, 3 % Fe, 9.1 g/mL
  Tantalum,         ///< 16.6 g/mL
  Tungsten,         ///< 19.3 g/mL
  Gold,             ///< 19.3 g/mL
  TungstenPolymer,  ///< polymer jacket with 2.7 g/mL of tungsten powder (~70 wt%, GK)
  BariumPolymer,    ///< polymer with 0.4 g/mL of BaSO4 (~30 wt%, GK)
  Water,
  Count
};
constexpr int kMaterials = int(Material::Count);

/// Printable name ("platinum-iridium", ...).
const char* MaterialName(Material m);

/// Linear attenuation of a material at an energy (unit: 1/m; devices and contrast as their excess
/// over soft tissue, see Material), from log-log interpolation of the tables.
Real MuAt(Material m, Real kev);
/// The same at 60 keV: the one effective energy the renderer used before the spectrum, and the
/// unit its `mu` fields keep (a primitive's mu is its attenuation at 60 keV; its material gives
/// the shape over energy).
Real Mu60(Material m);

/// Tube technique for one pulse or frame.
struct Technique {
  Real kvp = 80;
  Real ma = 10;                 ///< tube current during the pulse (unit: mA)
  Real pulse_ms = 8;            ///< pulse width (unit: ms)
  Real al_mm = 3.0;             ///< total aluminium filtration, inherent + added (unit: mm)
  Real cu_mm = 0.2;             ///< added copper (unit: mm)
  Real water_eq = 0.2;          ///< patient water-equivalent thickness it was chosen for (unit: m)
  Real mas() const { return ma * pulse_ms * 1e-3; }
};

/// Automatic exposure control (a cath-lab curve, GK): kVp rises with the water-equivalent
/// thickness along the central ray from 65 kVp at 15 cm to 110 kVp at 40 cm, less copper on thick
/// patients, and mA sets the detector dose per pulse to its target (the target for cine ~4x
/// fluoroscopy's, Dixon-style cardiac settings, GK). Fluoroscopy pulses 8 ms, cine frames 6 ms.
Technique Aec(Real water_eq_m, bool cine);

/// The beam through a technique, in kBins energy bins.
struct Beam {
  Technique tech;
  BinVec edge_lo{}, edge_hi{};  ///< bin limits (unit: keV)
  BinVec mean_kev{};            ///< detected-signal-weighted mean energy per bin
  /// Per material, its mean attenuation in each bin (unit: 1/m), weighted by the detected signal
  /// behind the patient's water-equivalent thickness.
  std::array<BinVec, kMaterials> mu{};
  BinVec signal{};              ///< share of the detected signal per bin without a patient (sums to 1)
  BinVec signal_sq{};           ///< the same weights' variance term: per-bin E^2 share / (mean E)^2 (noise)
  Real fluence_per_kerma = 0;   ///< photons per m^2 per Gy of air kerma in the filtered beam
  Real detected_fraction = 0;   ///< photons absorbed by the CsI per photon reaching it
  Real kerma_per_mas_1m = 0;    ///< tube output: air kerma at 1 m per mAs (unit: Gy/mAs)
  Real mean_kev_open = 0;       ///< mean photon energy of the filtered beam (unit: keV)
  Real signal_per_photon = 0;   ///< energy absorbed in the CsI per photon reaching it (unit: keV)
  /// Detector-signal transmission through `water_m` of water (unit: fraction of the open beam's).
  Real WaterTransmission(Real water_m) const;
};

/// The spectrum of a technique through its filtration, binned (Kramers 1923 bremsstrahlung
/// N(E) ~ Z (kVp - E) / E with tungsten K lines above 69.5 kV; filtration and detector from the
/// tables; CsI:Tl 600 um at 75 % packing, 0.2 g/cm^2).
Beam MakeBeam(const Technique& t);

/// Air kerma at the interventional reference point per pulse that the AEC's technique gives,
/// relative to the same at the reference thickness (1 at ref_water_m): how the dose follows the
/// technique as the patient thickness along the beam changes.
Real AecKermaRatio(Real water_m, Real ref_water_m, bool cine);

}  // namespace sim::xray
