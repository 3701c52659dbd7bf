// Random polygons of the crushable-polygon study (pfc2d-crushable-polygons, eqs 1-4) and the
// disc clumps that stand for them: the polygon meshed into triangles, each triangle replaced by
// a disc of the same area at its centroid (the study meshes in ANSYS and does the same per
// element). Model page: docs/models/polygon_grains.md.
#pragma once
#include <array>
#include <span>
#include <vector>

#include "core/rng.hpp"
#include "core/vec3.hpp"

namespace grainlab::shapes {

struct RandomPolygonDef {
  int vertices_min = 5, vertices_max = 9;  // n_min, n_max (eq 1)
  double angle_noise = 0;                  // delta, [0, 1) (eq 2)
  double radial_noise = 0;                 // lambda, [0, 1): 0 gives convex polygons (eq 4)
};

// Throws InputError naming `where` (a scenario's file:line and table) if a key is out of range.
void check_random_polygon(const RandomPolygonDef& def, const char* where);

// The vertices (z = 0), counter-clockwise about the origin (the circumcircle's centre):
//   eq 1  n = n_min + floor((n_max - n_min + 1) u), u uniform in [0, 1): every integer in
//         [n_min, n_max] equally likely (the study's n_min + (n_max - n_min) rand, made an
//         integer without favouring the ends);
//   eq 2  theta_k = 2 pi [1 + (2u - 1) delta] / n, k = 1..n (all drawn again if one would
//         span half a turn after eq 3, possible only for delta > (n - 2) / n);
//   eq 3  theta_k scaled by 2 pi / sum theta_j so that they close the polygon;
//   eq 4  vertex k at angle theta'_k = sum_{i <= k} theta_i, at radius r (1 + lambda g), g
//         standard normal (drawn again while 1 + lambda g < 0.2: the radius stays positive
//         and the polygon, star-shaped about the origin with every angle step under pi, simple).
// With lambda = 0 every vertex lies on the circle of radius r and the polygon is convex.
std::vector<Vec3> random_polygon(const RandomPolygonDef& def, double r, Rng& rng);

// Area-equivalent radius sqrt(A / pi) of a simple polygon (either orientation) [m].
double equivalent_radius(std::span<const Vec3> polygon);

// Discs standing for the polygon's cells: a constrained Delaunay mesh of the polygon refined
// by CGAL's Delaunay mesher until no edge is longer than `mesh_size` and no angle smaller than
// 20.6 degrees; each triangle becomes a disc of its area (r = sqrt(A / pi)) at its centroid.
// The discs' areas sum to the polygon's and their area-weighted centroid is its centroid.
// Deterministic. Throws InputError if mesh_size is not > 0 or would make over 100,000 cells.
struct PolygonDiscs {
  std::vector<Vec3> centres;  // z = 0 [m]
  std::vector<double> radii;  // [m]
  std::vector<double> areas;  // of the cells [m^2]
  std::vector<std::array<Vec3, 3>> cells;  // the triangles, counter-clockwise (z = 0) [m]
  double longest_edge = 0;    // of the mesh [m]
};
PolygonDiscs polygon_discs(std::span<const Vec3> polygon, double mesh_size);

}  // namespace grainlab::shapes
