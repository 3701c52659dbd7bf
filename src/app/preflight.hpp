// What `grainlab check` and the start of a run test beyond each key's own range: a state that
// would blow up at once (contacts overlapping at the start), a membrane softer than its cell
// pressure needs, and values that are valid but implausible for the scenario, the signs of a
// unit slip (docs/commands.md#check).
#pragma once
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

// Tests the world of a loaded scenario after prepare() (or restore(); `fresh` = false skips
// the initial-overlap test, a restored state being a run's own).
std::vector<Finding> preflight(const Scenario& sc, bool fresh = true);

}  // namespace grainlab::app
