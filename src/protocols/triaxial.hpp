// Triaxial test control: a specimen between two plane platens, held first by a rigid
// cylindrical mould, then confined by a bonded-sphere membrane that carries the cell pressure,
// made by one of the PFC3D study's two methods: (a) built around the packed specimen, or (b)
// the specimen's outer layer turned into membrane; or by the mould itself, servo-controlled.
// Stages:
//   growth     - (start = "grown") the grains, placed at a fraction of their size, grow in
//               place to their full size in the mould, platens held (the top one retreats
//               only to keep sigma_axial <= p); then compaction;
//   compaction - in the mould, top platen servo-controlled to sigma_axial = p; ends when the
//               axial stress has been within `tolerance` of p for a while (and the porosity
//               is down to its target, if one is set); then the membrane is made and the
//               mould switched off;
//   isotropic - top platen servo-controlled to sigma_axial = p, membrane at p; ends when the
//               means of the measured axial and radial stresses over a window of
//               settle_steps steps are within `tolerance` of p and the volume changed by
//               less than `creep_tolerance` over it;
//   shear     - top platen driven down at the axial strain rate, membrane at p, to the target
//               axial strain (drained, constant cell pressure).
// Strains and stresses are positive in compression; a dilating specimen has a negative
// volumetric strain.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "boundaries/pivot.hpp"
#include "protocols/protocol.hpp"
#include "protocols/servo.hpp"
#include "scenarios/membrane.hpp"
#include "sim/world.hpp"

namespace grainlab::protocols {

struct TriaxialDef {
  std::uint32_t bottom_platen = 0, top_platen = 1;  // plane walls, normals towards the specimen
  std::uint32_t mould = 2;                          // cylinder wall, switched off when the membrane is built
  double cell_pressure = 1e5;                       // [Pa]
  double strain_rate = 0.01;                        // shear stage [1/s]
  double target_axial_strain = 0.1;                 // end of the shear stage [-]
  double frame_every_strain = 0.01;                 // shear stage: a frame at each multiple (0: off) [-]
  double tolerance = 0.02;                          // isotropic stage: |sigma / p - 1| [-]
  double creep_tolerance = 1e-4;                    // ... and |volume change| / volume over the window [-]
  double servo_factor = 0.2;                        // platen step as a share of the force error / wall stiffness
  double max_platen_speed = 0.1;                    // [m/s]
  // Membrane, method (a): spheres of this radius touching the mould from outside, `spheres` of
  // them. Method (b) (outer_layer): the spheres whose outer surface comes within
  // `layer_thickness` of the mould (0: their mean radius) become the membrane.
  bool outer_layer = false;
  double layer_thickness = 0;                       // [m]
  std::size_t membrane_spheres = 0;                 // 0: neighbours touching (spacing 2 r)
  double membrane_sphere_radius = 0;                // [m]; 0: 0.044 x the mould radius (LS-DEM)
  double membrane_density = 1000;                   // [kg/m^3]
  // Method (a): each membrane sphere moved inwards from the mould onto the specimen's spheres
  // (fit = "specimen"), so that it starts in their surface, not on the cylinder through the
  // outermost of them.
  bool membrane_fit_specimen = false;
  std::uint32_t membrane_material = 0;
  double bond_kn = 100, bond_ks = 100;              // [N/m]
  double bond_tensile_strength = 0, bond_shear_strength = 0;  // [N]; 0: unbreakable
  std::uint64_t settle_steps = 200;                 // steps in a row a stage must stay settled
  // Friction of the grains' materials during compaction (< 0: their own). A low value packs
  // the specimen densely; the materials' friction is restored when the membrane is built.
  double compaction_friction = -1;
  // Target porosity of the compaction stage (0: none). Each time the compaction settles looser
  // than this, the grains' friction during compaction (their own if compaction_friction < 0)
  // is cut to 0.8 of its value and compaction goes on; at zero friction it is an error.
  double target_porosity = 0;
  // From the isotropic stage on, the top platen may tilt freely about the ram tip, a pivot on
  // the axis `pivot_arm` above its face (0: the mould radius), with this moment of inertia
  // about the pivot (0: a steel disk of the mould's radius and the arm's thickness).
  bool platen_rotation = false;
  // Both platens move, each at half the closing speed (the PFC3D membrane study's loading),
  // instead of the top one alone.
  bool symmetric_loading = false;
  // Confinement after compaction: the bonded membrane (method (a)), or the rigid mould itself
  // with its radius servo-controlled to sigma_radial = p (for comparison with rigid-wall codes).
  bool rigid_confinement = false;
  double pivot_arm = 0;       // [m]
  double platen_inertia = 0;  // [kg m^2]
  // The membrane's end rows: free to move radially (their height follows the platen), or
  // fixed to their platens (every velocity component and the spin follow the platen's rigid
  // motion), as the LS-DEM study fixes them to represent the membrane's grip.
  bool end_rows_fixed = false;
  // Start from the specimen as given (grains placed as a scan's avatars are), without
  // compaction: at the first step the platens are moved to touch its ends, the membrane is
  // fitted around it (the mould's radius set to the specimen's outer radius) and the
  // isotropic stage begins.
  bool given_specimen = false;
  // Grow the specimen in place (start = "grown"): its grains were placed at growth_from of
  // their size and grow to it in equal increments every kGrowthEvery steps, growth_steps steps
  // in all if nothing holds them back, in the mould between held platens (the top platen is
  // first moved to where the full-size grains fill the mould at target_porosity, if one is
  // set). While the mean stress of the grains' contacts exceeds the cell pressure the growth
  // waits (and while sigma_axial does, the top platen retreats): a packing that jams before
  // full size goes on growing at the pace it can relax.
  // A dense packing needs no platen travel from a loose pour, only local moves.
  // full_templates are the level-set templates at full size (the world's are scaled copies
  // while growing).
  bool grown_specimen = false;
  double growth_from = 0.6;                         // [-], (0, 1]
  std::uint64_t growth_steps = 10000;
  std::vector<shapes::LevelSetShape> full_templates;
};
// Growth increments come every this many steps (each rebuilds the neighbour lists).
inline constexpr std::uint64_t kGrowthEvery = 20;
// The world's templates as full_templates scaled by `scale` (1: the full-size ones).
void set_grown_templates(World& w, const TriaxialDef& def, double scale);

enum class TriaxialStage : std::uint8_t { Growth, Compaction, Isotropic, Shear, Done };
const char* stage_name(TriaxialStage s);

// What history.csv reports, from the current state.
struct TriaxialMeasures {
  double height = 0;             // platen gap [m]
  double volume = 0;             // specimen volume inside the membrane [m^3]
  double axial_strain = 0, volumetric_strain = 0;  // since the start of shearing [-]
  double sigma_axial = 0, sigma_radial = 0;         // [Pa], compression positive
  double q = 0, p = 0, stress_ratio = 0;
  double stress_ratio_cell = 0;  // sigma_axial / the cell pressure (the LS-DEM study's sigma_1 / sigma_3) [-]
  double porosity = 0;           // 1 - solid volume / volume [-]
};

struct TriaxialState {
  TriaxialStage stage = TriaxialStage::Compaction;
  scenarios::Membrane membrane;
  double height0 = 0, volume0 = 0;  // at the start of the shear stage (strain references) [m], [m^3]
  // Compaction: consecutive steps within tolerance; isotropic: steps into the current window.
  std::uint64_t settled_checks = 0;
  double window_volume = 0;                      // volume when the window began [m^3]
  double window_axial = 0, window_radial = 0;    // sums of sigma over the window [Pa]
  double compaction_friction = -1;  // the grains' friction while compacting (< 0: their own)
  double solid_volume = 0;          // of the specimen's grains (not the membrane's) [m^3]
  // Not saved in checkpoints: the materials' own frictions while compaction_friction is in
  // force (a restart rebuilds the world from the scenario and applies it again).
  std::vector<double> own_friction;
  PivotedWall pivot;                // the top platen's ram tip (platen_rotation)
  Vec3 top_start;                   // the top platen's point when the test started (lateral travel) [m]
  double growth_scale = 1;          // start = "grown": the grains' size as a share of their own [-]
  // What the growth does at the next increment, judged after the step that precedes it from
  // the contact forces of that step (they are not in checkpoints: judged before a restart, the
  // verdict is).
  enum class GrowthNext : std::uint8_t { None, Grow, Rest, Relaxed };
  GrowthNext growth_next = GrowthNext::None;
  // The boundary loads (and, while isotropic, the measures) of the contact forces after step
  // measured_step in stage measured_stage, for the control before the next step: contact
  // forces are not in checkpoints, these are, so a restart controls as the run did.
  std::uint64_t measured_step = ~std::uint64_t(0);
  TriaxialStage measured_stage = TriaxialStage::Done;
  BoundaryLoad top_load, mould_load;
  TriaxialMeasures measures;
};

// Checks the walls and starts the first stage (growth or compaction).
TriaxialState start_triaxial(const World& w, const TriaxialDef& def);
// Builds the membrane around the specimen (at the mould, from platen to platen), switches
// the mould off and starts the isotropic stage (called by control_triaxial after compaction).
void build_triaxial_membrane(World& w, const TriaxialDef& def, TriaxialState& st);
// The sphere spacing the membrane will have, before it is built [m]: method (a) from its
// lattice on the mould over the height of the specimen compacted to target_porosity (0.4 if
// none is set), method (b) the mean diameter of the spheres; 0 if it cannot be told.
double estimated_membrane_spacing(const World& w, const TriaxialDef& def);
// The membrane rule (bonds::membrane_stability) as a message, empty if it holds: an error
// when the bonds are softer than p x spacing (such membranes blew up), else a warning.
struct MembraneVerdict {
  bool error = false;
  std::string message;
};
MembraneVerdict judge_membrane(const bonds::MembraneStability& s, bool estimated);
// Before each step: the stage's platen velocity (servo or strain rate), the membrane's end
// rows moving with their platens, the cell pressure; stage changes.
void control_triaxial(World& w, const TriaxialDef& def, TriaxialState& st);
// After each step: the measures the next control needs that come from the step's contact
// forces (the growth's verdict every kGrowthEvery steps).
void after_triaxial_step(const World& w, const TriaxialDef& def, TriaxialState& st);
TriaxialMeasures measure_triaxial(const World& w, const TriaxialDef& def, const TriaxialState& st);
// Axial strain of the shear stage from the platen gap alone (cheap; 0 before shearing).
double shear_axial_strain(const World& w, const TriaxialDef& def, const TriaxialState& st);

// The state as bytes for checkpoints, and back (throws InputError naming `what` if corrupt).
std::string save_triaxial(const TriaxialState& st);
TriaxialState load_triaxial(const std::string& bytes, const std::string& what);

// Inertial number I = (strain rate) d sqrt(rho / p) of the shear stage, with d the mean grain
// diameter and rho their density (0 outside the shear stage).
double inertial_number(const World& w, const TriaxialDef& def, const TriaxialState& st, double mean_stress);

// The specimen's grains (free particles outside the membrane's group, clumps) whose centre
// lies outside the membrane's lateral surface, prolonged past its end rings to the platens
// (they passed through it; 0 without a membrane); `scratch` is reused.
std::size_t grains_outside_membrane(const World& w, const TriaxialDef& def, const TriaxialState& st,
                                    bonds::MembraneContainment& scratch);

// The triaxial test as a Protocol for the run loop: the functions above, its history columns
// (stage, strains, stresses, platen tilt and travel, inertial number, porosity, grains outside
// the membrane), frames at
// each `frame_every_strain` of axial strain while shearing, and progress in axial strain.
class TriaxialProtocol final : public Protocol {
 public:
  // A test from its start (`saved` empty), or resumed from a checkpoint's state bytes.
  TriaxialProtocol(const World& w, const TriaxialDef& def, const std::string& saved = {});
  const char* name() const override { return "triaxial"; }
  void before_step(World& w) override { control_triaxial(w, def_, st_); }
  void after_step(World& w) override { after_triaxial_step(w, def_, st_); }
  void bodies_changed(World& w) override;
  bool done() const override { return st_.stage == TriaxialStage::Done; }
  std::string stage() const override { return stage_name(st_.stage); }
  std::vector<HistoryColumn> history_columns() const override;
  std::string history_values(const World& w) const override;
  bool wants_frame(const World& w, bool last) override;
  Progress progress(const World& w) const override;
  std::string save() const override { return save_triaxial(st_); }
  std::string summary(const World& w) const override;
  void finish(const std::string& out_dir, bool completed) const override;

  const TriaxialDef& def() const { return def_; }
  const TriaxialState& state() const { return st_; }

 private:
  TriaxialDef def_;
  TriaxialState st_;
  double last_strain_slot_;    // the frame rule's last multiple of frame_every_strain
  mutable bonds::MembraneContainment containment_;  // grains_outside's scratch
  TriaxialStage framed_stage_;
};

}  // namespace grainlab::protocols
