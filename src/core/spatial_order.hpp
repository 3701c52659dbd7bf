// A spatial order of points by cells: layers along the longest axis of the cloud, Morton
// (Z-curve) order inside a layer. Particles close in space are then close in memory and in
// the contact list, and the static split of the particle range between threads cuts the
// cloud by planes (few contacts across threads). Measured on the 100k dense packing: the
// force scatter runs ~1.5x faster than in file order; a plain 3D Morton order made the thread
// boundary ragged and 2 threads 10 % slower. Used for the ids of new particles and for
// re-sorting the storage as grains flow (sim/topology.hpp).
#pragma once
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab {

// Permutation that visits the points in that order, for cells of size `cell`; points in one
// cell keep their input order.
std::vector<std::size_t> spatial_order(const std::vector<Vec3>& x, double cell);

}  // namespace grainlab
