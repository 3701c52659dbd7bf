// The PFC3D study's "once membrane-forming method": the outer layer of a packed specimen
// becomes the membrane (see membrane.hpp).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "scenarios/membrane.hpp"

namespace grainlab::scenarios {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

using Edge = std::pair<std::uint32_t, std::uint32_t>;  // particle indices, directed

// Follows directed edges u -> next[u] from `start` until the loop closes.
std::vector<std::uint32_t> follow_loop(const std::map<std::uint32_t, std::uint32_t>& next, std::uint32_t start) {
  std::vector<std::uint32_t> loop{start};
  for (std::uint32_t v = next.at(start); v != start; v = next.at(v)) {
    if (loop.size() > next.size()) throw InputError("membrane layer: its boundary does not close into loops");
    loop.push_back(v);
  }
  return loop;
}

}  // namespace

Membrane turn_layer_into_membrane(const LayerMembraneDef& def, ParticleStore& ps, bonds::BondStore& bonds,
                                  bonds::MembraneFaces& faces) {
  if (!(def.radius > 0) || !(def.thickness > 0)) throw InputError("membrane layer: radius and thickness must be > 0");
  // The layer, unrolled: s = R theta in [0, L), height z.
  const double L = 2 * kPi * def.radius;
  std::vector<std::uint32_t> layer;
  std::vector<Kernel::Point_2> unrolled;
  double z_lo = INFINITY, z_hi = -INFINITY;
  // In id order, and by id from here on: the membrane does not depend on the storage order.
  if (!ps.indexed()) ps.reindex();
  auto pos_of = [&](std::uint32_t id) { return ps.pos[ps.find(id)]; };
  for (std::uint32_t i : ps.by_id) {
    if (ps.shape[i] != ParticleStore::kSphere || ps.group[i] != 0 || ps.fixed[i] == kFixAll) continue;
    const Vec3 x = ps.pos[i] - def.axis_point;
    if (std::hypot(x.x, x.y) + ps.radius[i] < def.radius - def.thickness) continue;
    double theta = std::atan2(x.y, x.x);
    if (theta < 0) theta += 2 * kPi;
    layer.push_back(ps.id[i]);
    unrolled.emplace_back(std::min(def.radius * theta, std::nextafter(L, 0.0)), x.z);
    z_lo = std::min(z_lo, x.z);
    z_hi = std::max(z_hi, x.z);
  }
  const std::size_t n = layer.size();
  if (n < 12)
    throw InputError("membrane layer: only " + std::to_string(n) + " spheres within " + std::to_string(def.thickness) +
                     " m of the mould; pack the specimen first or increase layer_thickness");
  // Periodic around: copies of the points within a margin of the seam on the other side; a
  // triangle belongs to the band if its centroid lies in [0, L) (one copy of each). At the
  // ends, mirror images of the points near them, half a spacing beyond the outermost,
  // keep the boundary local (the bare convex hull would join far-apart end points by long
  // slivers); triangles with an image are not the band's.
  const double spacing = std::sqrt(L * std::max(z_hi - z_lo, 1e-300) / double(n));
  const double margin = std::min(0.5 * L, 8 * spacing);
  constexpr std::uint32_t kImage = ~0u;
  std::vector<std::pair<Kernel::Point_2, std::uint32_t>> points;  // with the index into `layer`
  auto add = [&](double s_, double z, std::uint32_t k) {
    points.emplace_back(Kernel::Point_2(s_, z), k);
    const double below = z_lo - 0.5 * spacing, above = z_hi + 0.5 * spacing;
    if (z < z_lo + 4 * spacing) points.emplace_back(Kernel::Point_2(s_, 2 * below - z), kImage);
    if (z > z_hi - 4 * spacing) points.emplace_back(Kernel::Point_2(s_, 2 * above - z), kImage);
  };
  // A lattice's layer has many co-circular quadruples (a cubic lattice is mirror-symmetric
  // about the seam), whose diagonal the triangulation picks by insertion order: the seam's
  // copies could then be split the other way and their triangles overlap. A jitter of 1e-6
  // spacings per sphere (by id, the same for its copies) moves the triangulation's points only
  // (not the spheres) so that no four are co-circular.
  for (std::uint32_t k = 0; k < n; ++k) {
    Rng jitter(layer[k]);
    const double js = (jitter.uniform() - 0.5) * 1e-6 * spacing, jz = (jitter.uniform() - 0.5) * 1e-6 * spacing;
    const double ps_ = unrolled[k].x() + js, pz = unrolled[k].y() + jz;
    add(ps_, pz, k);
    if (ps_ < margin) add(ps_ + L, pz, k);
    if (ps_ >= L - margin) add(ps_ - L, pz, k);
  }
  Delaunay dt;
  dt.insert(points.begin(), points.end());
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::map<Edge, int> edge_count;  // undirected (low, high) -> faces using it
  std::map<std::uint32_t, std::uint32_t> next_lo, next_hi;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const double cs = (f->vertex(0)->point().x() + f->vertex(1)->point().x() + f->vertex(2)->point().x()) / 3.0;
    if (cs < 0 || cs >= L) continue;
    if (f->vertex(0)->info() == kImage || f->vertex(1)->info() == kImage || f->vertex(2)->info() == kImage) continue;
    // CGAL's faces are counter-clockwise in (s, z), i.e. seen from outside the cylinder.
    const std::array<std::uint32_t, 3> t{layer[f->vertex(0)->info()], layer[f->vertex(1)->info()],
                                         layer[f->vertex(2)->info()]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InputError("membrane layer: too few spheres around the mould to close the membrane");
    tris.push_back(t);
    for (int e = 0; e < 3; ++e) ++edge_count[std::minmax(t[e], t[(e + 1) % 3])];
  }
  // Edges of one face only are the band's two boundary loops. Walked in the faces' own
  // direction, the bottom loop runs towards growing theta and the top loop against it.
  std::map<std::uint32_t, std::uint32_t> next;
  for (const auto& t : tris)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = t[e], v = t[(e + 1) % 3];
      const int c = edge_count.at(std::minmax(u, v));
      if (c > 2) throw InputError("membrane layer: its triangulation is not a surface (an edge of " + std::to_string(c) + " faces)");
      if (c == 1 && !next.emplace(u, v).second)
        throw InputError("membrane layer: its boundary touches itself; increase layer_thickness");
    }
  std::vector<std::vector<std::uint32_t>> loops;
  std::map<std::uint32_t, std::uint32_t> rest = next;
  while (!rest.empty()) {
    std::vector<std::uint32_t> loop = follow_loop(next, rest.begin()->first);
    for (std::uint32_t v : loop) rest.erase(v);
    loops.push_back(std::move(loop));
  }
  if (loops.size() != 2)
    throw InputError("membrane layer: its boundary has " + std::to_string(loops.size()) +
                     " loops instead of two (bottom and top); increase layer_thickness");
  auto mean_z = [&](const std::vector<std::uint32_t>& loop) {
    double z = 0;
    for (std::uint32_t v : loop) z += pos_of(v).z;
    return z / double(loop.size());
  };
  if (mean_z(loops[0]) > mean_z(loops[1])) std::swap(loops[0], loops[1]);
  std::reverse(loops[1].begin(), loops[1].end());  // top: towards growing theta as well

  Membrane m;
  m.group = def.group;
  m.spheres = n;
  for (const std::uint32_t id : layer) {
    const std::uint32_t i = ps.find(id);
    ps.material[i] = def.material;
    ps.group[i] = def.group;
    m.sphere_radius += ps.radius[i] / double(n);
  }
  for (const auto& [e, c] : edge_count)
    bonds.add(ps, ps.find(e.first), ps.find(e.second), norm(pos_of(e.first) - pos_of(e.second)), def.bond_kn,
              def.bond_ks, def.tensile_strength, def.shear_strength);
  bonds.finalize(ps);
  faces.vertex_id.insert(faces.vertex_id.end(), tris.begin(), tris.end());
  m.bottom = loops[0];
  m.top = loops[1];
  faces.bottom_ring_id = m.bottom;
  faces.top_ring_id = m.top;
  faces.resolve(ps);
  return m;
}

}  // namespace grainlab::scenarios
