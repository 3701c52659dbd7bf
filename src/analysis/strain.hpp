// Local strain of each grain between two frames, from the motion of its Delaunay neighbours.
//
// Best-fit strain (Cundall; Liao et al. 1997): over the grain and its neighbours S, the
// deformation gradient F = I + L minimising sum_S |(u_j - u_mean) - L (x_j - x_mean)|^2
// (deviations from the means of S, reference positions x, displacements u). The strain is
// its rotation-free part: F = R U (polar decomposition), strain = U - I, which is sym(L) for
// small increments and zero for any rigid motion. Reported as
//   eps_v = 1 - det F                  volumetric, positive in compression (as history.csv)
//   eps_s = sqrt(2/3) |dev(U - I)|     deviatoric invariant (simple shear gamma: gamma/sqrt(3))
//
// Effective strain (the PFC3D study's 3D "nominal effective strain"): for each neighbour pair
// AB the pair deformation F_AB stretches the branch vector by lambda = l2 / l1 and turns it
// onto its new direction (the smallest rotation, by theta); D = F_AB - I and
// gamma_AB = sqrt(2/3 D_ij D_ij) = sqrt(2/3 (lambda^2 + 3 - 2 (lambda + 1) cos theta)) (the
// rotation of the branch counts: the paper's D = F - I);
// a grain's effective strain is the mean of gamma_AB over its neighbours.
// The paper builds the rotation from the branch's spherical angles instead (its eqs 5-8): a
// frame per branch (the branch, the horizontal normal to it, and their cross product; from
// the elevation beta and azimuth gamma), and F_AB = Q2 diag(lambda, 1, 1) Q1^T carries the first
// frame onto the second. It agrees with the smallest rotation when only the elevation or only
// a horizontal branch's azimuth changes; otherwise it turns the branch's vertical plane with the
// branch, so an azimuth change of dgamma counts 4 (1 - cos dgamma) in |D|^2 whatever the
// elevation (the smallest rotation: cos^2 beta of it), and a near-vertical branch tipping over
// the pole counts a half turn.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "analysis/delaunay.hpp"
#include "core/vec3.hpp"

namespace grainlab::analysis {

struct LocalStrain {
  std::vector<std::array<double, 6>> strain;  // U - I: xx, yy, zz, xy, xz, yz
  std::vector<double> eps_v, eps_s;
  std::vector<std::uint8_t> valid;            // 0: neighbours do not span 3D (values NaN)
};

// x0, x1: positions of the same grains (same order) in the two frames; nb from x0.
LocalStrain best_fit_strain(const Neighbourhood& nb, const std::vector<Vec3>& x0, const std::vector<Vec3>& x1);

// The best-fit strain of a region as one body (the LS-DEM study's band-volume strain): the same
// fit over all grains with mask[i] (U - I; NaN and valid = false if they do not span 3D).
struct RegionStrain {
  std::array<double, 6> strain{std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0, 0};
  double eps_v = std::numeric_limits<double>::quiet_NaN(), eps_s = eps_v;
  bool valid = false;
};
RegionStrain region_strain(const std::vector<Vec3>& x0, const std::vector<Vec3>& x1, const std::vector<std::uint8_t>& mask);
// Its dilatancy angle [deg]: sin psi = (d1 + d3) / (d1 - d3) with d1 >= d3 the extreme principal
// values of U - I (extension positive), the plane-strain form (a band deforms in its plane of
// shear): a band sheared by gamma and opening by delta has tan psi = delta / gamma. NaN if invalid
// or undeformed.
double dilatancy_angle_deg(const RegionStrain& r);

// The rotation that carries a neighbour pair's branch onto its new direction.
enum class PairRotation { Smallest, Spherical };

std::vector<double> effective_strain(const Neighbourhood& nb, const std::vector<Vec3>& x0, const std::vector<Vec3>& x1,
                                     PairRotation rotation = PairRotation::Smallest);

// gamma_AB of one pair (branch vectors at the two frames).
double pair_effective_strain(const Vec3& d0, const Vec3& d1, PairRotation rotation = PairRotation::Smallest);

}  // namespace grainlab::analysis
