// The [[clump]] scenario table -> a ClumpShape (docs/scenario.md, "[[clump]]"): members given
// in their own coordinates, mass properties from their union or given.
#pragma once
#include "io/toml_reader.hpp"
#include "state/clumps.hpp"

namespace grainlab::io {

ClumpShape read_clump_table(TableReader& r);

}  // namespace grainlab::io
