// The [[clump]] scenario table -> a ClumpShape (docs/scenario.md, "[[clump]]"): members given
// in their own coordinates, mass properties from their union or given.
#pragma once
#include <span>
#include <string>

#include "io/toml_reader.hpp"
#include "shapes/level_set.hpp"  // MassProperties
#include "sim/topology.hpp"  // make_clump_shape
#include "state/clumps.hpp"

namespace grainlab::app {

using io::TableReader;

// In 2D (dimension 2) members are rows [x, y, r] (discs) and the mass properties those of a
// plate of the given thickness.
ClumpShape read_clump_table(TableReader& r, int dimension = 3, double thickness = 1.0);

}  // namespace grainlab::app
