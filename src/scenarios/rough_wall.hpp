// A rough wall of held beads across a periodic x-y box (the plane shear's walls,
// protocols/plane_shear.hpp): one layer of spheres of radius r on a triangular lattice of
// nearest-neighbour spacing `spacing` (rows along x), its row and column counts rounded so that
// the lattice tiles the box's periods exactly (an even number of rows), each bead raised or
// lowered from z by a uniform random amount in [-roughness r, roughness r] (seeded). The beads
// are held (kFixAll: they move at the velocity a protocol gives them) and share contact group
// `group`, so they never touch each other.
#pragma once
#include <cstdint>

#include "core/vec3.hpp"
#include "state/particles.hpp"

namespace grainlab::scenarios {

struct RoughWallDef {
  Vec3 lo, hi;             // the periodic box (x and y used) [m]
  double z = 0;            // the layer's mid-plane [m]
  double radius = 0;       // of its beads [m]
  double spacing = 0;      // nearest neighbours on the lattice, before rounding [m]
  double roughness = 0.5;  // z scatter / radius [-]
  double density = 0;      // of the beads [kg/m^3]
  std::uint32_t material = 0, group = 0;
  std::uint64_t seed = 1;
};

struct RoughWall {
  std::size_t beads = 0;
  // The largest sphere that fits between three neighbouring beads in their plane: a grain
  // smaller than it can fall through the wall [m].
  double hole = 0;
};

// Adds the layer's beads to ps. Throws InputError if the box holds fewer than 3 beads along x
// or 2 rows along y at that spacing.
RoughWall add_rough_wall(const RoughWallDef& def, ParticleStore& ps);

}  // namespace grainlab::scenarios
