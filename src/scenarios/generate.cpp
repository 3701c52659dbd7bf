#include "scenarios/generate.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "scenarios/spatial_order.hpp"

namespace grainlab::scenarios {

namespace {

struct HashGrid {
  double h;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  static std::uint64_t key(long x, long y, long z) {
    return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) | std::uint64_t(z & 0x1FFFFF);
  }
  long c(double v) const { return long(std::floor(v / h)); }
};

// The spheres placed so far (those already in the store first), hashed on cells of twice the
// largest radius, so that an overlap test looks at 27 cells.
struct Occupied {
  HashGrid grid;
  std::vector<Vec3> x;
  std::vector<double> r;
  void insert(const Vec3& p, double radius) {
    x.push_back(p);
    r.push_back(radius);
    grid.cells[HashGrid::key(grid.c(p.x), grid.c(p.y), grid.c(p.z))].push_back(std::uint32_t(x.size() - 1));
  }
  bool free(const Vec3& p, double radius) const {
    const long cx = grid.c(p.x), cy = grid.c(p.y), cz = grid.c(p.z);
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          auto it = grid.cells.find(HashGrid::key(cx + dx, cy + dy, cz + dz));
          if (it == grid.cells.end()) continue;
          for (std::uint32_t j : it->second) {
            const double s = radius + r[j];
            if (norm2(p - x[j]) < s * s) return false;
          }
        }
    return true;
  }
};

// The free bodies of ps and the clumps' bounding spheres (a clump is kept apart by its
// bounding sphere, not by its members), for new bodies up to radius r_new.
Occupied occupied_by(const ParticleStore& ps, const ClumpStore* clumps, double r_new) {
  double r_existing = 0;
  for (double r : ps.radius) r_existing = std::max(r_existing, r);
  if (clumps)
    for (double r : clumps->body.radius) r_existing = std::max(r_existing, r);
  Occupied o{HashGrid{2.0 * std::max(r_new, r_existing), {}}, {}, {}};
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.body[i] == ParticleStore::kNoBody) o.insert(ps.pos[i], ps.radius[i]);
  if (clumps)
    for (std::size_t c = 0; c < clumps->size(); ++c) o.insert(clumps->body.pos[c], clumps->body.radius[c]);
  return o;
}

// Spheres on a close-packed lattice filling the region (GenerateDef::lattice).
void generate_lattice(const GenerateDef& def, ParticleStore& ps, const ClumpStore* clumps) {
  const double radius = def.radius_max, d = 2 * radius;
  const std::vector<Vec3> sites =
      def.region == Region::Box
          ? lattice_sites_box(def.lattice, d, radius, def.box_min, def.box_max)
          : lattice_sites_cylinder(def.lattice, d, radius, def.cylinder_base, def.cylinder_radius, def.cylinder_height);
  const Occupied occupied = occupied_by(ps, clumps, radius);
  Rng rng(def.seed);
  const double r_top = radius * (1 - def.position_noise), jiggle = radius * def.position_noise;
  std::vector<Vec3> x;
  std::vector<double> r;
  x.reserve(sites.size());
  r.reserve(sites.size());
  for (const Vec3& site : sites) {
    if (!occupied.free(site, radius)) continue;
    Vec3 p = site;
    if (jiggle > 0) {  // uniform in a ball of radius jiggle
      Vec3 u;
      do { u = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}; } while (norm2(u) > 1.0);
      p = site + jiggle * u;
    }
    x.push_back(p);
    r.push_back(def.radius_noise > 0 ? r_top * (1 - def.radius_noise * rng.uniform()) : r_top);
  }
  if (x.empty())
    throw InputError(def.where + fmt::format(": no lattice site of spacing {} m fits in the region (or every one is on a "
                                             "particle already there); enlarge the region or lower the radius", d));
  append_spheres(ps, x, r, def.density, def.material, def.velocity);
}

}  // namespace

namespace {

// A diameter from a grading curve by mass: the number density is the mass density over the
// grain's mass, (dF/dd) d^-k, which on each linear piece integrates in closed form; a piece is
// drawn by its share of the number, then d by inverting its cumulative number.
double draw_graded_diameter(const GenerateDef& def, Rng& rng) {
  const auto& g = def.grading;
  const double k = def.grading_exponent;
  auto integral = [k](double a, double b) {  // of d^-k over [a, b]
    return std::fabs(k - 1) < 1e-12 ? std::log(b / a) : (std::pow(b, 1 - k) - std::pow(a, 1 - k)) / (1 - k);
  };
  double total = 0;
  for (std::size_t i = 1; i < g.size(); ++i)
    total += (g[i].second - g[i - 1].second) / (g[i].first - g[i - 1].first) * integral(g[i - 1].first, g[i].first);
  double u = rng.uniform() * total;
  for (std::size_t i = 1; i < g.size(); ++i) {
    const double a = g[i - 1].first, b = g[i].first, c = (g[i].second - g[i - 1].second) / (b - a);
    const double w = c * integral(a, b);
    if (u >= w && i + 1 < g.size()) {
      u -= w;
      continue;
    }
    if (!(w > 0)) continue;
    const double v = std::clamp(u / w, 0.0, 1.0);  // the share of this piece's number below d
    if (std::fabs(k - 1) < 1e-12) return a * std::pow(b / a, v);
    const double pa = std::pow(a, 1 - k), pb = std::pow(b, 1 - k);
    return std::pow(pa + v * (pb - pa), 1 / (1 - k));
  }
  return g.back().first;
}

}  // namespace

double draw_radius(const GenerateDef& def, Rng& rng) {
  if (def.distribution == SizeDistribution::Uniform) return rng.uniform(def.radius_min, def.radius_max);
  if (def.distribution == SizeDistribution::Grading) return 0.5 * draw_graded_diameter(def, rng);
  double r;
  int tries = 0;
  do {
    r = def.radius_median * std::exp(def.radius_sigma * rng.normal());
    if (++tries > 10000)
      throw InputError(def.where + ": radius_range keeps almost no part of the lognormal distribution; widen it");
  } while (r < def.radius_min || r > def.radius_max);
  return r;
}

void generate_particles(const GenerateDef& def, ParticleStore& ps, ClumpStore* clumps,
                        const std::vector<ClumpShape>* clump_shapes) {
  if (def.lattice != Lattice::None) return generate_lattice(def, ps, clumps);
  Rng rng(def.seed);
  // Radii first, largest first: large particles are the hardest to place. For grains the
  // radius is the bounding radius of the template drawn for the particle.
  std::vector<double> radii(def.count);
  std::vector<std::pair<double, std::size_t>> drawn(def.count);  // (radius, grain kind)
  if (def.one_per_kind && def.count != def.grains.size())
    throw InputError(def.where + ": one grain per kind needs count = the number of kinds");
  const std::size_t classes = std::max<std::size_t>(def.size_classes, 1);
  const std::size_t templates = def.grains.size() / classes;
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    auto& [r, kind] = drawn[k];
    if (def.one_per_kind) {  // (grains made one by one, each its own shape)
      kind = k;
      r = def.grains[k].bounding_radius;
      continue;
    }
    kind = 0;
    if (def.grains.empty()) {
      r = def.sphere_scale * draw_radius(def, rng);
      continue;
    }
    kind = std::min(templates - 1, std::size_t(rng.uniform() * double(templates)));
    if (def.size_classes > 0) {
      const double req = draw_radius(def, rng);
      const double t = def.radius_max > def.radius_min ? std::log(req / def.radius_min) / std::log(def.radius_max / def.radius_min) : 0;
      kind = kind * classes + std::min(classes - 1, std::size_t(std::max(0.0, t) * double(classes)));
    }
    r = def.grains[kind].bounding_radius;
  }
  std::sort(drawn.begin(), drawn.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  for (std::size_t k = 0; k < drawn.size(); ++k) radii[k] = drawn[k].first;
  const double r_big = radii.empty() ? 1.0 : radii.front();
  Occupied placed = occupied_by(ps, clumps, r_big);
  const std::size_t n_existing = placed.x.size();

  // The region's height from the particles' volume at full size (fill_porosity).
  double cylinder_height = def.cylinder_height;
  Vec3 box_max = def.box_max;
  if (def.fill_porosity > 0) {
    constexpr double kPi = 3.14159265358979323846;
    double volume = 0;
    for (const auto& [r, kind] : drawn) volume += def.grains.empty() ? 4.0 / 3.0 * kPi * r * r * r : def.grains[kind].volume;
    volume /= def.sphere_scale * def.sphere_scale * def.sphere_scale;
    const double area = def.region == Region::Cylinder ? kPi * def.cylinder_radius * def.cylinder_radius
                                                       : (def.box_max.x - def.box_min.x) * (def.box_max.y - def.box_min.y);
    const double height = volume / ((1 - def.fill_porosity) * area);
    if (def.region == Region::Cylinder) cylinder_height = height;
    else box_max.z = def.box_min.z + height;
    if (!(height > 2 * r_big))
      throw InputError(def.where + fmt::format(": at porosity {:.3g} the particles fill only {:.3g} m of height, less than "
                                               "the largest one's diameter; narrow the region or add particles",
                                               def.fill_porosity, height));
  }
  const std::size_t budget = def.max_attempts ? def.max_attempts : 200 * std::max<std::size_t>(def.count, 1);
  std::size_t attempts = 0;
  for (double r : radii) {
    bool ok = false;
    while (!ok) {
      if (++attempts > budget)
        throw InputError(def.where + ": could place only " + std::to_string(placed.x.size() - n_existing) + " of " +
                         std::to_string(def.count) +
                         " particles without overlap; enlarge the region, reduce count, or raise max_attempts" +
                         (def.sphere_scale != 1 ? std::string(" (or lower [triaxial] growth_from: they are placed at that size)") : std::string()));
      Vec3 x;
      if (def.region == Region::Box) {
        for (int k = 0; k < (def.planar ? 2 : 3); ++k) x[k] = rng.uniform(def.box_min[k] + r, box_max[k] - r);
      } else {
        const double rr = def.cylinder_radius - r;
        double u, v;
        do { u = rng.uniform(-1, 1); v = rng.uniform(-1, 1); } while (u * u + v * v > 1.0);
        x = def.cylinder_base + Vec3{rr * u, rr * v, rng.uniform(r, cylinder_height - r)};
      }
      ok = placed.free(x, r);
      if (ok) placed.insert(x, r);
    }
  }
  const std::vector<Vec3> new_x(placed.x.begin() + std::ptrdiff_t(n_existing), placed.x.end());
  if (def.grains.empty()) {
    append_spheres(ps, new_x, std::vector<double>(placed.r.begin() + std::ptrdiff_t(n_existing), placed.r.end()), def.density,
                   def.material, def.velocity);
    return;
  }
  // Grains: uniformly random orientations (Shoemake 1992), drawn in placement order, then
  // stored in spatial order like spheres.
  std::vector<Quat> q(new_x.size());
  for (Quat& o : q) {
    if (def.planar) {  // 2D: a uniform turn about z
      o = quat_from_rotation_vector({0, 0, 6.283185307179586 * rng.uniform()});
      continue;
    }
    const double u1 = rng.uniform(), u2 = 6.283185307179586 * rng.uniform(), u3 = 6.283185307179586 * rng.uniform();
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    o = normalized(Quat{b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3)});
  }
  std::vector<std::size_t> kinds(new_x.size());
  for (std::size_t k = 0; k < kinds.size(); ++k) kinds[k] = drawn[k].second;
  if (def.clumps) append_clumps(*clumps, ps, *clump_shapes, new_x, q, kinds, def.grains, def.density, def.material, def.velocity);
  else append_grains(ps, new_x, q, kinds, def.grains, def.density, def.material, def.velocity);
}

}  // namespace grainlab::scenarios
