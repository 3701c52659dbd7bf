// The grain scale of a packing as the quasi-static criteria use it (the shear cell's
// omega sqrt(rho x50^2 / sigma), the plane shear's inertial number): the median diameter by
// volume x50 and the mean density of the particles not held (kFixAll: wall beads).
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "state/particles.hpp"

namespace grainlab::protocols {

struct GrainScale {
  double x50 = 0;      // [m]
  double density = 0;  // [kg/m^3]
};

inline GrainScale free_grain_scale(const ParticleStore& ps) {
  std::vector<std::pair<double, double>> d;  // (diameter, volume), in id order
  double mass = 0, volume = 0;
  for (std::uint32_t i : ps.by_id) {
    if (ps.fixed[i] == kFixAll) continue;
    const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(ps.radius[i], 3);
    d.emplace_back(2 * ps.radius[i], v);
    mass += ps.mass[i];
    volume += v;
  }
  if (d.empty()) return {};
  std::sort(d.begin(), d.end());
  GrainScale g{d.back().first, mass / volume};
  double below = 0;
  for (const auto& [x, v] : d)
    if ((below += v) >= 0.5 * volume) { g.x50 = x; break; }
  return g;
}

}  // namespace grainlab::protocols
