#include "shapes/sources.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace grainlab::shapes {

Implicit sphere_implicit(double radius) {
  return [radius](const Vec3& x) { return norm(x) - radius; };
}

Implicit ellipsoid_implicit(const Vec3& s) {
  const double scale = std::min({s.x, s.y, s.z});
  return [s, scale](const Vec3& x) {
    return scale * (std::sqrt(x.x * x.x / (s.x * s.x) + x.y * x.y / (s.y * s.y) + x.z * x.z / (s.z * s.z)) - 1.0);
  };
}

Implicit superellipsoid_implicit(const Vec3& s, double eps_e, double eps_n) {
  const double scale = std::min({s.x, s.y, s.z});
  return [s, eps_e, eps_n, scale](const Vec3& x) {
    const double ax = std::pow(std::fabs(x.x / s.x), 2.0 / eps_e), ay = std::pow(std::fabs(x.y / s.y), 2.0 / eps_e);
    const double az = std::pow(std::fabs(x.z / s.z), 2.0 / eps_n);
    return scale * (std::pow(std::pow(ax + ay, eps_e / eps_n) + az, eps_n / 2.0) - 1.0);
  };
}

ShapeSource sand_source(const SandParams& p) {
  struct Wave {
    Vec3 k;  // wave vector on the unit sphere (direction times wave number)
    double amplitude, phase;
  };
  constexpr int kWaves = 96;
  constexpr double kMinK = 1.0, kMaxK = 16.0;
  std::vector<Wave> waves;
  Rng rng(p.seed * 0x9E3779B97F4A7C15ULL + 12345);
  const double slope = 3.0 - 2.0 * p.angularity;
  for (int j = 0; j < kWaves; ++j) {
    Vec3 d{rng.normal(), rng.normal(), rng.normal()};
    while (!(norm2(d) > 1e-12)) d = {rng.normal(), rng.normal(), rng.normal()};
    const double k = kMinK * std::pow(kMaxK / kMinK, rng.uniform());
    waves.push_back({k * normalized(d), std::pow(k, -slope), 6.283185307179586 * rng.uniform()});
  }
  // The field is tabulated on a cube map (kM x kM cells a face, bilinear inside a face; the
  // samples on shared edges coincide, so the radius is continuous): the implicit function is
  // then cheap, and the mean and RMS of the field are set exactly (weighted by solid angle).
  constexpr int kM = 96, kS = kM + 1;
  struct Table {
    std::vector<double> g;  // 6 faces x kS x kS
    static Vec3 direction(int face, double s, double t) {
      Vec3 x;
      const int fa = face / 2, ua = (fa + 1) % 3, va = (fa + 2) % 3;
      x[fa] = face % 2 ? -1.0 : 1.0;
      x[ua] = s;
      x[va] = t;
      return normalized(x);
    }
    double at(const Vec3& u) const {
      const Vec3 a{std::fabs(u.x), std::fabs(u.y), std::fabs(u.z)};
      const int fa = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
      const int ua = (fa + 1) % 3, va = (fa + 2) % 3, face = 2 * fa + (u[fa] < 0);
      const double su = (u[ua] / a[fa] + 1.0) * 0.5 * kM, sv = (u[va] / a[fa] + 1.0) * 0.5 * kM;
      const int i = std::clamp(int(su), 0, kM - 1), j = std::clamp(int(sv), 0, kM - 1);
      const double fx = std::clamp(su - i, 0.0, 1.0), fy = std::clamp(sv - j, 0.0, 1.0);
      const double* b = &g[(std::size_t(face) * kS + j) * kS + i];
      return (b[0] * (1 - fx) + b[1] * fx) * (1 - fy) + (b[kS] * (1 - fx) + b[kS + 1] * fx) * fy;
    }
  };
  auto table = std::make_shared<Table>();
  table->g.resize(6 * kS * kS);
  double sw = 0, s1 = 0, s2 = 0;
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < kS; ++j)
      for (int i = 0; i < kS; ++i) {
        const double s = 2.0 * i / kM - 1.0, t = 2.0 * j / kM - 1.0;
        const Vec3 u = Table::direction(face, s, t);
        double g = 0;
        for (const Wave& w : waves) g += w.amplitude * std::cos(dot(w.k, u) + w.phase);
        table->g[(std::size_t(face) * kS + j) * kS + i] = g;
        const double weight = std::pow(1.0 + s * s + t * t, -1.5);  // solid angle of the sample
        sw += weight; s1 += weight * g; s2 += weight * g * g;
      }
  const double mean = s1 / sw, rms = std::sqrt(std::max(s2 / sw - mean * mean, 1e-300));
  for (double& g : table->g) g = p.roughness * (g - mean) / rms;
  const Vec3 s = p.semi_axes;
  // Radius of the grain in unit direction u.
  auto radius = [table, s](const Vec3& u) {
    const double e = std::sqrt(u.x * u.x / (s.x * s.x) + u.y * u.y / (s.y * s.y) + u.z * u.z / (s.z * s.z));
    return std::exp(table->at(u)) / e;
  };
  ShapeSource src;
  const double r_min = std::min({s.x, s.y, s.z});
  src.f = [radius, r_min](const Vec3& x) {
    const double r = norm(x);
    if (r < 1e-9 * r_min) return -r_min;
    return r - radius(x / r);
  };
  // Box: the extent over many directions plus a margin for what the sampling misses.
  const int kDirs = 20000;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  Vec3 lo, hi;
  for (int q = 0; q < kDirs; ++q) {
    const double z = 1.0 - (2.0 * q + 1.0) / kDirs, rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 u{rho * std::cos(golden * q), rho * std::sin(golden * q), z};
    const Vec3 x = radius(u) * u;
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], x[a]); hi[a] = std::max(hi[a], x[a]); }
  }
  const double margin = 0.05 * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  src.lo = lo - Vec3{margin, margin, margin};
  src.hi = hi + Vec3{margin, margin, margin};
  return src;
}

namespace {

// Squared Euclidean distance transform of one line (Felzenszwalb & Huttenlocher 2012):
// d[q] = min_p (q - p)^2 + f[p], by the lower envelope of parabolas.
void edt_line(const double* f, int n, std::ptrdiff_t stride, double* d, std::vector<int>& v, std::vector<double>& z,
              std::vector<double>& fl) {
  for (int q = 0; q < n; ++q) fl[q] = f[q * stride];
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = ((fl[q] + double(q) * q) - (fl[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = ((fl[q] + double(q) * q) - (fl[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q * stride] = (q - v[k]) * double(q - v[k]) + fl[v[k]];
  }
}

// Squared distance from every voxel to the nearest voxel where `target` is true.
std::vector<double> squared_edt(const std::vector<char>& target, const std::array<int, 3>& n) {
  constexpr double kInf = 1e20;
  const std::size_t total = target.size();
  std::vector<double> d(total);
  for (std::size_t q = 0; q < total; ++q) d[q] = target[q] ? 0.0 : kInf;
  const int nmax = std::max({n[0], n[1], n[2]});
  std::vector<int> v(nmax);
  std::vector<double> z(nmax + 1), fl(nmax);
  const std::ptrdiff_t stride[3] = {1, n[0], std::ptrdiff_t(n[0]) * n[1]};
  std::vector<double> tmp(total);
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int j = 0; j < n[a2]; ++j)
      for (int i = 0; i < n[a1]; ++i) {
        const std::ptrdiff_t start = i * stride[a1] + j * stride[a2];
        edt_line(d.data() + start, n[axis], stride[axis], tmp.data() + start, v, z, fl);
      }
    d.swap(tmp);
  }
  return d;
}

}  // namespace

ShapeSource voxel_source(const imaging::LabelVolume& vol, std::uint32_t label, double h, const std::string& what,
                         const imaging::LabelBox* box) {
  std::array<int, 3> lo{vol.n[0], vol.n[1], vol.n[2]}, hi{-1, -1, -1};
  if (box) {
    lo = box->lo;
    hi = box->hi;
  } else {
    for (int k = 0; k < vol.n[2]; ++k)
      for (int j = 0; j < vol.n[1]; ++j)
        for (int i = 0; i < vol.n[0]; ++i)
          if (vol.at(i, j, k) == label) {
            lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
            hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
          }
  }
  if (hi[0] < 0) throw InputError(what + ": label " + std::to_string(label) + " has no voxels");
  // The label's bounding box and a margin of background (voxels beyond the volume count as
  // background), so that the distance field reaches past the surface.
  constexpr int kMargin = 3;
  LevelSetGrid g;
  g.spacing = h;
  std::array<int, 3> o{};
  for (int a = 0; a < 3; ++a) {
    o[a] = lo[a] - kMargin;
    g.n[a] = hi[a] - lo[a] + 1 + 2 * kMargin;
  }
  g.origin = h * Vec3{double(o[0]), double(o[1]), double(o[2])};
  const std::size_t total = std::size_t(g.n[0]) * g.n[1] * g.n[2];
  std::vector<char> inside(total), outside(total);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const int x = i + o[0], y = j + o[1], z = k + o[2];
        const bool in = x >= 0 && y >= 0 && z >= 0 && x < vol.n[0] && y < vol.n[1] && z < vol.n[2] &&
                        vol.at(x, y, z) == label;
        inside[g.index(i, j, k)] = in;
        outside[g.index(i, j, k)] = !in;
      }
  const std::vector<double> to_inside = squared_edt(inside, g.n), to_outside = squared_edt(outside, g.n);
  std::vector<double> phi(total);
  std::size_t count = 0;
  for (std::size_t q = 0; q < total; ++q) {
    phi[q] = h * (inside[q] ? 0.5 - std::sqrt(to_outside[q]) : std::sqrt(to_inside[q]) - 0.5);
    count += inside[q];
  }
  g.set_phi(phi);
  ShapeSource src;
  src.volume = double(count) * h * h * h;
  src.lo = h * Vec3{lo[0] - 0.5, lo[1] - 0.5, lo[2] - 0.5};
  src.hi = h * Vec3{hi[0] + 0.5, hi[1] + 0.5, hi[2] + 0.5};
  auto grid = std::make_shared<const LevelSetGrid>(std::move(g));
  src.f = [grid](const Vec3& x) { return grid->value(x); };
  return src;
}

}  // namespace grainlab::shapes
