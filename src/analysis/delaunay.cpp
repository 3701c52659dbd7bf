#include "analysis/delaunay.hpp"

#include <algorithm>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <fmt/format.h>

#include "core/error.hpp"

namespace grainlab::analysis {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, CGAL::Delaunay_triangulation_cell_base_3<K>>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
}  // namespace

Neighbourhood delaunay_neighbours(const std::vector<Vec3>& points) {
  const std::size_t n = points.size();
  if (n < 4) throw InputError(fmt::format("Delaunay triangulation needs at least 4 grains, got {}", n));
  std::vector<std::pair<K::Point_3, std::uint32_t>> in(n);
  for (std::size_t i = 0; i < n; ++i) in[i] = {K::Point_3(points[i].x, points[i].y, points[i].z), std::uint32_t(i)};
  const Delaunay dt(in.begin(), in.end());  // spatially sorted insertion
  if (dt.dimension() < 3) throw InputError("Delaunay triangulation: the grain centroids are coplanar");
  if (dt.number_of_vertices() != n)
    throw InputError(fmt::format("Delaunay triangulation: {} grains share a centroid with another grain",
                                 n - dt.number_of_vertices()));
  Neighbourhood nb;
  nb.boundary.assign(n, 0);
  nb.tets.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
    nb.tets.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
  // Neighbours from the cells (faster than CGAL's edge iterator): per grain, the corners of
  // its cells, unique and ascending, in parallel over grains.
  std::vector<std::uint32_t> first(n + 1, 0), cells(4 * nb.tets.size());
  for (const auto& t : nb.tets)
    for (std::uint32_t v : t) ++first[v + 1];
  for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t k = 0; k < nb.tets.size(); ++k)
      for (std::uint32_t v : nb.tets[k]) cells[fill[v]++] = std::uint32_t(k);
  }
  // One pass into room for every corner (3 per cell), unique by a per-thread stamp, sorted;
  // then compacted.
  std::vector<std::uint32_t> room(3 * std::size_t(first[n])), count(n);
#pragma omp parallel
  {
    std::vector<std::uint32_t> stamp(n, std::uint32_t(-1));
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t* out = room.data() + 3 * std::size_t(first[i]);
      std::uint32_t m = 0;
      for (std::uint32_t k = first[i]; k < first[i + 1]; ++k)
        for (std::uint32_t v : nb.tets[cells[k]])
          if (v != i && stamp[v] != i) {
            stamp[v] = std::uint32_t(i);
            out[m++] = v;
          }
      std::sort(out, out + m);
      count[i] = m;
    }
  }
  nb.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) nb.offset[i + 1] = nb.offset[i] + count[i];
  nb.adj.resize(nb.offset[n]);
  for (std::size_t i = 0; i < n; ++i)
    std::copy_n(room.data() + 3 * std::size_t(first[i]), count[i], nb.adj.begin() + nb.offset[i]);
  std::vector<Delaunay::Vertex_handle> hull;
  dt.finite_adjacent_vertices(dt.infinite_vertex(), std::back_inserter(hull));
  for (const auto& v : hull) nb.boundary[v->info()] = 1;
  // Surface grains just inside the hull: corners of the flat tetrahedra that join grains of
  // the surface across it, whose circumspheres are far larger than the grain spacing.
  std::vector<double> len(nb.adj.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = nb.offset[i]; k < nb.offset[i + 1]; ++k) len[k] = norm(points[nb.adj[k]] - points[i]);
  std::nth_element(len.begin(), len.begin() + long(len.size() / 2), len.end());
  const double limit = kBoundaryCircumradius * len[len.size() / 2];
  for (const auto& t : nb.tets) {
    const K::Point_3 c = CGAL::circumcenter(in[t[0]].first, in[t[1]].first, in[t[2]].first, in[t[3]].first);
    const double r = std::sqrt(CGAL::squared_distance(c, in[t[0]].first));
    if (r > limit)
      for (std::uint32_t v : t) nb.boundary[v] = 1;
  }
  return nb;
}

}  // namespace grainlab::analysis
