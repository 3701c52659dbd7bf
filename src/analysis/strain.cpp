#include "analysis/strain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace grainlab::analysis {

namespace {

// Cundall's best-fit strain of the points for_each(f) visits (f(j) for each index j), relative to
// point o for accuracy: false if they do not span 3D.
template <class ForEach>
bool fit_strain(ForEach&& for_each, const std::vector<Vec3>& x0, const std::vector<Vec3>& x1, std::size_t o,
                std::array<double, 6>& strain, double& eps_v, double& eps_s) {
  Vec3 xm, um;
  std::size_t count = 0;
  for_each([&](std::uint32_t j) {
    xm += x0[j] - x0[o];
    um += (x1[j] - x0[j]) - (x1[o] - x0[o]);
    ++count;
  });
  const double inv = 1.0 / double(count);
  xm *= inv;
  um *= inv;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero(), B = Eigen::Matrix3d::Zero();
  for_each([&](std::uint32_t j) {
    const Vec3 dx = (x0[j] - x0[o]) - xm, du = (x1[j] - x0[j]) - (x1[o] - x0[o]) - um;
    const Eigen::Vector3d ex(dx.x, dx.y, dx.z), eu(du.x, du.y, du.z);
    A.noalias() += ex * ex.transpose();
    B.noalias() += eu * ex.transpose();
  });
  // Points on a plane or a line leave L undetermined.
  const double scale = A.trace() / 3;
  if (!(scale > 0) || A.determinant() < 1e-9 * scale * scale * scale) return false;
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + B * A.inverse();
  // U = sqrt(F^T F) from the eigen decomposition of the right Cauchy-Green tensor.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(F.transpose() * F);
  const Eigen::Vector3d stretch = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix3d E = es.eigenvectors() * stretch.asDiagonal() * es.eigenvectors().transpose() - Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d dev = E - (E.trace() / 3) * Eigen::Matrix3d::Identity();
  strain = {E(0, 0), E(1, 1), E(2, 2), E(0, 1), E(0, 2), E(1, 2)};
  eps_v = 1 - F.determinant();
  eps_s = std::sqrt(2.0 / 3.0) * dev.norm();
  return true;
}

}  // namespace

LocalStrain best_fit_strain(const Neighbourhood& nb, const std::vector<Vec3>& x0, const std::vector<Vec3>& x1) {
  const std::size_t n = nb.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LocalStrain out;
  out.strain.assign(n, {nan, nan, nan, nan, nan, nan});
  out.eps_v.assign(n, nan);
  out.eps_s.assign(n, nan);
  out.valid.assign(n, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    // S = {i} + its neighbours.
    const std::uint32_t* nbr = nb.adj.data() + nb.offset[i];
    const std::size_t m = nb.degree(i);
    auto for_each = [&](auto&& f) {
      f(std::uint32_t(i));
      for (std::size_t k = 0; k < m; ++k) f(nbr[k]);
    };
    if (fit_strain(for_each, x0, x1, i, out.strain[i], out.eps_v[i], out.eps_s[i])) out.valid[i] = 1;
  }
  return out;
}

RegionStrain region_strain(const std::vector<Vec3>& x0, const std::vector<Vec3>& x1, const std::vector<std::uint8_t>& mask) {
  RegionStrain r;
  std::size_t first = x0.size();
  for (std::size_t i = 0; i < x0.size() && first == x0.size(); ++i)
    if (mask[i]) first = i;
  if (first == x0.size()) return r;
  auto for_each = [&](auto&& f) {
    for (std::size_t i = 0; i < x0.size(); ++i)
      if (mask[i]) f(std::uint32_t(i));
  };
  r.valid = fit_strain(for_each, x0, x1, first, r.strain, r.eps_v, r.eps_s);
  return r;
}

double dilatancy_angle_deg(const RegionStrain& r) {
  if (!r.valid) return std::numeric_limits<double>::quiet_NaN();
  const auto& e = r.strain;
  Eigen::Matrix3d E;
  E << e[0], e[3], e[4], e[3], e[1], e[5], e[4], e[5], e[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(E);
  const double d1 = es.eigenvalues()(2), d3 = es.eigenvalues()(0);
  if (!(d1 > d3)) return std::numeric_limits<double>::quiet_NaN();
  return std::asin(std::clamp((d1 + d3) / (d1 - d3), -1.0, 1.0)) * 180 / 3.14159265358979323846;
}

namespace {

// |Q2 diag(lambda, 1, 1) Q1^T - I|^2 with Q the branch's spherical-angle frame: the branch e,
// the horizontal h = (-sin gamma, cos gamma, 0) normal to it (gamma its azimuth, 0 for a vertical
// branch), and v = e x h.
double spherical_pair_d2(const Vec3& e0, const Vec3& e1, double lambda) {
  auto frame = [](const Vec3& e, Vec3& h, Vec3& v) {
    const double az = std::atan2(e.y, e.x);
    h = {-std::sin(az), std::cos(az), 0};
    v = cross(e, h);
  };
  Vec3 h0, v0, h1, v1;
  frame(e0, h0, v0);
  frame(e1, h1, v1);
  const double a[3] = {e1.x, e1.y, e1.z}, b[3] = {h1.x, h1.y, h1.z}, c[3] = {v1.x, v1.y, v1.z};
  const double p[3] = {e0.x, e0.y, e0.z}, q[3] = {h0.x, h0.y, h0.z}, r[3] = {v0.x, v0.y, v0.z};
  double d2 = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = lambda * a[i] * p[j] + b[i] * q[j] + c[i] * r[j] - (i == j ? 1.0 : 0.0);
      d2 += d * d;
    }
  return d2;
}

}  // namespace

double pair_effective_strain(const Vec3& d0, const Vec3& d1, PairRotation rotation) {
  const double l0 = norm(d0), l1 = norm(d1);
  const double lambda = l1 / l0;
  const Vec3 e0 = d0 / l0, e1 = d1 / l1;
  if (rotation == PairRotation::Spherical) return std::sqrt(2.0 / 3.0 * spherical_pair_d2(e0, e1, lambda));
  // The smallest rotation: |D|^2 = (lambda - 1)^2 + (lambda + 1) |e0 - e1|^2 (the same as
  // lambda^2 + 3 - 2 (lambda + 1) cos theta, without the cancellation near theta = 0).
  return std::sqrt(2.0 / 3.0 * ((lambda - 1) * (lambda - 1) + (lambda + 1) * norm2(e0 - e1)));
}

std::vector<double> effective_strain(const Neighbourhood& nb, const std::vector<Vec3>& x0, const std::vector<Vec3>& x1,
                                     PairRotation rotation) {
  const std::size_t n = nb.size();
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t m = nb.degree(i);
    if (m == 0) continue;
    double sum = 0;
    for (std::size_t k = nb.offset[i]; k < nb.offset[i + 1]; ++k) {
      const std::uint32_t j = nb.adj[k];
      sum += pair_effective_strain(x0[j] - x0[i], x1[j] - x1[i], rotation);
    }
    out[i] = sum / double(m);
  }
  return out;
}

}  // namespace grainlab::analysis
