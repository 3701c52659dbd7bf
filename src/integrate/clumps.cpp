#include "integrate/clumps.hpp"

#include "core/parallel.hpp"

namespace grainlab::integrate {

void sync_clump(const ClumpStore& c, std::size_t b, ParticleStore& ps, bool positions) {
  const Vec3 x = c.body.pos[b], v = c.body.vel[b], w = c.body.omega[b];
  const Quat q = c.body.ori[b];
  for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
    const std::uint32_t i = c.member_slot[k];
    const Vec3 arm = rotate(q, c.member_offset[k]);
    if (positions) {
      ps.pos[i] = x + arm;
      ps.ori[i] = q;
    }
    ps.vel[i] = v + cross(w, arm);
    ps.omega[i] = w;
  }
}

void sync_members(const ClumpStore& c, ParticleStore& ps, bool positions) {
  const std::size_t n = c.size();
#pragma omp parallel for schedule(static) if (c.members() >= kMinParallel)
  for (std::size_t b = 0; b < n; ++b) sync_clump(c, b, ps, positions);
}

void gather_members(ClumpStore& c, const ParticleStore& ps) {
  const std::size_t n = c.size();
#pragma omp parallel for schedule(static) if (c.members() >= kMinParallel)
  for (std::size_t b = 0; b < n; ++b) {
    const Vec3 x = c.body.pos[b];
    Vec3 f{}, t{};
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      const std::uint32_t i = c.member_slot[k];
      f += ps.force[i];
      t += ps.torque[i] + cross(ps.pos[i] - x, ps.force[i]);
    }
    c.body.force[b] = f;
    c.body.torque[b] = t;
  }
}

}  // namespace grainlab::integrate
