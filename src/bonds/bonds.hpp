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
#include <cmath>
#include <cstdint>
#include <vector>

#include "boundaries/periodic.hpp"
#include "core/vec3.hpp"
#include "state/particles.hpp"

namespace grainlab::bonds {

// Bonds and faces refer to particles by stable id; the slots they use in the loops are
// derived (resolve) after any change of the particle store's order or content.
struct BondStore {
  std::vector<std::uint32_t> a_id, b_id;    // stable ids, a_id < b_id, sorted by (a_id, b_id)
  std::vector<double> rest_length;          // [m]
  std::vector<double> kn, ks;               // normal and shear stiffness [N/m]
  std::vector<double> tensile_strength;     // [N]; 0: unbreakable
  std::vector<double> shear_strength;       // [N]; 0: unbreakable
  std::vector<Vec3> shear;                  // shear spring elongation, across the bond [m]
  std::vector<Vec3> normal;                 // unit bond direction (b -> a) of the last step
  std::vector<std::uint8_t> broken;
  std::vector<Vec3> force;                  // on a this step [N] (on b: the opposite)
  // Derived by resolve(): the slots of a and b, and per slot the bonds where it is a,
  // [a_start[i], a_start[i+1]) of a_adj, and where it is b, likewise of b_adj, each in
  // ascending bond order (ascending partner id).
  std::vector<std::uint32_t> a, b;
  std::vector<std::uint32_t> a_start, a_adj, b_start, b_adj;

  std::size_t size() const { return a_id.size(); }
  // Appends a bond between the particles in slots i and j (order is restored by finalize()).
  void add(const ParticleStore& ps, std::uint32_t i, std::uint32_t j, double length, double k_normal, double k_shear,
           double tensile = 0, double shear_limit = 0);
  // Sorts by ids, removes duplicates and resolves; call after adding.
  void finalize(const ParticleStore& ps);
  // Slots and per-slot ranges from the ids (ps indexed). Throws InputError naming the id if
  // a bond refers to a particle that is not in the store.
  void resolve(const ParticleStore& ps);
  // Drops the bonds to particles that are not in the store (they were removed), then resolves.
  void drop_missing(const ParticleStore& ps);
};

struct MembraneFaces {
  std::vector<std::array<std::uint32_t, 3>> vertex_id;  // stable ids, counter-clockwise seen from outside
  std::vector<Vec3> force;                           // pressure force on each vertex this step [N]
  double pressure = 0;                               // cell pressure [Pa]
  // The rings closing the membrane at the bottom and top (stable ids, in order around), for
  // the enclosed volume.
  std::vector<std::uint32_t> bottom_ring_id, top_ring_id;
  // Derived by resolve(): the slots of the vertices and rings, and per slot its faces,
  // [start[i], start[i+1]) of faces_of (ascending face index).
  std::vector<std::array<std::uint32_t, 3>> vertex;
  std::vector<std::uint32_t> bottom_ring, top_ring;
  std::vector<std::uint32_t> start, faces_of;

  std::size_t size() const { return vertex_id.size(); }
  // Slots and ranges from the ids (ps indexed); force is sized to the faces (kept if it is).
  void resolve(const ParticleStore& ps);
  // Drops the faces with a vertex that is not in the store, and such vertices from the
  // rings, then resolves.
  void drop_missing(const ParticleStore& ps);
};

// A 2D flexible boundary (the crushable-polygon study's membrane, its eq 8): chains of bonded
// discs with a confining pressure on the segments between neighbouring centres. A chain runs
// with the specimen on its left (counter-clockwise about it); segment (x_k, x_k+1) of length L
// carries p L t along its inward normal (t the run's thickness), half on each of its discs, so
// an inner disc gets p t (x_k+1 - x_k-1) x z / 2 and an end disc its one segment's half. For
// touching discs of radius r (L = 2 r) that is eq 8, f = p r (n_1 + n_2) per unit thickness.
// A chain whose ends ride on walls (the platens) is loaded up to them: each end disc also
// carries p t end_reach along its segment's normal (end_reach the gap from its centre to the
// wall, the discs' radius). Recomputed every step from the current positions.
struct PressureChains {
  std::vector<std::uint32_t> id;        // stable ids of the discs, chain after chain
  std::vector<std::uint32_t> start{0};  // chain c is id[start[c] .. start[c+1])
  double pressure = 0;                  // [Pa]
  double end_reach = 0;                 // [m]
  // Derived by resolve(): the slots; and the pressure force on each listed disc this step [N].
  std::vector<std::uint32_t> slot;
  std::vector<Vec3> force;

  std::size_t chains() const { return start.size() - 1; }
  std::size_t size() const { return id.size(); }
  // Appends a chain (ids in order, at least 2).
  void add_chain(const std::vector<std::uint32_t>& ids);
  // Slots from the ids (ps indexed). Throws InputError for a disc listed twice or missing.
  void resolve(const ParticleStore& ps);
  // Drops the discs that are not in the store (their chain closes over the gap), then resolves.
  void drop_missing(const ParticleStore& ps);
};
void evaluate_chain_pressure(PressureChains& chains, const ParticleStore& ps, double thickness);
// The area of the loop through the chains' disc centres, chain after chain, each chain's end
// joined to the next one's start by a straight line (the platens) [m^2]; positive counter-clockwise.
double enclosed_area(const PressureChains& chains, const ParticleStore& ps);

// Bond forces of this step (dt advances the shear springs; 0 evaluates without advancing).
// Along the periodic axes of `cell` a bond joins the minimum images.
void evaluate_bonds(BondStore& bonds, const ParticleStore& ps, double dt, const PeriodicCell& cell = {});
// Pressure forces of this step on the faces' vertices.
void evaluate_pressure(MembraneFaces& faces, const ParticleStore& ps);
// Adds bond, face and chain forces to ps.force in the fixed order described above (a chain
// disc is listed once: its chain force comes last).
void add_forces(const BondStore& bonds, const MembraneFaces& faces, const PressureChains& chains, ParticleStore& ps);

// Volume enclosed by the faces and the two rings closed by flat fans about their centroids
// (the platens) [m^3]; the sphere centres are the surface. Positive for outward faces.
double enclosed_volume(const MembraneFaces& faces, const ParticleStore& ps);
// Total current area of the faces [m^2].
double total_face_area(const MembraneFaces& faces, const ParticleStore& ps);
// Whether x lies inside that closed surface (winding number).
bool inside_membrane(const MembraneFaces& faces, const ParticleStore& ps, const Vec3& x);

// The same inside test for many points: from each point a horizontal ray away from the
// vertical axis through `axis` crosses the closed surface an odd number of times if the point
// is inside. The triangles are binned by their angle about the axis and their height, so a
// query tests a few of them; those whose top view holds the axis (the caps) are tested by
// every query in their height range. build() once per configuration (it reuses its buffers).
class MembraneContainment {
 public:
  void build(const MembraneFaces& faces, const ParticleStore& ps, const Vec3& axis);
  bool inside(const Vec3& x) const;
  // Inside the lateral surface prolonged along the axis past the end rings (to the platens):
  // beyond the rings' heights a point is tested just within them. Grains between a ring's cap
  // and its platen are then inside; only those that passed through the membrane are not.
  bool inside_laterally(const Vec3& x) const;

 private:
  struct Triangle {
    Vec3 a, b, c;
    double z_lo, z_hi;
    bool around_axis;
  };
  std::vector<Triangle> tris_;
  std::vector<std::uint32_t> around_axis_;          // triangles whose top view holds the axis
  std::vector<std::uint32_t> bin_start_, bin_items_;  // CSR over (angle, height) bins
  std::vector<std::uint32_t> fill_;
  Vec3 axis_;
  int n_angle_ = 1, n_height_ = 1;
  double z0_ = 0, dz_ = 1;
  double ring_bottom_ = 0, ring_top_ = 0;  // the bottom ring's highest vertex, the top ring's lowest [m]
};

// Stability under the cell pressure (docs/models/membrane.md#stability). The pressure follows
// the faces as they turn and stretch, which acts in the sheet like a negative stiffness of
// about p x spacing: membranes with bonds softer than that blew up (grains pushed through
// the wrinkles), stiffer ones held, lattice and outer layer alike. The rule keeps a margin:
// k_n >= kMembraneStiffnessRule x p x spacing.
constexpr double kMembraneStiffnessRule = 1.25;
inline double membrane_bond_stiffness_needed(double pressure, double spacing) {
  return kMembraneStiffnessRule * std::fabs(pressure) * spacing;
}
struct MembraneStability {
  double pressure = 0;        // [Pa]
  double spacing = 0;         // mean rest length of the bonds between face vertices [m]
  double bond_stiffness = 0;  // smallest k_n of those bonds [N/m]
  double needed = 0;          // by the rule [N/m]
  bool stable() const { return bond_stiffness >= needed; }
};
MembraneStability membrane_stability(const BondStore& bonds, const MembraneFaces& faces, const ParticleStore& ps);

}  // namespace grainlab::bonds
