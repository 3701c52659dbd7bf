#include "sim/step.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "contact/evaluate.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"

namespace grainlab {

void prepare(World& w, std::span<const SavedHistory> restored_pairs,
             std::span<const SavedHistory> restored_walls) {
  w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
  w.particles.update_derived();
  w.contacts = {};
  w.wall_contacts = {};
  w.neighbors.build(w.particles, w.walls, w.contacts, w.wall_contacts, restored_pairs, restored_walls);
  // Initial forces with dt = 0; the history is put back so that no spring (e.g. one set by a
  // Coulomb clamp of an initial sliding dashpot force) changes before the first step.
  const auto pair_history = w.contacts.history;
  const auto wall_history = w.wall_contacts.history;
  contact::evaluate_pairs(w.law, w.pair_table, w.templates, w.particles, w.contacts, 0.0);
  contact::evaluate_walls(w.law, w.pair_table, w.templates, w.particles, w.walls, w.wall_contacts, 0.0);
  w.contacts.history = pair_history;
  w.wall_contacts.history = wall_history;
  contact::scatter(w.contacts, w.wall_contacts, w.particles);
  contact::measure_walls(w.wall_contacts, w.walls);
  bonds::evaluate_bonds(w.bonds, w.particles, 0.0);
  bonds::evaluate_pressure(w.membrane, w.particles);
  bonds::add_forces(w.bonds, w.membrane, w.particles);
}

void step(World& w) {
  using clock = std::chrono::steady_clock;
  const double dt = w.dt;
  StageTimes& tm = w.timers;
  auto lap = [last = clock::now()](double& into) mutable {
    const auto now = clock::now();
    into += std::chrono::duration<double>(now - last).count();
    last = now;
  };
  integrate::kick(w.particles, w.integration, 0.5 * dt);         // v(t + dt/2)
  integrate::drift(w.particles, dt);                             // x(t + dt), q(t + dt)
  const Vec3 centre = 0.5 * (w.domain_hi + w.domain_lo);
  const double size = norm(w.domain_hi - w.domain_lo);
  for (Wall& wall : w.walls) move_wall(wall, dt, size + norm(wall.point - centre));  // prescribed motion
  lap(tm.integrate);
  if (w.neighbors.needs_rebuild(w.particles, w.walls))           // skin exceeded
    w.neighbors.build(w.particles, w.walls, w.contacts, w.wall_contacts);
  lap(tm.neighbors);
  tm.node_checks += contact::evaluate_pairs(w.law, w.pair_table, w.templates, w.particles, w.contacts, dt);
  lap(tm.pair_forces);
  contact::evaluate_walls(w.law, w.pair_table, w.templates, w.particles, w.walls, w.wall_contacts, dt);
  lap(tm.wall_forces);
  contact::scatter(w.contacts, w.wall_contacts, w.particles);    // fixed order per particle
  contact::measure_walls(w.wall_contacts, w.walls);
  lap(tm.scatter);
  if (w.bonds.size() + w.membrane.size() > 0) {                  // bonds and cell pressure
    bonds::evaluate_bonds(w.bonds, w.particles, dt);
    bonds::evaluate_pressure(w.membrane, w.particles);
    bonds::add_forces(w.bonds, w.membrane, w.particles);         // fixed order per particle
    lap(tm.bonds);
  }
  integrate::kick(w.particles, w.integration, 0.5 * dt);         // v(t + dt)
  lap(tm.integrate);
  tm.contact_evaluations += w.contacts.size() + w.wall_contacts.size();
  ++tm.steps;
  w.time += dt;
  ++w.step;
}

Diagnostics diagnose(const World& w) {
  Diagnostics d;
  const ParticleStore& ps = w.particles;
  const std::size_t n = ps.size();
  // Sums in fixed blocks, combined in block order: the same bits for any thread count.
  constexpr std::size_t kBlock = 4096;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  // Reused between calls (no allocation). The reference is what the loop uses: a thread_local
  // named inside the parallel region would be each worker's own, empty, instance.
  static thread_local std::vector<std::array<double, 4>> scratch;
  scratch.resize(nb);
  std::vector<std::array<double, 4>>& part = scratch;
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t b = 0; b < nb; ++b) {
    double ke_b = 0, re_b = 0, pe_b = 0, v2_b = 0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const double v2 = norm2(ps.vel[i]);
      ke_b += 0.5 * ps.mass[i] * v2;
      re_b += ps.rotational_energy(i);
      pe_b -= ps.mass[i] * dot(w.integration.gravity, ps.pos[i]);
      v2_b = std::max(v2_b, v2);
    }
    part[b] = {ke_b, re_b, pe_b, v2_b};
  }
  double ke = 0, re = 0, pe = 0, vmax2 = 0;
  for (const auto& p : part) { ke += p[0]; re += p[1]; pe += p[2]; vmax2 = std::max(vmax2, p[3]); }
  d.kinetic_energy = ke;
  d.rotational_energy = re;
  d.potential_energy = pe;
  d.max_speed = std::sqrt(vmax2);
  for (std::size_t q = 0; q < w.contacts.size(); ++q) {
    const double o = w.contacts.overlap[q];
    if (o <= 0) continue;
    ++d.n_contacts;
    d.max_overlap = std::max(d.max_overlap, o);
    const double rmin = std::min(ps.radius[w.contacts.a[q]], ps.radius[w.contacts.b[q]]);
    d.max_overlap_ratio = std::max(d.max_overlap_ratio, o / rmin);
  }
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q) {
    const double o = w.wall_contacts.overlap[q];
    if (o <= 0) continue;
    ++d.n_contacts;
    d.max_overlap = std::max(d.max_overlap, o);
    d.max_overlap_ratio = std::max(d.max_overlap_ratio, o / ps.radius[w.wall_contacts.particle[q]]);
  }
  return d;
}

void check_sanity(const World& w, const Diagnostics& d) {
  if (!std::isfinite(d.kinetic_energy) || !std::isfinite(d.rotational_energy))
    throw BlowUpError("kinetic energy became NaN or infinite at step " + std::to_string(w.step) +
                      ": the time step is too large for the contact stiffness (try a smaller simulation.dt)");
  if (d.max_overlap_ratio > w.max_overlap_ratio)
    throw BlowUpError("a contact overlap reached " + std::to_string(d.max_overlap_ratio * 100.0) +
                      " % of the particle radius at step " + std::to_string(w.step) +
                      ": the time step is too large or the stiffness too low for the loads");
  const ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3& x = ps.pos[i];
    if (x.x < w.domain_lo.x || x.y < w.domain_lo.y || x.z < w.domain_lo.z || x.x > w.domain_hi.x ||
        x.y > w.domain_hi.y || x.z > w.domain_hi.z)
      throw BlowUpError("particle " + std::to_string(ps.id[i]) + " left the domain at step " + std::to_string(w.step) +
                        " (position " + std::to_string(x.x) + ", " + std::to_string(x.y) + ", " +
                        std::to_string(x.z) + " m); enlarge simulation.domain_min / domain_max or check walls and time step");
  }
}

}  // namespace grainlab
