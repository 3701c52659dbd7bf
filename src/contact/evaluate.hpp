// Contact force evaluation over all candidate pairs and wall contacts, and the deterministic
// scatter of per-contact forces onto particles (fixed order: partner id, then wall index).
#pragma once
#include <vector>

#include "boundaries/periodic.hpp"
#include "boundaries/walls.hpp"
#include "state/contacts.hpp"
#include "contact/law.hpp"
#include "contact/mixing.hpp"
#include "narrowphase/shape_pairs.hpp"
#include "shapes/level_set.hpp"
#include "state/particles.hpp"

namespace grainlab::contact {

// The level-set templates that ParticleStore::shape indexes.
using Shapes = std::vector<shapes::LevelSetShape>;

// How the sphere pairs are evaluated: in batches of simd::kWidth contacts (default) or one at a
// time. Both give the same bits (ADR 0004); the scalar kernel is kept to test that and as the
// reference. Worlds with level-set grains or periodic axes evaluate one pair at a time.
enum class PairKernel { Simd, Scalar };

// How pairs are evaluated; no option changes a result (the tests compare them bit for bit).
struct PairOptions {
  PairKernel kernel = PairKernel::Simd;
  // Near-node skin of level-set pairs, in grid spacings of the finer grid (NearNodes): nodes
  // within it of penetrating are listed, and a list lasts until the pair has moved this far.
  // 0: every pair of grains evaluated in full every step (the reference).
  double node_skin = 0.25;
};

// dt = 0 evaluates forces without advancing the history springs (initial forces). Returns
// the number of level-set nodes looked up in another grain's grid (0 for spheres).
// Along the periodic axes of `periodic` each pair is taken at its minimum image.
std::uint64_t evaluate_pairs(const ContactLaw& law, const PairTable& table, const Shapes& shapes,
                             const ParticleStore& ps, PairContacts& c, double dt, const PeriodicCell& periodic = {},
                             const PairOptions& options = {});
void evaluate_walls(const ContactLaw& law, const PairTable& table, const Shapes& shapes, const ParticleStore& ps,
                    const std::vector<Wall>& walls, const std::vector<WallMesh>& meshes, WallContacts& c, double dt);
// Sets ps.force and ps.torque to the sum of contact forces (gravity is added by the integrator).
void scatter(const PairContacts& pairs, const WallContacts& walls, ParticleStore& ps);
// Sets force and torque (about wall.point) exerted by the particles on each wall.
void measure_walls(const WallContacts& c, std::vector<Wall>& walls);

}  // namespace grainlab::contact
