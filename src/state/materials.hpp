// Materials (per-body parameters) and the mixing rules that turn two of them into the
// parameters of one contact. Mixed pair parameters are precomputed into a dense table so
// the contact loop does one lookup. Rules: docs/models/mixing.md.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace grainlab {

struct Material {
  std::string name;
  double density = 0;              // [kg/m^3] (required in scenario files)
  double youngs_modulus = 0;       // [Pa]   (Hertz law)
  double poisson_ratio = 0.25;     // [-]
  double normal_stiffness = 0;     // [N/m]  (linear law: contact stiffness of a pair of this material)
  double tangential_stiffness = 0; // [N/m]  (linear law; 0 -> 2/7 of normal_stiffness)
  // Linear law with stiffness proportional to size (k = k0 r, the crushable-polygon study):
  // a pair of this material with radii r_a, r_b gets k = k0 2 r_a r_b / (r_a + r_b) = 2 k0 R*
  // (k0 r for two equal radii r; 2 k0 r against a wall). Instead of normal_stiffness.
  double normal_stiffness_per_radius = 0;     // k0 [N/m^2]
  double tangential_stiffness_per_radius = 0; // [N/m^2] (0 -> 2/7 of normal_stiffness_per_radius)
  double restitution = 0.5;        // [-]    normal coefficient of restitution, (0, 1]
  double friction = 0.5;           // [-]    sliding friction coefficient
  double rolling_friction = 0;     // [-]    rolling torque limit mu_r R* |Fn + Fc|
  double twisting_friction = 0;    // [-]    twisting torque limit mu_t R* |Fn + Fc|
  double surface_energy = 0;       // [J/m^2] DMT pull-off 4 pi gamma R*
  double pull_off_force = 0;       // [N]    constant DMT pull-off force (overrides surface_energy)
};

// Explicit overrides of the mixed values for one pair of materials.
struct MaterialPairOverride {
  std::uint32_t a = 0, b = 0;
  std::optional<double> restitution, friction, rolling_friction, twisting_friction, pull_off_force, surface_energy,
      normal_stiffness, tangential_stiffness, normal_stiffness_per_radius, tangential_stiffness_per_radius;
};

}  // namespace grainlab
