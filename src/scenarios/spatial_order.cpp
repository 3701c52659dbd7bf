#include "scenarios/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scenarios/generate.hpp"

namespace grainlab::scenarios {

std::size_t append_spheres(ParticleStore& ps, const std::vector<Vec3>& x, const std::vector<double>& r, double density,
                           std::uint32_t material, const Vec3& velocity) {
  const std::size_t first = ps.size();
  double r_max = 0;
  for (double v : r) r_max = std::max(r_max, v);
  for (std::size_t k : spatial_order(x, 2.0 * std::max(r_max, 1e-300))) {
    const std::uint32_t i = ps.add_sphere(x[k], r[k], density, material);
    ps.vel[i] = velocity;
  }
  return first;
}

std::size_t append_grains(ParticleStore& ps, const std::vector<Vec3>& x, const std::vector<Quat>& q,
                          const std::vector<std::size_t>& kind, const std::vector<GrainKind>& kinds, double density,
                          std::uint32_t material, const Vec3& velocity) {
  const std::size_t first = ps.size();
  double r_max = 0;
  for (std::size_t k : kind) r_max = std::max(r_max, kinds[k].bounding_radius);
  for (std::size_t k : spatial_order(x, 2.0 * std::max(r_max, 1e-300))) {
    const GrainKind& g = kinds[kind[k]];
    const std::uint32_t i = ps.add_grain(x[k], q[k], g.shape, g.bounding_radius, g.volume, g.inertia_per_density, density, material);
    ps.vel[i] = velocity;
  }
  return first;
}

std::size_t append_clumps(ClumpStore& clumps, ParticleStore& ps, const std::vector<ClumpShape>& shapes,
                          const std::vector<Vec3>& x, const std::vector<Quat>& q, const std::vector<std::size_t>& kind,
                          const std::vector<GrainKind>& kinds, double density, std::uint32_t material, const Vec3& velocity) {
  const std::size_t first = clumps.size();
  double r_max = 0;
  for (std::size_t k : kind) r_max = std::max(r_max, kinds[k].bounding_radius);
  for (std::size_t k : spatial_order(x, 2.0 * std::max(r_max, 1e-300))) {
    const std::uint32_t s = kinds[kind[k]].shape;
    const std::uint32_t c = clumps.add(ps, shapes[s], s, x[k], q[k], density, material);
    clumps.body.vel[c] = velocity;  // members take it from the body (update_derived)
  }
  return first;
}

}  // namespace grainlab::scenarios
