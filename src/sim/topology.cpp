#include "sim/topology.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "contact/evaluate.hpp"
#include "core/error.hpp"
#include "core/spatial_order.hpp"
#include "integrate/clumps.hpp"
#include "shapes/clump.hpp"
#include "sim/step.hpp"

namespace grainlab {

SavedContacts saved_contacts(const World& w) {
  SavedContacts out;
  auto springs = [](const NodeSprings& ns, std::size_t q, std::uint64_t key, std::vector<SavedNodeSpring>& to) {
    if (ns.active())
      for (const NodeSpring& s : ns.of(q)) to.push_back({key, s.node, s.xi});
  };
  const PairContacts& c = w.contacts;
  for_each_pair_in_key_order(c, w.particles, [&](std::uint32_t q) {
    if (c.overlap[q] == 0) return;
    out.pairs.push_back({c.key[q], c.history.get(q), Vec3{}});
    springs(c.node_springs, q, c.key[q], out.pair_nodes);
  });
  const WallContacts& wc = w.wall_contacts;
  for (std::size_t q = 0; q < wc.size(); ++q) {  // (rows are in key order)
    if (wc.overlap[q] == 0) continue;
    const std::uint64_t key = wall_contact_key(w.particles.id[wc.particle[q]], wc.wall[q], wc.slot[q]);
    out.walls.push_back({key, wc.history.get(q), wc.normal[q]});
    springs(wc.node_springs, q, key, out.wall_nodes);
  }
  return out;
}

void evaluate_forces_at_rest(World& w) {
  // The history is put back so that no spring (e.g. one set by a Coulomb clamp of an initial
  // sliding dashpot force) changes before the next step.
  const auto pair_history = w.contacts.history;
  const auto wall_history = w.wall_contacts.history;
  const NodeSprings pair_nodes = w.contacts.node_springs, wall_nodes = w.wall_contacts.node_springs;
  contact::evaluate_pairs(w.law, w.pair_table, w.templates, w.particles, w.contacts, 0.0, w.periodic, w.pair_options);
  contact::evaluate_walls(w.law, w.pair_table, w.templates, w.particles, w.walls, w.meshes, w.wall_contacts, 0.0);
  w.contacts.history = pair_history;
  w.wall_contacts.history = wall_history;
  w.contacts.node_springs = pair_nodes;
  w.wall_contacts.node_springs = wall_nodes;
  contact::scatter(w.contacts, w.wall_contacts, w.particles);
  contact::measure_walls(w.wall_contacts, w.walls);
  bonds::evaluate_bonds(w.bonds, w.particles, 0.0, w.periodic);
  bonds::evaluate_pressure(w.membrane, w.particles);
  bonds::evaluate_chain_pressure(w.chains, w.particles, w.thickness);
  bonds::add_forces(w.bonds, w.membrane, w.chains, w.particles);
  if (w.clumps.size() > 0) integrate::gather_members(w.clumps, w.particles);
}

namespace {

// After the stores were re-ordered or changed: every reference by id resolved again, the
// lists rebuilt from the saved history (the old lists refer to the old slots).
void rebuild_from(World& w, const SavedContacts& saved) {
  update_derived(w);
  wrap_into_cell(w);
  w.contacts = {};
  w.wall_contacts = {};
  w.neighbors.invalidate();
  w.neighbors.build(w.particles, w.walls, w.meshes, w.periodic, w.contacts, w.wall_contacts, &saved);
}

}  // namespace

void sort_storage(World& w) {
  const ParticleStore& ps = w.particles;
  std::vector<Vec3> x(ps.size());
  double r_max = 0;
  for (std::size_t r = 0; r < ps.size(); ++r) {  // input in id order: ties follow the ids
    x[r] = ps.pos[ps.by_id[r]];
    r_max = std::max(r_max, ps.radius[ps.by_id[r]]);
  }
  std::vector<std::uint32_t> order(ps.size());
  const auto visit = spatial_order(x, 2.0 * std::max(r_max, 1e-300));
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = ps.by_id[visit[k]];
  reorder_storage(w, order);
}

void reorder_storage(World& w, std::span<const std::uint32_t> order) {
  if (order.size() != w.particles.size()) throw std::logic_error("reorder_storage: not a permutation of the slots");
  const SavedContacts saved = saved_contacts(w);
  w.particles.reorder(order);
  rebuild_from(w, saved);
}

ClumpShape make_clump_shape(std::string name, const shapes::MassProperties& mp, std::span<const Vec3> centres,
                            std::span<const double> radii, std::span<const std::array<Vec3, 3>> cells) {
  if (!cells.empty() && cells.size() != centres.size())
    throw std::logic_error("make_clump_shape: one cell per member, or none");
  ClumpShape s;
  s.name = std::move(name);
  const shapes::ClumpBody b = shapes::clump_body(mp, centres);
  s.offset = b.members;
  s.radius.assign(radii.begin(), radii.end());
  s.volume = b.volume;
  s.inertia_per_density = b.inertia_per_density;
  s.source_centroid = b.centroid;
  s.source_frame = b.orientation;
  for (std::size_t k = 0; k < s.offset.size(); ++k) s.bounding_radius = std::max(s.bounding_radius, norm(s.offset[k]) + radii[k]);
  const Quat to_body = conj(b.orientation);
  for (const auto& t : cells)
    s.cell.push_back({rotate(to_body, t[0] - b.centroid), rotate(to_body, t[1] - b.centroid), rotate(to_body, t[2] - b.centroid)});
  return s;
}

void TopologyChange::remove(std::uint32_t id) {
  const ParticleStore& ps = w_.particles;
  const std::uint32_t s = ps.find(id);
  if (s != ParticleStore::kNoSlot && ps.body[s] != ParticleStore::kNoBody)
    throw InputError("body " + std::to_string(id) + " is a member of clump " + std::to_string(ps.body[s]) +
                     "; remove the clump");
  if (s == ParticleStore::kNoSlot && w_.clumps.body.find(id) == ParticleStore::kNoSlot)
    throw InputError("there is no body with id " + std::to_string(id) + " to remove");
  removed_.push_back(id);
}

std::uint32_t TopologyChange::add(const BodyPart& p) {
  ParticleStore& ps = w_.particles;
  constexpr double kPi = 3.14159265358979323846;
  constexpr std::uint8_t kOutOfPlane = kFixZ | kFixRx | kFixRy;
  if (!(p.density > 0)) throw InputError("a new body needs a density > 0");
  switch (p.kind) {
    case BodyPart::Kind::Sphere: {
      if (!(p.radius > 0)) throw InputError("a new sphere needs a radius > 0");
      const std::uint32_t i = ps.add_sphere(p.position, p.radius, p.density, p.material);
      ps.ori[i] = p.orientation;
      if (w_.dimension == 2) {  // a disc of the run's thickness (as scenarios/planar.cpp)
        ps.mass[i] = p.density * kPi * p.radius * p.radius * w_.thickness;
        const double inertia = 0.5 * ps.mass[i] * p.radius * p.radius;
        ps.inertia[i] = {inertia, inertia, inertia};
        ps.fixed[i] = kOutOfPlane;
      }
      return ps.id[i];
    }
    case BodyPart::Kind::Grain: {
      if (p.shape >= w_.templates.size()) throw InputError("a new grain refers to template " + std::to_string(p.shape) + ", which does not exist");
      if (w_.dimension == 2) throw InputError("level-set grains are 3D shapes; a 2D run takes discs and clumps of discs");
      const shapes::LevelSetShape& t = w_.templates[p.shape];
      const std::uint32_t i = ps.add_grain(p.position, p.orientation, p.shape, t.bounding_radius, t.volume,
                                           t.inertia_per_density, p.density, p.material);
      return ps.id[i];
    }
    case BodyPart::Kind::Clump: {
      if (p.shape >= w_.clump_shapes.size()) throw InputError("a new clump refers to clump shape " + std::to_string(p.shape) + ", which does not exist");
      const std::uint32_t c = w_.clumps.add(ps, w_.clump_shapes[p.shape], p.shape, p.position, p.orientation, p.density, p.material);
      if (w_.dimension == 2) w_.clumps.body.fixed[c] = kOutOfPlane;
      return w_.clumps.body.id[c];
    }
  }
  return 0;
}

void TopologyChange::commit() {
  World& w = w_;
  ParticleStore& ps = w.particles;
  // History first, by id (the slots are about to change).
  const SavedContacts saved = saved_contacts(w);
  std::vector<std::uint8_t> gone_id(ps.next_id, 0);
  for (std::uint32_t id : removed_) gone_id[id] = 1;
  // Clumps go with their members.
  std::vector<std::uint32_t> keep_clumps;
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) {
    if (!gone_id[w.clumps.body.id[c]]) { keep_clumps.push_back(c); continue; }
    for (std::uint32_t k = w.clumps.member_start[c]; k < w.clumps.member_start[c + 1]; ++k) gone_id[w.clumps.member_id[k]] = 1;
  }
  if (keep_clumps.size() != w.clumps.size()) w.clumps.keep(keep_clumps);
  std::vector<std::uint32_t> keep;  // survivors in their order, then the new ones
  keep.reserve(ps.size());
  for (std::uint32_t i = 0; i < ps.size(); ++i)
    if (!gone_id[ps.id[i]]) keep.push_back(i);
  ps.reorder(keep);
  w.bonds.drop_missing(ps);
  w.membrane.drop_missing(ps);
  w.chains.drop_missing(ps);
  removed_.clear();
  rebuild_from(w, saved);
  evaluate_forces_at_rest(w);
}

namespace {

// Symmetric 3x3 matrix as rows.
struct Sym3 {
  double m[3][3] = {};
  void add_principal(const Quat& q, const Vec3& principal) {  // R diag(I) R^T, column by column
    for (int a = 0; a < 3; ++a) {
      Vec3 e{};
      e[a] = 1;
      const Vec3 b = rotate(conj(q), e);
      const Vec3 col = rotate(q, Vec3{principal.x * b.x, principal.y * b.y, principal.z * b.z});
      for (int k = 0; k < 3; ++k) m[k][a] += col[k];
    }
  }
  void add_point(double mass, const Vec3& r) {  // m (|r|^2 1 - r r^T)
    const double r2 = norm2(r);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m[a][b] += mass * ((a == b ? r2 : 0.0) - r[a] * r[b]);
  }
  Vec3 times(const Vec3& v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  // Solves M x = b by Cramer's rule (M is positive definite for a body of non-zero extent).
  Vec3 solve(const Vec3& b) const {
    const Vec3 c0{m[0][0], m[1][0], m[2][0]}, c1{m[0][1], m[1][1], m[2][1]}, c2{m[0][2], m[1][2], m[2][2]};
    const double det = dot(c0, cross(c1, c2));
    return {dot(b, cross(c1, c2)) / det, dot(c0, cross(b, c2)) / det, dot(c0, cross(c1, b)) / det};
  }
};

}  // namespace

std::vector<std::uint32_t> split_body(TopologyChange& change, World& w, std::uint32_t id, std::span<const BodyPart> parts) {
  if (parts.empty()) throw InputError("splitting body " + std::to_string(id) + ": no parts given");
  // The body's state, from its own store.
  const bool is_clump = w.particles.find(id) == ParticleStore::kNoSlot;
  const ParticleStore& bs = is_clump ? w.clumps.body : w.particles;
  const std::uint32_t s = bs.find(id);
  if (s == ParticleStore::kNoSlot) throw InputError("splitting: there is no body with id " + std::to_string(id));
  const double mass = bs.mass[s];
  const Vec3 x = bs.pos[s], momentum = mass * bs.vel[s], spin = bs.angular_momentum(s);
  const std::uint8_t fixed = bs.fixed[s];  // (bs is not used after the appends below)
  const std::array<std::int32_t, 3> image = bs.image[s];  // periods wrapped: the parts' unwrapped positions continue the body's
  const std::uint32_t group = is_clump ? 0 : bs.group[s];
  change.remove(id);
  // The parts, where add() appended them (the slots of appended bodies stay put).
  std::vector<std::uint32_t> ids;
  std::vector<std::pair<ParticleStore*, std::uint32_t>> at;
  for (const BodyPart& p : parts) {
    ids.push_back(change.add(p));
    ParticleStore* st = p.kind == BodyPart::Kind::Clump ? &w.clumps.body : &w.particles;
    at.emplace_back(st, std::uint32_t(st->size() - 1));
  }
  double m_parts = 0;
  Vec3 centroid{};
  for (const auto& [st, k] : at) {
    m_parts += st->mass[k];
    centroid += st->mass[k] * st->pos[k];
  }
  centroid = centroid / m_parts;
  Sym3 J;
  for (const auto& [st, k] : at) {
    J.add_principal(st->ori[k], st->inertia[k]);
    J.add_point(st->mass[k], st->pos[k] - centroid);
  }
  const Vec3 v = momentum / m_parts;
  const Vec3 target = spin + cross(x - centroid, momentum);
  Vec3 omega;
  if (w.dimension == 2) {
    omega = {0, 0, target.z / J.m[2][2]};
  } else {
    omega = J.solve(target);
  }
  for (const auto& [st, k] : at) {
    st->vel[k] = v + cross(omega, st->pos[k] - centroid);
    st->omega[k] = omega;
    st->fixed[k] = fixed;
    st->image[k] = image;
    if (st == &w.particles) st->group[k] = group;
    else  // a clump's members carry its image
      for (std::uint32_t e = w.clumps.member_start[k]; e < w.clumps.member_start[k + 1]; ++e)
        w.particles.image[w.particles.find(w.clumps.member_id[e])] = image;
  }
  return ids;
}

void scale_bodies(World& w, double f) {
  if (!(f > 0) || !std::isfinite(f)) throw std::logic_error("scale_bodies: the factor must be > 0");
  const double fm = std::pow(f, w.dimension), fi = fm * f * f;
  ParticleStore& ps = w.particles;
  ClumpStore& cs = w.clumps;
  w.breakage.strength_of.clear();  // (a grain's strength depends on its size: drawn again)
  std::vector<std::uint8_t> scaled(w.clump_shapes.size(), 0);
  for (std::uint32_t c = 0; c < cs.size(); ++c) {
    const std::uint32_t k = cs.body.shape[c];
    if (!scaled[k]) {
      ClumpShape& s = w.clump_shapes[k];
      for (Vec3& o : s.offset) o = f * o;
      for (double& r : s.radius) r *= f;
      for (auto& t : s.cell)
        for (Vec3& v : t) v = f * v;
      s.volume *= fm;
      s.inertia_per_density = fi * s.inertia_per_density;
      s.bounding_radius *= f;
      s.source_centroid = f * s.source_centroid;
      scaled[k] = 1;
    }
    cs.volume[c] *= fm;
    cs.body.mass[c] *= fm;
    cs.body.inertia[c] = fi * cs.body.inertia[c];
    cs.body.radius[c] *= f;
    cs.body.vel[c] = {};
    cs.body.omega[c] = {};
    for (std::uint32_t e = cs.member_start[c]; e < cs.member_start[c + 1]; ++e) cs.member_offset[e] = f * cs.member_offset[e];
  }
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const bool member = ps.body[i] != ParticleStore::kNoBody;
    if (!member && (ps.fixed[i] == kFixAll || ps.shape[i] != ParticleStore::kSphere)) continue;
    ps.radius[i] *= f;
    if (member) {  // (a member carries its clump's mass and inertia)
      const std::uint32_t c = cs.body.find(ps.body[i]);
      ps.mass[i] = cs.body.mass[c];
      ps.inertia[i] = cs.body.inertia[c];
    } else {
      ps.mass[i] *= fm;
      ps.inertia[i] = fi * ps.inertia[i];
    }
    ps.vel[i] = {};
    ps.omega[i] = {};
  }
  update_derived(w);  // (members placed at their new offsets)
  w.neighbors.invalidate();
}

Momenta total_momenta(const World& w) {
  Momenta m;
  auto add = [&](const ParticleStore& s, bool skip_members) {
    for (const std::uint32_t i : s.by_id) {
      if (skip_members && s.body[i] != ParticleStore::kNoBody) continue;
      const Vec3 p = s.mass[i] * s.vel[i];
      m.mass += s.mass[i];
      m.linear += p;
      m.angular += cross(s.pos[i], p) + s.angular_momentum(i);
    }
  };
  add(w.particles, true);
  add(w.clumps.body, false);
  return m;
}

std::vector<LostBody> remove_lost(World& w) {
  // A clump goes when its centre or any member's centre has left (check_sanity tests them all).
  std::vector<LostBody> lost;
  const ParticleStore& ps = w.particles;
  const ParticleStore& bodies = w.clumps.body;
  auto gone = [&](const Vec3& x) { return isfinite(x) && w.outside_domain(x); };
  bool any = false;
  for (std::size_t i = 0; i < ps.size() && !any; ++i) any = gone(ps.pos[i]);
  for (std::size_t c = 0; c < bodies.size() && !any; ++c) any = gone(bodies.pos[c]);
  if (!any) return lost;
  std::vector<std::uint8_t> on_membrane(ps.size(), 0), clump_gone(bodies.size(), 0);
  for (const auto& t : w.membrane.vertex)
    for (const std::uint32_t v : t) on_membrane[v] = 1;
  for (std::uint32_t i = 0; i < ps.size(); ++i) {
    if (!gone(ps.pos[i])) continue;
    if (ps.body[i] != ParticleStore::kNoBody) clump_gone[bodies.find(ps.body[i])] = 1;  // (body: the clump's id)
    else if (!on_membrane[i]) lost.push_back({ps.id[i], ps.pos[i], ps.vel[i], w.size_of(i)});
  }
  for (std::uint32_t c = 0; c < bodies.size(); ++c)
    if (clump_gone[c] || gone(bodies.pos[c])) lost.push_back({bodies.id[c], bodies.pos[c], bodies.vel[c], 0.0});
  if (lost.empty()) return lost;
  std::sort(lost.begin(), lost.end(), [](const LostBody& a, const LostBody& b) { return a.id < b.id; });
  TopologyChange change(w);
  for (const LostBody& b : lost) change.remove(b.id);
  change.commit();
  return lost;
}

}  // namespace grainlab
