// Mass properties of clumps: one rigid body made of overlapping spheres (3D) or discs (2D, per
// unit thickness as PFC2D), from the union of the members (overlaps counted once) or given
// (the polygon that a disc clump replaces). Derivations: docs/models/clump.md.
//
// Union of balls: sliced along z. A slice is a union of circles whose area and area moments are
// exact by Green's theorem over the boundary arcs (for each circle, the arcs outside every other
// circle; x dy and its higher-moment analogues in closed form along each arc). Between events
// (poles; z-extremes of pairwise intersection circles; triple points; only those on the union's
// surface) the slice moments are analytic up to square-root terms at the interval ends, which
// z = a + (b - a)(1 - cos t) / 2 makes analytic in t: 16- and 32-point Gauss-Legendre in t,
// bisected until they agree to 1e-11 of the clump's scale (in practice never needed).
// Measured (tests/unit/clump_mass_test.cpp): relative error <= 6e-15 in volume, centroid and
// inertia tensor against the closed forms (equal and unequal pairs from nearly coincident to
// nearly apart, chains, contained, repeated and disjoint members); 20 balls moved rigidly agree
// with themselves to 1e-15 (30 densely overlapping: 5e-14); eight times finer intervals change
// nothing above 3e-16. Cost ~ (events) x 48 slices x N^2: 0.3 ms for 3 balls, 11 ms for 20,
// 70 ms for 50, 0.25 s for 100. Discs and polygons are exact (closed forms, microseconds).
#pragma once
#include <array>
#include <span>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"
#include "shapes/level_set.hpp"  // MassProperties: volume, centroid, inertia tensor, principal frame

namespace grainlab::shapes {

// MassProperties (shapes/level_set.hpp) is shared with level-set templates: volume [m^3],
// centroid [m], inertia tensor per unit density about the centroid [m^5] in the source frame
// (xx, yy, zz, xy, yz, zx; off-diagonals are the tensor's, i.e. minus the products of
// inertia), principal moments ascending and the rotation whose columns are the principal axes.
// Every function here fills all of them, the frame by principal_axes.

struct PrincipalFrame {
  Vec3 moments;     // ascending [m^5]
  Quat orientation; // body -> source; its columns are the principal axes
};

// Principal moments and axes of a symmetric tensor (xx, yy, zz, xy, yz, zx), deterministic for
// equal input: axes 0 and 2 point so that their largest component is positive and axis 1 =
// axis 2 x axis 0 (right-handed; a planar tensor whose z moment is the largest keeps body z =
// +z, so a 2D body only ever turns about z). Moments within 1e-9 of the largest count as equal:
// a repeated pair keeps the distinct axis and completes it with the coordinate axis least
// aligned with it, projected; three equal moments give the identity. Orientation has w >= 0.
PrincipalFrame principal_axes(const std::array<double, 6>& tensor);

// Union of balls (overlaps counted once; members inside others, repeated members and disjoint
// members allowed). Throws InputError for empty input, mismatched sizes, non-finite centres or
// radii that are not positive and finite.
MassProperties sphere_union_mass(std::span<const Vec3> centres, std::span<const double> radii);

// Union of discs in the xy plane (z of the centres ignored), exact, as a plate of `thickness`
// [m] (2D mode: 1 m per unit thickness). volume = area * thickness, centroid z = 0, and the
// thin-plate tensor: Ixx = t Int y^2 dA, Iyy = t Int x^2 dA, Ixy = -t Int xy dA, Izz = t Int
// (x^2 + y^2) dA = Ixx + Iyy (the polar moment; the only one a 2D body uses), Ixz = Iyz = 0;
// the t^3 / 12 terms of a real prism are left out.
MassProperties disc_union_mass(std::span<const Vec3> centres, std::span<const double> radii, double thickness);

// A simple polygon (x, y of the vertices in order, either orientation; z ignored), exact, in
// the convention of disc_union_mass: the "given" mass properties of a disc clump that replaces
// it. Throws InputError for fewer than 3 vertices, non-finite coordinates, repeated
// consecutive vertices, zero area or crossing edges.
MassProperties polygon_mass(std::span<const Vec3> vertices, double thickness);

// A region tiled by triangles (x, y of each cell's corners, either orientation; z ignored), in
// the convention of disc_union_mass: the mass properties of a piece of a meshed polygon (a
// fragment of a broken grain made of whole cells). Throws InputError for no cells, a
// non-finite corner or zero total area.
MassProperties cells_mass(std::span<const std::array<Vec3, 3>> cells, double thickness);

// A clump template: what a body stores, and its members in the body frame.
struct ClumpBody {
  double volume = 0;          // [m^3]
  Vec3 centroid;              // source frame [m]
  Vec3 inertia_per_density;   // principal moments [m^5], ascending
  Quat orientation;           // body -> source
  std::vector<Vec3> members;  // x_body = R^T (x_source - centroid) [m]
};
// From mass properties computed from (or given for) the members at `centres`. In 2D pass the
// centres with z = 0: the centroid has z = 0 and the frame turns only about z.
ClumpBody clump_body(const MassProperties& mp, std::span<const Vec3> centres);

}  // namespace grainlab::shapes
