// Time-step figures for a world: the critical step of the stiffest contact, the Rayleigh
// step, and the expected contact duration at a reference impact speed.
//   linear: dt_crit = 2 sqrt(m* / kn)  (stability limit of velocity Verlet for one contact)
//   Hertz:  dt_crit = min(Rayleigh dt, 2 sqrt(m* / k_max)), k_max = 2 E* a at the Hertz
//           maximum overlap d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) for speed v_ref
//   Rayleigh dt = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)   (minimum over particles)
//   contact time: Hertz 2.868 (m*^2 / (R* E*^2 v))^(1/5); linear pi / sqrt(kn/m* - (gamma/2m*)^2)
// m*, R* are those of the lightest / smallest particles of each material pair (walls: m, R).
#pragma once
#include <string>

#include "sim/world.hpp"

namespace grainlab {

struct TimeStepReport {
  double critical = 0;        // [s]
  double rayleigh = 0;        // [s] (0 if no material has a Young's modulus)
  double rotational = 0;      // [s] the linear tangential spring's rotational mode, damped (0: no such spring)
  double contact_time = 0;    // shortest expected contact duration [s]
  double reference_speed = 0; // impact speed used for the Hertz figures [m/s]
  double total_mass = 0;      // [kg]
  std::string stiffest;       // which pair sets the critical step
};

// v_ref: characteristic impact speed [m/s].
TimeStepReport time_step_report(const World& w, double v_ref);
// max(2 max particle speed, 2 max wall speed, sqrt(2 |g| H), 0.1 m/s), H the height of the
// particle cloud along gravity.
double reference_speed(const World& w);

}  // namespace grainlab
