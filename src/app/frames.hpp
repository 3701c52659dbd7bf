// The frames of a run: a World written as VTK files (io/vtu.hpp). Particle frames carry
// positions as points plus point data, in id order; contact frames one line cell per touching
// contact with the force as cell data, in pair-key order (docs/outputs.md).
#pragma once
#include <string>

#include "sim/world.hpp"

namespace grainlab::app {

void write_particles_vtu(const World& w, const std::string& path);
void write_contacts_vtu(const World& w, const std::string& path);
// Surface nodes of every level-set grain, placed by its pose (a node cloud per grain, point
// data `id`), so ParaView shows the real shapes. Returns false (and writes nothing) if the
// world has no grains.
bool write_grain_surfaces_vtu(const World& w, const std::string& path);
// 2D runs: every disc as a filled 24-gon (plus its centre, so the outline shows its turn),
// cell data id, body, radius, velocity, angular_velocity_z: what ParaView shows as discs.
// Returns false (and writes nothing) in 3D.
bool write_discs_vtu(const World& w, const std::string& path);
// The triangles of every mesh wall in its current pose (cell data `wall`: the wall index).
// Returns false (and writes nothing) if there are no mesh walls.
bool write_mesh_walls_vtu(const World& w, const std::string& path);
// Clump bodies (centroid, pose, velocities, force and torque summed from the members, mass,
// volume, clump shape, member count), point data keyed by clump id. Returns false (and writes
// nothing) if the world has no clumps. Members are in the particle frames, with `body`.
bool write_bodies_vtu(const World& w, const std::string& path);

}  // namespace grainlab::app
