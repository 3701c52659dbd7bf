// Walls are rigid bodies with prescribed motion: infinite planes, finite cylinders (contact on
// the inside or the outside surface) and triangle meshes (docs/models/mesh_walls.md). Their
// contacts use the same laws as particle pairs; the force and torque that particles exert on
// each wall are measured.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab {

enum class WallKind : std::uint8_t { Plane, Cylinder, Mesh };

// The geometry of a mesh wall in its own frame (the wall's point and orientation place it),
// with its spatial index. Shared by value in World::meshes; walls refer to it by index.
struct WallMesh {
  shapes::TriangleMesh mesh;
  shapes::MeshIndex index;
  double reach = 0;  // largest distance of a vertex from the frame's origin [m]
};

// A particle touches a mesh wall in at most this many places at once (a sphere in the corner
// of a vane and a piston touches two or three faces); each has its own contact and history.
constexpr std::uint32_t kMeshSlots = 4;

struct Wall {
  std::string name;
  WallKind kind = WallKind::Plane;
  Vec3 point;                 // plane: a point on it; cylinder: centre of its base, on the axis [m]
  Vec3 normal{0, 0, 1};       // plane: unit normal towards the particles; cylinder: unit axis
  double radius = 0;          // cylinder [m]
  double length = 0;          // cylinder extent from `point` along the axis [m]
  bool inside = true;         // cylinder: particles are inside it
  bool active = true;         // switched off (e.g. a mould once the membrane holds the specimen): no contacts
  std::uint32_t material = 0;
  // Mesh: index into World::meshes; orientation of the mesh frame (its origin at `point`, the
  // centre of rotation); cosine of the merge angle of contacts (sphere_mesh.hpp).
  std::uint32_t mesh = 0;
  Quat orientation;
  double merge_cos = 0.9396926207859084;  // cos 20 deg
  Vec3 velocity;              // prescribed translation [m/s]
  Vec3 angular_velocity;      // prescribed rotation about `point` [rad/s]
  double radial_velocity = 0; // cylinder: rate of change of the radius (a radial servo) [m/s]
  Vec3 displacement;          // translation since the last neighbour rebuild [m]
  double turn_travel = 0;     // bound on surface travel by rotation since then [m]
  // Measured each step: total force and torque (about `point`) exerted by the particles.
  Vec3 force;                 // [N]
  Vec3 torque;                // [N m]
};

// Signed gap between a sphere surface and the wall (negative = overlap), the unit normal
// pointing from the wall to the sphere, and the wall point nearest the sphere centre.
struct WallGap {
  double gap;
  Vec3 normal;
  bool in_range;              // false beyond the ends of a finite cylinder
  double r_eff;               // effective radius of curvature of the contact [m]
};

// (Planes and cylinders only: a mesh's gap is the mesh query's.)
inline WallGap wall_gap(const Wall& w, const Vec3& x, double r) {
  if (w.kind == WallKind::Plane) return {dot(x - w.point, w.normal) - r, w.normal, true, r};
  const Vec3 d = x - w.point;
  const double s = dot(d, w.normal);
  const Vec3 radial = d - s * w.normal;
  const double rho = norm(radial);
  const Vec3 u = rho > 0 ? radial / rho : Vec3{1, 0, 0};
  const bool in_range = s >= 0 && s <= w.length;
  // Sphere against a cylinder: principal radii r (along the axis) and r R / (R -+ r) (around
  // it); R* = sqrt(R1 R2), the usual equivalent radius of an elliptical Hertz contact.
  if (w.inside) return {w.radius - rho - r, -u, in_range, w.radius > r ? std::sqrt(r * r * w.radius / (w.radius - r)) : r};
  return {rho - w.radius - r, u, in_range, std::sqrt(r * r * w.radius / (w.radius + r))};
}

// Rigid motion over dt: translate, then turn the orientation vector about the moving point.
// `reach` bounds the distance of any surface point in use from `point` (the domain size); a
// turn that moves the surface (not a cylinder's spin about its own axis) counts as
// displacement for the neighbour-list rebuild test.
inline void move_wall(Wall& w, double dt, double reach) {
  const Vec3 dx = dt * w.velocity;
  w.point += dx;
  w.displacement += dx;
  if (w.kind == WallKind::Cylinder && w.radial_velocity != 0) {  // the surface moves by |dr|
    w.radius += dt * w.radial_velocity;
    w.turn_travel += std::fabs(dt * w.radial_velocity);
  }
  if (norm2(w.angular_velocity) > 0) {
    const Vec3 moving = w.kind == WallKind::Cylinder ? cross(w.angular_velocity, w.normal) : w.angular_velocity;
    w.turn_travel += dt * norm(moving) * reach;
    const Quat q = quat_from_rotation_vector(dt * w.angular_velocity);
    w.normal = normalized(rotate(q, w.normal));
    if (w.kind == WallKind::Mesh) w.orientation = normalized(q * w.orientation);
  }
}

// Velocity of the wall's material at point c.
inline Vec3 wall_velocity_at(const Wall& w, const Vec3& c) { return w.velocity + cross(w.angular_velocity, c - w.point); }

}  // namespace grainlab
