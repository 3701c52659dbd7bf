#include "analysis/stress.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <unordered_map>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "core/error.hpp"
#include "io/vtu.hpp"

namespace grainlab::analysis {
namespace {
constexpr double kPi = std::numbers::pi;
}

ContactSet read_contact_frame(const std::string& path) {
  const io::VtuArrays a = io::read_vtu(path);
  const std::size_t n = a.data.count("id_a") ? a.data.at("id_a").size() : 0;
  auto need = [&](const char* name, int comps) -> const std::vector<double>& {
    const auto it = a.data.find(name);
    if (it == a.data.end() || a.components.at(name) != comps || it->second.size() != n * std::size_t(comps))
      throw InputError(fmt::format("{}: not a contact frame with array '{}' ({} components){}", path, name, comps,
                                   std::string(name) == "point" ? " (written by an older grainlab: run again for stresses)" : ""));
    return it->second;
  };
  const auto &ia = need("id_a", 1), &ib = need("id_b_or_wall", 1), &wall = need("wall_contact", 1);
  const auto &f = need("force", 3), &p = need("point", 3), &nn = need("normal", 3);
  ContactSet c;
  c.source = path;
  for (std::size_t q = 0; q < n; ++q) {
    c.id_a.push_back(std::int64_t(ia[q]));
    c.id_b.push_back(std::int64_t(ib[q]));
    c.wall.push_back(wall[q] != 0);
    c.force.push_back({f[3 * q], f[3 * q + 1], f[3 * q + 2]});
    c.point.push_back({p[3 * q], p[3 * q + 1], p[3 * q + 2]});
    c.normal.push_back({nn[3 * q], nn[3 * q + 1], nn[3 * q + 2]});
  }
  return c;
}

std::vector<Sym3> force_moments(const std::vector<std::int64_t>& ids, const std::vector<Vec3>& pos, const ContactSet& c) {
  std::unordered_map<std::int64_t, std::size_t> where;
  where.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) where.emplace(ids[i], i);
  std::vector<Sym3> m(ids.size(), Sym3{});
  auto add = [&](std::size_t p, const Vec3& arm, const Vec3& f) {
    Sym3& s = m[p];
    s[0] += arm.x * f.x;
    s[1] += arm.y * f.y;
    s[2] += arm.z * f.z;
    s[3] += 0.5 * (arm.x * f.y + arm.y * f.x);
    s[4] += 0.5 * (arm.x * f.z + arm.z * f.x);
    s[5] += 0.5 * (arm.y * f.z + arm.z * f.y);
  };
  for (std::size_t q = 0; q < c.size(); ++q) {
    if (const auto it = where.find(c.id_a[q]); it != where.end()) add(it->second, c.point[q] - pos[it->second], c.force[q]);
    if (c.wall[q]) continue;
    if (const auto it = where.find(c.id_b[q]); it != where.end()) add(it->second, c.point[q] - pos[it->second], -c.force[q]);
  }
  return m;
}

PrincipalStress principal(const Sym3& s) {
  Eigen::Matrix3d S;
  S << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(S);
  PrincipalStress r;
  r.sigma = s;
  r.s1 = es.eigenvalues()(2);
  r.s2 = es.eigenvalues()(1);
  r.s3 = es.eigenvalues()(0);
  const Eigen::Vector3d d = es.eigenvectors().col(2);
  r.dir1 = normalized(Vec3{d(0), d(1), d(2)});
  if (r.dir1.z < 0) r.dir1 = -r.dir1;
  const Eigen::Vector3d d3 = es.eigenvectors().col(0);
  r.dir3 = normalized(Vec3{d3(0), d3(1), d3(2)});
  if (r.dir3.z < 0) r.dir3 = -r.dir3;
  r.s1_inclination_deg = std::acos(std::clamp(r.dir1.z, -1.0, 1.0)) * 180 / kPi;
  r.p = (r.s1 + r.s2 + r.s3) / 3;
  r.q = std::sqrt(0.5 * ((r.s1 - r.s2) * (r.s1 - r.s2) + (r.s2 - r.s3) * (r.s2 - r.s3) + (r.s3 - r.s1) * (r.s3 - r.s1)));
  return r;
}

Sym3 average_stress(const std::vector<Sym3>& moments, const std::vector<double>& volumes, const std::vector<std::uint8_t>& mask,
                    double* volume) {
  Sym3 sum{};
  double v = 0;
  for (std::size_t p = 0; p < moments.size(); ++p) {
    if (!mask[p] || !std::isfinite(volumes[p])) continue;
    for (int k = 0; k < 6; ++k) sum[std::size_t(k)] += moments[p][std::size_t(k)];
    v += volumes[p];
  }
  if (volume) *volume = v;
  if (!(v > 0)) return Sym3{std::nan(""), std::nan(""), std::nan(""), std::nan(""), std::nan(""), std::nan("")};
  for (double& x : sum) x = -x / v;
  return sum;
}

Sym3 fabric(const std::vector<Vec3>& normals) {
  Sym3 f{};
  for (const Vec3& n : normals) {
    f[0] += n.x * n.x; f[1] += n.y * n.y; f[2] += n.z * n.z;
    f[3] += n.x * n.y; f[4] += n.x * n.z; f[5] += n.y * n.z;
  }
  if (!normals.empty())
    for (double& x : f) x /= double(normals.size());
  return f;
}

DirectionHistogram direction_histogram(const std::vector<Vec3>& normals, const std::vector<double>& weights, int n_cos, int n_phi) {
  DirectionHistogram h;
  h.n_cos = n_cos;
  h.n_phi = n_phi;
  h.count.assign(std::size_t(n_cos * n_phi), 0);
  h.force.assign(std::size_t(n_cos * n_phi), 0);
  h.solid_angle = 2 * kPi / double(n_cos * n_phi);  // the hemisphere in equal-area bins
  for (std::size_t q = 0; q < normals.size(); ++q) {
    if (!isfinite(normals[q]) || !(norm2(normals[q]) > 0)) continue;  // no direction
    Vec3 n = normalized(normals[q]);
    if (n.z < 0) n = -n;
    const int ic = std::min(n_cos - 1, int(n.z * n_cos));
    double phi = std::atan2(n.y, n.x);
    if (phi < 0) phi += 2 * kPi;
    const int ip = std::min(n_phi - 1, int(phi / (2 * kPi) * n_phi));
    const std::size_t b = std::size_t(ic * n_phi + ip);
    h.count[b] += 1;
    h.force[b] += weights.empty() ? 1.0 : weights[q];
  }
  return h;
}

}  // namespace grainlab::analysis
