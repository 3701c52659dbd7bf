// Changes of the set of bodies during a run (grains that split, vanish or flow in) and of the
// storage order (a spatial re-sort), with every result independent of both (ADR 0003,
// docs/models/topology.md):
//  - new bodies take new stable ids from the id sequence, in the order they are added;
//  - contacts between surviving partners keep their history, carried by the pair of ids;
//  - bonds and membrane faces refer to ids and lose only the members that were removed;
//  - sums over particles and contacts run in id order, so the storage order changes speed only.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shapes/level_set.hpp"  // MassProperties
#include "sim/world.hpp"

namespace grainlab {

// The contacts with history (touching, or carried and not yet evaluated) and their node
// springs, keyed by stable ids, ascending key: what a checkpoint saves and what carries history
// over a change of storage.
SavedContacts saved_contacts(const World& w);

// Contact forces of the current configuration without advancing any spring (dt = 0; the
// history is put back), summed onto particles, walls and clump bodies. Used by prepare() and
// after a topology change, so that the first half kick sees the new set of contacts.
void evaluate_forces_at_rest(World& w);

// Re-sorts the particle storage into spatial order (core/spatial_order.hpp) through the
// positions, ties by id, and rebuilds the neighbour lists carrying all history. Nothing but
// the speed changes.
void sort_storage(World& w);
// The same for any order: slot k takes the particle of slot order[k] (a permutation).
void reorder_storage(World& w, std::span<const std::uint32_t> order);

// A clump shape from its members (centres and radii in their own coordinates) and the mass
// properties that the body takes (of their union, given, or of the polygon or cells they stand
// for); `cells`, if given, are the members' mesh cells in the same coordinates (one per member).
ClumpShape make_clump_shape(std::string name, const shapes::MassProperties& mp, std::span<const Vec3> centres,
                            std::span<const double> radii, std::span<const std::array<Vec3, 3>> cells = {});

// A body to add: a sphere (a disc in 2D), a level-set grain or a clump, as placed.
struct BodyPart {
  enum class Kind : std::uint8_t { Sphere, Grain, Clump };
  Kind kind = Kind::Sphere;
  std::uint32_t shape = 0;   // Grain: template index; Clump: clump shape index
  double radius = 0;         // Sphere [m]
  Vec3 position;             // centre (Sphere), centroid (Grain, Clump) [m]
  Quat orientation;          // principal frame -> world
  double density = 0;        // [kg/m^3]
  std::uint32_t material = 0;
};

// One change of the body set between two steps: remove() and add() collect it, commit()
// makes it. Nothing happens to the world before commit() (add() appends new bodies at the
// end of the stores; they take part in nothing until then).
class TopologyChange {
 public:
  explicit TopologyChange(World& w) : w_(w) {}
  // A free particle or a clump (with its members), by stable id; throws InputError if there
  // is no such body (or it is a clump member: remove its clump).
  void remove(std::uint32_t id);
  // Appends a body at rest with a new id (returned) and no fixed degree of freedom (in 2D the
  // out-of-plane ones); set its velocity in the world's stores.
  std::uint32_t add(const BodyPart& part);
  // Removes what was removed, re-resolves every reference by id, rebuilds the neighbour lists
  // with the history of the surviving contacts and evaluates the forces of the new set.
  void commit();

 private:
  World& w_;
  std::vector<std::uint32_t> removed_;  // stable ids of removed bodies
};

// Replaces body `id` by `parts` (added to `change`, ids returned in order), giving the parts
// the rigid motion that conserves the total linear and angular momentum (about the origin):
// V = M v / M', and a common spin w' solving J' w' = L_spin + (X - X') x M v, where J' is the
// parts' inertia about their centroid X'. If the parts' mass M' equals the body's M, this is
// the body's own rigid motion when the parts tile it exactly. The parts take the body's fixed
// degrees of freedom and contact group.
std::vector<std::uint32_t> split_body(TopologyChange& change, World& w, std::uint32_t id, std::span<const BodyPart> parts);

// Grows (f > 1) or shrinks every body about its own centre by the factor f: free spheres (and
// discs), and clumps with their shapes (each shape once; its members' offsets, radii and cells),
// masses as f^dimension and inertias as f^(dimension + 2); free particles fixed in every degree
// of freedom and level-set grains are left alone (every clump is scaled). The bodies are brought to rest and the lists
// rebuilt (a grown specimen's growth increment).
void scale_bodies(World& w, double f);

// Total linear momentum [kg m/s] and angular momentum about the origin [kg m^2/s] of the
// bodies (free particles and clumps; members count through their clump).
struct Momenta {
  Vec3 linear, angular;
  double mass = 0;
};
Momenta total_momenta(const World& w);

// A body that left the domain and was removed (simulation.lost = "remove").
struct LostBody {
  std::uint32_t id = 0;
  Vec3 position, velocity;  // [m], [m/s]
  double size = 0;          // radius, equivalent-volume radius of a level-set grain, or 0 for a clump [m]
};

// Removes the free particles whose centre has left the domain (w.outside_domain), and the
// clumps whose centre or any member's centre has,
// as LAMMPS's `thermo_modify lost ignore` does, and returns them by ascending id. Left alone
// for check_sanity to report: a position that is not finite (a blow-up) and a membrane sphere
// (the membrane tore). Costs one pass over the bodies when nothing left (the run loop calls it
// every step); allocates only when something did.
std::vector<LostBody> remove_lost(World& w);

}  // namespace grainlab
