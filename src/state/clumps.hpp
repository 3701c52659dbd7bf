// Clumps: rigid bodies made of many shapes (sphere or disc members), as PFC's clumps and
// YADE's clumps. Each member is a slot of the particle store with its own stable id, so the
// neighbour search, the shape-pair table, every contact law, the contact history (keyed by
// the two members' ids: each member-member contact between two clumps is its own contact)
// and the frames treat it as any sphere. The clump body is integrated instead of its members:
//   after the drift   members take their pose and velocity from the body (sync_members),
//   after the forces  member forces and torques sum on the body in member order (gather).
// A single-shape body (a free sphere or level-set grain) is its own slot, with no indirection
// in the hot loops; the clump layer costs nothing when there are no clumps.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "state/particles.hpp"

namespace grainlab {

// A clump shape as placed: members in the body frame (centroid, principal axes), mass
// properties per unit density.
struct ClumpShape {
  std::string name;
  std::vector<Vec3> offset;      // member centres in the body frame [m]
  std::vector<double> radius;    // member radii [m]
  double volume = 0;             // [m^3] (per the clump's thickness in 2D)
  Vec3 inertia_per_density;      // principal moments / density [m^5]
  double bounding_radius = 0;    // max |offset| + radius [m]
  // Where the body frame sits in the coordinates the members were given in: centroid and
  // orientation (principal axes), so that a clump can be placed by those coordinates.
  Vec3 source_centroid;
  Quat source_frame;
  // The mesh cell each member stands for (body frame), when the members are the cells of a
  // polygon (random polygons); empty otherwise. A fragment of a broken grain takes the mass
  // properties of its cells (sim/breakage.hpp).
  std::vector<std::array<Vec3, 3>> cell;
};

struct ClumpStore {
  // One rigid body per clump: pose (centroid + principal frame), velocities, force and torque
  // (summed from the members), mass, principal inertia, fixed DOFs, stable id (taken from the
  // particles' id sequence, ascending in clump order).
  // body.radius is the bounding radius, body.shape the ClumpShape index, body.material the
  // members' material.
  ParticleStore body;
  std::vector<double> volume;                 // [m^3]
  // Members, CSR over clumps in clump order: stable particle ids and body-frame offsets.
  std::vector<std::uint32_t> member_start{0};
  std::vector<std::uint32_t> member_id;
  std::vector<Vec3> member_offset;            // [m]
  // Derived (not checkpointed): the particle slot of each member.
  std::vector<std::uint32_t> member_slot;

  std::size_t size() const { return body.size(); }
  std::size_t members() const { return member_id.size(); }

  // A clump of shape `s` (index `shape`) with its centroid at x and its principal frame q;
  // members are appended to ps with the material and density given. Returns the clump slot.
  std::uint32_t add(ParticleStore& ps, const ClumpShape& s, std::uint32_t shape, const Vec3& x, const Quat& q,
                    double density, std::uint32_t mat) {
    body.next_id = ps.next_id;  // from the particles' sequence: unique among all grains
    const std::uint32_t c = body.add_sphere(x, s.bounding_radius, density, mat);
    ps.next_id = body.next_id;
    body.ori[c] = q;
    body.mass[c] = density * s.volume;
    body.inertia[c] = density * s.inertia_per_density;
    body.shape[c] = shape;
    volume.push_back(s.volume);
    const std::uint32_t cid = body.id[c];
    for (std::size_t k = 0; k < s.offset.size(); ++k) {
      const std::uint32_t i = ps.add_sphere(x + rotate(q, s.offset[k]), s.radius[k], density, mat);
      ps.ori[i] = q;
      ps.body[i] = cid;
      ps.fixed[i] = kFixAll;
      ps.mass[i] = body.mass[c];
      ps.inertia[i] = body.inertia[c];
      member_id.push_back(ps.id[i]);
      member_offset.push_back(s.offset[k]);
    }
    member_start.push_back(std::uint32_t(member_id.size()));
    return c;
  }

  // Keeps the clumps in slots `order`, in that order (their members stay in the particle
  // store: remove those there). Derived columns are recomputed by finalize().
  void keep(std::span<const std::uint32_t> order) {
    std::vector<double> vol;
    std::vector<std::uint32_t> start{0}, ids;
    std::vector<Vec3> offsets;
    for (const std::uint32_t c : order) {
      vol.push_back(volume[c]);
      for (std::uint32_t k = member_start[c]; k < member_start[c + 1]; ++k) {
        ids.push_back(member_id[k]);
        offsets.push_back(member_offset[k]);
      }
      start.push_back(std::uint32_t(ids.size()));
    }
    body.reorder(order);
    volume.swap(vol);
    member_start.swap(start);
    member_id.swap(ids);
    member_offset.swap(offsets);
  }

  // Map member ids to slots (ps must be indexed: ParticleStore::reindex) and give members
  // their clump's inverse mass for contacts (0 where the clump's translation is fixed).
  void finalize(ParticleStore& ps) {
    member_slot.resize(member_id.size());
    for (std::size_t k = 0; k < member_id.size(); ++k) {
      member_slot[k] = ps.find(member_id[k]);
      if (member_slot[k] == ParticleStore::kNoSlot)
        throw InputError("clump member " + std::to_string(member_id[k]) + " is not a particle (corrupt state)");
    }
    body.update_derived();
    for (std::size_t c = 0; c < size(); ++c)
      for (std::uint32_t k = member_start[c]; k < member_start[c + 1]; ++k)
        ps.contact_inv_mass[member_slot[k]] = body.contact_inv_mass[c];
  }
};

}  // namespace grainlab
