// Neighbourhoods of grains: the Delaunay triangulation of their centroids (CGAL). Two grains
// are neighbours when they share a Delaunay edge. Boundary handling: a grain at the surface of
// the specimen has neighbours on one side only. It is flagged `boundary` when it is on the
// convex hull of the centroids, or a corner of a tetrahedron whose circumradius exceeds
// kBoundaryCircumradius times the median Delaunay edge: the flat tetrahedra that join the
// grains of an uneven surface across it (an alpha-shape test). The statistics and the band detection leave
// boundary grains out; their own measures are still computed where the neighbours span 3D.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::analysis {

constexpr double kBoundaryCircumradius = 1.2;

struct Neighbourhood {
  std::vector<std::uint32_t> offset;     // neighbours of i: adj[offset[i] .. offset[i + 1])
  std::vector<std::uint32_t> adj;        // ascending per grain
  std::vector<std::uint8_t> boundary;    // 1: at the specimen's surface (see above)
  std::vector<std::array<std::uint32_t, 4>> tets;  // finite Delaunay cells
  std::size_t size() const { return boundary.size(); }
  std::size_t degree(std::size_t i) const { return offset[i + 1] - offset[i]; }
};

// Throws InputError if fewer than 4 points or all coplanar, or two coincide.
Neighbourhood delaunay_neighbours(const std::vector<Vec3>& points);

}  // namespace grainlab::analysis
