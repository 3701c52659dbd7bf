// A periodic cell: along each periodic axis k the box [lo_k, hi_k) repeats with period
// L_k = hi_k - lo_k. Particles are wrapped into the box when the neighbour lists are rebuilt
// (not in between: a pair's image shift is fixed from one rebuild to the next, so its contact
// and history continue unchanged across the boundary); every pair computation uses the
// minimum image, fixed per candidate pair by the neighbour list (contacts) or taken on the
// fly (bonds). A box of at least 3 neighbour-grid cells (3 x (largest diameter + skin)) per
// periodic axis guarantees that a pair has at most one image within reach.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"

namespace grainlab {

struct PeriodicCell {
  bool axis[3] = {false, false, false};
  Vec3 lo, hi;  // [m]

  bool any() const { return axis[0] || axis[1] || axis[2]; }
  double length(int k) const { return hi[k] - lo[k]; }
  // d -> its minimum image along the periodic axes.
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k)
      if (axis[k]) d[k] -= length(k) * std::nearbyint(d[k] / length(k));
    return d;
  }
  // The number of periods to subtract from x so that it lies in [lo, hi) along axis k.
  std::int32_t periods(const Vec3& x, int k) const {
    return axis[k] ? std::int32_t(std::floor((x[k] - lo[k]) / length(k))) : 0;
  }
};

}  // namespace grainlab
