#include "scenarios/lattice.hpp"

#include <cmath>

namespace grainlab::scenarios {

namespace {

// Every site of the lattice with its origin at `origin` whose centre lies in [lo, hi] and passes
// `keep`. A close-packed layer is the triangular lattice a1 = (d, 0), a2 = (d/2, d sqrt3/2); the
// layers are d sqrt(2/3) apart, and the B and C layers are shifted by (a1 + a2)/3 and
// 2(a1 + a2)/3. FCC stacks A B C A B C, HCP A B A B.
template <class Keep>
std::vector<Vec3> sites(Lattice kind, double d, const Vec3& origin, const Vec3& lo, const Vec3& hi, Keep keep) {
  std::vector<Vec3> out;
  const double row = d * std::sqrt(3.0) / 2, layer = d * std::sqrt(2.0 / 3.0);
  const double shift_x = d / 2, shift_y = d * std::sqrt(3.0) / 6;  // (a1 + a2) / 3
  const long k0 = long(std::ceil((lo.z - origin.z) / layer - 1e-9)), k1 = long(std::floor((hi.z - origin.z) / layer + 1e-9));
  for (long k = k0; k <= k1; ++k) {
    const long phase = kind == Lattice::Fcc ? ((k % 3) + 3) % 3 : ((k % 2) + 2) % 2;
    const double z = origin.z + double(k) * layer;
    const double ox = origin.x + double(phase) * shift_x, oy = origin.y + double(phase) * shift_y;
    const long j0 = long(std::ceil((lo.y - oy) / row - 1e-9)), j1 = long(std::floor((hi.y - oy) / row + 1e-9));
    for (long j = j0; j <= j1; ++j) {
      const double y = oy + double(j) * row, rx = ox + double(j) * d / 2;
      const long i0 = long(std::ceil((lo.x - rx) / d - 1e-9)), i1 = long(std::floor((hi.x - rx) / d + 1e-9));
      for (long i = i0; i <= i1; ++i) {
        const Vec3 x{rx + double(i) * d, y, z};
        if (keep(x)) out.push_back(x);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Vec3> lattice_sites_box(Lattice kind, double spacing, double reach, const Vec3& lo, const Vec3& hi) {
  const Vec3 a = lo + Vec3{reach, reach, reach}, b = hi - Vec3{reach, reach, reach};
  return sites(kind, spacing, a, a, b, [](const Vec3&) { return true; });
}

std::vector<Vec3> lattice_sites_cylinder(Lattice kind, double spacing, double reach, const Vec3& base, double radius,
                                         double height) {
  const double r = radius - reach;
  const Vec3 lo = base + Vec3{-r, -r, reach}, hi = base + Vec3{r, r, height - reach};
  // A tolerance of 1e-9 spacings keeps the sites that touch the wall exactly.
  const double r2 = r * r + 1e-9 * spacing * spacing;
  return sites(kind, spacing, base + Vec3{0, 0, reach}, lo, hi, [&](const Vec3& x) {
    const double dx = x.x - base.x, dy = x.y - base.y;
    return dx * dx + dy * dy <= r2;
  });
}

}  // namespace grainlab::scenarios
