// New particles are given ids in a spatial order of their cells: layers along the longest
// axis of the cloud, Morton (Z-curve) order inside a layer. Particles close in space are then
// close in memory and in the contact list, and the static split of the particle range
// between threads cuts the cloud by planes (few contacts across threads). Measured on the
// 100k dense packing: the force scatter runs ~1.5x faster than in file order; a plain 3D
// Morton order made the thread boundary ragged and 2 threads 10 % slower. Ids are stable
// afterwards.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "state/clumps.hpp"
#include "state/particles.hpp"

namespace grainlab::scenarios {

// Permutation that visits the points in that order, for cells of size `cell`.
std::vector<std::size_t> spatial_order(const std::vector<Vec3>& x, double cell);

// Appends spheres (all of one material and density) in spatial order; returns the dense index
// of the first one.
std::size_t append_spheres(ParticleStore& ps, const std::vector<Vec3>& x, const std::vector<double>& r, double density,
                           std::uint32_t material, const Vec3& velocity);

// Appends level-set grains (template index, bounding radius, volume, inertia per density from
// `kinds[kind[k]]`) in spatial order; returns the dense index of the first one.
struct GrainKind;
std::size_t append_grains(ParticleStore& ps, const std::vector<Vec3>& x, const std::vector<Quat>& q,
                          const std::vector<std::size_t>& kind, const std::vector<GrainKind>& kinds, double density,
                          std::uint32_t material, const Vec3& velocity);

// Appends clumps (clump shape index of `kinds[kind[k]]`, centroid x, principal frame q) in
// spatial order, their members to ps; returns the first clump slot.
std::size_t append_clumps(ClumpStore& clumps, ParticleStore& ps, const std::vector<ClumpShape>& shapes,
                          const std::vector<Vec3>& x, const std::vector<Quat>& q, const std::vector<std::size_t>& kind,
                          const std::vector<GrainKind>& kinds, double density, std::uint32_t material, const Vec3& velocity);

}  // namespace grainlab::scenarios
