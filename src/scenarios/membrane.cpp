#include "scenarios/membrane.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"

namespace grainlab::scenarios {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

void choose_membrane_counts(MembraneDef& def, std::size_t spheres) {
  // n_around * n_rows = N with (2 pi R / n_around) * sqrt(3)/2 = H / (n_rows - 1).
  const double area = 2 * kPi * def.radius * def.height;
  const double a = spheres == 0 ? 2 * def.sphere_radius  // touching neighbours
                                : std::sqrt(area / (std::sqrt(3.0) / 2.0 * double(spheres)));
  def.around = std::max<std::size_t>(6, std::size_t(std::lround(2 * kPi * def.radius / a)));
  def.around += def.around % 2;  // even: the half-turned rows close around the circle
  def.rows = std::max<std::size_t>(2, std::size_t(std::lround(def.height / (std::sqrt(3.0) / 2.0 * a))) + 1);
}

Membrane build_membrane(const MembraneDef& def, ParticleStore& ps, bonds::BondStore& bonds, bonds::MembraneFaces& faces) {
  if (def.around < 6 || def.rows < 2) throw InputError("membrane: needs at least 6 spheres around and 2 rows");
  Membrane m;
  m.group = def.group;
  m.spheres = def.around * def.rows;
  m.sphere_radius = def.sphere_radius;
  const auto first = std::uint32_t(ps.size());
  m.around = def.around;
  m.rows = def.rows;
  const double dz = def.height / double(def.rows - 1);
  const double step = 2 * kPi / double(def.around);
  auto index = [&](std::size_t row, std::size_t k) {
    return std::uint32_t(first + row * def.around + (k % def.around));
  };
  if (def.fit_centres.size() != def.fit_radii.size()) throw InputError("membrane: fit centres and radii differ in number");
  // The fit spheres by height, for the ones within reach of a membrane sphere's radial line.
  std::vector<std::size_t> by_z(def.fit_centres.size());
  for (std::size_t g = 0; g < by_z.size(); ++g) by_z[g] = g;
  std::sort(by_z.begin(), by_z.end(), [&](std::size_t a, std::size_t b) { return def.fit_centres[a].z < def.fit_centres[b].z; });
  double reach = 0;  // the largest contact distance
  for (double r : def.fit_radii) reach = std::max(reach, r + def.sphere_radius);
  // The radius along direction (c, s) at height z at which a sphere first touches a fit sphere
  // coming in from the cylinder: the larger root of |t u - b|^2 = (r + r_g)^2 over the fit
  // spheres, b the fit sphere's centre from the line's origin; the cylinder's if none.
  auto fitted_radius = [&](double c, double s_, double z) {
    double t = -1e300;
    auto lo = std::lower_bound(by_z.begin(), by_z.end(), z - reach,
                               [&](std::size_t g, double v) { return def.fit_centres[g].z < v; });
    for (auto it = lo; it != by_z.end() && def.fit_centres[*it].z <= z + reach; ++it) {
      const Vec3 b = def.fit_centres[*it] - Vec3{def.base_center.x, def.base_center.y, z};
      const double ub = c * b.x + s_ * b.y, rr = def.fit_radii[*it] + def.sphere_radius;
      const double disc = ub * ub - norm2(b) + rr * rr;
      if (disc >= 0) t = std::max(t, ub + std::sqrt(disc));
    }
    return t > -1e299 ? std::min(t, def.radius) : def.radius;
  };
  for (std::size_t row = 0; row < def.rows; ++row)
    for (std::size_t k = 0; k < def.around; ++k) {
      const double angle = (double(k) + (row % 2 ? 0.5 : 0.0)) * step;
      const double c = std::cos(angle), s_ = std::sin(angle), z = def.base_center.z + dz * double(row);
      const double rho = def.fit_centres.empty() ? def.radius : fitted_radius(c, s_, z);
      const Vec3 x = def.base_center + Vec3{rho * c, rho * s_, dz * double(row)};
      const std::uint32_t i = ps.add_sphere(x, def.sphere_radius, def.density, def.material);
      ps.group[i] = def.group;
    }
  auto bond = [&](std::uint32_t i, std::uint32_t j) {
    bonds.add(ps, i, j, norm(ps.pos[i] - ps.pos[j]), def.bond_kn, def.bond_ks);
  };
  // The row above of sphere k in row r: in an even row sphere k lies between k - 1 and k of
  // the (half-turned) odd row above; in an odd row, between k and k + 1 of the even row above.
  for (std::size_t row = 0; row < def.rows; ++row)
    for (std::size_t k = 0; k < def.around; ++k) {
      const std::uint32_t i = index(row, k);
      bond(i, index(row, k + 1));
      if (row + 1 == def.rows) continue;
      const std::size_t left = row % 2 ? k : k + def.around - 1, right = row % 2 ? k + 1 : k;
      const std::uint32_t ul = index(row + 1, left), ur = index(row + 1, right);
      bond(i, ul);
      bond(i, ur);
      // Two triangles per sphere and row gap: (i, i+1, upper right) and (i, upper right, upper left),
      // counter-clockwise seen from outside (angle grows to the right, z upwards).
      std::array<std::uint32_t, 3> lower{i, index(row, k + 1), ur}, upper{i, ur, ul};
      for (auto* t : {&lower, &upper}) {
        // Orientation check: every face normal must point away from the axis.
        auto& v = *t;
        const Vec3 c = (ps.pos[v[0]] + ps.pos[v[1]] + ps.pos[v[2]]) / 3.0 - def.base_center;
        const Vec3 radial{c.x, c.y, 0.0};
        if (dot(cross(ps.pos[v[1]] - ps.pos[v[0]], ps.pos[v[2]] - ps.pos[v[0]]), radial) < 0) std::swap(v[1], v[2]);
        faces.vertex_id.push_back({ps.id[v[0]], ps.id[v[1]], ps.id[v[2]]});
      }
    }
  ps.reindex();
  bonds.finalize(ps);
  m.first = ps.id[first];
  for (std::size_t k = 0; k < def.around; ++k) {
    m.bottom.push_back(ps.id[index(0, k)]);
    m.top.push_back(ps.id[index(def.rows - 1, k)]);
  }
  faces.bottom_ring_id = m.bottom;
  faces.top_ring_id = m.top;
  faces.resolve(ps);
  return m;
}

}  // namespace grainlab::scenarios
