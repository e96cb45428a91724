// Virtual bench: the trainer's rod model (same solver, same node spacing) clamped or supported
// like a bench test rig, to check a catalog device against measured stiffness. No gravity, blood
// or walls unless asked.
#pragma once

#include <string>

#include "sim/device.h"
#include "sim/rod_params.h"
#include "sim/status.h"

namespace sim {

enum class BenchTest {
  Cantilever,  ///< section clamped horizontally, vertical dead load at the free (distal) end
  ThreePoint,  ///< section on two supports `span` apart, load at midspan
  Buckling,    ///< clamped-free section, critical axial load at the free end
};

/// "cantilever", "three-point", "buckling"; false if unknown.
bool ParseBenchTest(const std::string& name, BenchTest& test);
const char* BenchTestName(BenchTest test);

struct BenchDesc {
  BenchTest test = BenchTest::Cantilever;
  Real length_mm = 50;   ///< free length for cantilever / buckling (unit: mm)
  Real span_mm = 0;      ///< three-point support span (unit: mm); 0 = length_mm
  Real load_N = 0.01;    ///< dead load (unit: N)
  Real offset_mm = 0;    ///< distance of the free / distal end from the device tip (unit: mm)
  bool gravity = false;  ///< add the device's weight (9.81 m/s², -z); deflections then include it
  int load_steps = 10;   ///< load increments for the static solve
  RodParams rod;         ///< resolution and numerics (default: the trainer's)
};

struct BenchResult {
  std::string device;
  BenchTest test = BenchTest::Cantilever;
  Real length_mm = 0, span_mm = 0, offset_mm = 0, load_N = 0;
  Real ei_N_mm2 = 0;       ///< mean EI of the section (unit: N·mm²)
  Real ei_min_N_mm2 = 0;   ///< min EI over the section
  Real ei_max_N_mm2 = 0;   ///< max EI over the section
  bool uniform = true;     ///< EI varies by < 0.1% over the section
  Real tip_deflection_mm = 0;   ///< cantilever: vertical drop of the free end (unit: mm, > 0 down)
  Real tip_horizontal_mm = 0;   ///< cantilever: horizontal pull-in of the free end (unit: mm)
  Real tip_slope_deg = 0;       ///< cantilever: free-end slope below horizontal (unit: deg)
  Real midspan_deflection_mm = 0;  ///< three-point: midspan deflection (unit: mm)
  Real ei_implied_N_mm2 = 0;    ///< three-point: P S^3 / (48 d); cantilever: P L^3 / (3 d)
  Real critical_load_N = 0;     ///< buckling: critical axial load of the discrete model (unit: N)
  Real euler_load_N = 0;        ///< buckling: pi^2 EI / (4 L^2) with the mean EI (unit: N)
  int nodes = 0;
  int iterations = 0;
  Real residual_N = 0;          ///< final force residual (unit: N)
};

/// Runs one bench test. Errors: bad lengths / loads, a section beyond the device's length, a
/// static solve that diverged or did not converge (its residual above 0.1% of the load + 1e-8 N,
/// named with the residual and the iterations).
[[nodiscard]] Result<BenchResult> RunDeviceBench(const DeviceDesc& device, const BenchDesc& bench);

}  // namespace sim
