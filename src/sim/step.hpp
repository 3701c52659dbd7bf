// The time step, stage by stage, and the set-up it needs.
#pragma once
#include <span>
#include <string>

#include "sim/world.hpp"

namespace grainlab {

// Mix material pairs, build neighbour lists (carrying restored history if given) and
// evaluate the initial forces (without advancing history springs).
void prepare(World& w, const SavedContacts* restored = nullptr);

// Derived per-particle data (contact inverse masses, clump member slots and poses) after the
// stores were filled or restored.
void update_derived(World& w);
// Clump members take their bodies' velocities at the end of the step. A step leaves them at
// those of the drift (v(t + dt/2)), which is all the next step's contacts use; whatever looks
// at members from outside the step loop (outputs, checkpoints, tests) calls this first.
void sync_member_velocities(World& w);

// Along the periodic axes, every body back into the periodic box (counting the periods in its
// image column); called before each neighbour build.
void wrap_into_cell(World& w);

// One velocity-Verlet step of length w.dt.
void step(World& w);

// Scalar diagnostics of the current state.
struct Diagnostics {
  double kinetic_energy = 0;      // translational [J]
  double rotational_energy = 0;   // [J]
  double potential_energy = 0;    // gravitational, relative to the origin [J]
  std::size_t n_contacts = 0;     // touching pairs + touching wall contacts
  double max_overlap = 0;         // [m]
  double max_overlap_ratio = 0;   // max overlap / smaller radius (World::overlap_scale) [-]
  double max_speed = 0;           // [m/s]
};
Diagnostics diagnose(const World& w);

// Stress of a periodic cell by Love-Weber over its volume, compression positive:
//   sigma = (1 / V) [ sum_pairs sym(f_a (x) d) - sum_wall_contacts sym(f (x) (x_c - x_p)) ],
// d = x_a - x_b at its minimum image, f_a the force on a; V the product of the periodic
// lengths and, along each other axis, the gap between the two active plane walls normal to
// it if there are exactly two, else the domain's extent.
// In 2D the cell is the rectangle of the x and y extents (area A, V = A x thickness) and the
// porosity 1 - (area of the discs and clumps) / A is given too.
struct CellStress {
  double volume = 0;                   // [m^3]
  double area = 0;                     // 2D: [m^2]
  double porosity = 0;                 // 2D: [-]
  double xx = 0, yy = 0, zz = 0, xy = 0, yz = 0, zx = 0;  // [Pa]
};
CellStress cell_stress(const World& w);

// YADE's unbalanced-force ratio: the mean magnitude of the net force on the free bodies
// (contacts, bonds, membrane pressure and gravity; translation not held) over the mean
// magnitude of the touching contacts' forces. ~0 at rest in equilibrium; infinite without a
// touching contact.
double unbalanced_force(const World& w);

// The contact that overlaps most relative to the smaller radius (ties: the smallest ids),
// and how many contacts touch: to name a contact in messages.
struct WorstOverlap {
  bool wall = false;          // partner is a wall index, else a particle id
  std::uint32_t id = 0;       // the particle (the smaller id of a pair)
  std::uint32_t partner = 0;
  double overlap = 0;         // [m]
  double ratio = 0;           // overlap / smaller radius [-]
  std::size_t touching = 0;
};
WorstOverlap worst_overlap(const World& w);
// "particle 12 overlaps wall "mould" by 6.1e-04 m (122 % of its radius)".
std::string describe_overlap(const World& w, const WorstOverlap& o);

// Throws BlowUpError if the state is non-physical (non-finite values, overlap beyond
// w.max_overlap_ratio, particles outside the domain).
void check_sanity(const World& w, const Diagnostics& d);

}  // namespace grainlab
