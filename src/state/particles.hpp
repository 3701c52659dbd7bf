// Structure-of-arrays particle store: one contact shape per slot (a sphere, a disc in 2D, a
// level-set grain), each with a pose (position + quaternion) and velocities. A slot is a rigid
// body of its own, or a member of a clump (`body`): then it is not integrated but follows its
// clump (state/clumps.hpp), which is integrated instead.
//
// Slots are in any order (ADR 0003): new particles are appended, removals compact, and the
// storage is re-sorted in space now and then (sim/reorder.hpp) so that neighbours in space stay
// neighbours in memory. Every result is independent of that order: whatever depends on an
// order (pair roles, per-particle sums, global sums, outputs) follows the stable ids, through
// the derived id -> slot map and the slots in ascending id order.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace grainlab {

// Bit flags for degrees of freedom held at their prescribed velocity (not integrated).
enum DofMask : std::uint8_t {
  kFixX = 1, kFixY = 2, kFixZ = 4, kFixRx = 8, kFixRy = 16, kFixRz = 32,
  kFixTranslation = kFixX | kFixY | kFixZ,
  kFixRotation = kFixRx | kFixRy | kFixRz,
  kFixAll = kFixTranslation | kFixRotation,
};

struct ParticleStore {
  // Hot kinematics, world frame.
  std::vector<Vec3> pos;       // [m]
  std::vector<Vec3> vel;       // [m/s]
  std::vector<Quat> ori;       // body -> world
  std::vector<Vec3> omega;     // [rad/s]
  // Accumulators, written by the force scatter each step.
  std::vector<Vec3> force;     // [N]
  std::vector<Vec3> torque;    // [N m]
  // Constant per particle.
  std::vector<double> radius;       // [m] (bounding radius for future shapes)
  std::vector<double> mass;         // [kg]
  std::vector<Vec3> inertia;        // principal moments, body frame [kg m^2] (equal for spheres)
  std::vector<std::uint32_t> material;
  std::vector<std::uint8_t> fixed;  // DofMask
  std::vector<std::uint32_t> id;    // stable id of each dense slot
  std::vector<std::uint32_t> shape; // kSphere, or the index of a level-set template
  // Contact group: particles of the same non-zero group never touch each other (the spheres
  // of a bonded membrane, whose neighbours are held by bonds instead). 0: touches everything.
  std::vector<std::uint32_t> group;
  // Stable id of the clump this shape is a member of, kNoBody if it is a body of its own.
  // Members of one clump never touch each other; their forces sum on the clump. A member's
  // mass is its clump's (for contact laws); it is held (fixed = kFixAll) by the integrator.
  std::vector<std::uint32_t> body;
  // Periodic cells: how many periods the particle was wrapped back by along x, y, z (its
  // unwrapped position is pos + image * L). Zero without periodic axes.
  std::vector<std::array<std::int32_t, 3>> image;
  // Derived (not checkpointed): 1/m for contacts, 0 where translation is fixed [1/kg].
  std::vector<double> contact_inv_mass;
  // Derived by reindex(): the slot of each id (kNoSlot for ids not in this store: removed,
  // or clumps), and the slots in ascending id order (the order of every order-dependent sum).
  std::vector<std::uint32_t> slot_of, by_id;

  // The id the next particle (or clump: clumps take their ids from the same sequence, so a
  // grain's id is unique whether it is a particle or a clump) gets.
  std::uint32_t next_id = 0;

  static constexpr std::uint32_t kSphere = ~0u;
  static constexpr std::uint32_t kNoBody = ~0u;
  static constexpr std::uint32_t kNoSlot = ~0u;

  std::size_t size() const { return pos.size(); }

  bool isotropic(std::size_t i) const { return inertia[i].x == inertia[i].y && inertia[i].y == inertia[i].z; }
  // World-frame angular momentum R (I o R^T omega) [kg m^2/s] and rotational energy [J].
  Vec3 angular_momentum(std::size_t i) const {
    const Vec3 wb = rotate(conj(ori[i]), omega[i]);
    return rotate(ori[i], Vec3{inertia[i].x * wb.x, inertia[i].y * wb.y, inertia[i].z * wb.z});
  }
  double rotational_energy(std::size_t i) const { return 0.5 * dot(omega[i], angular_momentum(i)); }

  void update_derived() {
    reindex();
    contact_inv_mass.resize(size());
    for (std::size_t i = 0; i < size(); ++i)
      contact_inv_mass[i] = (fixed[i] & kFixTranslation) == kFixTranslation ? 0.0 : 1.0 / mass[i];
  }

  // slot_of and by_id from the id column (linear in the id range). Throws std::logic_error
  // on a duplicate id (a corrupt state).
  void reindex() {
    std::uint32_t top = next_id;
    for (std::uint32_t x : id) top = std::max(top, x + 1);
    slot_of.assign(top, kNoSlot);
    for (std::size_t i = 0; i < size(); ++i) {
      if (slot_of[id[i]] != kNoSlot) throw std::logic_error("particle id " + std::to_string(id[i]) + " is duplicated");
      slot_of[id[i]] = static_cast<std::uint32_t>(i);
    }
    by_id.clear();
    by_id.reserve(size());
    for (std::uint32_t s : slot_of)
      if (s != kNoSlot) by_id.push_back(s);
  }

  // The slot of a stable id, kNoSlot if it is not in the store.
  std::uint32_t find(std::uint32_t stable_id) const {
    return stable_id < slot_of.size() ? slot_of[stable_id] : kNoSlot;
  }
  // True when slot_of and by_id are current: after reindex(), kept so by add_sphere / add_grain.
  bool indexed() const { return by_id.size() == size(); }

  // New storage order: slot k takes the particle from slot order[k] (a permutation), or, if
  // `order` is shorter, only the listed particles are kept (a compaction). Derived columns
  // are recomputed.
  void reorder(std::span<const std::uint32_t> order) {
    auto gather = [&](auto& v) {
      std::remove_reference_t<decltype(v)> out(order.size());
      for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
      v.swap(out);
    };
    gather(pos); gather(vel); gather(ori); gather(omega); gather(force); gather(torque);
    gather(radius); gather(mass); gather(inertia); gather(material); gather(fixed); gather(id); gather(shape);
    gather(group); gather(body); gather(image);
    update_derived();
  }

  std::uint32_t add_sphere(const Vec3& x, double r, double density, std::uint32_t mat) {
    const double pi = 3.14159265358979323846;
    const double m = density * 4.0 / 3.0 * pi * r * r * r;
    const std::uint32_t new_id = next_id++;
    pos.push_back(x); vel.push_back({}); ori.push_back({}); omega.push_back({});
    force.push_back({}); torque.push_back({});
    const double I = 0.4 * m * r * r;
    radius.push_back(r); mass.push_back(m); inertia.push_back({I, I, I});
    material.push_back(mat); fixed.push_back(0); id.push_back(new_id); shape.push_back(kSphere); group.push_back(0);
    body.push_back(kNoBody);
    image.push_back({0, 0, 0});
    const auto slot = static_cast<std::uint32_t>(pos.size() - 1);
    if (by_id.size() == slot) {  // indexed before: the largest id at the end keeps it so
      slot_of.resize(std::max<std::size_t>(slot_of.size(), new_id + 1), kNoSlot);
      slot_of[new_id] = slot;
      by_id.push_back(slot);
    }
    return slot;
  }

  // A rigid grain of a level-set template: bounding radius for the neighbour search, mass and
  // principal inertia from the template's volume and inertia per unit density.
  std::uint32_t add_grain(const Vec3& x, const Quat& q, std::uint32_t shape_index, double bounding_radius,
                          double volume, const Vec3& inertia_per_density, double density, std::uint32_t mat) {
    const std::uint32_t i = add_sphere(x, bounding_radius, density, mat);
    ori[i] = q;
    mass[i] = density * volume;
    inertia[i] = density * inertia_per_density;
    shape[i] = shape_index;
    return i;
  }
};

}  // namespace grainlab
