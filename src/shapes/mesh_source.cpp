// Signed distance to a closed triangle mesh (STL) for level-set templates.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include "core/error.hpp"
#include "shapes/sources.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab::shapes {

namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

// Distance queries with the sign from angle-weighted pseudo-normals (Baerentzen & Aanaes
// 2005): the pseudo-normal of the closest feature (face, edge or vertex) points to the side
// of the query point for any closed, consistently oriented mesh.
struct MeshDistance {
  Mesh mesh;
  std::unique_ptr<Tree> tree;
  std::vector<Vec3> face_normal, vertex_normal;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Vec3> edge_normal;
  double orientation = 1;  // -1 if the facets are wound inwards

  static Vec3 v3(const Point& p) { return {p.x(), p.y(), p.z()}; }

  double operator()(const Vec3& x) const {
    const Point q(x.x, x.y, x.z);
    const auto [cp, face] = tree->closest_point_and_primitive(q);
    const Vec3 c = v3(cp);
    // Barycentric coordinates of the closest point decide the feature.
    std::array<std::uint32_t, 3> vid;
    std::array<Vec3, 3> p;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(face), mesh)) {
      vid[k] = std::uint32_t(v);
      p[k++] = v3(mesh.point(v));
    }
    const Vec3 e0 = p[1] - p[0], e1 = p[2] - p[0], d = c - p[0];
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), d20 = dot(d, e0), d21 = dot(d, e1);
    const double den = d00 * d11 - d01 * d01;
    const double b1 = den > 0 ? (d11 * d20 - d01 * d21) / den : 0, b2 = den > 0 ? (d00 * d21 - d01 * d20) / den : 0;
    const double bary[3] = {1 - b1 - b2, b1, b2};
    constexpr double kTol = 1e-9;
    int zeros = 0, nonzero[3], nz = 0;
    for (int a = 0; a < 3; ++a) {
      if (bary[a] < kTol) ++zeros;
      else nonzero[nz++] = a;
    }
    Vec3 n;
    if (zeros >= 2) {
      n = vertex_normal[vid[nz == 1 ? nonzero[0] : 0]];
    } else if (zeros == 1) {
      const std::uint32_t a = vid[nonzero[0]], b = vid[nonzero[1]];
      n = edge_normal.at({std::min(a, b), std::max(a, b)});
    } else {
      n = face_normal[std::size_t(face)];
    }
    const Vec3 r = x - c;
    const double dist = norm(r);
    return orientation * dot(r, n) < 0 ? -dist : dist;
  }
};

}  // namespace

ShapeSource mesh_source(const std::string& path, double scale) {
  // One STL reader for walls and templates (shapes/triangle_mesh.hpp): welded vertices, and a
  // closed, consistently oriented surface required, with the offending facet named.
  const TriangleMesh stl = read_stl(path, scale);
  if (stl.size() < 4) throw InputError(path + ": " + std::to_string(stl.size()) + " facets; a closed mesh needs at least 4");
  if (const auto problem = closed_mesh_problem(stl)) throw InputError(path + ": the mesh is not closed (a level-set template needs an inside): " + *problem);
  auto md = std::make_shared<MeshDistance>();
  Mesh& mesh = md->mesh;
  std::vector<Mesh::Vertex_index> vertex;
  for (const Vec3& v : stl.vertices) vertex.push_back(mesh.add_vertex(Point(v.x, v.y, v.z)));
  for (std::size_t f = 0; f < stl.size(); ++f) {
    const auto& t = stl.triangles[f];
    if (mesh.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]) == Mesh::null_face())
      throw InputError(path + ": facet " + std::to_string(f + 1) +
                       " makes the mesh non-manifold or is wound against its neighbours; repair the mesh (e.g. MeshLab)");
  }
  md->face_normal.resize(mesh.num_faces());
  md->vertex_normal.assign(mesh.num_vertices(), Vec3{});
  double volume6 = 0;
  ShapeSource src;
  src.lo = {1e300, 1e300, 1e300};
  src.hi = {-1e300, -1e300, -1e300};
  for (auto v : mesh.vertices()) {
    const Vec3 p = MeshDistance::v3(mesh.point(v));
    for (int a = 0; a < 3; ++a) { src.lo[a] = std::min(src.lo[a], p[a]); src.hi[a] = std::max(src.hi[a], p[a]); }
  }
  for (auto f : mesh.faces()) {
    std::array<Vec3, 3> p;
    std::array<std::uint32_t, 3> vid;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      vid[k] = std::uint32_t(v);
      p[k++] = MeshDistance::v3(mesh.point(v));
    }
    const Vec3 cr = cross(p[1] - p[0], p[2] - p[0]);
    volume6 += dot(p[0], cross(p[1], p[2]));
    const Vec3 n = norm(cr) > 0 ? normalized(cr) : Vec3{};
    md->face_normal[std::size_t(f)] = n;
    for (int a = 0; a < 3; ++a) {
      const Vec3 u = p[(a + 1) % 3] - p[a], w = p[(a + 2) % 3] - p[a];
      const double nu = norm(u), nw = norm(w);
      const double angle = nu > 0 && nw > 0 ? std::acos(std::clamp(dot(u, w) / (nu * nw), -1.0, 1.0)) : 0.0;
      md->vertex_normal[vid[a]] += angle * n;
      const std::uint32_t e0 = std::min(vid[a], vid[(a + 1) % 3]), e1 = std::max(vid[a], vid[(a + 1) % 3]);
      md->edge_normal[{e0, e1}] += n;
    }
  }
  if (volume6 == 0) throw InputError(path + ": the mesh encloses no volume");
  md->orientation = volume6 > 0 ? 1.0 : -1.0;
  md->tree = std::make_unique<Tree>(mesh.faces().first, mesh.faces().second, mesh);
  md->tree->build();
  md->tree->accelerate_distance_queries();
  src.f = [md](const Vec3& x) { return (*md)(x); };
  return src;
}

}  // namespace grainlab::shapes
