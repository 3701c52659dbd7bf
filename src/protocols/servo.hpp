// Boundary controllers shared by the lab tests: the load the grains put on a wall, and the
// wall velocity that drives it to a target (a stress on a platen, a confining stress on a
// cylinder through its radius; later a torque or a normal load on a mesh).
#pragma once
#include <cstdint>

#include "sim/world.hpp"

namespace grainlab::protocols {

// A load on a wall and the stiffness of its contacts (sum of secant stiffnesses |F_n| / overlap).
struct BoundaryLoad {
  double force = 0;      // [N]
  double stiffness = 0;  // [N/m]
};

// Compressive force of the particles on a plane wall along its normal. Particles of contact
// group `skip` (if not 0: a membrane's spheres) are left out. Summed in id order.
BoundaryLoad plane_load(const World& w, std::uint32_t wall, std::uint32_t skip = 0);
// Outward force of the particles on a cylinder wall (the sum of radial components).
BoundaryLoad radial_load(const World& w, std::uint32_t wall);

// A servo's gains: each step closes `gain` of the load error through the contacts' stiffness,
// at most `max_speed`.
struct Servo {
  double gain = 0.2;       // [-]
  double max_speed = 0.1;  // [m/s]
};

// The velocity (towards more load) that moves `load` to `target` this step:
// gain (target - F) / (k dt), within +-max_speed; max_speed while nothing touches (k = 0).
double servo_velocity(const Servo& s, double target, const BoundaryLoad& load, double dt);

}  // namespace grainlab::protocols
