// Gaussian coarse graining of particle data about a vertical axis, and the error-function fit
// of a shear band (the micro-shear-tester study, § 3.1 and § 3.3; docs/analysis.md).
//
// A particle i at x_i with weight q_i (1: number density; its volume: solid fraction) spreads
// as a 3D Gaussian of width w, G(x) = (2 pi w^2)^(-3/2) exp(-|x - x_i|^2 / (2 w^2)). Averaged
// over the azimuth about the axis (the z axis through `axis`), at (r, z):
//   K(r, z; i) = (2 pi w^2)^(-3/2) exp(-((r - r_i)^2 + (z - z_i)^2) / (2 w^2)) I0e(r r_i / w^2)
// with I0e(x) = exp(-x) I0(x), the exponentially scaled modified Bessel function, so that the
// field f(r, z) = sum_i q_i K(r, z; i) integrates to sum_i q_i over space. Profiles average it:
//   axial   f(z) = sum_i q_i g_w(z - z_i) / (pi R^2)           (over the section of radius R)
//   radial  f(r) = sum_i q_i K_2(r; i) [Phi((z1 - z_i)/w) - Phi((z0 - z_i)/w)] / (z1 - z0)
// with g_w the 1D Gaussian, K_2 the azimuthal average of the 2D Gaussian in the section and
// Phi the normal distribution function. A field per particle (an angular velocity v_i) is
// averaged with the number weights: v(r, z) = sum_i v_i K / sum_i K.
#pragma once
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::analysis {

// exp(-x) I0(x) for x >= 0 (the series below 50, the asymptotic expansion above it, relative
// error below 1e-12 in both).
double bessel_i0e(double x);

// The azimuthally averaged field sum_i q_i K(r, z; i) on the grid r[a] x z[b] (row-major, r
// outer), with r measured from the z axis through `axis`. q empty: all 1.
std::vector<double> axisymmetric_field(const std::vector<Vec3>& x, const std::vector<double>& q, const Vec3& axis,
                                       const std::vector<double>& r, const std::vector<double>& z, double w);
// sum_i q_i g_w(z - z_i) / (pi R^2) at each z.
std::vector<double> axial_profile(const std::vector<Vec3>& x, const std::vector<double>& q, double radius,
                                  const std::vector<double>& z, double w);
// The radial profile over the slab z0 < z < z1, at each r.
std::vector<double> radial_profile(const std::vector<Vec3>& x, const std::vector<double>& q, const Vec3& axis,
                                   const std::vector<double>& r, double z0, double z1, double w);

// v(z) = 1/2 - 1/2 erf((z - z_sb) / w_sb), fitted by least squares (Levenberg-Marquardt from
// the profile's half-crossing), with the standard errors of the parameters from the residuals:
// cov = s^2 (J^T J)^-1, s^2 = sum of squared residuals / (n - 2).
struct ErfFit {
  bool ok = false;        // converged, with at least 4 points and a crossing, z_sb inside the profile's z range, 0 < w_sb < that range
  double z_sb = 0, w_sb = 0;    // [m]
  double se_z = 0, se_w = 0;    // [m]
  double rms = 0;               // of the residuals [-]
  int iterations = 0;
};
ErfFit fit_erf_band(const std::vector<double>& z, const std::vector<double>& v);

}  // namespace grainlab::analysis
