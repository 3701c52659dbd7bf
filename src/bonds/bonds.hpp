// Bonded pairs and bonded-sphere membranes with face pressure.
//
// A bond joins two particles by a normal spring along the line of centres (tension and
// compression, about the rest length) and a shear spring across it (incremental: the
// relative transverse displacement of the centres, rotated with the bond line like contact
// history). The spheres' spins are not coupled (membrane spheres carry no bending moment).
// A bond with a strength breaks for good when its tension or shear force exceeds it.
//
// A membrane is a closed-around surface of bonded spheres, triangulated through their
// centres. The cell pressure p acts on every triangle along its inward normal times its
// current area, p A n_in, split evenly over its three spheres, and is recomputed every step.
//
// Forces are stored per bond and per face, then summed per particle in a fixed order (bonds
// where it is a, then where it is b, ascending; then faces ascending): the results do not
// depend on the thread count.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "boundaries/periodic.hpp"
#include "core/vec3.hpp"
#include "state/particles.hpp"

namespace grainlab::bonds {

struct BondStore {
  std::vector<std::uint32_t> a, b;          // dense indices, id[a] < id[b], sorted by (a, b)
  std::vector<double> rest_length;          // [m]
  std::vector<double> kn, ks;               // normal and shear stiffness [N/m]
  std::vector<double> tensile_strength;     // [N]; 0: unbreakable
  std::vector<double> shear_strength;       // [N]; 0: unbreakable
  std::vector<Vec3> shear;                  // shear spring elongation, across the bond [m]
  std::vector<Vec3> normal;                 // unit bond direction (b -> a) of the last step
  std::vector<std::uint8_t> broken;
  std::vector<Vec3> force;                  // on a this step [N] (on b: the opposite)
  // Per particle: the bonds where it is b, [b_start[i], b_start[i+1]) of b_adj (ascending a);
  // those where it is a are the contiguous range [a_start[i], a_start[i+1]).
  std::vector<std::uint32_t> a_start, b_start, b_adj;

  std::size_t size() const { return a.size(); }
  // Appends a bond at its current length (order is restored by finalize()).
  void add(std::uint32_t i, std::uint32_t j, double length, double k_normal, double k_shear, double tensile = 0,
           double shear_limit = 0);
  // Sorts by (a, b), removes duplicates and builds the per-particle ranges; call after adding.
  void finalize(std::size_t particles);
};

struct MembraneFaces {
  std::vector<std::array<std::uint32_t, 3>> vertex;  // dense indices, counter-clockwise seen from outside
  std::vector<Vec3> force;                           // pressure force on each vertex this step [N]
  double pressure = 0;                               // cell pressure [Pa]
  // Per particle: its faces, [start[i], start[i+1]) of faces_of (ascending face index).
  std::vector<std::uint32_t> start, faces_of;
  // The rings closing the membrane at the bottom and top (dense indices, in order around),
  // for the enclosed volume.
  std::vector<std::uint32_t> bottom_ring, top_ring;

  std::size_t size() const { return vertex.size(); }
  void finalize(std::size_t particles);
};

// Bond forces of this step (dt advances the shear springs; 0 evaluates without advancing).
// Along the periodic axes of `cell` a bond joins the minimum images.
void evaluate_bonds(BondStore& bonds, const ParticleStore& ps, double dt, const PeriodicCell& cell = {});
// Pressure forces of this step on the faces' vertices.
void evaluate_pressure(MembraneFaces& faces, const ParticleStore& ps);
// Adds bond and face forces to ps.force in the fixed order described above.
void add_forces(const BondStore& bonds, const MembraneFaces& faces, ParticleStore& ps);

// Volume enclosed by the faces and the two rings closed by flat fans about their centroids
// (the platens) [m^3]; the sphere centres are the surface. Positive for outward faces.
double enclosed_volume(const MembraneFaces& faces, const ParticleStore& ps);
// Total current area of the faces [m^2].
double total_face_area(const MembraneFaces& faces, const ParticleStore& ps);

}  // namespace grainlab::bonds
