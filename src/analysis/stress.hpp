// Stress and fabric of grains from their contacts (a contact frame of grainlab).
//
// Average stress (Love-Weber; Christoffersen et al. 1981; Bagi 1996): for a set G of grains
//   sigma = -(1 / V_G) sum_{p in G} sum_{c on p} sym((x_c - x_p) (x) f_c),
// f_c the force on p, x_c the contact point, V_G the sum of the grains' Laguerre cell volumes
// (tessellation.hpp); compression positive. For the grains of a region this is the mean
// stress over their cells; contacts with walls or membrane spheres count for their grain.
// Fabric: F = <n (x) n> over the region's grain-grain contacts. Contact-direction histograms:
// equal-area bins on the upper hemisphere (n and -n folded), divided by bin solid angle and
// the region's volume.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::analysis {

using Sym3 = std::array<double, 6>;  // xx, yy, zz, xy, xz, yz

struct ContactSet {
  std::vector<std::int64_t> id_a, id_b;  // id_b: particle id, or the wall index for a wall contact
  std::vector<std::uint8_t> wall;
  std::vector<Vec3> force, point, normal;  // force on a; normal from b to a
  std::string source;
  std::size_t size() const { return id_a.size(); }
};

// frames/contacts_<step>.vtu (needs its `point` array: grainlab 0.x frames from before it are refused).
ContactSet read_contact_frame(const std::string& path);

// Per grain (index into ids/pos): sum over its contacts of sym((x_c - x_p) (x) f_c) [N m].
std::vector<Sym3> force_moments(const std::vector<std::int64_t>& ids, const std::vector<Vec3>& pos, const ContactSet& c);

struct PrincipalStress {
  Sym3 sigma{};              // [Pa] (force / length^2 of the input)
  double s1 = 0, s2 = 0, s3 = 0;  // principal values, s1 the most compressive
  Vec3 dir1, dir3;           // directions of s1 and s3 (unit, z >= 0)
  double s1_inclination_deg = 0;  // angle of dir1 from the vertical (z) axis
  double p = 0, q = 0;       // (s1 + s2 + s3) / 3, sqrt(3 J2)
};
PrincipalStress principal(const Sym3& sigma);

// -sum M_p / sum V_p over grains with mask[p] (NaN volumes skipped, with their moments).
Sym3 average_stress(const std::vector<Sym3>& moments, const std::vector<double>& volumes, const std::vector<std::uint8_t>& mask,
                    double* volume = nullptr);

// Fabric tensor <n n> of the given unit normals.
Sym3 fabric(const std::vector<Vec3>& normals);

struct DirectionHistogram {
  int n_cos = 9, n_phi = 36;                       // bins in cos(theta) in [0, 1] and in phi
  std::vector<double> count, force;                 // n_cos x n_phi, row-major by cos bin
  double solid_angle = 0;                           // of one bin [sr]
};
// Normals folded to n_z >= 0; `weights` (e.g. |f|) summed into `force`.
DirectionHistogram direction_histogram(const std::vector<Vec3>& normals, const std::vector<double>& weights, int n_cos = 9,
                                       int n_phi = 36);

}  // namespace grainlab::analysis
