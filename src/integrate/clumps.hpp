// The two passes that tie clump members to their bodies (state/clumps.hpp). Both run in
// parallel over clumps, each clump in member order: results do not depend on threads.
#pragma once
#include "state/clumps.hpp"

namespace grainlab::integrate {

// Members take their clump's pose (x = X + R p, q = Q) and velocities (v = V + w x R p, w).
// With positions = false only the velocities (sim/step.hpp's sync_member_velocities).
void sync_members(const ClumpStore& c, ParticleStore& ps, bool positions = true);
// The same for clump slot b alone (e.g. after it was wrapped across a periodic boundary).
void sync_clump(const ClumpStore& c, std::size_t b, ParticleStore& ps, bool positions = true);

// Each clump's force and torque about its centroid from its members' (F = sum f,
// T = sum t + (x - X) x f), in member order.
void gather_members(ClumpStore& c, const ParticleStore& ps);

}  // namespace grainlab::integrate
