#include "core/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace grainlab {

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

}  // namespace grainlab
