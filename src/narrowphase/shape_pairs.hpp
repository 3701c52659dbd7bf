// The narrow phase as one table: a row per pair of shape kinds, each row a function in one
// place, the order of the two sides handled once (Swapped). Adding a shape kind means adding
// its rows to kPairRows / kWallRows, not branches across the engine.
//
// Kinds: a particle slot is a sphere (also a disc in 2D, and the member of a clump) or a
// level-set grain; a wall is a plane, a cylinder or a triangle mesh. Every row returns the
// same ContactGeometry, reduced to one equivalent sphere contact per pair (or per mesh
// patch), so every contact law applies to every row.
#pragma once
#include <algorithm>
#include <cstdint>

#include <span>

#include "boundaries/walls.hpp"
#include "core/kernel.hpp"
#include "core/simd.hpp"
#include "narrowphase/levelset_levelset.hpp"
#include "narrowphase/sphere_mesh.hpp"

namespace grainlab::narrowphase {

enum class ShapeKind : std::uint8_t { Sphere = 0, LevelSet = 1 };
constexpr int kShapeKinds = 2;
constexpr int kWallKinds = 3;  // WallKind::Plane, WallKind::Cylinder, WallKind::Mesh

// One side of a pair: its kind, pose, radius (a sphere's, or a grain's bounding radius) and,
// for a level-set grain, its template.
struct ShapeRef {
  ShapeKind kind;
  Pose pose;
  double radius;
  const shapes::LevelSetShape* grain;  // LevelSet only
};

// The wall side of a particle-wall pair: the wall, and for a mesh its geometry and the
// candidate triangles near the particle (from the neighbour list).
struct WallRef {
  const Wall* wall;
  const WallMesh* mesh = nullptr;
  std::span<const std::uint32_t> triangles{};
};

// One contact: normal from b to a, overlap, R*, the lever arms from each centre to the
// contact point (the point is centre + arm), and for level-set rows their cost and clearance.
struct ContactGeometry {
  bool touching = false;
  Vec3 normal;                // unit, from b to a (from the wall to the particle)
  double overlap = 0;         // [m]
  double r_eff = 0;           // [m]
  Vec3 arm_a, arm_b;          // centre of a / of b -> contact point [m]
  Vec3 point;                 // contact point (level-set rows) [m]
  double clearance = 0;       // two grains apart: lower bound of the motion before touching [m]
  std::size_t nodes_checked = 0;
};

// Sphere - sphere, from d = x_a - x_b and |d|^2 < (r_a + r_b)^2: the point halfway through
// the overlap. A template on the number type (double, or a simd::Pack of a batch of pairs with
// V its PackVec3): the sphere engine's batches and this table's row share it.
template <class V, class Real>
struct SphereContact {
  V normal;              // unit, from b to a
  Real overlap, r_eff;   // [m]
  V arm_a, arm_b;        // centre of a / of b -> contact point [m]
};
template <class V, class Real>
GL_KERNEL SphereContact<V, Real> sphere_contact(const V& d, const Real& dist2, const Real& ra, const Real& rb) {
  const Real rsum = ra + rb;
  const Real dist = simd::sqrt(dist2);
  SphereContact<V, Real> g;
  g.normal = (1.0 / dist) * d;
  g.overlap = rsum - dist;
  g.r_eff = ra * rb / rsum;
  g.arm_a = -(ra - 0.5 * g.overlap) * g.normal;
  g.arm_b = (rb - 0.5 * g.overlap) * g.normal;
  return g;
}

inline ContactGeometry sphere_sphere(const Vec3& d, double dist2, double ra, double rb) {
  const SphereContact<Vec3, double> s = sphere_contact(d, dist2, ra, rb);
  ContactGeometry g;
  g.touching = true;
  g.normal = s.normal;
  g.overlap = s.overlap;
  g.r_eff = s.r_eff;
  g.arm_a = s.arm_a;
  g.arm_b = s.arm_b;
  return g;
}

namespace rows {

inline ContactGeometry from_level_set(const LevelSetContact& c, const Vec3& xa, const Vec3& xb) {
  ContactGeometry g;
  g.touching = c.touching;
  g.normal = c.normal;
  g.overlap = c.overlap;
  g.r_eff = c.r_eff;
  g.point = c.point;
  g.arm_a = c.point - xa;
  g.arm_b = c.point - xb;
  g.clearance = c.clearance;
  g.nodes_checked = c.nodes_checked;
  return g;
}

inline ContactGeometry sphere_sphere_row(const ShapeRef& a, const ShapeRef& b) {
  const Vec3 d = a.pose.x - b.pose.x;
  const double dist2 = norm2(d), rsum = a.radius + b.radius;
  if (dist2 >= rsum * rsum) return {};
  return sphere_sphere(d, dist2, a.radius, b.radius);
}

// The grain's nodes inside the exact sphere (levelset_sphere returns the normal from the
// sphere to the grain: from a to b here, hence the flip).
inline ContactGeometry sphere_levelset_row(const ShapeRef& a, const ShapeRef& b) {
  LevelSetContact c = levelset_sphere(*b.grain, b.pose, a.pose.x, a.radius);
  c.normal = -1.0 * c.normal;
  return from_level_set(c, a.pose.x, b.pose.x);
}

inline ContactGeometry levelset_levelset_row(const ShapeRef& a, const ShapeRef& b) {
  return from_level_set(levelset_levelset(*a.grain, a.pose, *b.grain, b.pose), a.pose.x, b.pose.x);
}

// Row (B, A) from row (A, B): the sides exchanged, the normal and arms swapped back.
template <ContactGeometry (*Row)(const ShapeRef&, const ShapeRef&)>
inline ContactGeometry swapped(const ShapeRef& a, const ShapeRef& b) {
  ContactGeometry g = Row(b, a);
  g.normal = -1.0 * g.normal;
  std::swap(g.arm_a, g.arm_b);
  return g;
}

// A sphere against a plane or a cylinder: the wall point under the centre. Wall rows write up
// to max_out contacts (one place each) to out and return how many they wrote; a plane or a
// cylinder always writes one (touching or not).
inline int sphere_wall_row(const ShapeRef& a, const WallRef& w, ContactGeometry* out, int) {
  const WallGap wg = wall_gap(*w.wall, a.pose.x, a.radius);
  ContactGeometry& g = out[0];  // (the fields the caller reads for a sphere: no point, no cost)
  g.touching = wg.gap < 0.0 && wg.in_range;
  g.normal = wg.normal;
  g.overlap = -wg.gap;
  g.r_eff = wg.r_eff;
  g.arm_a = -(a.radius - 0.5 * g.overlap) * g.normal;
  return 1;
}

// A grain's nodes against a plane or a cylinder (a wall has no centre: arm_b is not used).
inline int levelset_wall_row(const ShapeRef& a, const WallRef& w, ContactGeometry* out, int) {
  out[0] = from_level_set(levelset_wall(*a.grain, a.pose, *w.wall), a.pose.x, a.pose.x);
  return 1;
}

// A sphere against a triangle mesh: one contact per place it touches (sphere_mesh.hpp), each
// like a plane contact there (R* = r, point halfway through the overlap), so a flat mesh gives
// the plane's contact to rounding.
inline int sphere_mesh_row(const ShapeRef& a, const WallRef& w, ContactGeometry* out, int max_out) {
  static thread_local SphereMeshScratch scratch;  // grows once, then no allocation
  MeshContact found[kMeshSlots];
  const Wall& wall = *w.wall;
  const Vec3 xl = rotate(conj(wall.orientation), a.pose.x - wall.point);
  const int n = sphere_mesh_contacts(w.mesh->mesh, w.triangles, xl, a.radius, wall.merge_cos, scratch, found,
                                     std::min<int>(max_out, int(kMeshSlots)));
  for (int k = 0; k < n; ++k) {
    ContactGeometry& g = out[k];
    g = {};
    g.touching = true;
    g.normal = rotate(wall.orientation, found[k].normal);
    g.overlap = a.radius - found[k].distance;
    g.r_eff = a.radius;
    g.arm_a = -(a.radius - 0.5 * g.overlap) * g.normal;
  }
  return n;
}

// A grain's nodes against a triangle mesh: one reduced contact (levelset_mesh).
inline int levelset_mesh_row(const ShapeRef& a, const WallRef& w, ContactGeometry* out, int) {
  const LevelSetContact c = levelset_mesh(*a.grain, a.pose, w.mesh->mesh, {w.wall->point, w.wall->orientation}, w.triangles);
  if (!c.touching) return 0;
  out[0] = from_level_set(c, a.pose.x, a.pose.x);
  return 1;
}

}  // namespace rows

using PairRow = ContactGeometry (*)(const ShapeRef&, const ShapeRef&);
using WallRow = int (*)(const ShapeRef&, const WallRef&, ContactGeometry* out, int max_out);

// [kind of a][kind of b]; rows below the diagonal are the swapped ones above it.
inline constexpr PairRow kPairRows[kShapeKinds][kShapeKinds] = {
    {rows::sphere_sphere_row, rows::sphere_levelset_row},
    {rows::swapped<rows::sphere_levelset_row>, rows::levelset_levelset_row},
};
// [kind of the particle][kind of the wall]
inline constexpr WallRow kWallRows[kShapeKinds][kWallKinds] = {
    {rows::sphere_wall_row, rows::sphere_wall_row, rows::sphere_mesh_row},
    {rows::levelset_wall_row, rows::levelset_wall_row, rows::levelset_mesh_row},
};

inline ContactGeometry pair_geometry(const ShapeRef& a, const ShapeRef& b) {
  return kPairRows[int(a.kind)][int(b.kind)](a, b);
}
// Writes the contacts of a with the wall (at most max_out) and returns how many.
inline int wall_geometry(const ShapeRef& a, const WallRef& w, ContactGeometry* out, int max_out) {
  return kWallRows[int(a.kind)][int(w.wall->kind)](a, w, out, max_out);
}

}  // namespace grainlab::narrowphase
