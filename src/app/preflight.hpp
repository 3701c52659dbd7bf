// What `grainlab check` and the start of a run test beyond each key's own range: a state that
// would blow up at once (contacts overlapping at the start), a membrane softer than its cell
// pressure needs, and values that are valid but implausible for the scenario, the signs of a
// unit slip (docs/commands.md#check).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "app/scenario.hpp"

namespace grainlab::app {

struct Finding {
  bool error = false;  // the run would fail: refused; else a warning
  std::string message;
};

// Plausibility limits (warnings).
constexpr double kMaxContainerRadii = 1e3;             // container span / median grain radius
constexpr double kMinDensity = 100, kMaxDensity = 25e3;  // [kg/m^3]
constexpr double kMaxExpectedOverlap = 0.05;           // overlap / radius at the expected stress
constexpr double kMaxInitialOverlap = 0.05;            // overlap / radius at the start (above: warned)

constexpr double kMinPatchSpacings = 2;                // level-set patch radius / node spacing (below: warned)

// Level-set contacts at the expected stress (docs/models/levelset.md#resolution-the-patch-must-span-several-node-spacings):
// per template used by a grain, two such grains pressed by the mean contact force (about
// stress x d^2) under the run's law; the median over templates and the least resolved one.
struct PatchEstimate {
  double stress = 0;           // [Pa]
  std::string why;             // what sets it
  double overlap = 0;          // median delta [m]
  double patch_radius = 0;     // median a = sqrt(R* delta) [m]
  double spacing = 0;          // median node spacing sqrt(mean node area) [m]
  double spacings = 0;         // median a / spacing
  double nodes = 0;            // median nodes in a patch, pi a^2 / mean node area
  double least_spacings = 0;   // the least a / spacing, and its template
  std::string least_template;
};
// Empty if the scenario has no level-set grains or no expected stress.
std::optional<PatchEstimate> level_set_patches(const Scenario& sc);

// Tests the world of a loaded scenario after prepare() (or restore(); `fresh` = false skips
// the initial-overlap test, a restored state being a run's own).
std::vector<Finding> preflight(const Scenario& sc, bool fresh = true);

}  // namespace grainlab::app
