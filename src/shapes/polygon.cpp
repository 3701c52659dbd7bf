#include "shapes/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <fmt/format.h>

#include "core/error.hpp"

namespace grainlab::shapes {

namespace {

constexpr double kTwoPi = 6.283185307179586;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;

// Twice the signed area (counter-clockwise positive).
double twice_area(std::span<const Vec3> p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& u = p[i];
    const Vec3& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return a;
}

}  // namespace

void check_random_polygon(const RandomPolygonDef& d, const char* where) {
  auto fail = [&](const std::string& m) { throw InputError(std::string(where) + ": " + m); };
  if (d.vertices_min < 3 || d.vertices_max < d.vertices_min || d.vertices_max > 1000)
    fail(fmt::format("vertices = [{}, {}]: give [n_min, n_max] with 3 <= n_min <= n_max <= 1000", d.vertices_min,
                     d.vertices_max));
  if (!(d.angle_noise >= 0 && d.angle_noise < 1))
    fail(fmt::format("angle_noise = {}: delta of eq 2 must be in [0, 1)", d.angle_noise));
  if (!(d.radial_noise >= 0 && d.radial_noise < 1))
    fail(fmt::format("radial_noise = {}: lambda of eq 4 must be in [0, 1) (0: convex polygons)", d.radial_noise));
}

std::vector<Vec3> random_polygon(const RandomPolygonDef& d, double r, Rng& rng) {
  const int span = d.vertices_max - d.vertices_min + 1;
  const int n = d.vertices_min + std::min(span - 1, int(std::floor(span * rng.uniform())));  // eq 1
  // Eq 2, drawn again while an edge would span half a turn or more (eq 3's scaling included):
  // with every step under pi the polygon is star-shaped about the origin, hence simple, for any
  // radii. (Only large angle noise on few vertices can reach it: delta > (n - 2) / n.)
  std::vector<double> theta(n);
  double sum = 0;
  for (int tries = 0;; ++tries) {
    sum = 0;
    double largest = 0;
    for (double& t : theta) {
      t = kTwoPi * (1 + (2 * rng.uniform() - 1) * d.angle_noise) / n;
      sum += t;
      largest = std::max(largest, t);
    }
    if (largest * (kTwoPi / sum) < 0.5 * kTwoPi) break;
    if (tries > 10000) throw InputError(fmt::format("angle_noise = {} with {} vertices: almost every draw has an edge of half a turn; "
                                                    "lower angle_noise or raise the vertex count", d.angle_noise, n));
  }
  std::vector<Vec3> v(n);
  double angle = 0;
  for (int k = 0; k < n; ++k) {
    angle += theta[k] * (kTwoPi / sum);  // eqs 3 and 4: theta'_k, the partial sums
    double g = 0;
    if (d.radial_noise > 0)
      do g = rng.normal();
      while (1 + d.radial_noise * g < 0.2);
    const double rho = r * (1 + d.radial_noise * g);
    v[k] = {rho * std::cos(angle), rho * std::sin(angle), 0};
  }
  return v;
}

double equivalent_radius(std::span<const Vec3> polygon) {
  return std::sqrt(std::fabs(0.5 * twice_area(polygon)) / 3.141592653589793);
}

PolygonDiscs polygon_discs(std::span<const Vec3> polygon, double h) {
  const double area = std::fabs(0.5 * twice_area(polygon));
  if (!(h > 0) || !std::isfinite(h)) throw InputError(fmt::format("mesh_size = {} m: must be > 0", h));
  // An equilateral triangle of side h has area 0.433 h^2: bound the cells before meshing.
  if (area / (0.43 * h * h) > 1e5)
    throw InputError(fmt::format("mesh_size = {:.3g} m would cut a polygon of {:.3g} m^2 into over 100,000 cells; "
                                 "give a mesh_size of the order of the grains' size / 4",
                                 h, area));
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vh;
  vh.reserve(polygon.size());
  for (const Vec3& p : polygon) vh.push_back(cdt.insert(K::Point_2(p.x, p.y)));
  for (std::size_t i = 0; i < vh.size(); ++i) cdt.insert_constraint(vh[i], vh[(i + 1) % vh.size()]);
  // B = 0.125 bounds the smallest angle at arcsin(sqrt(0.125)) = 20.7 deg; the size bound is
  // the longest edge. Without seeds the bounded region (the polygon) is the domain.
  CGAL::refine_Delaunay_mesh_2(cdt, Criteria(0.125, h));
  PolygonDiscs out;
  for (const auto f : cdt.finite_face_handles()) {
    if (!f->is_in_domain()) continue;
    const K::Point_2 &a = f->vertex(0)->point(), &b = f->vertex(1)->point(), &c = f->vertex(2)->point();
    const double cell = 0.5 * std::fabs((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
    if (!(cell > 0)) continue;
    out.centres.push_back({(a.x() + b.x() + c.x()) / 3, (a.y() + b.y() + c.y()) / 3, 0});
    out.radii.push_back(std::sqrt(cell / 3.141592653589793));
    out.areas.push_back(cell);
    const bool ccw = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()) > 0;
    const Vec3 va{a.x(), a.y(), 0}, vb{b.x(), b.y(), 0}, vc{c.x(), c.y(), 0};
    out.cells.push_back(ccw ? std::array<Vec3, 3>{va, vb, vc} : std::array<Vec3, 3>{va, vc, vb});
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
      out.longest_edge = std::max(out.longest_edge, std::hypot(q.x() - p.x(), q.y() - p.y()));
  }
  if (out.centres.empty()) throw InputError("a polygon of zero area cannot be meshed");
  return out;
}

}  // namespace grainlab::shapes
