// The [triaxial] scenario table -> scenarios::TriaxialDef (docs/scenario.md, "[triaxial]").
#pragma once
#include "io/toml_reader.hpp"
#include "scenarios/triaxial.hpp"
#include "sim/world.hpp"

namespace grainlab::io {

// Walls and materials are named as in [[wall]] and [[material]] of the same file.
scenarios::TriaxialDef read_triaxial_table(TableReader& r, const World& w);

}  // namespace grainlab::io
