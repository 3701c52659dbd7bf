#include "scenarios/rough_wall.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace grainlab::scenarios {

RoughWall add_rough_wall(const RoughWallDef& def, ParticleStore& ps) {
  const double lx = def.hi.x - def.lo.x, ly = def.hi.y - def.lo.y;
  const long nx = std::lround(lx / def.spacing);
  long ny = std::lround(ly / (def.spacing * std::sqrt(3.0) / 2));
  ny += ny % 2;  // (odd rows are shifted by half a spacing: an even count closes the period)
  if (nx < 3 || ny < 2)
    throw InputError("rough wall: a box of " + std::to_string(lx) + " x " + std::to_string(ly) + " m holds too few beads " +
                     "at a spacing of " + std::to_string(def.spacing) + " m (needs 3 along x, 2 rows along y)");
  const double ax = lx / double(nx), ay = ly / double(ny);
  Rng rng(def.seed);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const double x = def.lo.x + (double(i) + 0.25 + 0.5 * double(j % 2)) * ax;
      const double y = def.lo.y + (double(j) + 0.5) * ay;
      const double z = def.z + def.roughness * def.radius * rng.uniform(-1.0, 1.0);
      const std::uint32_t k = ps.add_sphere({x, y, z}, def.radius, def.density, def.material);
      ps.fixed[k] = kFixAll;
      ps.group[k] = def.group;
    }
  ps.update_derived();
  // The hole: the circumcircle of a bead and its two neighbours in the next row, less a radius.
  const double side = std::hypot(0.5 * ax, ay);
  return {std::size_t(nx * ny), ax * side * side / (2.0 * ax * ay) - def.radius};
}

}  // namespace grainlab::scenarios
