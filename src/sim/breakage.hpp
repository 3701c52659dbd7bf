// Crushable grains (2D): disc clumps that split in two when their shear stress reaches their
// strength, the fragments becoming new grains (docs/models/breakage.md). The model of the
// crushable-polygon study (pfc2d-crushable-polygons, eqs 5-7):
//   particle stress  sigma = -(1 / V) sum_c sym(d_c (x) f_c)   (compression positive; f_c the
//                    force on the grain at contact c, d_c from its centroid to the contact
//                    point, V its volume = area x thickness)
//   failure          tau = (sigma_max - sigma_min) / 2 >= tau_f   (Mohr-Coulomb; eq 6)
//   strength         tau_f = tau_a (-ln U)^(1/m), U uniform in (0, 1]   (Weibull of modulus m:
//                    37 % of the grains are stronger than tau_a), with the size effect
//                    tau_a = tau_f^0 (d_0 / d)^k (eq 7), d the grain's area-equivalent diameter;
//                    U from (seed, grain id) alone, so a grain's strength does not depend on
//                    the order grains are checked in, on threads or on restarts
//   split            through the centroid, along the direction of the grain's largest contact
//                    force: the members on each side of that line form the two fragments
//                    (mass properties of their mesh cells, or of their discs' union), with the
//                    rigid motion that conserves linear and angular momentum; repeated at once
//                    for fragments that fail under the forces after the split.
// A grain cannot split when all its members lie on one side of the line (a single disc, the
// model's resolution): it stays whole. Discs of two fragments that overlapped when they split
// do not touch each other until they have moved apart (NeighborList::excluded): the overlap
// inside a rigid clump is not a contact.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab {
struct World;
class TopologyChange;
}  // namespace grainlab

namespace grainlab::breakage {

// The stress state of one grain from its contacts.
struct GrainLoad {
  double sxx = 0, syy = 0, sxy = 0;  // symmetric particle stress, compression positive [Pa]
  double tau = 0;                    // (sigma_max - sigma_min) / 2 [Pa]
  Vec3 largest;                      // the largest contact force on the grain [N] (0: none)
  std::uint32_t contacts = 0;
  bool fails = false;                // (set by crush: it can split and tau >= its strength)
};

// One grain that split.
struct Split {
  std::uint64_t step = 0;
  double time = 0;
  std::uint32_t parent = 0;              // stable id of the broken grain
  std::array<std::uint32_t, 2> fragments{};  // their ids
  std::array<std::uint32_t, 2> discs{};      // members of each
  Vec3 position;                         // the parent's centroid [m]
  Vec3 direction;                        // of the split line (unit, the largest force's)
  double diameter = 0;                   // the parent's area-equivalent diameter [m]
  double tau = 0, strength = 0;          // its shear stress and strength [Pa]
};

struct Model {
  bool enabled = false;
  double strength = 0;            // tau_f^0, characteristic shear strength at d_0 [Pa]
  double reference_diameter = 0;  // d_0 [m]
  double weibull_modulus = 0;     // m [-]
  double size_exponent = 0;       // k [-]
  std::uint64_t seed = 0;
  std::uint64_t splits = 0;       // grains split so far (checkpointed)
  std::vector<Split> last;        // the splits of the last step (what the run logs)
  std::vector<GrainLoad> load;    // scratch: per clump slot, reused (no allocation per step)
  // Derived (not checkpointed): per clump slot, the strength of the grain whose id is in
  // strength_of (a grain's strength depends on its id and size only: drawn once, not per step).
  std::vector<double> strength_cache;
  std::vector<std::uint32_t> strength_of;
  std::vector<double> screen;     // scratch: per clump slot, the screening pass's moments (crush)
};

// tau_a = tau_f^0 (d_0 / d)^k [Pa].
double characteristic_strength(const Model& m, double diameter);
// The Weibull strength of grain `id` of area-equivalent diameter d [Pa].
double grain_strength(const Model& m, std::uint32_t id, double diameter);
// Area-equivalent diameter of the clump in slot c: 2 sqrt(V / (pi thickness)) [m].
double grain_diameter(const World& w, std::uint32_t c);

// The load of the clump in slot c from the contacts of the last force evaluation (its members'
// pair and wall contacts, in member order, partners by id: the same bits for any storage order).
GrainLoad grain_load(const World& w, std::uint32_t c);

// Splits the clump in slot c along the line through its centroid with direction `dir` (world
// frame): the two fragments are added to `change` (their clump shapes appended to
// w.clump_shapes) and the pairs of their members that overlap are excluded from contact.
// Returns the fragments' ids and member counts, or nothing (count 0) when every member lies on
// one side. Conserves mass (fragments share the parent's mass in proportion to their volumes),
// linear and angular momentum. Takes effect at change.commit().
struct Fragments {
  std::array<std::uint32_t, 2> id{}, discs{};
  bool split = false;
};
Fragments split_grain(TopologyChange& change, World& w, std::uint32_t c, const Vec3& dir);

// The breakage pass at the end of a step (step() calls it when the model is enabled): every
// clump whose shear stress reaches its strength splits; fragments that fail under the forces
// after the split split again, until none does. First lets excluded disc pairs that no longer
// overlap touch again (also with the model off: step() calls it while exclusions remain). The
// splits, in the order made (grains by ascending id in each round), are left in m.last. Costs
// one pass over the clumps' contacts when nothing breaks, and nothing is allocated then.
void crush(World& w);

}  // namespace grainlab::breakage
