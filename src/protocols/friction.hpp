// The compaction friction lab tests pack their specimens with: every material but one (a
// membrane's) takes a lower friction while the specimen is packed, which packs it densely
// (frictionless grains: the densest), and gets its own back for the test. The materials' own
// frictions are kept in `own` while the compaction friction is on. They are not in checkpoints:
// a restart reads the materials' own from the scenario, and the test puts the compaction
// friction back on if it is still packing.
#pragma once
#include <cstddef>
#include <limits>
#include <vector>

#include "sim/world.hpp"

namespace grainlab::protocols {

inline constexpr std::size_t kNoMaterial = std::numeric_limits<std::size_t>::max();

// Every material but `keep` (kNoMaterial: all) at `friction` (nothing if friction < 0); the
// pair table is rebuilt when a friction changes.
void apply_compaction_friction(World& w, double friction, std::size_t keep, std::vector<double>& own);
// The materials' own frictions back (nothing if `own` is empty), `own` emptied.
void restore_own_friction(World& w, std::vector<double>& own);

}  // namespace grainlab::protocols
