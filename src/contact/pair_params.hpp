// Parameters of one material pair, mixed once at set-up (see state/materials.hpp and
// docs/models/mixing.md). The law slots read only what they need.
#pragma once

namespace grainlab::contact {

struct PairParams {
  double e_star = 0;             // effective Young's modulus E* [Pa]
  double g_star = 0;             // effective shear modulus G* [Pa]
  double kn = 0;                 // linear normal stiffness [N/m]
  double kt = 0;                 // linear tangential stiffness [N/m]
  // Linear stiffness proportional to size: k = kn + 2 kn_r R* (one of kn, kn_r is zero), and
  // likewise kt [N/m^2].
  double kn_r = 0, kt_r = 0;
  double beta = 0;               // dashpot ratio: gamma = beta sqrt(m* k_tangent) [-]
  double friction = 0;           // mu [-]
  double rolling_friction = 0;   // mu_r [-]
  double twisting_friction = 0;  // mu_t [-]
  double surface_energy = 0;     // gamma_s [J/m^2] (DMT, F_c = 4 pi gamma_s R*)
  double pull_off_force = 0;     // constant F_c [N] (DMT; overrides surface_energy when > 0)
  double restitution = 1;        // the e that beta reproduces (kept for reports) [-]
  // Derived: sqrt(kt / kn) where it is a constant of the pair, so that the tangential dashpot
  // reuses sqrt(m* kn) of the normal one: Hertz + Mindlin (kt/kn = 4 G*/E*), linear + linear.
  double sqrt_kt_kn_mindlin = 0; // [-]
  double sqrt_kt_kn_linear = 0;  // [-]
};

}  // namespace grainlab::contact
