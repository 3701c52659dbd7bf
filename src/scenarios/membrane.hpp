// A flexible membrane of bonded spheres on a vertical cylinder (the LS-DEM triaxial study,
// Kawamoto et al. 2018; PFC3D membranes): rows of spheres around the axis, every other row
// turned by half a spacing (a hexagonal pattern), each sphere bonded to its six neighbours
// (four at the end rows), the centres triangulated for the cell pressure.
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
};

// The counts for about `spheres` spheres on a cylinder of this radius and height, as close to
// equilateral triangles as the closure allows (row spacing sqrt(3)/2 of the spacing around).
void choose_membrane_counts(MembraneDef& def, std::size_t spheres);

struct Membrane {
  std::uint32_t first = 0;                    // dense index of its first sphere (rows follow, bottom up)
  std::size_t around = 0, rows = 0;
  std::vector<std::uint32_t> bottom, top;     // dense indices of the end rows, in order around
};

// Appends the spheres (ids after the existing ones), their bonds and faces.
Membrane build_membrane(const MembraneDef& def, ParticleStore& ps, bonds::BondStore& bonds, bonds::MembraneFaces& faces);

}  // namespace grainlab::scenarios
