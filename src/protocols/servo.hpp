// Boundary controllers shared by the lab tests: the load the grains put on a wall, and the
// wall velocity that drives it to a target (a stress on a platen, a confining stress on a
// cylinder through its radius; later a torque or a normal load on a mesh).
#pragma once
#include <cstdint>

#include "core/binary_io.hpp"
#include "sim/world.hpp"

namespace grainlab::protocols {

// A load on a wall, the stiffness of its contacts (sum of secant stiffnesses |F_n| / overlap)
// and their normal dashpots (sum of the coefficients c of F_d = -c v_n).
struct BoundaryLoad {
  double force = 0;      // [N]
  double stiffness = 0;  // [N/m]
  double damping = 0;    // [N s/m]
};

// A load in a test's checkpoint state: its force and stiffness (the layout the tests' states
// have always had; the dashpots are measured again after a restart).
inline void write_load(BinaryWriter& w, const BoundaryLoad& l) {
  w.pod(l.force);
  w.pod(l.stiffness);
}
inline BoundaryLoad read_load(BinaryReader& r) {
  BoundaryLoad l;
  l.force = r.pod<double>();
  l.stiffness = r.pod<double>();
  return l;
}

// Compressive force of the particles on a plane wall along its normal. Particles of contact
// group `skip` (if not 0: a membrane's spheres) are left out. Summed in id order.
BoundaryLoad plane_load(const World& w, std::uint32_t wall, std::uint32_t skip = 0);
// Outward force of the particles on a cylinder wall (the sum of radial components).
BoundaryLoad radial_load(const World& w, std::uint32_t wall);

// The load of the other particles on the beads of contact group `group` (held beads making a
// wall, whose normal towards the grains is `normal`): force = -(their force on the beads) .
// normal, and the touching contacts' stiffness and dashpots (m* the grain's mass: a held bead
// is immovable). on_group (if given) receives the whole force on the beads [N]. Summed in the
// contacts' key order.
BoundaryLoad group_load(const World& w, std::uint32_t group, const Vec3& normal, Vec3* on_group = nullptr);

// A servo's gains: each step closes `gain` of the load error through the contacts' stiffness,
// at most `max_speed`. With count_dashpots the contacts' dashpots count too: a wall moving at
// v adds c v to the load at once, and where c exceeds k dt (well-resolved, strongly damped
// Hertz contacts) a servo that ignores it overshoots every step and locks into a limit cycle
// at +-max_speed. (The triaxial and biaxial servos leave it off: their contacts' c is small
// against k dt, and their prepared specimens stay as they were.)
struct Servo {
  double gain = 0.2;       // [-]
  double max_speed = 0.1;  // [m/s]
  bool count_dashpots = false;
};

// The velocity (towards more load) that moves `load` to `target` this step:
// gain (target - F) / (k dt + c), c = load.damping with count_dashpots (else 0), within
// +-max_speed; max_speed while nothing touches (k = 0).
double servo_velocity(const Servo& s, double target, const BoundaryLoad& load, double dt);

}  // namespace grainlab::protocols
