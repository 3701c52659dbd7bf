// New particles are given ids in a spatial order (core/spatial_order.hpp), so that particles
// close in space are close in memory from the start. Ids are stable afterwards.
#pragma once
#include <cstdint>
#include <vector>

#include "core/spatial_order.hpp"
#include "core/vec3.hpp"
#include "state/clumps.hpp"
#include "state/particles.hpp"

namespace grainlab::scenarios {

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
