// Where level-set templates come from: inside-outside functions (negative inside) for analytic
// shapes, seeded random sand-like grains, one label of a segmented voxel volume, and closed
// triangle meshes. make_level_set_shape (level_set.hpp) turns any of them into a template.
#pragma once
#include <cstdint>
#include <string>

#include "core/vec3.hpp"
#include "imaging/label_volume.hpp"
#include "shapes/level_set.hpp"

namespace grainlab::shapes {

// Analytic sources (centred at the origin, axes along x, y, z).
Implicit sphere_implicit(double radius);
Implicit ellipsoid_implicit(const Vec3& semi_axes);
// Superellipsoid (Barr 1981): ((|x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1))^(e1/2) - 1,
// with exponents e1 (north-south, "eps_n") and e2 (east-west, "eps_e"), as in YADE.
Implicit superellipsoid_implicit(const Vec3& semi_axes, double eps_e, double eps_n);

// Sand-like grain: an ellipsoid (elongation b/a and flatness c/b set by the semi-axes) whose
// radius in every direction u is multiplied by exp(roughness * g(u)), g a smooth random field
// on the unit sphere with unit RMS: a sum of plane waves cos(k d.u + phase) with random
// directions d, wave numbers k log-spaced in [1, 16] and amplitudes ~ k^-(3 - 2 angularity).
// angularity 0 gives gently lumpy grains, 1 sharp-edged ones. Star-shaped by construction; the
// same seed always gives the same grain.
struct SandParams {
  Vec3 semi_axes;          // [m] of the underlying ellipsoid
  double roughness = 0.1;  // RMS of ln(radius / ellipsoid radius) [-]
  double angularity = 0.5; // [0, 1]
  std::uint64_t seed = 1;
};
ShapeSource sand_source(const SandParams& p);

// One label of a segmented volume (label 0 = background or any other label): the signed
// Euclidean distance between voxel centres (Felzenszwalb & Huttenlocher 2012), shifted by half
// a voxel so that the zero level lies on the faces between inside and outside voxels, and
// interpolated trilinearly. Coordinates in metres with voxel (0, 0, 0) centred at the origin.
// The smooth zero level of that field encloses less than the voxels on curved surfaces (~2-3 %
// for grains 20-30 voxels across), so the source carries the voxel-count volume and the
// template's surface is offset to enclose it (make_level_set_shape).
// `box` is the label's voxel box if known (imaging::label_boxes), else it is searched for.
// Throws InputError (naming `what`) if the label has no voxels.
ShapeSource voxel_source(const imaging::LabelVolume& volume, std::uint32_t label, double voxel_size,
                         const std::string& what, const imaging::LabelBox* box = nullptr);

// A closed triangle mesh (STL, ASCII or binary; coordinates times `scale` in metres): exact
// signed distance, the sign from the angle-weighted pseudo-normal at the closest point
// (Baerentzen & Aanaes 2005), queries through a CGAL AABB tree. Throws InputError naming the
// file for a missing, corrupt, open or non-manifold mesh.
ShapeSource mesh_source(const std::string& stl_path, double scale);

}  // namespace grainlab::shapes
