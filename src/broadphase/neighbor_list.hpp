// Verlet lists from a hierarchy of linked-cell grids. Particles are binned by radius into
// levels (factor 2 apart) with cell size 2 r_max(level) + skin, so a size ratio of 10 or more
// costs no more than a few levels: pairs inside a level use the 27-cell stencil, pairs across
// levels a box query of the other level's grid. The list holds every pair closer than
// r_a + r_b + skin and is rebuilt when some particle (plus the walls) has moved more than
// skin / 2. Results do not depend on when rebuilds happen (see state/contacts.hpp, docs/models/neighbor_list.md).
#pragma once
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "boundaries/periodic.hpp"
#include "boundaries/walls.hpp"
#include "state/contacts.hpp"
#include "state/particles.hpp"

namespace grainlab::broadphase {

struct GridLevel {
  double h = 0;                 // cell size [m]
  Vec3 cell;                    // cell size per axis: h, or L / n along a periodic axis [m]
  double r_max = 0;             // largest radius in the level [m]
  Vec3 lo;                      // grid origin [m]
  int n[3] = {1, 1, 1};
  std::vector<std::uint32_t> members;     // particle indices of this level, ascending
  std::vector<std::uint32_t> cell_start;  // CSR over cells
  std::vector<std::uint32_t> items;       // particle indices by cell, ascending in a cell
};

class NeighborList {
 public:
  double skin = 0;              // [m]
  std::uint64_t rebuilds = 0;
  // Pairs never listed as candidates, by pair_key of their stable ids, ascending: the discs of
  // two fragments of a broken grain that overlapped when it split, until they have moved apart
  // (sim/breakage.hpp). A change takes effect at the next build (invalidate()).
  std::vector<std::uint64_t> excluded;

  // The next needs_rebuild() says yes (the storage was re-sorted or changed).
  void invalidate() { ref_pos_.clear(); }

  // True when the list may miss a contact after the moves since the last build.
  // Throws BlowUpError on a non-finite position.
  bool needs_rebuild(const ParticleStore& ps, const std::vector<Wall>& walls, const PeriodicCell& cell = {}) const;

  // Rebuild pair and wall candidate lists, carrying history (and node springs) from the
  // previous lists, and from `restored` (after loading a checkpoint or changing the storage).
  // Mesh walls (kind Mesh) refer to `meshes` by index. Along the periodic axes of `cell` the
  // grid wraps and distances are the minimum image's (particles lie in the box, within the
  // motion since the last wrap).
  void build(const ParticleStore& ps, std::vector<Wall>& walls, const std::vector<WallMesh>& meshes,
             const PeriodicCell& cell, PairContacts& pairs,
             WallContacts& wall_contacts, const SavedContacts* restored = nullptr);

  const std::vector<GridLevel>& levels() const { return levels_; }

 private:
  void bin_levels(const ParticleStore& ps, const PeriodicCell& cell);
  std::vector<Vec3> ref_pos_;
  std::vector<GridLevel> levels_;
  std::vector<std::uint8_t> level_of_;
  std::vector<std::uint32_t> cell_of_;
  // Per-thread output buffers and scratch, reused across builds: once the lists have reached
  // their size, a rebuild allocates nothing.
  std::vector<std::vector<std::uint32_t>> pair_a_, pair_b_, wall_p_, wall_w_;
  std::vector<std::vector<std::uint64_t>> cand_;  // (b's id << 32) | b's slot
  std::vector<std::pair<std::uint64_t, std::uint32_t>> wall_keys_, saved_keys_;  // (merge key, row)
  std::vector<std::vector<std::uint32_t>> wall_tb_, wall_te_, tris_;  // mesh rows: candidate triangles
  std::vector<std::vector<std::uint8_t>> wall_s_;
  std::vector<shapes::MeshQueryScratch> mesh_scratch_;
  std::vector<std::uint32_t> fill_;
  PairContacts next_pairs_;
  WallContacts next_walls_;
};

}  // namespace grainlab::broadphase
