// Closed test meshes shared by the mesh tests and benchmarks (unit: m): spheres, tori, tubes.
#pragma once

#include <functional>

#include "sim/mesh.h"

namespace simtest {

/// Flips every triangle if the mesh encloses negative volume (faces then point outward).
void FixOrientation(sim::TriMesh& m);
/// Subdivided icosahedron of radius r (Euler 2).
sim::TriMesh Icosphere(sim::Real r, int subdiv, sim::Vec3 centre = {});
/// Torus with tube radius small_r around a circle of radius big_r (Euler 0).
sim::TriMesh Torus(sim::Real big_r, sim::Real small_r, int nu, int nv);
/// Closed tube of radius r around centreline(s), s in [0, length]: rings of n vertices every
/// `step`, capped by fans; ring vertices are rotated half a step on alternate rings.
sim::TriMesh Tube(const std::function<sim::Vec3(sim::Real)>& centreline, sim::Real length, sim::Real r, int n,
                  sim::Real step);

}  // namespace simtest
