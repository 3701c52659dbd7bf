// Plane shear between two rough walls under constant normal stress, periodic along x and y
// (the micro-shear-tester study's calibration, § 2.4.2, after da Cruz et al. 2005): each wall
// is a layer of held beads (scenarios/rough_wall.hpp, contact groups of their own), the
// bottom one at z = bottom, the top one above. Stages:
//   compress - the top wall servo-controlled along z to the normal stress sigma on the cell's
//              section A = Lx Ly; ends when the mean of sigma over a window of settle_steps
//              steps is within `tolerance` of the target;
//   shear    - the walls move along x at +-V/2 (the top one +x) and the top one keeps the
//              load; V from wall_speed, or from the inertial number I = gamma' x50 sqrt(rho/sigma)
//              with gamma' = V / H at the start of shearing; to target_strain of
//              gamma = integral of V / H dt;
//   done.
// sigma and tau are the grains' push on the walls (the mean of the two walls' for tau);
// mu_macro = tau / sigma, and its steady value the ratio of their means over the steps with
// gamma >= steady_strain. Beads held: their forces are the walls' loads.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "protocols/grain_scale.hpp"
#include "protocols/protocol.hpp"
#include "protocols/servo.hpp"
#include "sim/world.hpp"

namespace grainlab::protocols {

struct PlaneShearDef {
  std::uint32_t bottom_group = 0, top_group = 0;  // the walls' contact groups (a new run's; a restart's come from its state)
  double normal_stress = 0;     // sigma [Pa]
  double wall_speed = 0;        // V, the walls' relative speed [m/s] (0: from inertial_number)
  double inertial_number = 0;   // I [-]
  double target_strain = 0;     // gamma that ends shearing [-]
  double steady_strain = 0;     // mu_macro is averaged from this gamma on [-]
  double tolerance = 0.02;      // |sigma / target - 1| that counts as reached [-]
  std::uint64_t settle_steps = 2000;
  Servo servo{0.05, 0.01, true};  // of the top wall (gain, max speed [m/s], its contacts' dashpots count)
};

enum class PlaneShearStage : std::uint8_t { Compress, Shear, Done };
const char* stage_name(PlaneShearStage s);

struct PlaneShearState {
  PlaneShearStage stage = PlaneShearStage::Compress;
  std::uint32_t bottom_group = 0, top_group = 0;
  std::uint64_t window_steps = 0;
  double window_sum = 0;       // of sigma over the window [Pa]
  double speed = 0;            // V, fixed when shearing begins [m/s]
  double strain = 0;           // gamma [-]
  double steady_steps = 0;     // steps counted in the steady means
  double steady_sigma = 0, steady_tau = 0;  // their sums [Pa]
  // The walls' loads after step measured_step (contact forces are not in checkpoints).
  std::uint64_t measured_step = ~std::uint64_t(0);
  BoundaryLoad top_load;       // along -z (the grains' push up on the top wall, its stiffness and dashpots)
  Vec3 top_force, bottom_force;  // the grains' forces on the walls [N]
};

struct PlaneShearMeasures {
  double sigma = 0;            // top wall's push up / A [Pa]
  double tau = 0;              // (-F_x top + F_x bottom) / (2 A) [Pa]
  double mu = 0;               // tau / sigma [-]
  double gap = 0;              // H: mean z of the top wall's beads - the bottom wall's [m]
  double solid_fraction = 0;   // the free particles' volume / (A H) [-]
};

PlaneShearState start_plane_shear(const World& w, const PlaneShearDef& def);
void control_plane_shear(World& w, const PlaneShearDef& def, PlaneShearState& st);
void after_plane_shear_step(const World& w, PlaneShearState& st);
PlaneShearMeasures measure_plane_shear(const World& w, const PlaneShearState& st);
// The steady-state mu_macro so far (0 before any step counts).
double steady_friction(const PlaneShearState& st);
std::string save_plane_shear(const PlaneShearState& st);
PlaneShearState load_plane_shear(const std::string& bytes, const std::string& what);

class PlaneShearProtocol final : public Protocol {
 public:
  PlaneShearProtocol(const World& w, const PlaneShearDef& def, const std::string& saved = {});
  const char* name() const override { return "plane_shear"; }
  void before_step(World& w) override { control_plane_shear(w, def_, st_); }
  void after_step(World& w) override { after_plane_shear_step(w, st_); }
  bool done() const override { return st_.stage == PlaneShearStage::Done; }
  std::string stage() const override { return stage_name(st_.stage); }
  std::vector<HistoryColumn> history_columns() const override;
  std::string history_values(const World& w) const override;
  bool wants_frame(const World& /*w*/, bool /*last*/) override { return false; }
  Progress progress(const World& w) const override;
  std::string save() const override { return save_plane_shear(st_); }
  std::string summary(const World& w) const override;

  const PlaneShearState& state() const { return st_; }

 private:
  PlaneShearDef def_;
  PlaneShearState st_;
};

}  // namespace grainlab::protocols
