// The torsional (vane) shear cell under constant normal load (the micro-shear-tester study,
// § 2.4.3): a cylinder about z, closed below and above by two vane pistons (a rod with a star
// of radial blades on its face, docs/models/mesh_walls.md), built by the [shear_cell] table
// (walls "cylinder", "lower_piston", "upper_piston"). Stages:
//   relax    - (relax_damping > 0) a viscous background friction F = -c m v on every body
//              while the largest overlap exceeds relax_overlap of the smaller radius; then
//              the scenario's own viscous damping is back;
//   compress - the lower piston servo-controlled (vertically) to the normal stress sigma on
//              the cell's section pi R^2; ends when the mean of sigma over a window of
//              settle_steps steps is within `tolerance` of the target;
//   shear    - the upper piston and the cylinder turn about the axis at angular_velocity
//              (the lower piston keeps the load), to target_angle;
//   done.
// The shear angle omega t (since shearing began) is the test's progress. Angles in the
// history and the keys are in degrees; z is the cell's axis, up.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "protocols/protocol.hpp"
#include "protocols/servo.hpp"
#include "sim/world.hpp"

namespace grainlab::protocols {

struct ShearCellDef {
  std::uint32_t cylinder = 0, lower = 1, upper = 2;  // wall indices (built by the scenario)
  double radius = 0;              // R, the cylinder's [m]
  double piston_radius = 0;       // R - gap [m]
  double lower_face = 0;          // z of the lower piston's face at the start [m]
  double upper_face = 0;          // z of the upper piston's face [m]
  double vane_height = 0;         // [m]
  double star_area = 0;           // a piston's blades' cross-section [m^2]
  double normal_stress = 500;     // sigma on the lower piston [Pa]
  double angular_velocity = 0;    // omega of the upper piston and the cylinder, about +z [rad/s]
  double quasi_static_number = 0; // or omega from omega sqrt(rho x50^2 / sigma) (when angular_velocity is 0) [-]
  double target_angle = 39.5;     // end of shearing [deg]
  double frame_every_angle = 1;   // shear stage: a frame at each multiple (0: off) [deg]
  double relax_damping = 0;       // c of the relaxation [1/s] (0: no relaxation stage)
  double relax_overlap = 0.01;    // largest overlap / smaller radius that ends it [-]
  double scenario_damping = 0;    // simulation.viscous_damping, restored after relaxing [1/s]
  double tolerance = 0.02;        // |sigma / target - 1| that counts as reached [-]
  std::uint64_t settle_steps = 2000;
  Servo servo{0.05, 0.01, true};  // of the lower piston (gain, max speed [m/s], its contacts' dashpots count)
};

enum class ShearCellStage : std::uint8_t { Relax, Compress, Shear, Done };
const char* stage_name(ShearCellStage s);

struct ShearCellState {
  ShearCellStage stage = ShearCellStage::Relax;
  std::uint64_t window_steps = 0;
  double window_sum = 0;          // of sigma over the window [Pa]
  double shear_start = 0;         // time shearing began [s]
  double omega = 0;               // the shear's angular velocity, fixed when it begins [rad/s]
  double frame_slot = -1;         // the last multiple of frame_every_angle a frame was written at
  // The lower piston's load after step measured_step (contact forces are not in checkpoints).
  std::uint64_t measured_step = ~std::uint64_t(0);
  BoundaryLoad lower_load;
};

struct ShearCellMeasures {
  double angle = 0;               // omega (t - shear start) [deg]
  double sigma = 0;               // lower piston's push along +z / (pi R^2) [Pa]
  double gap = 0;                 // upper face - lower face [m]
  double solid_fraction = 0;      // particles' volume with centres between the faces / the chamber's [-]
  std::size_t inside = 0;         // particles with centres between the faces
};

// sqrt(rho x50^2 / sigma) [s], x50 the median of the particles' diameters by volume and rho
// their mean density: omega times it is the shear's quasi-static number (the study's
// criterion, ~1e-4).
double shear_cell_time_scale(const World& w, const ShearCellDef& def);

ShearCellState start_shear_cell(const World& w, const ShearCellDef& def);
void control_shear_cell(World& w, const ShearCellDef& def, ShearCellState& st);
void after_shear_cell_step(const World& w, const ShearCellDef& def, ShearCellState& st);
ShearCellMeasures measure_shear_cell(const World& w, const ShearCellDef& def, const ShearCellState& st);
std::string save_shear_cell(const ShearCellState& st);
ShearCellState load_shear_cell(const std::string& bytes, const std::string& what);

class ShearCellProtocol final : public Protocol {
 public:
  ShearCellProtocol(const World& w, const ShearCellDef& def, const std::string& saved = {});
  const char* name() const override { return "shear_cell"; }
  void before_step(World& w) override { control_shear_cell(w, def_, st_); }
  void after_step(World& w) override { after_shear_cell_step(w, def_, st_); }
  bool done() const override { return st_.stage == ShearCellStage::Done; }
  std::string stage() const override { return stage_name(st_.stage); }
  std::vector<HistoryColumn> history_columns() const override;
  std::string history_values(const World& w) const override;
  bool wants_frame(const World& w, bool last) override;
  Progress progress(const World& w) const override;
  std::string save() const override { return save_shear_cell(st_); }
  std::string summary(const World& w) const override;

  const ShearCellState& state() const { return st_; }

 private:
  ShearCellDef def_;
  ShearCellState st_;
};

}  // namespace grainlab::protocols
