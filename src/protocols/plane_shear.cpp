#include "protocols/plane_shear.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"

namespace grainlab::protocols {

namespace {
constexpr std::uint8_t kStateTag = 0x5d, kStateVersion = 1;
const Vec3 kDown{0, 0, -1};  // the top wall's normal towards the grains

double section(const World& w) { return w.periodic.length(0) * w.periodic.length(1); }

// Mean z of a wall's beads [m] (in id order: the same bits for any storage order).
double wall_height(const World& w, std::uint32_t group) {
  const ParticleStore& ps = w.particles;
  double z = 0;
  std::size_t n = 0;
  for (std::uint32_t i : ps.by_id)
    if (ps.group[i] == group) { z += ps.pos[i].z; ++n; }
  return n ? z / double(n) : 0.0;
}

// sigma and tau from the walls' loads after the last step [Pa].
std::pair<double, double> stresses(const World& w, const PlaneShearState& st) {
  const double a = section(w);
  return {st.top_force.z / a, 0.5 * (st.bottom_force.x - st.top_force.x) / a};
}

// The walls' beads move as one: along x at +-speed/2, the top one also along z at vz.
void move_walls(World& w, const PlaneShearState& st, double speed, double vz) {
  ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.group[i] == st.top_group) ps.vel[i] = {0.5 * speed, 0, vz};
    else if (ps.group[i] == st.bottom_group) ps.vel[i] = {-0.5 * speed, 0, 0};
  }
}
}  // namespace

const char* stage_name(PlaneShearStage s) {
  switch (s) {
    case PlaneShearStage::Compress: return "compress";
    case PlaneShearStage::Shear: return "shear";
    case PlaneShearStage::Done: return "done";
  }
  return "?";
}

PlaneShearState start_plane_shear(const World& w, const PlaneShearDef& def) {
  if (!w.periodic.axis[0] || !w.periodic.axis[1] || w.periodic.axis[2])
    throw InputError("plane_shear: needs simulation.periodic = [\"x\", \"y\"] (the walls are layers across the periodic x-y box)");
  if (!(def.normal_stress > 0)) throw InputError("plane_shear: normal_stress must be > 0");
  PlaneShearState st;
  st.bottom_group = def.bottom_group;
  st.top_group = def.top_group;
  if (!(wall_height(w, st.top_group) > wall_height(w, st.bottom_group)))
    throw InputError("plane_shear: the top wall must lie above the bottom wall");
  return st;
}

void control_plane_shear(World& w, const PlaneShearDef& def, PlaneShearState& st) {
  // (the loads as measured after the last step; a restart measures them from its contacts)
  if (st.measured_step != w.step) after_plane_shear_step(w, st);
  if (st.stage == PlaneShearStage::Done) {
    move_walls(w, st, 0, 0);
    return;
  }
  const double vz = -servo_velocity(def.servo, def.normal_stress * section(w), st.top_load, w.dt);
  const double sigma = st.top_load.force / section(w);
  if (st.stage == PlaneShearStage::Compress) {
    st.window_sum += sigma;
    if (++st.window_steps >= def.settle_steps) {
      if (std::fabs(st.window_sum / double(st.window_steps) / def.normal_stress - 1) < def.tolerance) {
        st.stage = PlaneShearStage::Shear;
        if (def.wall_speed > 0) {
          st.speed = def.wall_speed;
        } else {
          const GrainScale g = free_grain_scale(w.particles);
          const double gap = wall_height(w, st.top_group) - wall_height(w, st.bottom_group);
          st.speed = def.inertial_number * gap / (g.x50 * std::sqrt(g.density / def.normal_stress));
        }
      }
      st.window_steps = 0;
      st.window_sum = 0;
    }
  }
  if (st.stage == PlaneShearStage::Shear) {
    if (st.strain >= def.target_strain) {
      st.stage = PlaneShearStage::Done;
      move_walls(w, st, 0, 0);
      return;
    }
    const double gap = wall_height(w, st.top_group) - wall_height(w, st.bottom_group);
    st.strain += st.speed * w.dt / gap;
    if (st.strain >= def.steady_strain) {
      const auto [sigma_now, tau_now] = stresses(w, st);
      st.steady_steps += 1;
      st.steady_sigma += sigma_now;
      st.steady_tau += tau_now;
    }
    move_walls(w, st, st.speed, vz);
    return;
  }
  move_walls(w, st, 0, vz);
}

void after_plane_shear_step(const World& w, PlaneShearState& st) {
  st.measured_step = w.step;
  st.top_load = group_load(w, st.top_group, kDown, &st.top_force);
  (void)group_load(w, st.bottom_group, {0, 0, 1}, &st.bottom_force);
}

PlaneShearMeasures measure_plane_shear(const World& w, const PlaneShearState& st) {
  PlaneShearMeasures m;
  const double a = section(w);
  std::tie(m.sigma, m.tau) = stresses(w, st);
  m.mu = m.sigma != 0 ? m.tau / m.sigma : 0.0;
  m.gap = wall_height(w, st.top_group) - wall_height(w, st.bottom_group);
  const ParticleStore& ps = w.particles;
  double solid = 0;
  for (std::uint32_t i : ps.by_id)
    if (ps.fixed[i] != kFixAll) solid += 4.0 / 3.0 * std::numbers::pi * std::pow(ps.radius[i], 3);
  m.solid_fraction = m.gap > 0 ? solid / (a * m.gap) : 0.0;
  return m;
}

double steady_friction(const PlaneShearState& st) { return st.steady_sigma != 0 ? st.steady_tau / st.steady_sigma : 0.0; }

std::string save_plane_shear(const PlaneShearState& st) {
  BinaryWriter w;
  w.pod(kStateTag);
  w.pod(kStateVersion);
  w.pod(st.stage);
  w.pod(st.bottom_group);
  w.pod(st.top_group);
  w.pod(st.window_steps);
  w.pod(st.window_sum);
  w.pod(st.speed);
  w.pod(st.strain);
  w.pod(st.steady_steps);
  w.pod(st.steady_sigma);
  w.pod(st.steady_tau);
  w.pod(st.measured_step);
  write_load(w, st.top_load);
  w.pod(st.top_load.damping);
  w.pod(st.top_force);
  w.pod(st.bottom_force);
  return std::move(w.buf);
}

PlaneShearState load_plane_shear(const std::string& bytes, const std::string& what) {
  BinaryReader r{bytes, 0, what};
  if (r.pod<std::uint8_t>() != kStateTag || r.pod<std::uint8_t>() != kStateVersion)
    throw InputError(what + ": not the state of a [plane_shear] test of this grainlab version; restart from the scenario");
  PlaneShearState st;
  st.stage = r.pod<PlaneShearStage>();
  if (std::uint8_t(st.stage) > std::uint8_t(PlaneShearStage::Done)) throw InputError(what + ": corrupt (stage)");
  st.bottom_group = r.pod<std::uint32_t>();
  st.top_group = r.pod<std::uint32_t>();
  st.window_steps = r.pod<std::uint64_t>();
  st.window_sum = r.pod<double>();
  st.speed = r.pod<double>();
  st.strain = r.pod<double>();
  st.steady_steps = r.pod<double>();
  st.steady_sigma = r.pod<double>();
  st.steady_tau = r.pod<double>();
  st.measured_step = r.pod<std::uint64_t>();
  st.top_load = read_load(r);
  st.top_load.damping = r.pod<double>();
  st.top_force = r.pod<Vec3>();
  st.bottom_force = r.pod<Vec3>();
  return st;
}

PlaneShearProtocol::PlaneShearProtocol(const World& w, const PlaneShearDef& def, const std::string& saved)
    : def_(def), st_(saved.empty() ? start_plane_shear(w, def) : load_plane_shear(saved, "checkpoint (plane_shear state)")) {}

std::vector<HistoryColumn> PlaneShearProtocol::history_columns() const {
  return {{"stage", "", "compress, shear or done"},
          {"shear_strain", "-", "gamma: the walls' relative displacement along x over the gap, integrated (V dt / H)"},
          {"normal_stress", "Pa", "sigma: the grains' push up on the top wall / (Lx Ly)"},
          {"shear_stress", "Pa", "tau: the grains' drag on the walls along their motion, the two walls' mean / (Lx Ly)"},
          {"mu_macro", "-", "tau / sigma"},
          {"mu_macro_steady", "-", "mean tau / mean sigma over the steps with gamma >= steady_strain (0 before)"},
          {"wall_gap", "m", "H: mean z of the top wall's beads - the bottom wall's"},
          {"solid_fraction", "-", "the free particles' volume / (Lx Ly H)"},
          {"wall_speed", "m/s", "V: the walls' relative speed along x"}};
}

std::string PlaneShearProtocol::history_values(const World& w) const {
  const PlaneShearMeasures m = measure_plane_shear(w, st_);
  const double v = st_.stage == PlaneShearStage::Shear ? st_.speed : 0.0;
  return fmt::format(",{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", stage_name(st_.stage), st_.strain,
                     m.sigma, m.tau, m.mu, steady_friction(st_), m.gap, m.solid_fraction, v);
}

Progress PlaneShearProtocol::progress(const World& w) const {
  (void)w;
  Progress p;
  p.stage = stage_name(st_.stage);
  if (st_.stage == PlaneShearStage::Compress) {
    p.measure = "normal stress [Pa]";
    p.value = st_.top_load.force / section(w);
    p.target = def_.normal_stress;
  } else {
    p.measure = "shear strain";
    p.value = st_.strain;
    p.target = def_.target_strain;
    p.fraction = std::clamp(p.value / p.target, 0.0, 1.0);
  }
  return p;
}

std::string PlaneShearProtocol::summary(const World& w) const {
  const PlaneShearMeasures m = measure_plane_shear(w, st_);
  const GrainScale g = free_grain_scale(w.particles);
  const double rate = m.gap > 0 ? st_.speed / m.gap : 0.0;
  return fmt::format("plane shear done at strain {:.4g}: steady mu_macro {:.4g} (from strain {:.4g}), normal stress {:.4g} Pa, "
                     "solid fraction {:.4g}, inertial number gamma' x50 sqrt(rho / sigma) = {:.3g}",
                     st_.strain, steady_friction(st_), def_.steady_strain, m.sigma, m.solid_fraction,
                     rate * g.x50 * std::sqrt(g.density / def_.normal_stress));
}

}  // namespace grainlab::protocols
