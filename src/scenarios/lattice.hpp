// Close-packed lattices of equal spheres: face-centred cubic (layers stacked ABCABC) and
// hexagonal close-packed (ABAB), close-packed layers horizontal. At contact both have the
// densest packing of equal spheres, solid fraction pi / (3 sqrt 2) = 0.74048 (porosity
// 0.25952), 12 neighbours per sphere; they differ from the second neighbours on. The PFC3D
// membrane study packs its specimens this way (docs/scenario.md#lattice-packings).
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::scenarios {

enum class Lattice { None, Fcc, Hcp };

// Porosity of a close-packed lattice of spheres at contact.
inline constexpr double kClosePackedPorosity = 0.259519510306939;  // 1 - pi / (3 sqrt 2)

// The sites, spacing `spacing` (nearest neighbours), whose spheres of radius `reach` lie inside
// the region: the box [lo, hi] (the lattice starts at lo + reach), or the vertical cylinder of
// `radius` and `height` on `base` (an A site on its axis). Sites come layer by layer, bottom up.
std::vector<Vec3> lattice_sites_box(Lattice kind, double spacing, double reach, const Vec3& lo, const Vec3& hi);
std::vector<Vec3> lattice_sites_cylinder(Lattice kind, double spacing, double reach, const Vec3& base, double radius,
                                         double height);

}  // namespace grainlab::scenarios
