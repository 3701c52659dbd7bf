// Flexible membranes of bonded spheres around a vertical cylinder, made two ways (the PFC3D
// study's two membrane-forming methods):
//  - a lattice membrane built around a packed specimen (the LS-DEM triaxial study, Kawamoto et
//    al. 2018): rows of spheres around the axis, every other row turned by half a spacing (a
//    hexagonal pattern), each sphere bonded to its six neighbours (four at the end rows), the
//    centres triangulated for the cell pressure;
//  - the outermost layer of a packed specimen of spheres turned into the membrane: those
//    particles keep their sizes and places, take the membrane's material and contact group,
//    and are bonded to their neighbours on the layer's triangulation.
#pragma once
#include <cstdint>
#include <vector>

#include "bonds/bonds.hpp"
#include "core/vec3.hpp"
#include "state/particles.hpp"

namespace grainlab::scenarios {

struct MembraneDef {
  Vec3 base_center;            // centre of the bottom row's circle [m]
  double radius = 0;           // radius of the circle through the sphere centres [m]
  double height = 0;           // from the bottom row to the top row [m]
  std::size_t around = 0;      // spheres per row
  std::size_t rows = 0;        // rows (>= 2)
  double sphere_radius = 0;    // [m]
  double density = 0;          // [kg/m^3]
  std::uint32_t material = 0;
  std::uint32_t group = 1;     // contact group of its spheres (they never touch each other)
  double bond_kn = 0, bond_ks = 0;  // [N/m]
  // Spheres the membrane is fitted onto (empty: none): each membrane sphere moves from the
  // cylinder radially inwards until it touches the first of them on its way (a sphere with none
  // on its line stays on the cylinder). Its bonds take the fitted lengths, so the membrane
  // starts unstressed in the specimen's surface instead of bridging it from its outermost points.
  std::vector<Vec3> fit_centres;
  std::vector<double> fit_radii;   // [m]
};

// The counts for about `spheres` spheres on a cylinder of this radius and height, as close to
// equilateral triangles as the closure allows (row spacing sqrt(3)/2 of the spacing around).
// spheres = 0: as many as touch their neighbours (spacing 2 x sphere_radius).
void choose_membrane_counts(MembraneDef& def, std::size_t spheres);

struct Membrane {
  std::uint32_t group = 0;                    // contact group of its spheres (no other particle has it)
  std::size_t spheres = 0;
  double sphere_radius = 0;                   // mean radius of its spheres [m]
  // Lattice membranes: stable id of the first sphere (rows follow, bottom up), the counts.
  std::uint32_t first = 0;
  std::size_t around = 0, rows = 0;
  std::vector<std::uint32_t> bottom, top;     // stable ids of the end rows, in order around
};

// Appends the spheres (ids after the existing ones), their bonds and faces.
Membrane build_membrane(const MembraneDef& def, ParticleStore& ps, bonds::BondStore& bonds, bonds::MembraneFaces& faces);

struct LayerMembraneDef {
  Vec3 axis_point;             // a point of the (vertical) cylinder axis [m]
  double radius = 0;           // the cylinder the specimen was packed in [m]
  // Spheres whose outer surface comes within this of the cylinder join the membrane [m].
  double thickness = 0;
  std::uint32_t material = 0;
  std::uint32_t group = 1;
  double bond_kn = 0, bond_ks = 0;                    // [N/m]
  double tensile_strength = 0, shear_strength = 0;   // [N]; 0: unbreakable
};

// Turns the outer layer of free spheres (contact group 0) into a membrane. The layer is
// unrolled onto the cylinder (arc length, height) and Delaunay-triangulated there, periodic
// around; the triangles are the pressure faces, their edges the bonds (at their current
// lengths), the two boundary loops the end rings. Throws InputError if the layer has too few
// spheres or does not close into a band.
Membrane turn_layer_into_membrane(const LayerMembraneDef& def, ParticleStore& ps, bonds::BondStore& bonds,
                                  bonds::MembraneFaces& faces);

}  // namespace grainlab::scenarios
