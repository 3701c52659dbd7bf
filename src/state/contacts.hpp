// Persistent contacts (ADR 0003). Pair contacts are the Verlet candidate pairs, each with its
// history and this step's force. A pair's roles follow the stable ids (a has the smaller), and
// its rows are grouped by a's slot, ascending in b's id within a group: the storage order
// decides where a group lies, never what is summed in which order. Wall contacts are sorted by
// (particle id, wall, slot). History survives list rebuilds by a merge on these orders and is
// zeroed when a contact stops touching.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"
#include "state/particles.hpp"

namespace grainlab {

// Per-contact state carried from step to step (the union of what the law slots need).
struct ContactHistory {
  Vec3 shear{};        // tangential spring elongation xi, in the tangent plane [m]
  Vec3 roll{};         // rolling spring torque on a, in the tangent plane [N m]
  double twist = 0;    // twisting spring torque on a along n [N m]
};


// History stored column by column, so that a law without rolling or twisting springs
// neither reads nor writes those columns (the contact loop is bound by memory traffic).
struct HistoryColumns {
  std::vector<Vec3> shear, roll;
  std::vector<double> twist;

  std::size_t size() const { return shear.size(); }
  void resize(std::size_t n) { shear.resize(n); roll.resize(n); twist.resize(n); }
  void clear_all() {
    std::fill(shear.begin(), shear.end(), Vec3{});
    std::fill(roll.begin(), roll.end(), Vec3{});
    std::fill(twist.begin(), twist.end(), 0.0);
  }
  ContactHistory get(std::size_t q) const { return {shear[q], roll[q], twist[q]}; }
  void set(std::size_t q, const ContactHistory& h) { shear[q] = h.shear; roll[q] = h.roll; twist[q] = h.twist; }
};

// The near-node list of a pair of level-set grains (narrowphase::NodeListing): the pose of its
// last full evaluation, the least motion before a node not listed could penetrate (`unlisted`),
// and where its listed nodes are (a's then b's) in PairContacts::node_lists. While the pair's
// motion since stays below `unlisted`, only the listed nodes are evaluated; a pair found apart
// lists none and is skipped. unlisted = 0: evaluate fully (a new row).
struct NearNodes {
  Vec3 d;               // x_a - x_b at the full evaluation [m]
  Quat qa, qb;          // orientations then
  double unlisted = 0;  // [m]
  std::uint32_t buffer = 0, begin = 0, n_a = 0, n_b = 0;
};

// The tangential spring of one surface node inside the other body (the node-based level-set
// laws, contact/node_law.hpp). node: the index into its template's nodes, | bit 31 for b's.
struct NodeSpring {
  std::uint32_t node;
  Vec3 xi;  // [m]
};

// The node springs of each row of a contact list (empty unless contact.levelset is node-based):
// row q's, in ascending node key, are buffers[ref[q].buffer][ref[q].begin, + ref[q].count).
// Each evaluation writes the springs of every touching row anew, into its thread's buffer of
// this evaluation's parity, reading the last evaluation's from the other parity.
struct NodeSprings {
  struct Ref {
    std::uint32_t buffer = 0, begin = 0, count = 0;
  };
  std::vector<Ref> ref;
  std::vector<std::vector<NodeSpring>> buffers;  // two per thread
  std::uint32_t parity = 0;

  bool active() const { return !ref.empty(); }
  std::span<const NodeSpring> of(std::size_t q) const {
    const Ref& r = ref[q];
    return r.count ? std::span<const NodeSpring>(buffers[r.buffer].data() + r.begin, r.count) : std::span<const NodeSpring>{};
  }
  // Before an evaluation (not in parallel): the other parity's buffers, cleared.
  void begin_evaluation(std::size_t threads) {
    parity ^= 1;
    buffers.resize(std::max(buffers.size(), 2 * threads));
    for (std::size_t t = parity; t < buffers.size(); t += 2) buffers[t].clear();
  }
  // The buffer of this thread (thread index t) in this evaluation.
  std::uint32_t buffer_of(std::size_t t) const { return std::uint32_t(2 * t + parity); }
};

// Node springs as saved (checkpoints, topology changes): by contact key, then node.
struct SavedNodeSpring {
  std::uint64_t key;  // pair_key of stable ids, or wall_contact_key
  std::uint32_t node;
  Vec3 xi;
};

constexpr std::uint64_t pair_key(std::uint32_t id_a, std::uint32_t id_b) {
  return id_a < id_b ? (std::uint64_t{id_a} << 32) | id_b : (std::uint64_t{id_b} << 32) | id_a;
}

struct PairContacts {
  std::vector<std::uint64_t> key;     // pair_key of the stable ids
  std::vector<std::uint32_t> a, b;    // slots, id[a] < id[b]; grouped by a, ascending id[b]
  HistoryColumns history;
  std::vector<Vec3> force;            // on a [N]
  std::vector<Vec3> torque_b;         // on b, about its centre [N m]
  std::vector<double> overlap;        // > 0 touching, 0 otherwise [m]
  std::vector<NearNodes> near;        // level-set worlds only (else empty); reset on rebuild
  // The lists' storage: two buffers per thread, written on alternate evaluations (a list still
  // valid is copied forward into the writing thread's buffer). No meaning outside the loop.
  std::vector<std::vector<std::uint32_t>> node_lists;
  std::uint32_t node_list_parity = 0;
  // Level-set worlds only (else empty): contact normal (from b to a) and point of touching
  // pairs; for two spheres they follow from the centres.
  std::vector<Vec3> normal, point;
  NodeSprings node_springs;
  // Contacts where the particle in slot i is a are the contiguous range [a_start[i], a_start[i+1]);
  // those where it is b are listed in b_adj[b_start[i] .. b_start[i+1]), ascending in a's id.
  std::vector<std::uint32_t> a_start, b_start, b_adj;
  // Per particle: sum of force and torque (about its centre) over the contacts where it is
  // a, accumulated by the force loop in ascending partner order [N], [N m].
  std::vector<Vec3> a_force, a_torque;
  // Scratch of the sphere force loop (no meaning between steps): the touching rows of each
  // block of a-side particles, listed in the block's own row range.
  std::vector<std::uint32_t> touching;

  std::size_t size() const { return a.size(); }
  // Row q stopped touching: no overlap, no force or torques, a fresh spring.
  void clear_row(std::size_t q) {
    overlap[q] = 0.0;
    force[q] = {}; torque_b[q] = {};
    history.set(q, {});
    if (node_springs.active()) node_springs.ref[q] = {};
  }
  void resize(std::size_t n) {
    key.resize(n); a.resize(n); b.resize(n); history.resize(n);
    force.resize(n); torque_b.resize(n); overlap.resize(n); touching.resize(n);
  }
};

// Wall contacts, one row per (particle, wall) candidate, or kMeshSlots rows (slot 0, 1, ...)
// per (particle, mesh wall) candidate: the places where the particle touches the mesh, each
// with its own history. Key: wall_contact_key.
struct WallContacts {
  std::vector<std::uint32_t> particle, wall;  // slot, wall; sorted by (particle id, wall, slot)
  std::vector<std::uint8_t> slot;             // 0 except for mesh walls
  // Mesh rows: the candidate triangles of the group (those within r + skin at the last build),
  // mesh_tris[tri_begin[q] .. tri_end[q]).
  std::vector<std::uint32_t> tri_begin, tri_end, mesh_tris;
  HistoryColumns history;
  std::vector<Vec3> force;            // on the particle [N]
  std::vector<Vec3> torque;           // on the particle, about its centre [N m]
  std::vector<Vec3> couple;           // pure couple on the particle (rolling, twisting) [N m]
  std::vector<Vec3> point;            // contact point [m]
  std::vector<Vec3> normal;           // unit, from the wall to the particle
  std::vector<double> overlap;        // [m]
  NodeSprings node_springs;
  // The rows of the particle in slot i: [row_begin[i], row_end[i]) (contiguous, in id order).
  std::vector<std::uint32_t> row_begin, row_end;

  std::size_t size() const { return particle.size(); }
  void resize(std::size_t n) {
    particle.resize(n); wall.resize(n); slot.resize(n); tri_begin.resize(n); tri_end.resize(n);
    history.resize(n); force.resize(n);
    torque.resize(n); couple.resize(n); point.resize(n); normal.resize(n); overlap.resize(n);
  }
};

constexpr std::uint64_t wall_contact_key(std::uint32_t particle_id, std::uint32_t wall, std::uint32_t slot) {
  return (std::uint64_t{particle_id} << 32) | (std::uint64_t{wall} << 8) | slot;
}

// Visits the pair rows in ascending pair key (a's id, then b's): the order of any sum over
// pairs whose bits must not depend on the storage order. ps must be indexed.
template <class F>
void for_each_pair_in_key_order(const PairContacts& c, const ParticleStore& ps, F&& f) {
  if (c.a_start.empty()) return;  // no lists built yet
  const std::size_t listed = c.a_start.size() - 1;  // (bodies appended since are not in the lists)
  for (const std::uint32_t i : ps.by_id)
    if (i < listed)
      for (std::uint32_t q = c.a_start[i]; q < c.a_start[i + 1]; ++q) f(q);
}

// A contact that touches, with its history, as saved in checkpoints.
struct SavedHistory {
  std::uint64_t key;  // pair_key of stable ids, or wall_contact_key for walls
  ContactHistory history;
  Vec3 normal;        // wall contacts: the last normal (a mesh contact keeps its slot by it)
};

// The contact state that outlives the lists (checkpoints, storage changes), by stable ids.
struct SavedContacts {
  std::vector<SavedHistory> pairs, walls;               // touching, ascending key
  std::vector<SavedNodeSpring> pair_nodes, wall_nodes;  // ascending (key, node)
};

}  // namespace grainlab
