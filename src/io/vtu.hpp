// ParaView output: VTK XML UnstructuredGrid (.vtu, appended raw binary, UInt64 headers)
// and .pvd collections. Particle frames carry positions as points plus point data; contact
// frames carry one line cell per touching contact with the force as cell data.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace grainlab::io {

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
// A cloud of points with named Float64 point arrays (e.g. per-grain analysis fields), so that
// ParaView colours the grains by them.
struct PointArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // components x points
};
void write_points_vtu(const std::string& path, const std::vector<Vec3>& points, const std::vector<PointArray>& arrays,
                      const std::map<std::string, double>& field = {});
// Line segments (ends[2k], ends[2k + 1]) with Float64 cell arrays (e.g. a force network).
void write_lines_vtu(const std::string& path, const std::vector<Vec3>& ends, const std::vector<PointArray>& cell_arrays);
// Collection of (time, file) entries, file names relative to the .pvd.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

// Arrays of a frame read back (for `grainlab export` and `grainlab analyze`): name -> values, with the
// number of components of each.
struct VtuArrays {
  std::size_t n_points = 0;
  std::map<std::string, std::vector<double>> data;
  std::map<std::string, int> components;
  std::map<std::string, double> field;  // FieldData scalars (STEP, TIME)
};
VtuArrays read_vtu(const std::string& path);

}  // namespace grainlab::io
