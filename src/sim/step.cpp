#include "sim/step.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "contact/evaluate.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "integrate/clumps.hpp"
#include "sim/topology.hpp"

namespace grainlab {

void prepare(World& w, const SavedContacts* restored) {
  w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
  update_derived(w);
  wrap_into_cell(w);  // bodies placed outside the periodic box are brought in
  w.contacts = {};
  w.wall_contacts = {};
  w.neighbors.build(w.particles, w.walls, w.meshes, w.periodic, w.contacts, w.wall_contacts, restored);
  evaluate_forces_at_rest(w);
}

void wrap_into_cell(World& w) {
  const PeriodicCell& pc = w.periodic;
  if (!pc.any()) return;
  // Only bodies that crossed move (rare), each by whole periods: the loop is a compare per axis.
  auto wrap = [&](ParticleStore& s, std::size_t i) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = pc.periods(s.pos[i], k);
      if (n == 0) continue;
      s.pos[i][k] -= n * pc.length(k);
      s.image[i][k] += n;
    }
  };
  ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.body[i] == ParticleStore::kNoBody) wrap(ps, i);
  if (w.clumps.size() == 0) return;
  // A clump moves as a whole: its centroid is wrapped, its members follow (they may stick out
  // of the box by up to its bounding radius: the neighbour grid takes any position).
  ClumpStore& c = w.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    const auto before = c.body.image[b];
    wrap(c.body, b);
    if (c.body.image[b] == before) continue;
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) ps.image[c.member_slot[k]] = c.body.image[b];
    integrate::sync_clump(c, b, ps);
  }
}

void sync_member_velocities(World& w) {
  if (w.clumps.size() > 0) integrate::sync_members(w.clumps, w.particles, false);
}

void update_derived(World& w) {
  w.particles.update_derived();
  if (w.clumps.size() > 0) {
    w.clumps.finalize(w.particles);
    integrate::sync_members(w.clumps, w.particles);
  }
  // Bonds, faces and chains refer to particles by id: their slots again.
  w.bonds.resolve(w.particles);
  w.membrane.resolve(w.particles);
  w.chains.resolve(w.particles);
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
  const bool clumps = w.clumps.size() > 0;
  integrate::kick(w.particles, w.integration, 0.5 * dt);         // v(t + dt/2)
  integrate::drift(w.particles, dt);                             // x(t + dt), q(t + dt)
  if (clumps) {                                                  // bodies of many shapes
    integrate::kick(w.clumps.body, w.integration, 0.5 * dt);
    integrate::drift(w.clumps.body, dt);
    integrate::sync_members(w.clumps, w.particles);
  }
  wrap_into_cell(w);                                             // periodic axes: back into the box
  const Vec3 centre = 0.5 * (w.domain_hi + w.domain_lo);
  const double size = norm(w.domain_hi - w.domain_lo);
  for (Wall& wall : w.walls)  // prescribed motion
    move_wall(wall, dt, wall.kind == WallKind::Mesh ? w.meshes[wall.mesh].reach : size + norm(wall.point - centre));
  lap(tm.integrate);
  if (w.neighbors.needs_rebuild(w.particles, w.walls, w.periodic)) {  // skin exceeded
    if (w.sort_every > 0 && w.step >= w.sorted_at_step + w.sort_every) {
      sort_storage(w);  // storage back into spatial order (changes no result), lists rebuilt
      w.sorted_at_step = w.step;
      ++w.sorts;
    } else {
      w.neighbors.build(w.particles, w.walls, w.meshes, w.periodic, w.contacts, w.wall_contacts);
    }
  }
  lap(tm.neighbors);
  tm.node_checks += contact::evaluate_pairs(w.law, w.pair_table, w.templates, w.particles, w.contacts, dt, w.periodic,
                                          w.pair_options);
  lap(tm.pair_forces);
  contact::evaluate_walls(w.law, w.pair_table, w.templates, w.particles, w.walls, w.meshes, w.wall_contacts, dt);
  lap(tm.wall_forces);
  contact::scatter(w.contacts, w.wall_contacts, w.particles);    // fixed order per particle
  contact::measure_walls(w.wall_contacts, w.walls);
  lap(tm.scatter);
  if (w.bonds.size() + w.membrane.size() + w.chains.size() > 0) {                  // bonds and cell pressure
    bonds::evaluate_bonds(w.bonds, w.particles, dt, w.periodic);
    bonds::evaluate_pressure(w.membrane, w.particles);
    bonds::evaluate_chain_pressure(w.chains, w.particles, w.thickness);
    bonds::add_forces(w.bonds, w.membrane, w.chains, w.particles);         // fixed order per particle
    lap(tm.bonds);
  }
  if (clumps) integrate::gather_members(w.clumps, w.particles);  // member forces -> bodies, in member order
  integrate::kick(w.particles, w.integration, 0.5 * dt);         // v(t + dt)
  // (the members keep the drift's velocities: the next step's forces need no others, and
  // sync_member_velocities gives them the bodies' before anything outside the loop looks)
  if (clumps) integrate::kick(w.clumps.body, w.integration, 0.5 * dt);
  lap(tm.integrate);
  tm.contact_evaluations += w.contacts.size() + w.wall_contacts.size();
  ++tm.steps;
  w.time += dt;
  ++w.step;
  if (w.breakage.enabled || !w.neighbors.excluded.empty()) {  // grains that fail under these forces split (a topology change)
    breakage::crush(w);
    lap(tm.breakage);
  }
}

namespace {

// Energies and the largest speed of the bodies in a store (clump members skipped: their
// clump counts), summed in id order in fixed blocks combined in block order: the same bits
// for any thread count and storage order. Returns {kinetic, rotational, potential, max v^2}.
std::array<double, 4> body_sums(const ParticleStore& ps, const Vec3& gravity, bool skip_members) {
  const std::size_t n = ps.size();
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
    for (std::size_t r = b * kBlock; r < std::min(n, (b + 1) * kBlock); ++r) {
      const std::uint32_t i = ps.by_id[r];
      if (skip_members && ps.body[i] != ParticleStore::kNoBody) continue;
      const double v2 = norm2(ps.vel[i]);
      ke_b += 0.5 * ps.mass[i] * v2;
      re_b += ps.rotational_energy(i);
      pe_b -= ps.mass[i] * dot(gravity, ps.pos[i]);
      v2_b = std::max(v2_b, v2);
    }
    part[b] = {ke_b, re_b, pe_b, v2_b};
  }
  std::array<double, 4> sum{0, 0, 0, 0};
  for (const auto& p : part) { sum[0] += p[0]; sum[1] += p[1]; sum[2] += p[2]; sum[3] = std::max(sum[3], p[3]); }
  return sum;
}

}  // namespace

Diagnostics diagnose(const World& w) {
  Diagnostics d;
  const ParticleStore& ps = w.particles;
  const bool clumps = w.clumps.size() > 0;
  std::array<double, 4> s = body_sums(ps, w.integration.gravity, clumps);
  if (clumps) {
    const std::array<double, 4> c = body_sums(w.clumps.body, w.integration.gravity, false);
    for (int k = 0; k < 3; ++k) s[k] += c[k];
    s[3] = std::max(s[3], c[3]);
  }
  d.kinetic_energy = s[0];
  d.rotational_energy = s[1];
  d.potential_energy = s[2];
  d.max_speed = std::sqrt(s[3]);
  for (std::size_t q = 0; q < w.contacts.size(); ++q) {
    const double o = w.contacts.overlap[q];
    if (o <= 0) continue;
    ++d.n_contacts;
    d.max_overlap = std::max(d.max_overlap, o);
    const double rmin = std::min(w.overlap_scale(w.contacts.a[q]), w.overlap_scale(w.contacts.b[q]));
    d.max_overlap_ratio = std::max(d.max_overlap_ratio, o / rmin);
  }
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q) {
    const double o = w.wall_contacts.overlap[q];
    if (o <= 0) continue;
    ++d.n_contacts;
    d.max_overlap = std::max(d.max_overlap, o);
    d.max_overlap_ratio = std::max(d.max_overlap_ratio, o / w.overlap_scale(w.wall_contacts.particle[q]));
  }
  return d;
}

CellStress cell_stress(const World& w) {
  const PeriodicCell& pc = w.periodic;
  const ParticleStore& ps = w.particles;
  double s[3][3] = {};
  auto add = [&](const Vec3& f, const Vec3& l, double sign) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s[i][j] += sign * 0.5 * (f[i] * l[j] + f[j] * l[i]);
  };
  const PairContacts& c = w.contacts;
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] > 0) add(c.force[q], pc.minimum_image(ps.pos[c.a[q]] - ps.pos[c.b[q]]), 1.0);
  });
  const WallContacts& wc = w.wall_contacts;
  for (std::size_t q = 0; q < wc.size(); ++q)
    if (wc.overlap[q] > 0) add(wc.force[q], wc.point[q] - ps.pos[wc.particle[q]], -1.0);
  CellStress r;
  r.volume = 1;
  for (int k = 0; k < w.dimension; ++k) {
    double extent = w.domain_hi[k] - w.domain_lo[k];
    if (pc.axis[k]) {
      extent = pc.length(k);
    } else {
      std::vector<double> at;
      for (const Wall& wl : w.walls)
        if (wl.active && wl.kind == WallKind::Plane && std::fabs(std::fabs(wl.normal[k]) - 1.0) < 1e-12) at.push_back(wl.point[k]);
      if (at.size() == 2) extent = std::fabs(at[1] - at[0]);
    }
    r.volume *= extent;
  }
  if (w.dimension == 2) {
    r.area = r.volume;
    r.volume *= w.thickness;
    double solid = 0;
    for (const std::uint32_t i : ps.by_id)
      if (ps.body[i] == ParticleStore::kNoBody) solid += 3.14159265358979323846 * ps.radius[i] * ps.radius[i];
    for (double v : w.clumps.volume) solid += v / w.thickness;
    r.porosity = 1.0 - solid / r.area;
  }
  r.xx = s[0][0] / r.volume; r.yy = s[1][1] / r.volume; r.zz = s[2][2] / r.volume;
  r.xy = s[0][1] / r.volume; r.yz = s[1][2] / r.volume; r.zx = s[2][0] / r.volume;
  return r;
}

double unbalanced_force(const World& w) {
  // Serial, in id order (pairs in key order): the same bits for any storage order and thread count.
  auto net = [&](const ParticleStore& ps, bool skip_members, double& sum, std::size_t& n) {
    for (const std::uint32_t i : ps.by_id) {
      const std::uint8_t held = ps.fixed[i];
      if ((skip_members && ps.body[i] != ParticleStore::kNoBody) || (held & kFixTranslation) == kFixTranslation) continue;
      Vec3 f = ps.force[i] + ps.mass[i] * w.integration.gravity;
      if (held & kFixX) f.x = 0;  // (a held direction carries a reaction, not an imbalance: 2D, end rows)
      if (held & kFixY) f.y = 0;
      if (held & kFixZ) f.z = 0;
      sum += norm(f);
      ++n;
    }
  };
  double net_sum = 0, contact_sum = 0;
  std::size_t bodies = 0, touching = 0;
  net(w.particles, w.clumps.size() > 0, net_sum, bodies);
  if (w.clumps.size() > 0) net(w.clumps.body, false, net_sum, bodies);
  for_each_pair_in_key_order(w.contacts, w.particles, [&](std::uint32_t q) {
    if (w.contacts.overlap[q] > 0) { contact_sum += norm(w.contacts.force[q]); ++touching; }
  });
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q)  // (rows in id order)
    if (w.wall_contacts.overlap[q] > 0) { contact_sum += norm(w.wall_contacts.force[q]); ++touching; }
  if (bodies == 0) return 0;
  if (touching == 0 || !(contact_sum > 0)) return std::numeric_limits<double>::infinity();
  return (net_sum / double(bodies)) / (contact_sum / double(touching));
}

WorstOverlap worst_overlap(const World& w) {
  const ParticleStore& ps = w.particles;
  WorstOverlap r;
  auto consider = [&](double o, double radius, std::uint32_t id, std::uint32_t partner, bool wall) {
    if (!(o > 0)) return;
    ++r.touching;
    const double ratio = o / radius;
    if (ratio > r.ratio || (ratio == r.ratio && r.overlap > 0 && (id < r.id || (id == r.id && partner < r.partner)))) {
      r.overlap = o;
      r.ratio = ratio;
      r.id = id;
      r.partner = partner;
      r.wall = wall;
    }
  };
  const PairContacts& c = w.contacts;
  for (std::size_t q = 0; q < c.size(); ++q) {
    const std::uint32_t a = c.a[q], b = c.b[q];
    consider(c.overlap[q], std::min(w.overlap_scale(a), w.overlap_scale(b)), std::min(ps.id[a], ps.id[b]), std::max(ps.id[a], ps.id[b]),
             false);
  }
  const WallContacts& wc = w.wall_contacts;
  for (std::size_t q = 0; q < wc.size(); ++q)
    consider(wc.overlap[q], w.overlap_scale(wc.particle[q]), ps.id[wc.particle[q]], wc.wall[q], true);
  return r;
}

std::string describe_overlap(const World& w, const WorstOverlap& o) {
  if (!(o.overlap > 0)) return "no contact overlaps";
  if (o.wall)
    return fmt::format("particle {} overlaps wall \"{}\" by {:.3g} m ({:.3g} % of its radius)", o.id, w.walls[o.partner].name,
                       o.overlap, 100.0 * o.ratio);
  return fmt::format("particles {} and {} overlap by {:.3g} m ({:.3g} % of the smaller radius)", o.id, o.partner, o.overlap,
                     100.0 * o.ratio);
}

namespace {

// For a particle that left the domain or overlaps too far in a run with a membrane: whether
// it is a membrane sphere or (`test_inside`) passed through the membrane, and the membrane's
// stability rule; empty if neither. (A contact with a platen is not tested for inside: the
// surface is closed by flat caps just inside the platens.)
std::string membrane_diagnosis(const World& w, std::uint32_t slot, bool test_inside) {
  const bonds::MembraneFaces& mf = w.membrane;
  if (mf.size() == 0 || slot == ParticleStore::kNoSlot) return {};
  const ParticleStore& ps = w.particles;
  bool on_membrane = false;
  for (const auto& t : mf.vertex) on_membrane |= t[0] == slot || t[1] == slot || t[2] == slot;
  std::string what;
  if (on_membrane) what = fmt::format("; particle {} is a membrane sphere: the membrane tore or wrinkled", ps.id[slot]);
  else if (test_inside && isfinite(ps.pos[slot]) && !bonds::inside_membrane(mf, ps, ps.pos[slot]))
    what = fmt::format("; particle {} passed through the membrane (it is outside the membrane's surface)", ps.id[slot]);
  else return {};
  const bonds::MembraneStability st = bonds::membrane_stability(w.bonds, mf, ps);
  return what + fmt::format(". Membrane rule (docs/models/membrane.md#stability): bond stiffness k_n >= {} x cell pressure x "
                            "sphere spacing = {} x {:.3g} Pa x {:.3g} m = {:.3g} N/m; the bonds have {:.3g} N/m{}",
                            bonds::kMembraneStiffnessRule, bonds::kMembraneStiffnessRule, st.pressure, st.spacing,
                            st.needed, st.bond_stiffness,
                            st.stable() ? " (the rule holds: check the time step and the membrane-grain stiffness)"
                                        : ": raise bond_normal_stiffness and bond_shear_stiffness in [triaxial.membrane]");
}

}  // namespace

void check_sanity(const World& w, const Diagnostics& d) {
  const ParticleStore& ps = w.particles;
  if (!std::isfinite(d.kinetic_energy) || !std::isfinite(d.rotational_energy))
    throw BlowUpError("kinetic energy became NaN or infinite at step " + std::to_string(w.step) +
                      ": the time step is too large for the contact stiffness (try a smaller simulation.dt)");
  if (d.max_overlap_ratio > w.max_overlap_ratio) {
    const WorstOverlap o = worst_overlap(w);
    // A pair: either side may be the membrane's (its spheres come after the grains' ids).
    std::string membrane = membrane_diagnosis(w, ps.find(o.id), !o.wall);
    if (membrane.empty() && !o.wall) membrane = membrane_diagnosis(w, ps.find(o.partner), true);
    throw BlowUpError(fmt::format("at step {} {}, beyond simulation.max_overlap_ratio = {:.3g}{}", w.step, describe_overlap(w, o),
                                  w.max_overlap_ratio,
                                  membrane.empty() ? ": the time step is too large or the stiffness too low for the loads" : membrane));
  }
  for (const std::uint32_t i : ps.by_id) {  // (the first by id is named)
    const Vec3& x = ps.pos[i];
    if (!w.outside_domain(x) && isfinite(x)) continue;
    const std::string membrane = membrane_diagnosis(w, i, true);
    throw BlowUpError(fmt::format("particle {} left the domain at step {} (position {:.6g}, {:.6g}, {:.6g} m){}", ps.id[i], w.step,
                                  x.x, x.y, x.z,
                                  membrane.empty() ? "; enlarge simulation.domain_min / domain_max or check walls and time step"
                                                   : membrane));
  }
}

}  // namespace grainlab
