// The World is a plain aggregate of stores; behaviour lives in free functions (step.hpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "bonds/bonds.hpp"
#include "boundaries/periodic.hpp"
#include "boundaries/walls.hpp"
#include "broadphase/neighbor_list.hpp"
#include "state/contacts.hpp"
#include "contact/evaluate.hpp"
#include "contact/law.hpp"
#include "contact/mixing.hpp"
#include "integrate/verlet.hpp"
#include "shapes/level_set.hpp"
#include "sim/breakage.hpp"
#include "state/materials.hpp"
#include "state/clumps.hpp"
#include "state/particles.hpp"

namespace grainlab {

// Wall time spent in each stage of step(), for performance reports [s].
struct StageTimes {
  double integrate = 0, neighbors = 0, pair_forces = 0, wall_forces = 0, scatter = 0, bonds = 0, breakage = 0;
  std::uint64_t steps = 0;
  std::uint64_t contact_evaluations = 0;  // candidate pairs + wall candidates evaluated
  std::uint64_t node_checks = 0;          // level-set nodes looked up in another grain's grid

  // Time inside step() [s] (what peers call loop time).
  double in_step() const { return integrate + neighbors + pair_forces + wall_forces + scatter + bonds + breakage; }
  // Adds the stage times spent between the snapshots `from` and `to` of a run's timers.
  void add_between(const StageTimes& from, const StageTimes& to) {
    integrate += to.integrate - from.integrate;
    neighbors += to.neighbors - from.neighbors;
    pair_forces += to.pair_forces - from.pair_forces;
    wall_forces += to.wall_forces - from.wall_forces;
    scatter += to.scatter - from.scatter;
    bonds += to.bonds - from.bonds;
    breakage += to.breakage - from.breakage;
  }
};

struct World {
  ParticleStore particles;           // contact shapes: free bodies and clump members
  ClumpStore clumps;                 // bodies made of several member shapes
  std::vector<ClumpShape> clump_shapes;
  std::vector<shapes::LevelSetShape> templates;  // shared shapes of level-set grains
  std::vector<Material> materials;
  std::vector<MaterialPairOverride> material_pairs;
  contact::ContactLaw law;
  contact::PairTable pair_table;
  contact::PairOptions pair_options;  // simulation.pair_kernel, simulation.node_skin
  std::vector<Wall> walls;
  std::vector<WallMesh> meshes;           // geometry of the mesh walls (Wall::mesh indexes it)
  PeriodicCell periodic;                  // periodic axes and their box
  // 2D mode (simulation.dimension = 2): motion in the x-y plane, rotation about z only; discs
  // carry mass and inertia per `thickness` (docs/models/two_d.md).
  int dimension = 3;
  double thickness = 1.0;                 // [m]
  broadphase::NeighborList neighbors;
  PairContacts contacts;
  WallContacts wall_contacts;
  bonds::BondStore bonds;                 // bonded pairs (membranes, contact bonds)
  bonds::MembraneFaces membrane;          // faces carrying the cell pressure
  bonds::PressureChains chains;           // 2D flexible boundary: disc chains under a confining pressure
  breakage::Model breakage;               // crushable grains ([breakage]; off by default)
  integrate::Params integration;
  double dt = 0;              // [s]
  double time = 0;            // [s]
  std::uint64_t step = 0;
  Vec3 domain_lo, domain_hi;  // a particle leaving this box stops the run (or is removed) [m]
  bool remove_lost = false;   // simulation.lost = "remove": bodies leaving the domain are removed
  double max_overlap_ratio = 0.5;  // overlap / smaller radius (overlap_scale) that counts as a blow-up [-]
  // Re-sort the particle storage into spatial order at the first neighbour rebuild after
  // every sort_every steps (0: never); results do not depend on it (ADR 0003).
  std::uint64_t sort_every = 0;
  std::uint64_t sorted_at_step = 0;
  std::uint64_t sorts = 0;
  StageTimes timers;

  // Outside the domain box along a non-periodic axis (periodic axes wrap instead).
  bool outside_domain(const Vec3& x) const {
    bool out = false;
    for (int k = 0; k < 3; ++k) out |= !periodic.axis[k] && (x[k] < domain_lo[k] || x[k] > domain_hi[k]);
    return out;
  }
  // The size of the body in slot i: its radius, or a level-set grain's equivalent-volume radius
  // (its `radius` is the bounding one) [m].
  double size_of(std::uint32_t i) const {
    return particles.shape[i] == ParticleStore::kSphere ? particles.radius[i] : templates[particles.shape[i]].equivalent_radius;
  }
  // The radius an overlap of slot i is measured against when telling a blow-up: its own, or for
  // a clump member its clump's area- (2D) or volume-equivalent radius. A member is a cell of its
  // grain's mesh: a small one at a vertex may sink deep into a neighbour under a strong force
  // chain while the grains themselves barely interpenetrate [m].
  double overlap_scale(std::uint32_t i) const {
    const std::uint32_t b = particles.body[i];
    if (b == ParticleStore::kNoBody) return particles.radius[i];
    const std::uint32_t c = clumps.body.find(b);
    return c == ParticleStore::kNoSlot ? particles.radius[i] : clump_equivalent_radius(c);
  }
  // The area- (2D, per the thickness) or volume-equivalent radius of the clump in slot c [m].
  double clump_equivalent_radius(std::uint32_t c) const {
    constexpr double kPi = 3.14159265358979323846;
    const double v = clumps.volume[c];
    return dimension == 2 ? std::sqrt(v / (kPi * thickness)) : std::cbrt(3.0 * v / (4.0 * kPi));
  }
};

}  // namespace grainlab
