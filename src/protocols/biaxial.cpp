#include "protocols/biaxial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "core/fractal.hpp"
#include "protocols/friction.hpp"
#include "sim/breakage.hpp"
#include "sim/step.hpp"
#include "sim/topology.hpp"

namespace grainlab::protocols {

namespace {

// 2: growth, the frames' strain slot
constexpr std::uint8_t kStateTag = 'B', kStateVersion = 2;

Servo servo_of(const BiaxialDef& def) { return {def.servo_factor, def.max_wall_speed}; }

// The four walls in the order of BiaxialState::wall_load.
std::array<std::uint32_t, 4> walls_of(const BiaxialDef& def) { return {def.left, def.right, def.bottom, def.top}; }

double platen_gap(const World& w, const BiaxialDef& def) {
  const Wall& b = w.walls[def.bottom];
  return dot(w.walls[def.top].point - b.point, b.normal);
}
double wall_gap(const World& w, const BiaxialDef& def) {
  const Wall& l = w.walls[def.left];
  return dot(w.walls[def.right].point - l.point, l.normal);
}

// Marks the chains' discs by slot in st.is_chain (its buffer reused).
void mark_chains(const World& w, BiaxialState& st) {
  st.is_chain.assign(w.particles.size(), 0);
  for (const std::uint32_t i : w.chains.slot) st.is_chain[i] = 1;
}

// The compressive force of the grains (not the chains' discs) on a plane wall along its normal,
// with the stiffness of those contacts (servo.hpp's plane_load without the chains).
BoundaryLoad grain_load_on(const World& w, std::uint32_t wall, const BiaxialState& st) {
  BoundaryLoad l;
  const Wall& p = w.walls[wall];
  const WallContacts& c = w.wall_contacts;
  const bool chains = !st.is_chain.empty();
  for (std::size_t q = 0; q < c.size(); ++q) {  // (rows are in id order)
    if (c.wall[q] != wall || (chains && st.is_chain[c.particle[q]])) continue;
    l.force += dot(c.force[q], p.normal);
    if (c.overlap[q] > 0) l.stiffness += std::fabs(dot(c.force[q], c.normal[q])) / c.overlap[q];
  }
  return l;
}

// The outward pushes of the grains on the two chains [N]: right (along +x), left (along -x).
// A chain disc is right of the platens' middle or left of it. (is_chain marked.)
std::array<double, 2> chain_loads(const World& w, const BiaxialDef& def, const BiaxialState& st) {
  std::array<double, 2> f{};
  if (st.is_chain.empty()) return f;
  const ParticleStore& ps = w.particles;
  const PairContacts& c = w.contacts;
  const double middle = 0.5 * (w.walls[def.left].point.x + w.walls[def.right].point.x);
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] <= 0) return;
    const bool a_chain = st.is_chain[c.a[q]], b_chain = st.is_chain[c.b[q]];
    if (a_chain == b_chain) return;
    const std::uint32_t disc = a_chain ? c.a[q] : c.b[q];
    const Vec3 on_disc = a_chain ? c.force[q] : -1.0 * c.force[q];
    if (ps.pos[disc].x > middle) f[0] += on_disc.x;
    else f[1] -= on_disc.x;
  });
  return f;
}

// The smallest area-equivalent diameter of the specimen's grains (clumps and free discs) [m].
double smallest_grain_diameter(const World& w) {
  double d = std::numeric_limits<double>::infinity();
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) d = std::min(d, breakage::grain_diameter(w, c));
  const ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.body[i] == ParticleStore::kNoBody) d = std::min(d, 2 * ps.radius[i]);
  return d;
}

// Adds this step's stresses (the first n of sigma) to the window; at its end true if each one's
// mean is within tolerance, and a new window starts.
template <class Within>
bool window_done(const BiaxialDef& def, BiaxialState& st, const std::array<double, 4>& sigma, int n, Within within) {
  for (int k = 0; k < n; ++k) st.window_sum[k] += sigma[k];
  if (++st.window_steps < def.settle_steps) return false;
  bool all = true;
  for (int k = 0; k < n; ++k) all = all && within(st.window_sum[k] / double(st.window_steps));
  st.window_steps = 0;
  st.window_sum = {};
  return all;
}

}  // namespace

double contact_mean_stress(const World& w, double area) {
  const ParticleStore& ps = w.particles;
  const ParticleStore& bodies = w.clumps.body;
  const PairContacts& c = w.contacts;
  auto centre = [&](std::uint32_t i) {
    return ps.body[i] == ParticleStore::kNoBody ? ps.pos[i] : bodies.pos[bodies.find(ps.body[i])];
  };
  double sum = 0;
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] > 0) sum += dot(c.force[q], centre(c.a[q]) - centre(c.b[q]));
  });
  return sum / (2 * area * w.thickness);
}

const char* stage_name(BiaxialStage s) {
  switch (s) {
    case BiaxialStage::Growth: return "growth";
    case BiaxialStage::Compression: return "compression";
    case BiaxialStage::Recompression: return "recompression";
    case BiaxialStage::Shear: return "shear";
    case BiaxialStage::Done: return "done";
  }
  return "?";
}

BiaxialState start_biaxial(const World& w, const BiaxialDef& def) {
  if (w.dimension != 2) throw InputError("the biaxial test is 2D (simulation.dimension = 2)");
  if (!(def.confining_pressure > 0)) throw InputError("biaxial: confining_pressure must be > 0");
  const std::array<std::uint32_t, 4> idx = walls_of(def);
  const std::array<const char*, 4> role = {"left_wall", "right_wall", "bottom_platen", "top_platen"};
  const std::array<Vec3, 4> facing = {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}};
  for (int k = 0; k < 4; ++k) {
    if (idx[k] >= w.walls.size()) throw InputError(fmt::format("biaxial: {} is not a wall", role[k]));
    const Wall& wall = w.walls[idx[k]];
    if (wall.kind != WallKind::Plane || norm(wall.normal - facing[k]) > 1e-9)
      throw InputError(fmt::format("biaxial: {} (\"{}\") must be a plane wall with normal [{}, {}, 0] (towards the specimen)",
                                   role[k], wall.name, facing[k].x, facing[k].y));
    for (int j = 0; j < k; ++j)
      if (idx[j] == idx[k]) throw InputError(fmt::format("biaxial: {} and {} are the same wall", role[j], role[k]));
  }
  if (!(platen_gap(w, def) > 0) || !(wall_gap(w, def) > 0))
    throw InputError("biaxial: the walls enclose no space (the bottom platen must lie below the top one, the left wall left of the right one)");
  if (!(def.growth_from > 0 && def.growth_from <= 1)) throw InputError("biaxial: growth_from must be in (0, 1]");
  BiaxialState st;
  if (def.growth_from < 1) {
    st.stage = BiaxialStage::Growth;
    st.growth_scale = def.growth_from;
  }
  return st;
}

namespace {
// The bonds' springs: given, or those of a contact between two of the discs (the linear law:
// k = kn + 2 kn_r R*, R* = r / 2).
std::pair<double, double> bond_springs(const World& w, const BiaxialDef& def, double r) {
  const contact::PairParams& pair = w.pair_table.params[std::size_t(def.membrane_material) * w.pair_table.n + def.membrane_material];
  return {def.bond_kn > 0 ? def.bond_kn : pair.kn + pair.kn_r * r, def.bond_ks > 0 ? def.bond_ks : pair.kt + pair.kt_r * r};
}
}  // namespace

BoundaryStep boundary_time_step(const World& w, const BiaxialDef& def, double grain_scale) {
  BoundaryStep b;
  b.radius = def.membrane_radius > 0 ? def.membrane_radius : smallest_grain_diameter(w) / grain_scale / 6;
  if (!(b.radius > 0) || !std::isfinite(b.radius) || w.pair_table.params.empty()) {
    b.radius = 0;
    return b;
  }
  constexpr double kPi = 3.14159265358979323846;
  b.mass = def.membrane_density * kPi * b.radius * b.radius * w.thickness;
  // Its two bonds, the contacts with its two neighbours (R* = r / 2; they touch under
  // compression) and with two grains (a disc in the hollow between two of a grain's discs; the
  // stiffest pairing: R* -> r against a large disc).
  const std::size_t row = std::size_t(def.membrane_material) * w.pair_table.n;
  double grain = 0;
  for (std::uint32_t m = 0; m < w.pair_table.n; ++m) {
    const contact::PairParams& q = w.pair_table.params[row + m];
    grain = std::max(grain, q.kn + 2 * q.kn_r * b.radius);
  }
  const contact::PairParams& self = w.pair_table.params[row + def.membrane_material];
  const double neighbour = self.kn + self.kn_r * b.radius;
  b.stiffness = 2 * bond_springs(w, def, b.radius).first + 2 * neighbour + 2 * grain;
  b.critical = 2 * std::sqrt(b.mass / b.stiffness);
  if (w.dt > kBoundaryStepShare * b.critical) {
    const double rho = def.membrane_density * std::pow(w.dt / (kBoundaryStepShare * b.critical), 2);
    b.message = fmt::format(
        "biaxial: the flexible boundary's discs (radius {:.3g} m, {:.3g} kg, springs {:.3g} N/m) are stable only for dt < "
        "{:.3g} s ({} of their critical step {:.3g} s), but dt = {:.3g} s; raise biaxial.membrane_density to at least "
        "{:.3g} kg/m^3 (their mass does not load the specimen: the pressure does), or lower simulation.dt",
        b.radius, b.mass, b.stiffness, kBoundaryStepShare * b.critical, kBoundaryStepShare, b.critical, w.dt, rho);
  }
  return b;
}

void build_flexible_boundary(World& w, const BiaxialDef& def, BiaxialState& st) {
  const double p = def.confining_pressure;
  restore_own_friction(w, st.own_friction);  // (before the time step's check: the contacts' own)
  const BoundaryStep step = boundary_time_step(w, def);
  const double r = step.radius;
  if (!(r > 0)) throw InputError("biaxial: no grain to size the flexible boundary's discs by; give membrane_radius");
  if (!step.message.empty()) throw InputError(step.message);
  const double y0 = w.walls[def.bottom].point.y + r, y1 = w.walls[def.top].point.y - r;
  // From platen to platen, touching or just apart (spacing >= 2 r): neighbours touch under
  // compression, and the chain cannot fold on itself (its discs touch one another as any).
  const int n = std::max(2, int(std::floor((y1 - y0) / (2 * r) + 1e-9)) + 1);
  const double spacing = (y1 - y0) / (n - 1);
  st.membrane_radius = r;
  // Just outside the side walls, so that the discs touch the grains that touched the walls.
  const double x_right = w.walls[def.right].point.x + r, x_left = w.walls[def.left].point.x - r;
  BodyPart disc;
  disc.kind = BodyPart::Kind::Sphere;
  disc.radius = r;
  disc.density = def.membrane_density;
  disc.material = def.membrane_material;
  std::vector<std::uint32_t> right, left;
  // The side walls off first: the change's rebuild must list no contact of the new discs with
  // them (the discs lie behind them; an inactive wall is left out of the lists only at a build).
  for (const std::uint32_t k : {def.left, def.right}) {
    w.walls[k].active = false;
    w.walls[k].velocity = {};
  }
  {
    TopologyChange change(w);
    for (int k = 0; k < n; ++k) {  // the right chain upwards, the left one downwards: the specimen on their left
      disc.position = {x_right, y0 + spacing * k, 0};
      right.push_back(change.add(disc));
    }
    for (int k = 0; k < n; ++k) {
      disc.position = {x_left, y1 - spacing * k, 0};
      left.push_back(change.add(disc));
    }
    change.commit();
  }
  ParticleStore& ps = w.particles;
  const auto [kn, ks] = bond_springs(w, def, r);
  if (!(kn > 0) || !(ks > 0))
    throw InputError("biaxial: the flexible boundary's material has no linear contact stiffness to give its bonds; "
                     "give bond_normal_stiffness and bond_shear_stiffness [N/m]");
  for (const auto* chain : {&right, &left}) {
    for (std::size_t k = 1; k < chain->size(); ++k) w.bonds.add(ps, ps.find((*chain)[k - 1]), ps.find((*chain)[k]), spacing, kn, ks);
    // The end discs ride on the platens vertically, free horizontally.
    ps.fixed[ps.find(chain->front())] |= kFixY;
    ps.fixed[ps.find(chain->back())] |= kFixY;
    w.chains.add_chain(*chain);
  }
  st.bottom_ends = {right.front(), left.back()};
  st.top_ends = {right.back(), left.front()};
  w.bonds.finalize(ps);
  w.chains.resolve(ps);
  w.chains.pressure = p;
  w.chains.end_reach = r;  // (loaded from platen to platen: the end discs' centres lie r off them)
  evaluate_forces_at_rest(w);  // (with the bonds and the pressure)
  mark_chains(w, st);
  st.stage = BiaxialStage::Recompression;
  st.window_steps = 0;
  st.window_sum = {};
}

void control_biaxial(World& w, const BiaxialDef& def, BiaxialState& st) {
  const double p = def.confining_pressure, t = w.thickness;
  const std::array<std::uint32_t, 4> idx = walls_of(def);
  const bool measured = st.measured_step == w.step;
  std::array<BoundaryLoad, 4> load = st.wall_load;
  std::array<double, 2> chain = st.chain_load;
  if (!measured) {
    if (st.membrane_radius > 0) mark_chains(w, st);
    for (int k = 0; k < 4; ++k) load[k] = grain_load_on(w, idx[k], st);
    chain = chain_loads(w, def, st);
  }
  const double height = platen_gap(w, def);
  auto within = [&](double sigma) { return std::fabs(sigma / p - 1) < def.tolerance; };
  w.breakage.enabled = def.breakable && (st.stage == BiaxialStage::Shear || st.stage == BiaxialStage::Done);
  if (st.stage == BiaxialStage::Growth || st.stage == BiaxialStage::Compression)
    apply_compaction_friction(w, def.compaction_friction, def.membrane_material, st.own_friction);
  if (st.stage == BiaxialStage::Growth) {
    const double width = wall_gap(w, def);
    for (int k = 0; k < 4; ++k) {  // the walls retreat to keep sigma <= p, else hold
      const double length = (k < 2 ? height : width) * t;
      Wall& wall = w.walls[idx[k]];
      wall.velocity = std::min(0.0, servo_velocity(servo_of(def), p * length, load[k], w.dt)) * wall.normal;
    }
    // (the interior's stress as measured after the last step: a restart has it from the state)
    if (!measured) after_biaxial_step(w, def, st);
    if (w.step % kBiaxialGrowthEvery == 0 && st.interior_stress < p && st.largest_overlap < kGrowthOverlap) {
      const double to = std::min(1.0, st.growth_scale + (1 - def.growth_from) * double(kBiaxialGrowthEvery) / double(def.growth_steps));
      scale_bodies(w, to / st.growth_scale);
      st.growth_scale = to;
      if (to >= 1.0) {
        st.stage = BiaxialStage::Compression;
        st.window_steps = 0;
        st.window_sum = {};
      }
    }
    if (st.stage == BiaxialStage::Growth) return;
  }
  if (st.stage == BiaxialStage::Compression) {
    const double width = wall_gap(w, def);
    std::array<double, 4> sigma{};
    for (int k = 0; k < 4; ++k) {
      const double length = (k < 2 ? height : width) * t;
      Wall& wall = w.walls[idx[k]];
      wall.velocity = servo_velocity(servo_of(def), p * length, load[k], w.dt) * wall.normal;
      sigma[k] = load[k].force / length;
    }
    if (!window_done(def, st, sigma, 4, within)) return;
    build_flexible_boundary(w, def, st);  // -> recompression, with the loads of the forces it evaluated
    for (int k = 0; k < 4; ++k) load[k] = grain_load_on(w, idx[k], st);
    chain = chain_loads(w, def, st);
  }
  Wall& bottom = w.walls[def.bottom];
  Wall& top = w.walls[def.top];
  if (st.stage == BiaxialStage::Recompression) {
    const BiaxialMeasures m = measure_biaxial(w, def, st);
    const double target = p * m.width * t;
    bottom.velocity = servo_velocity(servo_of(def), target, load[2], w.dt) * bottom.normal;
    top.velocity = servo_velocity(servo_of(def), target, load[3], w.dt) * top.normal;
    const std::array<double, 4> sigma = {0.5 * (load[2].force + load[3].force) / (m.width * t),
                                         0.5 * (chain[0] + chain[1]) / (height * t), 0, 0};
    if (window_done(def, st, sigma, 2, within)) {
      st.stage = BiaxialStage::Shear;
      st.height0 = m.height;
      st.area0 = m.area;
    }
  }
  if (st.stage == BiaxialStage::Shear) {
    const double v = def.prepare_only ? 0.0 : def.platen_speed;  // (prepared: this step is the last, at rest)
    bottom.velocity = v * bottom.normal;
    top.velocity = v * top.normal;
    if ((st.height0 - height) / st.height0 >= def.target_axial_strain) st.stage = BiaxialStage::Done;
  }
  if (st.stage == BiaxialStage::Done) bottom.velocity = top.velocity = {};
  w.chains.pressure = p;
  ParticleStore& ps = w.particles;
  for (const std::uint32_t id : st.bottom_ends) ps.vel[ps.find(id)].y = bottom.velocity.y;
  for (const std::uint32_t id : st.top_ends) ps.vel[ps.find(id)].y = top.velocity.y;
}

void after_biaxial_step(const World& w, const BiaxialDef& def, BiaxialState& st) {
  st.measured_step = w.step;
  const std::array<std::uint32_t, 4> idx = walls_of(def);
  if (st.membrane_radius > 0) mark_chains(w, st);
  for (int k = 0; k < 4; ++k) st.wall_load[k] = grain_load_on(w, idx[k], st);
  if (st.stage == BiaxialStage::Growth && w.step % kBiaxialGrowthEvery == 0) {
    st.interior_stress = contact_mean_stress(w, wall_gap(w, def) * platen_gap(w, def));
    const ParticleStore& ps = w.particles;
    const PairContacts& c = w.contacts;
    st.largest_overlap = 0;
    for (std::size_t q = 0; q < c.size(); ++q)
      if (c.overlap[q] > 0) st.largest_overlap = std::max(st.largest_overlap, c.overlap[q] / std::min(ps.radius[c.a[q]], ps.radius[c.b[q]]));
  }
  // (the chains' loads are needed only to end the recompression)
  st.chain_load = st.stage == BiaxialStage::Recompression ? chain_loads(w, def, st) : std::array<double, 2>{};
}

BiaxialMeasures measure_biaxial(const World& w, const BiaxialDef& def, BiaxialState& st) {
  BiaxialMeasures m;
  const double t = w.thickness;
  m.height = platen_gap(w, def);
  if (st.membrane_radius > 0) mark_chains(w, st);
  const double f_axial = 0.5 * (grain_load_on(w, def.bottom, st).force + grain_load_on(w, def.top, st).force);
  if (st.membrane_radius == 0) {
    m.width = wall_gap(w, def);
    m.area = m.width * m.height;
    m.sigma_lateral = 0.5 * (plane_load(w, def.left).force + plane_load(w, def.right).force) / (m.height * t);
  } else {
    // The loop through the discs' centres, each chain moved inwards by the discs' radius, and
    // the strips between the end discs' centres and the platens (height r, from the inner edge
    // of one chain's end disc to the other's).
    const double r = st.membrane_radius;
    const ParticleStore& ps = w.particles;
    const bonds::PressureChains& pc = w.chains;
    double length = 0, ends = 0;
    for (std::size_t c = 0; c < pc.chains(); ++c) {
      if (pc.start[c + 1] == pc.start[c]) continue;  // (a chain emptied by losses)
      for (std::uint32_t k = pc.start[c] + 1; k < pc.start[c + 1]; ++k) length += norm(ps.pos[pc.slot[k]] - ps.pos[pc.slot[k - 1]]);
      std::size_t d = (c + 1) % pc.chains();  // the next chain with a disc: the closing line along a platen
      while (pc.start[d + 1] == pc.start[d]) d = (d + 1) % pc.chains();
      ends += norm(ps.pos[pc.slot[pc.start[d]]] - ps.pos[pc.slot[pc.start[c + 1] - 1]]) - 2 * r;
    }
    m.area = bonds::enclosed_area(pc, ps) - r * length + r * ends;
    m.width = m.area / m.height;
    const std::array<double, 2> chain = chain_loads(w, def, st);
    m.sigma_lateral = 0.5 * (chain[0] + chain[1]) / (m.height * t);
  }
  m.sigma_axial = f_axial / (m.width * t);
  m.q = m.sigma_axial - m.sigma_lateral;
  if (st.height0 > 0) {
    m.axial_strain = (st.height0 - m.height) / st.height0;
    m.volumetric_strain = (st.area0 - m.area) / st.area0;
  }
  return m;
}

std::string save_biaxial(const BiaxialState& st) {
  BinaryWriter w;
  w.pod(kStateTag);
  w.pod(kStateVersion);
  w.pod(st.stage);
  w.pod(st.window_steps);
  w.pod(st.window_sum);
  w.pod(st.height0);
  w.pod(st.area0);
  w.pod(st.growth_scale);
  w.pod(st.interior_stress);
  w.pod(st.largest_overlap);
  w.pod(st.membrane_radius);
  w.vec(st.bottom_ends);
  w.vec(st.top_ends);
  w.pod(st.measured_step);
  for (const BoundaryLoad& l : st.wall_load) write_load(w, l);
  w.pod(st.chain_load);
  w.pod(st.frame_slot);
  return std::move(w.buf);
}

BiaxialState load_biaxial(const std::string& bytes, const std::string& what) {
  BinaryReader r{bytes, 0, what};
  if (r.pod<std::uint8_t>() != kStateTag || r.pod<std::uint8_t>() != kStateVersion)
    throw InputError(what + ": not the state of a [biaxial] test of this grainlab version; restart from the scenario");
  BiaxialState st;
  st.stage = r.pod<BiaxialStage>();
  if (std::uint8_t(st.stage) > std::uint8_t(BiaxialStage::Done)) throw InputError(what + ": corrupt (stage)");
  st.window_steps = r.pod<std::uint64_t>();
  st.window_sum = r.pod<std::array<double, 4>>();
  st.height0 = r.pod<double>();
  st.area0 = r.pod<double>();
  st.growth_scale = r.pod<double>();
  st.interior_stress = r.pod<double>();
  st.largest_overlap = r.pod<double>();
  st.membrane_radius = r.pod<double>();
  r.vec(st.bottom_ends);
  r.vec(st.top_ends);
  st.measured_step = r.pod<std::uint64_t>();
  for (BoundaryLoad& l : st.wall_load) l = read_load(r);
  st.chain_load = r.pod<std::array<double, 2>>();
  st.frame_slot = r.pod<double>();
  return st;
}

BiaxialProtocol::BiaxialProtocol(const World& w, const BiaxialDef& def, const std::string& saved)
    : def_(def), st_(saved.empty() ? start_biaxial(w, def) : load_biaxial(saved, "checkpoint (biaxial state)")) {}

std::vector<HistoryColumn> BiaxialProtocol::history_columns() const {
  return {{"stage", "", "growth, compression, recompression, shear or done"},
          {"axial_strain", "-", "(H0 - H) / H0, H the platen gap, H0 at the start of shearing"},
          {"volumetric_strain", "-", "(A0 - A) / A0, A the area inside the boundary (compression positive)"},
          {"sigma_axial", "Pa", "mean platen force / (width x thickness), width = A / H"},
          {"sigma_lateral", "Pa", "mean side-wall force, or mean push of the grains on the chains, / (H x thickness)"},
          {"deviator_stress", "Pa", "sigma_axial - sigma_lateral"},
          {"area", "m^2", "inside the side walls, or inside the chains and platens (the chains' centre loop offset inwards by the disc radius, with the strips between the end discs and the platens)"},
          {"height", "m", "platen gap"},
          {"grains", "-", "clumps and free discs of the specimen"},
          {"splits", "-", "grains split so far ([breakage])"},
          {"psd_mass_slope", "-", "b of M(<d)/M = (d/d_max)^b over 20 log-spaced sieves from the smallest grain to the largest (area-equivalent d; the study's D)"},
          {"fractal_dimension", "-", "3 - b"},
          {"fractal_number_dimension", "-", "D_n of N(>=d) ~ d^-D_n over the same sieves (those with >= 5 grains)"}};
}

std::string BiaxialProtocol::history_values(const World& w) const {
  const BiaxialMeasures m = measure_biaxial(w, def_, st_);  // (marks the chains)
  // The specimen's grains: clumps and the free discs that are not the chains'.
  std::vector<double>& d = st_.grain_size;
  std::vector<double>& mass = st_.grain_mass;
  d.clear();
  mass.clear();
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) {
    d.push_back(breakage::grain_diameter(w, c));
    mass.push_back(w.clumps.body.mass[c]);
  }
  const ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.body[i] == ParticleStore::kNoBody && (st_.is_chain.empty() || !st_.is_chain[i])) {
      d.push_back(2 * ps.radius[i]);
      mass.push_back(ps.mass[i]);
    }
  const FractalFit f = fractal_fit(d, mass);
  auto g = [](double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); };
  return fmt::format(",{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{},{},{},{}", stage_name(st_.stage),
                     m.axial_strain, m.volumetric_strain, m.sigma_axial, m.sigma_lateral, m.q, m.area, m.height, d.size(),
                     w.breakage.splits, g(f.mass_slope), g(f.dimension()), g(f.number_dimension));
}

bool BiaxialProtocol::wants_frame(const World& w, bool last) {
  if (st_.stage != BiaxialStage::Shear && st_.stage != BiaxialStage::Done) return false;
  if (def_.frame_every_strain <= 0) return false;
  // (a preparation's last frame is its own: the members that restart from it write theirs at
  // strain 0, the reference of their analysis)
  if (def_.prepare_only) return last;
  return frame_at_multiple((st_.height0 - platen_gap(w, def_)) / st_.height0, def_.frame_every_strain, st_.frame_slot, last);
}

Progress BiaxialProtocol::progress(const World& w) const {
  Progress p;
  p.stage = stage_name(st_.stage);
  if (st_.stage == BiaxialStage::Shear || st_.stage == BiaxialStage::Done) {
    p.measure = "axial strain";
    p.value = (st_.height0 - platen_gap(w, def_)) / st_.height0;
    p.target = def_.target_axial_strain;
    p.fraction = std::clamp(p.value / p.target, 0.0, 1.0);
  }
  return p;
}

std::string BiaxialProtocol::summary(const World& w) const {
  const BiaxialMeasures m = measure_biaxial(w, def_, st_);
  return fmt::format("biaxial test done at axial strain {:.4g}: deviator stress {:.4g} Pa, volumetric strain {:.4g}, {} splits",
                     m.axial_strain, m.q, m.volumetric_strain, w.breakage.splits);
}

}  // namespace grainlab::protocols
