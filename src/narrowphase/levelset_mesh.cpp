// A level-set grain's surface nodes against a triangle mesh (levelset_levelset.hpp). In its own
// translation unit: the node-vs-grid code keeps the exact instruction stream (and so the
// bits) it had before meshes existed.
#include <algorithm>
#include <cmath>

#include "narrowphase/levelset_levelset.hpp"
#include "narrowphase/sphere_mesh.hpp"

namespace grainlab::narrowphase {

LevelSetContact levelset_mesh(const shapes::LevelSetShape& a, const Pose& pa, const shapes::TriangleMesh& mesh,
                              const Pose& pm, std::span<const std::uint32_t> triangles) {
  if (triangles.empty()) return {};
  // Work in the mesh's frame: grain centre c, nodes p; the candidate triangles' box, grown by
  // the grain's reach, culls the nodes that cannot be behind them.
  const Quat to_mesh = conj(pm.q), node_to_mesh = to_mesh * pa.q;
  const Vec3 c = rotate(to_mesh, pa.x - pm.x);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::uint32_t t : triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = mesh.vertex(t, k);
      for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], v[d] - a.reach); hi[d] = std::max(hi[d], v[d] + a.reach); }
    }
  double volume = 0;
  Vec3 nsum, psum;
  std::size_t inside = 0;
  for (const shapes::SurfaceNode& n : a.nodes) {
    const Vec3 p = c + rotate(node_to_mesh, n.position());
    if (p.x < lo.x || p.y < lo.y || p.z < lo.z || p.x > hi.x || p.y > hi.y || p.z > hi.z) continue;
    double best = 1e300;
    Vec3 q, face;
    for (std::uint32_t t : triangles) {
      const TrianglePoint cp = closest_point_on_triangle(p, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2));
      if (cp.dist2 < best) { best = cp.dist2; q = cp.point; face = mesh.normals[t]; }
    }
    // Penetrating: the node lies on the other side of that triangle's plane than the centre.
    const double s_node = dot(p - q, face), s_centre = dot(c - q, face);
    if (!(s_node * s_centre < 0)) continue;
    ++inside;
    const double w = double(n.area) * std::sqrt(best);
    volume += w;
    nsum += w * (s_centre > 0 ? face : -1.0 * face);
    psum += w * p;
  }
  LevelSetContact r;
  r.nodes_checked = a.nodes.size();
  r.nodes_inside = inside;
  if (!(volume > 0)) return r;
  // The equivalent sphere contact of the overlap volume V = sum A d (R* = equivalent radius).
  r.touching = true;
  r.volume = volume;
  r.r_eff = a.equivalent_radius;
  r.overlap = std::sqrt(volume / (3.14159265358979323846 * r.r_eff));
  r.normal = normalized(rotate(pm.q, nsum));
  r.point = pm.x + rotate(pm.q, psum / volume);
  return r;
}

}  // namespace grainlab::narrowphase
