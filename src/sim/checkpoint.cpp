#include "sim/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "sim/step.hpp"
#include "sim/topology.hpp"

namespace grainlab {

namespace {

constexpr char kMagic[8] = {'G', 'L', 'C', 'K', 'P', 'T', '0', '1'};
// 2: principal moments (Vec3); 3: shape column; 4: templates hash; 5: contact group column, wall
// switch and radius, bonds, membrane, controller state; 6: body column, clumps; 7: bonds and
// faces by stable id, the id sequence, clump shapes (they may be made during a run); 8: node
// springs of the node-based level-set laws; 9: clump shapes' cells, excluded pairs, breakage count,
// pressure chains; 10: the chains' end reach
constexpr std::uint32_t kVersion = 10;

struct WallState {  // the POD part of a wall
  Vec3 point, normal, velocity, angular_velocity, displacement, force, torque;
  double active;  // 1 or 0 (a double: no padding bytes in the file)
  double radius, radial_velocity;
  Quat orientation;  // mesh walls
};

void write_store(BinaryWriter& wr, const ParticleStore& p) {
  wr.vec(p.pos); wr.vec(p.vel); wr.vec(p.ori); wr.vec(p.omega); wr.vec(p.force); wr.vec(p.torque);
  wr.vec(p.radius); wr.vec(p.mass); wr.vec(p.inertia); wr.vec(p.material); wr.vec(p.fixed); wr.vec(p.id);
  wr.vec(p.shape);
  wr.vec(p.group);
  wr.vec(p.body);
  wr.vec(p.image);
}

void read_store(BinaryReader& rd, ParticleStore& p, const std::string& path, const char* what) {
  rd.vec(p.pos); rd.vec(p.vel); rd.vec(p.ori); rd.vec(p.omega); rd.vec(p.force); rd.vec(p.torque);
  rd.vec(p.radius); rd.vec(p.mass); rd.vec(p.inertia); rd.vec(p.material); rd.vec(p.fixed); rd.vec(p.id);
  rd.vec(p.shape);
  rd.vec(p.group);
  rd.vec(p.body);
  rd.vec(p.image);
  const std::size_t n = p.pos.size();
  for (auto sz : {p.vel.size(), p.ori.size(), p.omega.size(), p.force.size(), p.torque.size(), p.radius.size(),
                  p.mass.size(), p.inertia.size(), p.material.size(), p.fixed.size(), p.id.size(), p.shape.size(),
                  p.group.size(), p.body.size(), p.image.size()})
    if (sz != n) throw InputError(path + ": checkpoint is corrupt (" + what + " columns differ in length)");
}

}  // namespace

std::string templates_file(const std::string& checkpoint_dir, std::uint64_t hash) {
  if (hash == 0) return (std::filesystem::path(checkpoint_dir) / "templates.gllib").string();
  char name[40];
  std::snprintf(name, sizeof name, "templates_%016llx.gllib", static_cast<unsigned long long>(hash));
  return (std::filesystem::path(checkpoint_dir) / name).string();
}

Checkpoint capture(const World& w, const std::string& scenario_text, const std::string& scenario_name,
                   std::uint64_t templates_hash, const std::string& controller) {
  Checkpoint c;
  c.templates_hash = templates_hash;
  c.controller = controller;
  c.bonds = w.bonds;
  c.membrane = w.membrane;
  c.scenario_text = scenario_text;
  c.scenario_name = scenario_name;
  c.step = w.step;
  c.time = w.time;
  c.dt = w.dt;
  c.domain_lo = w.domain_lo;
  c.domain_hi = w.domain_hi;
  // In id order: the file is the same whatever the storage order was (ADR 0003).
  c.particles = w.particles;
  c.particles.reorder(w.particles.by_id);
  c.clumps = w.clumps;
  c.clump_shapes = w.clump_shapes;
  c.walls = w.walls;
  c.contacts = saved_contacts(w);
  c.excluded_pairs = w.neighbors.excluded;
  c.chains = w.chains;
  c.splits = w.breakage.splits;
  return c;
}

void write_checkpoint(const Checkpoint& c, const std::string& path) {
  BinaryWriter wr;
  wr.str(c.scenario_text);
  wr.str(c.scenario_name);
  wr.pod(c.step);
  wr.pod(c.time);
  wr.pod(c.dt);
  wr.pod(c.domain_lo);
  wr.pod(c.domain_hi);
  write_store(wr, c.particles);
  wr.pod(c.particles.next_id);
  write_store(wr, c.clumps.body);
  wr.vec(c.clumps.volume); wr.vec(c.clumps.member_start); wr.vec(c.clumps.member_id); wr.vec(c.clumps.member_offset);
  wr.pod(std::uint64_t(c.walls.size()));
  for (const Wall& w : c.walls)
    wr.pod(WallState{w.point, w.normal, w.velocity, w.angular_velocity, w.displacement, w.force, w.torque,
                     w.active ? 1.0 : 0.0, w.radius, w.radial_velocity, w.orientation});
  wr.vec(c.contacts.pairs);
  wr.vec(c.contacts.walls);
  wr.vec(c.contacts.pair_nodes);
  wr.vec(c.contacts.wall_nodes);
  wr.pod(c.templates_hash);
  const bonds::BondStore& b = c.bonds;
  wr.vec(b.a_id); wr.vec(b.b_id); wr.vec(b.rest_length); wr.vec(b.kn); wr.vec(b.ks); wr.vec(b.tensile_strength);
  wr.vec(b.shear_strength); wr.vec(b.shear); wr.vec(b.normal); wr.vec(b.broken); wr.vec(b.force);
  wr.vec(c.membrane.vertex_id); wr.vec(c.membrane.force); wr.pod(c.membrane.pressure);
  wr.vec(c.membrane.bottom_ring_id); wr.vec(c.membrane.top_ring_id);
  wr.str(c.controller);
  wr.pod(std::uint64_t(c.clump_shapes.size()));
  for (const ClumpShape& k : c.clump_shapes) {
    wr.str(k.name); wr.vec(k.offset); wr.vec(k.radius); wr.pod(k.volume); wr.pod(k.inertia_per_density);
    wr.pod(k.bounding_radius); wr.pod(k.source_centroid); wr.pod(k.source_frame); wr.vec(k.cell);
  }
  wr.vec(c.excluded_pairs);
  wr.pod(c.splits);
  wr.vec(c.chains.id); wr.vec(c.chains.start); wr.pod(c.chains.pressure); wr.pod(c.chains.end_reach);
  write_binary_file(path, kMagic, kVersion, wr.buf);
}

Checkpoint read_checkpoint(const std::string& path) {
  std::size_t at = 0;
  const std::string buf = read_binary_file(path, kMagic, kVersion, "checkpoint", at);
  BinaryReader rd{buf, at, path};
  Checkpoint c;
  c.scenario_text = rd.str();
  c.scenario_name = rd.str();
  c.step = rd.pod<std::uint64_t>();
  c.time = rd.pod<double>();
  c.dt = rd.pod<double>();
  c.domain_lo = rd.pod<Vec3>();
  c.domain_hi = rd.pod<Vec3>();
  read_store(rd, c.particles, path, "particle");
  c.particles.next_id = rd.pod<std::uint32_t>();
  {
    ClumpStore& k = c.clumps;
    read_store(rd, k.body, path, "clump");
    rd.vec(k.volume); rd.vec(k.member_start); rd.vec(k.member_id); rd.vec(k.member_offset);
    bool ok = k.volume.size() == k.size() && k.member_start.size() == k.size() + 1 && k.member_start.front() == 0 &&
              k.member_start.back() == k.member_id.size() && k.member_offset.size() == k.member_id.size();
    for (std::size_t b = 0; ok && b < k.size(); ++b) ok = k.member_start[b] <= k.member_start[b + 1];
    if (!ok) throw InputError(path + ": checkpoint is corrupt (clump members)");
    for (const ParticleStore* s : {&c.particles, &k.body})
      for (std::uint32_t id : s->id)
        if (id >= c.particles.next_id) throw InputError(path + ": checkpoint is corrupt (an id beyond the id sequence)");
  }
  const auto nw = rd.pod<std::uint64_t>();
  if (nw > 1'000'000) throw InputError(path + ": checkpoint is corrupt (wall count)");
  c.walls.resize(nw);
  for (Wall& w : c.walls) {
    const auto s = rd.pod<WallState>();
    w.point = s.point; w.normal = s.normal; w.velocity = s.velocity; w.angular_velocity = s.angular_velocity;
    w.displacement = s.displacement; w.force = s.force; w.torque = s.torque; w.active = s.active != 0.0;
    w.radius = s.radius; w.radial_velocity = s.radial_velocity; w.orientation = s.orientation;
  }
  rd.vec(c.contacts.pairs);
  rd.vec(c.contacts.walls);
  rd.vec(c.contacts.pair_nodes);
  rd.vec(c.contacts.wall_nodes);
  c.templates_hash = rd.pod<std::uint64_t>();
  bonds::BondStore& b = c.bonds;
  rd.vec(b.a_id); rd.vec(b.b_id); rd.vec(b.rest_length); rd.vec(b.kn); rd.vec(b.ks); rd.vec(b.tensile_strength);
  rd.vec(b.shear_strength); rd.vec(b.shear); rd.vec(b.normal); rd.vec(b.broken); rd.vec(b.force);
  for (auto sz : {b.b_id.size(), b.rest_length.size(), b.kn.size(), b.ks.size(), b.tensile_strength.size(),
                  b.shear_strength.size(), b.shear.size(), b.normal.size(), b.broken.size(), b.force.size()})
    if (sz != b.a_id.size()) throw InputError(path + ": checkpoint is corrupt (bond columns differ in length)");
  rd.vec(c.membrane.vertex_id); rd.vec(c.membrane.force);
  c.membrane.pressure = rd.pod<double>();
  rd.vec(c.membrane.bottom_ring_id); rd.vec(c.membrane.top_ring_id);
  if (c.membrane.force.size() != c.membrane.vertex_id.size())
    throw InputError(path + ": checkpoint is corrupt (membrane columns differ in length)");
  c.controller = rd.str();
  const auto nk = rd.pod<std::uint64_t>();
  if (nk > 100'000'000) throw InputError(path + ": checkpoint is corrupt (clump shape count)");
  c.clump_shapes.resize(nk);
  for (ClumpShape& k : c.clump_shapes) {
    k.name = rd.str(); rd.vec(k.offset); rd.vec(k.radius); k.volume = rd.pod<double>();
    k.inertia_per_density = rd.pod<Vec3>(); k.bounding_radius = rd.pod<double>();
    k.source_centroid = rd.pod<Vec3>(); k.source_frame = rd.pod<Quat>(); rd.vec(k.cell);
    if (k.offset.size() != k.radius.size() || (!k.cell.empty() && k.cell.size() != k.offset.size()))
      throw InputError(path + ": checkpoint is corrupt (clump shape " + k.name + ")");
  }
  rd.vec(c.excluded_pairs);
  if (!std::is_sorted(c.excluded_pairs.begin(), c.excluded_pairs.end()))
    throw InputError(path + ": checkpoint is corrupt (excluded pairs)");
  c.splits = rd.pod<std::uint64_t>();
  rd.vec(c.chains.id); rd.vec(c.chains.start);
  c.chains.pressure = rd.pod<double>();
  c.chains.end_reach = rd.pod<double>();
  {
    const auto& st = c.chains.start;
    bool ok = !st.empty() && st.front() == 0 && st.back() == c.chains.id.size();
    for (std::size_t k = 0; ok && k + 1 < st.size(); ++k) ok = st[k] + 2 <= st[k + 1];
    if (!ok) throw InputError(path + ": checkpoint is corrupt (pressure chains)");
  }
  // Bonds and faces must refer to particles of the checkpoint.
  try {
    c.particles.reindex();
    c.bonds.resolve(c.particles);
    c.membrane.resolve(c.particles);
    c.chains.resolve(c.particles);
  } catch (const std::exception& e) {
    throw InputError(path + ": checkpoint is corrupt (" + e.what() + ")");
  }
  if (c.templates_hash != 0) {
    // The run's own library, or the one written when templates were added during the run.
    const std::string dir = std::filesystem::path(path).parent_path().string();
    std::string lib = templates_file(dir, c.templates_hash);
    if (!std::filesystem::exists(lib)) lib = templates_file(dir);
    if (std::filesystem::exists(lib)) {
      c.templates = shapes::read_template_library(lib);
      if (shapes::template_library_hash(c.templates) != c.templates_hash)
        throw InputError(lib + ": these templates are not the ones of checkpoint " + path +
                         " (the folder holds checkpoints of another run?)");
    }
  }
  return c;
}

void restore(World& w, const Checkpoint& c) {
  if (c.walls.size() != w.walls.size())
    throw InputError("checkpoint has " + std::to_string(c.walls.size()) + " walls but the scenario has " +
                     std::to_string(w.walls.size()));
  // Clump shapes: the scenario's first (the same), then those made during the run.
  if (c.clump_shapes.size() < w.clump_shapes.size())
    throw InputError("checkpoint has fewer clump shapes than the scenario defines ([[clump]] tables were added?)");
  // The same shapes up to their size (a grown specimen's grains have grown since the scenario
  // placed them).
  auto same_shape = [](const ClumpShape& a, const ClumpShape& b) {
    if (a.name != b.name || a.offset.size() != b.offset.size() || a.radius.size() != b.radius.size() || b.radius.empty())
      return false;
    const double f = a.radius[0] / b.radius[0], tol = 1e-9 * a.bounding_radius;
    for (std::size_t j = 0; j < a.offset.size(); ++j)
      if (norm(a.offset[j] - f * b.offset[j]) > tol || std::fabs(a.radius[j] - f * b.radius[j]) > tol) return false;
    return true;
  };
  for (std::size_t k = 0; k < w.clump_shapes.size(); ++k)
    if (!same_shape(c.clump_shapes[k], w.clump_shapes[k]))
      throw InputError("checkpoint's clump shape " + std::to_string(k) + " (" + c.clump_shapes[k].name +
                       ") is not the scenario's [[clump]] " + w.clump_shapes[k].name + " (the scenario changed?)");
  for (std::uint32_t s : c.clumps.body.shape)
    if (s >= c.clump_shapes.size()) throw InputError("checkpoint is corrupt (a clump of an unknown shape)");
  w.clump_shapes = c.clump_shapes;
  w.particles = c.particles;
  w.clumps = c.clumps;
  for (std::size_t i = 0; i < w.walls.size(); ++i) {
    Wall& d = w.walls[i];
    const Wall& s = c.walls[i];
    d.point = s.point; d.normal = s.normal; d.velocity = s.velocity; d.angular_velocity = s.angular_velocity;
    d.displacement = s.displacement; d.force = s.force; d.torque = s.torque; d.active = s.active;
    d.radius = s.radius; d.radial_velocity = s.radial_velocity; d.orientation = s.orientation;
  }
  w.step = c.step;
  w.time = c.time;
  w.dt = c.dt;
  w.bonds = c.bonds;
  w.membrane = c.membrane;
  w.neighbors.excluded = c.excluded_pairs;
  w.chains = c.chains;
  w.breakage.splits = c.splits;
  // Rebuild lists, restore history; keep the saved forces (they are the ones of the last
  // step, which the first half kick needs, and recomputing them would advance the springs).
  w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
  update_derived(w);  // (resolves bonds and faces too)
  w.contacts = {};
  w.wall_contacts = {};
  w.neighbors.build(w.particles, w.walls, w.meshes, w.periodic, w.contacts, w.wall_contacts, &c.contacts);
}

}  // namespace grainlab
