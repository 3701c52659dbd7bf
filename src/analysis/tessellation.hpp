// Laguerre (radical Voronoi) tessellation of grains (CGAL regular triangulation, weights r^2):
// each grain's cell is the space nearer to it in the power distance |x - x_p|^2 - r_p^2, so
// for spheres the cell walls pass between the surfaces, not the centres. Cell volumes come
// from the dual: V_p = sum over its edges (p, q) of A_pq h_pq / 3, A the face (the polygon of
// the power centres of the cells around the edge) and h = (|d|^2 + r_p^2 - r_q^2) / (2 |d|)
// the distance from x_p to it. Cells of grains on the convex hull are unbounded: NaN (also
// for a grain hidden by its neighbours' weights, which has no cell).
// Local porosity of a grain: 1 - V_grain / V_cell.
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::analysis {

std::vector<double> laguerre_volumes(const std::vector<Vec3>& centres, const std::vector<double>& radii);

// Porosity inside a measurement sphere (PFC style): 1 - (volume of the grains inside it) /
// its volume, the grains taken as spheres of their equivalent radius (exact lens volumes).
double sphere_porosity(const Vec3& centre, double radius, const std::vector<Vec3>& x, const std::vector<double>& r,
                       std::size_t* grains = nullptr);

// Volume of the intersection of two spheres at distance d.
double lens_volume(double r1, double r2, double d);

}  // namespace grainlab::analysis
