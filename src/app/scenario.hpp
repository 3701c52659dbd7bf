// Scenario files (TOML, SI units) -> a ready World plus run settings. Every key is
// documented in docs/scenario.md; unknown keys and out-of-range values are errors that name
// file, line, key and the accepted values.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocols/biaxial.hpp"
#include "protocols/settle.hpp"
#include "protocols/plane_shear.hpp"
#include "protocols/shear_cell.hpp"
#include "protocols/triaxial.hpp"
#include "sim/checkpoint.hpp"
#include "sim/timestep.hpp"
#include "sim/world.hpp"

namespace grainlab::app {

// Filled by load_scenario; its defaults depend on the run length (docs/scenario.md).
struct OutputSettings {
  std::uint64_t history_every = 1;     // [steps]
  std::uint64_t frame_every = 0;       // [steps], 0 = no frames by steps
  double frame_interval = 0;           // [s] of simulated time, 0 = no frames by time
  std::uint64_t checkpoint_every = 0;  // [steps], 0 = only at the start and the end
  int checkpoints_kept = 3;
  bool contacts = true;                // write contact-force frames
  double log_every = 10.0;             // [s] of wall time between log lines when not on a terminal
};

struct Scenario {
  std::string name;            // file path, or "<built-in default>"
  std::string text;            // resolved TOML (after --set), saved in run.json and checkpoints
  World world;
  std::uint64_t total_steps = 0;
  OutputSettings output;
  std::uint64_t seed = 1;
  TimeStepReport time_step;
  bool dt_from_file = false;
  std::optional<protocols::TriaxialDef> triaxial;  // [triaxial]: the run is a triaxial test
  std::optional<protocols::BiaxialDef> biaxial;    // [biaxial]: a 2D biaxial test with a flexible boundary
  std::optional<protocols::ShearCellDef> shear_cell;  // [shear_cell]: a torsional vane shear cell under normal load
  std::optional<protocols::PlaneShearDef> plane_shear;  // [plane_shear]: plane shear between rough walls, periodic in x and y
  std::optional<protocols::SettleDef> settle;      // [settle]: the run ends when the packing is at rest
};

// Parses, applies "key.path=value" overrides, validates and builds the world. With a
// checkpoint, particles, time step and domain come from it instead of being generated.
Scenario load_scenario(const std::string& text, const std::string& name, const std::vector<std::string>& overrides,
                       const Checkpoint* restart = nullptr);
Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides);
// Only the [[template]] tables of a file (the rest is not read): for `grainlab templates`,
// which builds template libraries, e.g. from a CT volume, without a simulation around them.
std::vector<shapes::LevelSetShape> load_templates_file(const std::string& path, const std::vector<std::string>& overrides);

// The built-in default (the main job): a triaxial test of ~4,000 spheres with a membrane.
const char* default_scenario_text();

}  // namespace grainlab::app
