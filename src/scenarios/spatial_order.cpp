#include "scenarios/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scenarios/generate.hpp"

namespace grainlab::scenarios {

namespace {
// Spread the low 20 bits of v so that there is one zero bit between each.
std::uint64_t spread2(std::uint64_t v) {
  v &= 0xfffff;
  v = (v | v << 16) & 0x0000ffff0000ffffULL;
  v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
  v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | v << 2) & 0x3333333333333333ULL;
  v = (v | v << 1) & 0x5555555555555555ULL;
  return v;
}
}  // namespace

std::vector<std::size_t> spatial_order(const std::vector<Vec3>& x, double cell) {
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const Vec3& p : x)
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], p[k]); hi[k] = std::max(hi[k], p[k]); }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(x.size());
  auto coord = [&](std::size_t i, int k) { return std::uint64_t(std::max(0.0, std::floor((x[i][k] - lo[k]) / cell))); };
  for (std::size_t i = 0; i < x.size(); ++i)
    keyed[i] = {(std::min<std::uint64_t>(coord(i, axis), 0xffffff) << 40) | spread2(coord(i, u)) | spread2(coord(i, v)) << 1, i};
  std::sort(keyed.begin(), keyed.end());  // ties keep input order (second member)
  std::vector<std::size_t> order(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order[i] = keyed[i].second;
  return order;
}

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
