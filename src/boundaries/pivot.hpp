// A wall that rotates freely about a pivot point whose motion is prescribed (the LS-DEM
// study's top platen: it follows the ram vertically and tilts about the ram tip). The wall is
// a plane through its face centre C = P + arm n (n its normal, towards the particles, P the
// pivot); it tilts (rotations about axes normal to the ram's line; no spin about it) under
// the torque of the contact forces about P: I dw/dt = tau_P, semi-implicit Euler, with the
// torque measured in the last step. The pivot never moves except with the ram.
#pragma once
#include <cmath>

#include "boundaries/walls.hpp"
#include "core/vec3.hpp"

namespace grainlab {

struct PivotedWall {
  Vec3 pivot;          // P [m]
  Vec3 axis{0, 0, 1};  // the ram's line (unit); spin about it is not allowed
  double arm = 0;      // distance from P to the face [m]
  double inertia = 0;  // moment of inertia about P for tilting [kg m^2]
  Vec3 omega;          // [rad/s]
};

// Before a step: advance the tilt rate by the last measured torque, and set the wall's
// velocity and angular velocity so that the step's rigid motion turns it about P while P
// moves at ram_velocity. The face centre is put back on P + arm n first (no drift).
inline void drive_pivoted_wall(PivotedWall& pw, Wall& w, const Vec3& ram_velocity, double dt) {
  w.point = pw.pivot + pw.arm * w.normal;
  const Vec3 torque_p = w.torque + cross(w.point - pw.pivot, w.force);  // about P
  Vec3 tilt = torque_p - dot(torque_p, pw.axis) * pw.axis;
  if (pw.inertia > 0) pw.omega += (dt / pw.inertia) * tilt;
  pw.omega -= dot(pw.omega, pw.axis) * pw.axis;
  w.angular_velocity = pw.omega;
  w.velocity = ram_velocity + cross(pw.omega, w.point - pw.pivot);
  pw.pivot += dt * ram_velocity;
}

// Moment of inertia about P, for tilting, of a solid disk (radius r, thickness t, density rho)
// whose top face holds P at its centre [kg m^2].
inline double disk_inertia_about_face(double r, double t, double rho) {
  const double m = rho * 3.14159265358979323846 * r * r * t;
  return m * (3 * r * r + t * t) / 12 + m * (t / 2) * (t / 2);
}

}  // namespace grainlab
