// Checkpoints: everything the future of a run depends on, written atomically (temp file +
// rename) with a checksum. Restoring one and stepping on is bitwise identical to never
// having stopped (tested): particle state and forces, wall poses, contact history of every
// touching contact, step and time. Neighbour lists are rebuilt on load; the results do not
// depend on when lists are rebuilt.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace grainlab {

struct Checkpoint {
  std::string scenario_text;        // resolved scenario (TOML), to rebuild everything else
  std::string scenario_name;        // where it came from (for messages)
  std::uint64_t step = 0;
  double time = 0;
  double dt = 0;
  Vec3 domain_lo, domain_hi;
  ParticleStore particles;
  ClumpStore clumps;
  std::vector<ClumpShape> clump_shapes;     // the scenario's and those made during the run
  std::vector<Wall> walls;
  SavedContacts contacts;                    // touching contacts' history and node springs
  std::vector<std::uint64_t> excluded_pairs; // NeighborList::excluded (fragments' discs)
  std::uint64_t splits = 0;                  // breakage::Model::splits
  // Level-set templates: they are kept once per output folder, in checkpoints/templates.gllib
  // next to the checkpoints (a checkpoint stores only their hash), so that a restart neither
  // rebuilds them nor needs their source files (CT volumes, meshes); templates added during
  // the run go to templates_<hash>.gllib with the first checkpoint after.
  bonds::BondStore bonds;                    // bonds and membrane faces with their state
  bonds::MembraneFaces membrane;
  bonds::PressureChains chains;              // a 2D flexible boundary
  std::string controller;                    // opaque state of a test controller (triaxial), written by io
  std::uint64_t templates_hash = 0;         // template_library_hash of the world's templates; 0: none
  std::vector<shapes::LevelSetShape> templates;  // filled by read_checkpoint from that file, if present
};

// The file holding the templates of the checkpoints in `checkpoint_dir`: templates.gllib
// (hash 0: those the run started with), or templates_<hash>.gllib for a set that grew during
// the run (a fragment's shape).
std::string templates_file(const std::string& checkpoint_dir, std::uint64_t hash = 0);

Checkpoint capture(const World& w, const std::string& scenario_text, const std::string& scenario_name,
                   std::uint64_t templates_hash = 0, const std::string& controller = {});
void write_checkpoint(const Checkpoint& c, const std::string& path);
// Throws InputError naming the file if it is missing, truncated or corrupt. Reads the
// templates file next to it when the checkpoint has templates and the file matches its hash.
Checkpoint read_checkpoint(const std::string& path);
// Put the checkpoint's state into a world built from the same scenario and rebuild its
// neighbour lists with the saved history (forces stay those saved; prepare() is not called).
void restore(World& w, const Checkpoint& c);

}  // namespace grainlab
