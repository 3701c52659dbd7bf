#include "protocols/servo.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::protocols {

BoundaryLoad plane_load(const World& w, std::uint32_t wall, std::uint32_t skip) {
  BoundaryLoad l;
  const Wall& p = w.walls[wall];
  const WallContacts& c = w.wall_contacts;
  for (std::size_t q = 0; q < c.size(); ++q) {  // (rows are in id order)
    if (c.wall[q] != wall || (skip != 0 && w.particles.group[c.particle[q]] == skip)) continue;
    l.force += dot(c.force[q], p.normal);  // the contact force is on the particle
    if (c.overlap[q] > 0) l.stiffness += std::fabs(dot(c.force[q], c.normal[q])) / c.overlap[q];
  }
  return l;
}

BoundaryLoad radial_load(const World& w, std::uint32_t wall) {
  BoundaryLoad l;
  const Wall& c = w.walls[wall];
  const WallContacts& wc = w.wall_contacts;
  for (std::size_t q = 0; q < wc.size(); ++q) {
    if (wc.wall[q] != wall || wc.overlap[q] <= 0) continue;
    Vec3 r = w.particles.pos[wc.particle[q]] - c.point;
    r -= dot(r, c.normal) * c.normal;
    l.force -= dot(wc.force[q], normalized(r));  // the contact force is on the particle
    l.stiffness += std::fabs(dot(wc.force[q], wc.normal[q])) / wc.overlap[q];
  }
  return l;
}

double servo_velocity(const Servo& s, double target, const BoundaryLoad& load, double dt) {
  const double v = load.stiffness > 0 ? s.gain * (target - load.force) / (load.stiffness * dt) : s.max_speed;
  return std::clamp(v, -s.max_speed, s.max_speed);
}

}  // namespace grainlab::protocols
