#include "protocols/servo.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

namespace grainlab::protocols {

namespace {
// The normal dashpot's coefficient of a contact (F_d = -c v_n): beta sqrt(m* k_n) +
// gamma_hv sqrt(m* overlap), k_n the normal law's tangent stiffness at R* (contact/law.hpp).
double dashpot(const World& w, const contact::PairParams& p, double m, double overlap, double r) {
  const double k = std::visit([&](auto n) { return decltype(n)::eval(p, overlap, r).stiffness; }, w.law.normal);
  return p.beta * std::sqrt(m * k) + p.gamma_hv * std::sqrt(m * overlap);
}
// Of wall contact q: m* the particle's mass, R* its radius.
double wall_dashpot(const World& w, std::size_t q) {
  const WallContacts& c = w.wall_contacts;
  const std::uint32_t i = c.particle[q];
  const ParticleStore& ps = w.particles;
  return dashpot(w, w.pair_table(ps.material[i], w.walls[c.wall[q]].material), ps.mass[i], c.overlap[q], ps.radius[i]);
}
}  // namespace

BoundaryLoad plane_load(const World& w, std::uint32_t wall, std::uint32_t skip) {
  BoundaryLoad l;
  const Wall& p = w.walls[wall];
  const WallContacts& c = w.wall_contacts;
  for (std::size_t q = 0; q < c.size(); ++q) {  // (rows are in id order)
    if (c.wall[q] != wall || (skip != 0 && w.particles.group[c.particle[q]] == skip)) continue;
    l.force += dot(c.force[q], p.normal);  // the contact force is on the particle
    if (c.overlap[q] > 0) {
      l.stiffness += std::fabs(dot(c.force[q], c.normal[q])) / c.overlap[q];
      l.damping += wall_dashpot(w, q);
    }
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
    l.damping += wall_dashpot(w, q);
  }
  return l;
}

BoundaryLoad group_load(const World& w, std::uint32_t group, const Vec3& normal, Vec3* on_group) {
  BoundaryLoad l;
  Vec3 total{};
  const ParticleStore& ps = w.particles;
  const PairContacts& c = w.contacts;
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] <= 0) return;
    const std::uint32_t a = c.a[q], b = c.b[q];
    const bool a_in = ps.group[a] == group, b_in = ps.group[b] == group;
    if (a_in == b_in) return;
    const Vec3 f = a_in ? c.force[q] : -1.0 * c.force[q];  // on the group's bead
    const std::uint32_t grain = a_in ? b : a;
    total += f;
    const Vec3 n = normalized(w.periodic.minimum_image(ps.pos[a] - ps.pos[b]));
    l.stiffness += std::fabs(dot(f, n)) / c.overlap[q];
    const double r = ps.radius[a] * ps.radius[b] / (ps.radius[a] + ps.radius[b]);
    l.damping += dashpot(w, w.pair_table(ps.material[a], ps.material[b]), ps.mass[grain], c.overlap[q], r);
  });
  l.force = -dot(total, normal);
  if (on_group) *on_group = total;
  return l;
}

double servo_velocity(const Servo& s, double target, const BoundaryLoad& load, double dt) {
  const double c = s.count_dashpots ? load.damping : 0.0;
  const double v = load.stiffness > 0 ? s.gain * (target - load.force) / (load.stiffness * dt + c) : s.max_speed;
  return std::clamp(v, -s.max_speed, s.max_speed);
}

}  // namespace grainlab::protocols
