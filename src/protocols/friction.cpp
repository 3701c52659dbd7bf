#include "protocols/friction.hpp"

#include "contact/mixing.hpp"

namespace grainlab::protocols {

void apply_compaction_friction(World& w, double friction, std::size_t keep, std::vector<double>& own) {
  if (friction < 0) return;
  if (own.empty())
    for (const Material& m : w.materials) own.push_back(m.friction);
  bool changed = false;
  for (std::size_t i = 0; i < w.materials.size(); ++i)
    if (i != keep && w.materials[i].friction != friction) {
      w.materials[i].friction = friction;
      changed = true;
    }
  if (changed) w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
}

void restore_own_friction(World& w, std::vector<double>& own) {
  if (own.empty()) return;
  for (std::size_t i = 0; i < w.materials.size(); ++i) w.materials[i].friction = own[i];
  own.clear();
  w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
}

}  // namespace grainlab::protocols
