// Biaxial test control (2D): a specimen between two plane platens (bottom and top, normals
// +-y), first held laterally by two rigid side walls (normals +-x), then by a flexible boundary
// of bonded discs carrying the confining pressure (the crushable-polygon study, §3, eq 8).
// Stages:
//   (growth and compression at compaction_friction, if given: a dense specimen; the
//   materials' own friction is back from the flexible boundary on)
//   growth        - (growth_from < 1) the grains, placed at growth_from of their size (a loose
//                   random placement cannot hold them at full size), grow in place to it in
//                   equal increments every kBiaxialGrowthEvery steps, brought to rest after
//                   each, while the mean stress of their contacts is below p and their largest
//                   overlap below kGrowthOverlap of the smaller radius (the walls only
//                   retreat, to keep their stress at most p); then compression;
//   compression   - all four walls servo-controlled to the confining pressure p; ends when
//                   the means of the four wall stresses over a window of settle_steps steps
//                   are within `tolerance` of p (a few rigid grains on a wall make each
//                   step's stress jump); then the flexible boundary is built along each side wall
//                   (a chain of bonded discs just outside it, from platen to platen, its end
//                   discs riding on the platens vertically and free horizontally; the discs
//                   touch each other and the grains) and the side walls are switched off;
//   recompression - platens servo-controlled to sigma_axial = p, the chains at p; ends when
//                   the means of sigma_axial and of the lateral stress the grains put on the
//                   chains over a window of settle_steps steps are within `tolerance` of p;
//   shear         - both platens driven towards each other at platen_speed, the chains at p,
//                   to the target axial strain. Grains break ([breakage]) in this stage only:
//                   the specimen is prepared unbreakable, so that the study's ensembles, which
//                   differ in the strengths' random draw, share one prepared specimen.
// Strains and stresses are positive in compression (a dilating specimen has a negative
// volumetric strain); forces are per the run's thickness t.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "protocols/protocol.hpp"
#include "protocols/servo.hpp"
#include "sim/world.hpp"

namespace grainlab::protocols {

struct BiaxialDef {
  std::uint32_t left = 0, right = 1, bottom = 2, top = 3;  // plane walls, normals into the specimen
  double confining_pressure = 1e6;   // p [Pa]
  double platen_speed = 0.05;        // shear stage: each platen [m/s]
  double target_axial_strain = 0.2;  // end of the shear stage [-]
  double frame_every_strain = 0.01;  // shear stage: a frame at each multiple (0: off) [-]
  double tolerance = 0.02;           // |sigma / p - 1| that counts as reached [-]
  std::uint64_t settle_steps = 200;  // the window over which the stresses' means must be within tolerance
  double servo_factor = 0.2;         // wall step as a share of the force error / wall stiffness
  double max_wall_speed = 0.1;       // [m/s]
  // The flexible boundary: discs of this radius (0: a sixth of the smallest grain's
  // area-equivalent diameter, i.e. discs of a third of its diameter, as the study), of this
  // material and density, bonded to their neighbours by unbreakable bonds of these stiffnesses
  // (0: the normal and tangential stiffness of a contact between two of the discs, as PFC's
  // contact bond, whose springs are the contact's, acting in tension too).
  double membrane_radius = 0;        // [m]
  std::uint32_t membrane_material = 0;
  double membrane_density = 1000;    // [kg/m^3]
  double bond_kn = 0, bond_ks = 0;   // [N/m]
  // Growth: placed at this share of their size (1: no growth), grown over growth_steps steps
  // if nothing holds them back.
  double growth_from = 1;
  std::uint64_t growth_steps = 20000;
  // The friction of every material but the boundary's while growing and compressing (< 0: their
  // own); their own comes back when the flexible boundary is built (protocols/friction.hpp).
  double compaction_friction = -1;
  bool breakable = false;            // [breakage] is on: grains break while shearing
  // End the test where shearing begins: its last checkpoint is the prepared specimen, which
  // the members of an ensemble restart from (with prepare_only = false).
  bool prepare_only = false;
};
inline constexpr std::uint64_t kBiaxialGrowthEvery = 20;
inline constexpr double kGrowthOverlap = 0.05;

enum class BiaxialStage : std::uint8_t { Growth, Compression, Recompression, Shear, Done };
const char* stage_name(BiaxialStage s);

// What history.csv reports, from the current state.
struct BiaxialMeasures {
  double height = 0;             // platen gap [m]
  double width = 0;              // area / height [m]
  double area = 0;               // inside the side walls, or inside the chains and the platens (the loop through the chains' centres offset inwards by their radius, and the strips between their end discs and the platens) [m^2]
  double axial_strain = 0, volumetric_strain = 0;  // since the start of shearing [-]
  double sigma_axial = 0;        // mean of the platens' forces / (width t) [Pa]
  double sigma_lateral = 0;      // mean of the side walls' forces, or of the grains' pushes on the chains, / (height t) [Pa]
  double q = 0;                  // sigma_axial - sigma_lateral [Pa]
};

struct BiaxialState {
  BiaxialStage stage = BiaxialStage::Compression;
  std::uint64_t window_steps = 0;     // into the current window
  std::array<double, 4> window_sum{}; // of the stresses over it: walls left, right, bottom, top (recompression: axial, lateral) [Pa]
  double height0 = 0, area0 = 0;      // at the start of shearing [m], [m^2]
  double growth_scale = 1;            // the grains' size as a share of their own [-]
  double interior_stress = 0;         // growth: the contacts' mean stress after the last step [Pa]
  double largest_overlap = 0;         // ... and their largest overlap / smaller radius [-]
  double membrane_radius = 0;         // of the chains' discs once built (0: not yet) [m]
  std::vector<std::uint32_t> bottom_ends, top_ends;  // ids of the chains' end discs on each platen
  // The loads of the contact forces after step measured_step (contact forces are not in
  // checkpoints, these are: a restart controls as the run did): the four walls', then the
  // grains' outward pushes on the two chains (right, left).
  std::uint64_t measured_step = ~std::uint64_t(0);
  std::array<BoundaryLoad, 4> wall_load{};
  std::array<double, 2> chain_load{};  // [N]
  double frame_slot = -1;              // shear: the last multiple of frame_every_strain a frame was written at
  std::vector<std::uint8_t> is_chain;  // scratch (not saved): per slot, a chain's disc
  std::vector<double> grain_size, grain_mass;  // scratch (not saved): the history's size distribution
  std::vector<double> own_friction;    // (not saved) the materials' own, while compaction_friction is on
};

// The flexible boundary's discs as they will be built: their radius (membrane_radius, or a
// sixth of the smallest grain's area-equivalent diameter at full size; 0 if there is no grain) and the
// stability limit of velocity Verlet for one of them, 2 sqrt(m / k) with k the stiffness of its
// two bonds, of its contacts with its two neighbours and of two contacts with grains [s]. The run's dt must stay below kBoundaryStepShare of it (checked
// before the run and when the boundary is built).
struct BoundaryStep {
  double radius = 0, mass = 0, stiffness = 0, critical = 0;
  std::string message;  // empty if dt is fine, else what to change
};
inline constexpr double kBoundaryStepShare = 0.3;
// grain_scale: the grains' size now as a share of their own (growth_from before a growth).
BoundaryStep boundary_time_step(const World& w, const BiaxialDef& def, double grain_scale = 1);

// The mean stress of the contacts between bodies over an area A (a growth's measure):
// tr(sigma) / 2 = sum f . (X_a - X_b) / (2 A t), Love-Weber over the contact pairs with X a
// body's centroid (a clump's, not its member's: the branch vector joins the bodies) [Pa].
double contact_mean_stress(const World& w, double area);

// Checks the walls (four planes facing in along +-x and +-y, p > 0) and starts the test.
BiaxialState start_biaxial(const World& w, const BiaxialDef& def);
// Builds the two chains along the side walls, switches those off; starts recompression.
void build_flexible_boundary(World& w, const BiaxialDef& def, BiaxialState& st);
// Before each step: the walls' velocities (servo or the shear speed), the chains' pressure,
// the end discs riding on the platens; stage changes.
void control_biaxial(World& w, const BiaxialDef& def, BiaxialState& st);
// After each step: the loads the next control needs.
void after_biaxial_step(const World& w, const BiaxialDef& def, BiaxialState& st);
BiaxialMeasures measure_biaxial(const World& w, const BiaxialDef& def, BiaxialState& st);

std::string save_biaxial(const BiaxialState& st);
BiaxialState load_biaxial(const std::string& bytes, const std::string& what);

class BiaxialProtocol final : public Protocol {
 public:
  BiaxialProtocol(const World& w, const BiaxialDef& def, const std::string& saved = {});
  const char* name() const override { return "biaxial"; }
  void before_step(World& w) override { control_biaxial(w, def_, st_); }
  void after_step(World& w) override { after_biaxial_step(w, def_, st_); }
  bool done() const override {
    return st_.stage == BiaxialStage::Done || (def_.prepare_only && st_.stage == BiaxialStage::Shear);
  }
  std::string stage() const override { return stage_name(st_.stage); }
  std::vector<HistoryColumn> history_columns() const override;
  std::string history_values(const World& w) const override;
  bool wants_frame(const World& w, bool last) override;
  Progress progress(const World& w) const override;
  std::string save() const override { return save_biaxial(st_); }
  std::string summary(const World& w) const override;

  const BiaxialState& state() const { return st_; }

 private:
  BiaxialDef def_;
  mutable BiaxialState st_;  // (measures reuse its scratch)
};

}  // namespace grainlab::protocols
