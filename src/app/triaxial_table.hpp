// The [triaxial] scenario table -> protocols::TriaxialDef (docs/scenario.md, "[triaxial]").
#pragma once
#include "io/toml_reader.hpp"
#include "protocols/triaxial.hpp"
#include "sim/world.hpp"

namespace grainlab::app {

using io::TableReader;

// Walls and materials are named as in [[wall]] and [[material]] of the same file.
protocols::TriaxialDef read_triaxial_table(TableReader& r, const World& w);

// The index of the [[wall]] named by key `key` of r (default name `def`); fails at the key,
// listing the walls defined, if there is none of that name. (The lab tests' tables name walls.)
std::uint32_t wall_named(TableReader& r, const World& w, const char* key, const char* def);

}  // namespace grainlab::app
