// The [triaxial] scenario table -> protocols::TriaxialDef (docs/scenario.md, "[triaxial]").
#pragma once
#include "io/toml_reader.hpp"
#include "protocols/triaxial.hpp"
#include "sim/world.hpp"

namespace grainlab::app {

using io::TableReader;

// Walls and materials are named as in [[wall]] and [[material]] of the same file.
protocols::TriaxialDef read_triaxial_table(TableReader& r, const World& w);

}  // namespace grainlab::app
