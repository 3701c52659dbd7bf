// Sphere and point queries against triangle meshes: closest points, the local-minimum rule and
// clustering by normal (sphere_mesh.hpp, docs/models/mesh_walls.md).
#include "narrowphase/sphere_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::narrowphase {

namespace {

using shapes::TriangleMesh;

constexpr double kLocalMinRel = 1e-10;     // tolerance of the local-minimum tests, relative
constexpr double kSameDirection = 1 - 1e-10;  // normals this close are one contact

// The contact of triangle t's closest point: faces use the exact face normal (so a flat mesh
// reproduces the plane to rounding), edges and vertices the direction to the centre.
MeshContact contact_from(const TriangleMesh& m, std::uint32_t t, const TrianglePoint& cp, const Vec3& centre) {
  const Vec3& n = m.normals[t];
  if (cp.feature == kFeatureFace) {
    const double s = dot(centre - m.vertex(t, 0), n);
    return {centre - s * n, s >= 0 ? n : -n, std::fabs(s), t, cp.feature};
  }
  const Vec3 d = centre - cp.point;
  const double dist = norm(d);
  // A centre exactly on an edge or vertex has no direction: take the triangle's side.
  return {cp.point, dist > 0 ? d / dist : n, dist, t, cp.feature};
}

// Moving from the closest point into the triangle(s) across edge k does not bring it closer:
// d . m <= tol, m pointing into the neighbour (precomputed; on the fly for a non-manifold edge).
bool edge_is_minimum(const TriangleMesh& m, std::uint32_t t, int k, const Vec3& d, double tol) {
  if (!(m.nonmanifold[t] >> k & 1u)) return dot(d, m.across[t][k]) <= tol;  // zero if open: kept
  const std::uint32_t ia = m.triangles[t][k], ib = m.triangles[t][(k + 1) % 3];
  const Vec3& a = m.vertices[ia];
  const Vec3 e = normalized(m.vertices[ib] - a);
  bool ok = true;
  shapes::for_each_across_edge(m, t, k, [&](std::uint32_t s) {
    const auto& v = m.triangles[s];
    const std::uint32_t ic = v[0] != ia && v[0] != ib ? v[0] : (v[1] != ia && v[1] != ib ? v[1] : v[2]);
    Vec3 into = cross(m.normals[s], e);
    if (dot(into, m.vertices[ic] - a) < 0) into = -into;
    if (dot(d, into) > tol) ok = false;
  });
  return ok;
}

// Moving from vertex v along any edge leaving it does not bring the point closer; the
// triangles' sectors are positive combinations of their edges, so this covers every direction
// on the surface.
bool vertex_is_minimum(const TriangleMesh& m, std::uint32_t v, const Vec3& d, double tol) {
  for (std::uint32_t q = m.vertex_edge_start[v]; q < m.vertex_edge_start[v + 1]; ++q)
    if (dot(d, m.vertex_edges[q]) > tol) return false;
  return true;
}

bool is_local_minimum(const TriangleMesh& m, std::uint32_t t, const MeshContact& c, const Vec3& centre) {
  if (c.feature == kFeatureFace) return true;
  const Vec3 d = centre - c.point;
  const double tol = kLocalMinRel * (c.distance + m.diagonal);
  if (c.feature < kFeatureVertex) return edge_is_minimum(m, t, c.feature - kFeatureEdge, d, tol);
  return vertex_is_minimum(m, m.triangles[t][c.feature - kFeatureVertex], d, tol);
}

constexpr auto closer = [](const MeshContact& x, const MeshContact& y) {
  return x.distance < y.distance || (x.distance == y.distance && x.triangle < y.triangle);
};

}  // namespace

namespace {

// Steps a)-d) over the triangles that `each_candidate` visits.
template <class ForEach>
int reduce_contacts(const TriangleMesh& mesh, ForEach&& each_candidate, const Vec3& centre, double reach,
                    double cos_merge, SphereMeshScratch& scratch, MeshContact* out, int max_out) {
  std::vector<MeshContact>& found = scratch.found;
  found.clear();
  // Ericson's squared distance may differ from the face distance |d . n| by rounding: the
  // margin keeps the final test (on the distance reported) the only one that decides.
  const double prefilter = reach * reach * (1 + 1e-9);
  each_candidate([&](std::uint32_t t) {
    const TrianglePoint cp = closest_point_on_triangle(centre, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2));
    if (!(cp.dist2 < prefilter)) return;
    const MeshContact c = contact_from(mesh, t, cp, centre);
    if (c.distance < reach && is_local_minimum(mesh, t, c, centre)) found.push_back(c);
  });
  // Few points survive the local-minimum rule (one per cluster plus duplicates), so the sort
  // and the clustering cost little.
  std::sort(found.begin(), found.end(), closer);
  const double merge = std::min(cos_merge, kSameDirection);
  std::size_t accepted = 0;  // found[0, accepted) are the clusters' representatives
  for (std::size_t i = 0; i < found.size(); ++i) {
    bool absorbed = false;
    for (std::size_t j = 0; j < accepted && !absorbed; ++j) absorbed = dot(found[i].normal, found[j].normal) >= merge;
    if (!absorbed) found[accepted++] = found[i];
  }
  const int n = int(std::min<std::size_t>(accepted, std::size_t(std::max(max_out, 0))));
  std::copy(found.begin(), found.begin() + n, out);
  return n;
}

}  // namespace

int sphere_mesh_contacts(const TriangleMesh& mesh, const shapes::MeshIndex& index, const Vec3& centre, double reach,
                         double cos_merge, SphereMeshScratch& scratch, MeshContact* out, int max_out) {
  auto each = [&](auto&& f) { shapes::for_each_near(index, centre, reach, scratch.query, f); };
  return reduce_contacts(mesh, each, centre, reach, cos_merge, scratch, out, max_out);
}

int sphere_mesh_contacts(const TriangleMesh& mesh, std::span<const std::uint32_t> triangles, const Vec3& centre,
                         double reach, double cos_merge, SphereMeshScratch& scratch, MeshContact* out, int max_out) {
  auto each = [&](auto&& f) {
    for (std::uint32_t t : triangles) f(t);
  };
  return reduce_contacts(mesh, each, centre, reach, cos_merge, scratch, out, max_out);
}

MeshClosest point_mesh_closest(const TriangleMesh& mesh, const shapes::MeshIndex& index, const Vec3& point,
                               double max_distance, SphereMeshScratch& scratch) {
  MeshClosest best;
  best.distance = max_distance;
  const double prefilter = max_distance * max_distance * (1 + 1e-9);
  shapes::for_each_near(index, point, max_distance, scratch.query, [&](std::uint32_t t) {
    const TrianglePoint cp = closest_point_on_triangle(point, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2));
    if (!(cp.dist2 < prefilter)) return;
    const MeshContact c = contact_from(mesh, t, cp, point);
    if (c.distance < best.distance || (best.found && c.distance == best.distance && t < best.triangle)) {
      best = {true, c.point, c.normal, c.distance, t, c.feature, mesh.normals[t]};
    }
  });
  if (!best.found) best.distance = 0;
  return best;
}

}  // namespace grainlab::narrowphase
