#include "analysis/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace grainlab::analysis {

namespace {
constexpr double kPi = std::numbers::pi;

double radius_of(const Vec3& x, const Vec3& axis) { return std::hypot(x.x - axis.x, x.y - axis.y); }

double weight(const std::vector<double>& q, std::size_t i) { return q.empty() ? 1.0 : q[i]; }

// The azimuthal average of the 2D Gaussian of width w centred at radius ri, at radius r
// (integrates to 1 over the plane).
double ring_kernel(double r, double ri, double w) {
  const double d = r - ri;
  return std::exp(-d * d / (2 * w * w)) * bessel_i0e(r * ri / (w * w)) / (2 * kPi * w * w);
}

double gauss(double d, double w) { return std::exp(-d * d / (2 * w * w)) / (std::sqrt(2 * kPi) * w); }
double normal_cdf(double t) { return 0.5 * std::erfc(-t / std::sqrt(2.0)); }
}  // namespace

double bessel_i0e(double x) {
  x = std::fabs(x);
  if (x < 50) {  // I0(x) = sum (x^2/4)^k / (k!)^2
    const double y = 0.25 * x * x;
    double term = 1, sum = 1;
    for (int k = 1; k < 500 && term > 1e-17 * sum; ++k) {
      term *= y / (double(k) * k);
      sum += term;
    }
    return sum * std::exp(-x);
  }
  // exp(-x) I0(x) ~ (2 pi x)^(-1/2) sum_k ((2k - 1)!!)^2 / (k! (8x)^k)
  double term = 1, sum = 1;
  for (int k = 0; k < 30; ++k) {
    const double next = term * (2.0 * k + 1) * (2.0 * k + 1) / (8.0 * (k + 1) * x);
    if (next > term || next < 1e-17 * sum) break;  // (an asymptotic series: stop at its smallest term)
    term = next;
    sum += term;
  }
  return sum / std::sqrt(2 * kPi * x);
}

std::vector<double> axisymmetric_field(const std::vector<Vec3>& x, const std::vector<double>& q, const Vec3& axis,
                                       const std::vector<double>& r, const std::vector<double>& z, double w) {
  std::vector<double> f(r.size() * z.size(), 0.0);
  const double reach = 6 * w;  // (the kernel is below 1e-8 of its peak beyond it)
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < r.size(); ++a) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double ri = radius_of(x[i], axis);
      if (std::fabs(r[a] - ri) > reach) continue;
      const double ring = weight(q, i) * ring_kernel(r[a], ri, w);
      for (std::size_t b = 0; b < z.size(); ++b) {
        const double dz = z[b] - x[i].z;
        if (std::fabs(dz) <= reach) f[a * z.size() + b] += ring * gauss(dz, w);
      }
    }
  }
  return f;
}

std::vector<double> axial_profile(const std::vector<Vec3>& x, const std::vector<double>& q, double radius,
                                  const std::vector<double>& z, double w) {
  std::vector<double> f(z.size(), 0.0);
  const double section = kPi * radius * radius;
  for (std::size_t b = 0; b < z.size(); ++b) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += weight(q, i) * gauss(z[b] - x[i].z, w);
    f[b] = s / section;
  }
  return f;
}

std::vector<double> radial_profile(const std::vector<Vec3>& x, const std::vector<double>& q, const Vec3& axis,
                                   const std::vector<double>& r, double z0, double z1, double w) {
  std::vector<double> f(r.size(), 0.0);
  for (std::size_t a = 0; a < r.size(); ++a) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double ri = radius_of(x[i], axis);
      if (std::fabs(r[a] - ri) > 6 * w) continue;
      s += weight(q, i) * ring_kernel(r[a], ri, w) * (normal_cdf((z1 - x[i].z) / w) - normal_cdf((z0 - x[i].z) / w));
    }
    f[a] = s / (z1 - z0);
  }
  return f;
}

ErfFit fit_erf_band(const std::vector<double>& z, const std::vector<double>& v) {
  ErfFit fit;
  const std::size_t n = std::min(z.size(), v.size());
  if (n < 4) return fit;
  // Start: where the profile (sorted by z) first falls through 1/2, and the distance between
  // its falls through 0.84 and 0.16 (z_sb -+ w_sb / sqrt 2 for the model... roughly w_sb).
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return z[a] < z[b]; });
  auto crossing = [&](double level) {
    for (std::size_t k = 1; k < n; ++k) {
      const double v0 = v[order[k - 1]], v1 = v[order[k]];
      if ((v0 - level) * (v1 - level) <= 0 && v0 != v1) {
        const double t = (v0 - level) / (v0 - v1);
        return z[order[k - 1]] + t * (z[order[k]] - z[order[k - 1]]);
      }
    }
    return std::nan("");
  };
  double a = crossing(0.5);
  if (!std::isfinite(a)) return fit;
  const double hi = crossing(0.84), lo = crossing(0.16);
  const double span = z[order[n - 1]] - z[order[0]];
  double b = std::isfinite(hi) && std::isfinite(lo) && lo > hi ? (lo - hi) / std::sqrt(2.0) : 0.1 * span;
  if (!(b > 0)) b = 0.1 * span;
  auto residuals = [&](double za, double wb, double* jt = nullptr) {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = (z[i] - za) / wb;
      const double e = v[i] - (0.5 - 0.5 * std::erf(t));
      s += e * e;
      if (jt) {  // d model / d za, d model / d wb
        const double g = std::exp(-t * t) / std::sqrt(kPi);
        jt[2 * i] = g / wb;
        jt[2 * i + 1] = g * t / wb;
      }
    }
    return s;
  };
  std::vector<double> jac(2 * n);
  double lambda = 1e-3, s = residuals(a, b);
  for (fit.iterations = 0; fit.iterations < 200; ++fit.iterations) {
    residuals(a, b, jac.data());
    double jtj[3] = {0, 0, 0}, jte[2] = {0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      const double t = (z[i] - a) / b, e = v[i] - (0.5 - 0.5 * std::erf(t));
      const double j0 = jac[2 * i], j1 = jac[2 * i + 1];
      jtj[0] += j0 * j0; jtj[1] += j0 * j1; jtj[2] += j1 * j1;
      jte[0] += j0 * e; jte[1] += j1 * e;
    }
    bool improved = false;
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      const double m0 = jtj[0] * (1 + lambda), m2 = jtj[2] * (1 + lambda), det = m0 * m2 - jtj[1] * jtj[1];
      if (!(det > 0)) { lambda *= 10; continue; }
      const double da = (m2 * jte[0] - jtj[1] * jte[1]) / det, db = (m0 * jte[1] - jtj[1] * jte[0]) / det;
      const double na = a + da, nb = b + db;
      const double ns = nb > 0 ? residuals(na, nb) : std::numeric_limits<double>::infinity();
      if (ns < s) {
        const bool small = std::fabs(da) < 1e-12 * (std::fabs(a) + b) && std::fabs(db) < 1e-12 * b;
        a = na; b = nb;
        improved = true;
        lambda = std::max(lambda / 10, 1e-12);
        if (small || s - ns < 1e-15 * s) { s = ns; fit.ok = true; break; }
        s = ns;
      } else {
        lambda *= 10;
      }
    }
    if (fit.ok || !improved) { fit.ok = true; break; }
  }
  // Standard errors from J^T J at the optimum.
  residuals(a, b, jac.data());
  double jtj[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    jtj[0] += jac[2 * i] * jac[2 * i]; jtj[1] += jac[2 * i] * jac[2 * i + 1]; jtj[2] += jac[2 * i + 1] * jac[2 * i + 1];
  }
  const double det = jtj[0] * jtj[2] - jtj[1] * jtj[1], s2 = s / double(n - 2);
  // A band is found only inside the profile, narrower than it: a profile without a step (all
  // grains turning together) drives the fit off to a meaningless flat erf.
  fit.ok = fit.ok && det > 0 && a >= z[order[0]] && a <= z[order[n - 1]] && b > 0 && b < span;
  fit.z_sb = a;
  fit.w_sb = b;
  fit.se_z = det > 0 ? std::sqrt(s2 * jtj[2] / det) : std::nan("");
  fit.se_w = det > 0 ? std::sqrt(s2 * jtj[0] / det) : std::nan("");
  fit.rms = std::sqrt(s / double(n));
  return fit;
}

}  // namespace grainlab::analysis
