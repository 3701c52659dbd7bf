#include "analysis/tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include "core/error.hpp"

namespace grainlab::analysis {
namespace {
constexpr double kPi = std::numbers::pi;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<std::uint32_t, K, CGAL::Regular_triangulation_cell_base_3<K>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Regular = CGAL::Regular_triangulation_3<K, Tds>;
}  // namespace

std::vector<double> laguerre_volumes(const std::vector<Vec3>& c, const std::vector<double>& r) {
  const std::size_t n = c.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> vol(n, nan);
  if (n < 4) return vol;
  std::vector<std::pair<K::Weighted_point_3, std::uint32_t>> in(n);
  for (std::size_t i = 0; i < n; ++i)
    in[i] = {K::Weighted_point_3(K::Point_3(c[i].x, c[i].y, c[i].z), r[i] * r[i]), std::uint32_t(i)};
  Regular rt(in.begin(), in.end());
  if (rt.dimension() < 3) throw InputError("Laguerre tessellation: the grain centroids are coplanar");
  // Power centres, once per cell.
  std::vector<Vec3> centre;
  centre.reserve(rt.number_of_finite_cells());
  for (auto cell = rt.finite_cells_begin(); cell != rt.finite_cells_end(); ++cell) {
    const K::Point_3 p = rt.dual(cell);
    cell->info() = std::uint32_t(centre.size());
    centre.push_back({p.x(), p.y(), p.z()});
  }
  std::vector<std::uint8_t> bounded(n, 0);
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) bounded[v->info()] = 1;  // not hidden
  std::vector<Regular::Vertex_handle> hull;
  rt.finite_adjacent_vertices(rt.infinite_vertex(), std::back_inserter(hull));
  for (const auto& v : hull) bounded[v->info()] = 0;
  std::vector<double> sum(n, 0.0);
  std::vector<Vec3> ring;
  for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
    const auto va = e->first->vertex(e->second), vb = e->first->vertex(e->third);
    const std::uint32_t a = va->info(), b = vb->info();
    if (!bounded[a] && !bounded[b]) continue;
    ring.clear();
    bool finite = true;
    auto cc = rt.incident_cells(*e), done = cc;
    do {
      if (rt.is_infinite(cc)) { finite = false; break; }
      ring.push_back(centre[cc->info()]);
    } while (++cc != done);
    if (!finite) continue;  // only around the hull's edges, whose vertices are unbounded
    const Vec3 d = c[b] - c[a];
    const double len = norm(d);
    const Vec3 u = d / len;
    Vec3 area2;  // twice the vector area of the face
    for (std::size_t k = 1; k + 1 < ring.size(); ++k) area2 += cross(ring[k] - ring[0], ring[k + 1] - ring[0]);
    const double area = 0.5 * std::fabs(dot(area2, u));
    const double ha = (len * len + r[a] * r[a] - r[b] * r[b]) / (2 * len);
    sum[a] += area * ha / 3;
    sum[b] += area * (len - ha) / 3;
  }
  // NaN stays for the hull's grains and for hidden ones (no cell: a heavy overlap).
  for (std::size_t i = 0; i < n; ++i)
    if (bounded[i]) vol[i] = sum[i];
  return vol;
}

double lens_volume(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0;
  if (d <= std::fabs(r1 - r2)) {
    const double r = std::min(r1, r2);
    return 4.0 / 3.0 * kPi * r * r * r;
  }
  const double s = r1 + r2 - d;
  return kPi * s * s * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) * (r1 - r2)) / (12 * d);
}

double sphere_porosity(const Vec3& centre, double radius, const std::vector<Vec3>& x, const std::vector<double>& r,
                       std::size_t* grains) {
  double solid = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double v = lens_volume(radius, r[i], norm(x[i] - centre));
    if (v > 0) { solid += v; ++k; }
  }
  if (grains) *grains = k;
  return 1 - solid / (4.0 / 3.0 * kPi * radius * radius * radius);
}

}  // namespace grainlab::analysis
