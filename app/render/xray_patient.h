// The procedural patient behind the vessels (spine, ribs, lungs and diaphragm, heart, soft tissue;
// skull, teeth and mandible for the head): not a CT, but placed from the anatomy's own aorta so
// that it sits behind the vessels plausibly, and seeded (the same seed, the same patient).
#pragma once

#include <cstdint>
#include <vector>

#include "render/xray_scene.h"
#include "sim/anatomy.h"
#include "sim/types.h"

namespace app {

/// Appends the patient for `anatomy` to xa.bone_tubes and xa.body and sets xa.chest / xa.head.
void BuildPatient(const sim::Anatomy& anatomy, uint64_t seed, XrayAnatomy& xa);

// Primitive builders the scene and the patient share (defined in xray_scene.cpp).

Float3 F(const sim::Vec3& v);

/// Tubes along polyline p with mitred ends (the bisector planes); piece i has r_out[i], r_in[i],
/// mu[i]; n_first / n_last override the end planes' normals.
void AddPolyline(const std::vector<sim::Vec3>& p, const std::vector<float>& r_out, const std::vector<float>& r_in,
                 const std::vector<float>& mu, std::vector<XrayTube>& out, const sim::Vec3* n_first = nullptr,
                 const sim::Vec3* n_last = nullptr);

/// An axis-aligned ellipsoid of semi-axes `semi` about c (a shell when inner > 0).
XrayEllipsoid Ellipsoid(const sim::Vec3& c, const sim::Vec3& semi, float mu, float inner = 0);

}  // namespace app
