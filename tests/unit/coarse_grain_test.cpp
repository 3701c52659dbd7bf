// Gaussian coarse graining about an axis and the error-function band fit
// (analysis/coarse_grain.hpp): the scaled Bessel function, a lattice's number density, a
// two-density column's profile, and the fit's parameters against their standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/coarse_grain.hpp"
#include "core/rng.hpp"

namespace grainlab::analysis {
namespace {

TEST(CoarseGrain, ScaledBesselMatchesTheLibrary) {
  for (double x : {0.0, 1e-3, 0.5, 5.0, 30.0, 49.9, 50.1, 120.0, 600.0}) {
    const double ref = std::cyl_bessel_i(0.0, x) * std::exp(-x);
    EXPECT_NEAR(bessel_i0e(x), ref, 1e-12 * ref) << x;
  }
}

// A simple cubic lattice of spacing a in the cylinder r < radius, |z| < half (points at
// (i + 1/2) a, so that each stands for its cube).
std::vector<Vec3> lattice(double a, double radius, double z0, double z1) {
  std::vector<Vec3> x;
  const int n = int(radius / a) + 1;
  for (int i = -n; i < n; ++i)
    for (int j = -n; j < n; ++j)
      for (double z = z0 + 0.5 * a; z < z1; z += a) {
        const Vec3 p{(i + 0.5) * a, (j + 0.5) * a, z};
        if (std::hypot(p.x, p.y) < radius) x.push_back(p);
      }
  return x;
}

TEST(CoarseGrain, ALatticeGivesItsNumberDensity) {
  // n = 1 / a^3 inside, for w of the spacing: the lattice's Fourier modes are damped by
  // exp(-(2 pi w / a)^2 / 2) ~ 3e-9.
  const double a = 1e-5, w = 1e-5;
  const std::vector<Vec3> x = lattice(a, 2e-4, -2e-4, 2e-4);
  const std::vector<double> r = {0.0, 5e-5, 1e-4}, z = {-5e-5, 0.0, 3e-5};
  const std::vector<double> f = axisymmetric_field(x, {}, {0, 0, 0}, r, z, w);
  for (double v : f) EXPECT_NEAR(v * a * a * a, 1.0, 1e-6);
  // Weights: the solid fraction of spheres of radius a/2 is pi/6 on this lattice.
  const double vol = M_PI / 6 * a * a * a;
  const std::vector<double> q(x.size(), vol);
  EXPECT_NEAR(axisymmetric_field(x, q, {0, 0, 0}, {5e-5}, {0.0}, w)[0], M_PI / 6, 1e-6);
  const std::vector<double> rad = radial_profile(x, {}, {0, 0, 0}, {0.0, 8e-5}, -1e-4, 1e-4, w);
  for (double v : rad) EXPECT_NEAR(v * a * a * a, 1.0, 1e-6);
}

TEST(CoarseGrain, TwoDensityColumnHasAnErfProfile) {
  // Below z = 0 spacing a (n1 = 1/a^3), above it a/2 (n2 = 8 n1): n(z) = n1 + (n2 - n1) Phi(z/w),
  // over the section pi R^2 that holds the lattice points (their count over the layer's area).
  const double a = 1e-5, w = 2e-5, radius = 3e-4;
  std::vector<Vec3> x = lattice(a, radius, -3e-4, 0.0);
  const std::vector<Vec3> top = lattice(0.5 * a, radius, 0.0, 3e-4);
  x.insert(x.end(), top.begin(), top.end());
  // The section each lattice really fills: its points per layer times the cell's area.
  const double n1 = 1 / (a * a * a), n2 = 8 * n1;
  const double per_layer1 = double(lattice(a, radius, 0, a).size()), per_layer2 = double(lattice(0.5 * a, radius, 0, 0.5 * a).size());
  const double area = M_PI * radius * radius;
  const double f1 = per_layer1 * a * a / area, f2 = per_layer2 * 0.25 * a * a / area;  // (~1: the rim's share)
  for (double z : {-1.5e-4, -4e-5, -1e-5, 0.0, 1e-5, 2.5e-5, 1.5e-4}) {
    const double phi = 0.5 * std::erfc(-z / (w * std::sqrt(2.0)));
    const double expected = n1 * f1 + (n2 * f2 - n1 * f1) * phi;
    // (at the interface the layers' sum is the erf only to O((a/w)^2): a midpoint rule that ends there)
    const double tol = std::fabs(z) > 4 * w ? 1e-6 : 2e-3;
    EXPECT_NEAR(axial_profile(x, {}, radius, {z}, w)[0] / expected, 1.0, tol) << z;
  }
}

TEST(CoarseGrain, ErfFitRecoversTheBandWithinItsStandardErrors) {
  // 400 noisy profiles of a band at 0.12 mm, 2 w = 0.23 mm (the study's), 0.03 of noise, on
  // 80 heights over 1 mm: the true values lie within one standard error in ~68 % of the fits.
  const double z_sb = 0.12e-3, w_sb = 0.115e-3, noise = 0.03;
  Rng rng(11);
  std::vector<double> z(80);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 1e-3 * double(i) / double(z.size() - 1);
  int within1 = 0, within3z = 0, within3w = 0, fits = 400;
  double mean_z = 0;
  for (int k = 0; k < fits; ++k) {
    std::vector<double> v(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) v[i] = 0.5 - 0.5 * std::erf((z[i] - z_sb) / w_sb) + noise * rng.normal();
    const ErfFit f = fit_erf_band(z, v);
    ASSERT_TRUE(f.ok);
    within1 += std::fabs(f.z_sb - z_sb) < f.se_z;
    within3z += std::fabs(f.z_sb - z_sb) < 3 * f.se_z;
    within3w += std::fabs(f.w_sb - w_sb) < 3 * f.se_w;
    mean_z += f.z_sb / fits;
    EXPECT_NEAR(f.rms, noise, 0.3 * noise);
  }
  EXPECT_GT(within1, 0.58 * fits);
  EXPECT_LT(within1, 0.78 * fits);
  EXPECT_GT(within3z, 0.98 * fits);
  EXPECT_GT(within3w, 0.98 * fits);
  EXPECT_NEAR(mean_z, z_sb, 0.02 * z_sb);
  // A profile without a crossing is no band.
  EXPECT_FALSE(fit_erf_band(z, std::vector<double>(z.size(), 0.9)).ok);
}

}  // namespace
}  // namespace grainlab::analysis
