// Grain tables for analysis: one frame of grains (stable id, centroid, orientation, volume),
// read from a grainlab particle frame or from a CSV table of grains measured in X-ray scans,
// and the pairing of two frames by id. Analysis never sees the simulation's stores, so
// simulated and measured grains go through the same code.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace grainlab::analysis {

struct GrainSet {
  std::vector<std::int64_t> id;
  std::vector<Vec3> pos;             // centroids [length unit of the source]
  std::vector<Quat> orientation;     // body -> world; empty if the source has none
  std::vector<double> volume;        // [length^3] (2D: area x thickness); empty if the source has none
  std::vector<Vec3> velocity, angular_velocity;  // [length/s], [rad/s]; empty if the source has none
  int dimension = 3;                 // 2: a 2D run's frame (z = 0, discs and disc clumps)
  double thickness = 0;              // 2D: the run's thickness [length]
  double step = -1;                  // the frame's step (grainlab frames), else -1
  std::string source;                // file it came from (for messages)
  std::size_t size() const { return pos.size(); }
};

// CSV with a header line naming the columns: id, x, y, z required; qw, qx, qy, qz (all four)
// and volume, equivalent_radius or radius optional (the first found); other columns are
// ignored (so `grainlab export --format csv --orientation` output reads as it is). '#' lines are comments. Errors
// name the file, the line and the column.
GrainSet read_grain_table(const std::string& path);

// A particle frame (frames/particles_*.vtu): the grains only (contact group 0; membrane
// spheres and a flexible boundary's discs are left out), volume from the equivalent radius
// (2D: pi r^2 t, t the frame's THICKNESS); clumps from the bodies frame of the same step.
// Velocities and angular velocities with them.
GrainSet read_grain_frame(const std::string& path);

// Indices of the grains present in both frames, paired by id, in the order of `a`; and the ids
// in only one of them (grains split, merged, lost or found between scans), ascending.
struct Pairing {
  std::vector<std::uint32_t> a, b;
  std::vector<std::int64_t> appeared;  // in `b` only
  std::vector<std::int64_t> vanished;  // in `a` only
};
Pairing pair_by_id(const GrainSet& a, const GrainSet& b);

// Median diameter of the grains' volume-equivalent spheres, by volume (D50 of the mass
// passing curve); 0 if the set has no volumes.
double d50_by_volume(const GrainSet& g);

}  // namespace grainlab::analysis
