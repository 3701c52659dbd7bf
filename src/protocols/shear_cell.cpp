#include "protocols/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "protocols/grain_scale.hpp"
#include "sim/step.hpp"

namespace grainlab::protocols {

namespace {
constexpr std::uint8_t kStateTag = 0x5c, kStateVersion = 1;
constexpr double kDeg = std::numbers::pi / 180.0;

double section(const ShearCellDef& def) { return std::numbers::pi * def.radius * def.radius; }
double lower_face(const World& w, const ShearCellDef& def) { return w.walls[def.lower].point.z; }
double upper_face(const World& w, const ShearCellDef& def) { return w.walls[def.upper].point.z; }

void turn(World& w, const ShearCellDef& def, double omega) {
  for (std::uint32_t k : {def.upper, def.cylinder}) w.walls[k].angular_velocity = {0, 0, omega};
}
}  // namespace

const char* stage_name(ShearCellStage s) {
  switch (s) {
    case ShearCellStage::Relax: return "relax";
    case ShearCellStage::Compress: return "compress";
    case ShearCellStage::Shear: return "shear";
    case ShearCellStage::Done: return "done";
  }
  return "?";
}

double shear_cell_time_scale(const World& w, const ShearCellDef& def) {
  const GrainScale g = free_grain_scale(w.particles);
  return g.x50 > 0 ? std::sqrt(g.density * g.x50 * g.x50 / def.normal_stress) : 0.0;
}

ShearCellState start_shear_cell(const World& w, const ShearCellDef& def) {
  if (!(def.normal_stress > 0)) throw InputError("shear_cell: normal_stress must be > 0");
  if (!(upper_face(w, def) - lower_face(w, def) > 2 * def.vane_height))
    throw InputError(fmt::format("shear_cell: the pistons' faces ({} m and {} m) leave no room between their vanes ({} m high)",
                                 lower_face(w, def), upper_face(w, def), def.vane_height));
  ShearCellState st;
  st.stage = def.relax_damping > 0 ? ShearCellStage::Relax : ShearCellStage::Compress;
  return st;
}

void control_shear_cell(World& w, const ShearCellDef& def, ShearCellState& st) {
  // (the loads as measured after the last step; a restart measures them from its contacts)
  if (st.measured_step != w.step) after_shear_cell_step(w, def, st);
  Wall& lower = w.walls[def.lower];
  if (st.stage == ShearCellStage::Relax) {
    w.integration.viscous_damping = def.relax_damping;
    lower.velocity = {};
    if (st.window_steps > 0 && worst_overlap(w).ratio < def.relax_overlap) {
      w.integration.viscous_damping = def.scenario_damping;
      st.stage = ShearCellStage::Compress;
      st.window_steps = 0;
      st.window_sum = 0;
    } else {
      ++st.window_steps;
      return;
    }
  }
  if (st.stage == ShearCellStage::Done) {
    lower.velocity = {};
    turn(w, def, 0);
    return;
  }
  lower.velocity = {0, 0, servo_velocity(def.servo, def.normal_stress * section(def), st.lower_load, w.dt)};
  const double sigma = st.lower_load.force / section(def);
  if (st.stage == ShearCellStage::Compress) {
    turn(w, def, 0);
    st.window_sum += sigma;
    if (++st.window_steps >= def.settle_steps) {
      if (std::fabs(st.window_sum / double(st.window_steps) / def.normal_stress - 1) < def.tolerance) {
        st.stage = ShearCellStage::Shear;
        st.shear_start = w.time;
        st.omega = def.angular_velocity > 0 ? def.angular_velocity : def.quasi_static_number / shear_cell_time_scale(w, def);
        st.frame_slot = -1;
      }
      st.window_steps = 0;
      st.window_sum = 0;
    }
  }
  if (st.stage == ShearCellStage::Shear) {
    if (st.omega * (w.time - st.shear_start) >= def.target_angle * kDeg) {
      st.stage = ShearCellStage::Done;
      lower.velocity = {};
      turn(w, def, 0);
    } else {
      turn(w, def, st.omega);
    }
  }
}

void after_shear_cell_step(const World& w, const ShearCellDef& def, ShearCellState& st) {
  st.measured_step = w.step;
  st.lower_load = plane_load(w, def.lower);
}

ShearCellMeasures measure_shear_cell(const World& w, const ShearCellDef& def, const ShearCellState& st) {
  ShearCellMeasures m;
  if (st.stage == ShearCellStage::Shear || st.stage == ShearCellStage::Done)
    m.angle = std::min(st.omega * (w.time - st.shear_start), def.target_angle * kDeg) / kDeg;
  m.sigma = plane_load(w, def.lower).force / section(def);
  const double lo = lower_face(w, def), hi = upper_face(w, def);
  m.gap = hi - lo;
  const ParticleStore& ps = w.particles;
  double solid = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.pos[i].z > lo && ps.pos[i].z < hi) {
      solid += 4.0 / 3.0 * std::numbers::pi * std::pow(ps.radius[i], 3);
      ++m.inside;
    }
  const double chamber = section(def) * m.gap - 2 * def.star_area * def.vane_height;
  m.solid_fraction = chamber > 0 ? solid / chamber : 0;
  return m;
}

std::string save_shear_cell(const ShearCellState& st) {
  BinaryWriter w;
  w.pod(kStateTag);
  w.pod(kStateVersion);
  w.pod(st.stage);
  w.pod(st.window_steps);
  w.pod(st.window_sum);
  w.pod(st.shear_start);
  w.pod(st.omega);
  w.pod(st.frame_slot);
  w.pod(st.measured_step);
  write_load(w, st.lower_load);
  w.pod(st.lower_load.damping);  // (its servo counts the dashpots)
  return std::move(w.buf);
}

ShearCellState load_shear_cell(const std::string& bytes, const std::string& what) {
  BinaryReader r{bytes, 0, what};
  if (r.pod<std::uint8_t>() != kStateTag || r.pod<std::uint8_t>() != kStateVersion)
    throw InputError(what + ": not the state of a [shear_cell] test of this grainlab version; restart from the scenario");
  ShearCellState st;
  st.stage = r.pod<ShearCellStage>();
  if (std::uint8_t(st.stage) > std::uint8_t(ShearCellStage::Done)) throw InputError(what + ": corrupt (stage)");
  st.window_steps = r.pod<std::uint64_t>();
  st.window_sum = r.pod<double>();
  st.shear_start = r.pod<double>();
  st.omega = r.pod<double>();
  st.frame_slot = r.pod<double>();
  st.measured_step = r.pod<std::uint64_t>();
  st.lower_load = read_load(r);
  st.lower_load.damping = r.pod<double>();
  return st;
}

ShearCellProtocol::ShearCellProtocol(const World& w, const ShearCellDef& def, const std::string& saved)
    : def_(def), st_(saved.empty() ? start_shear_cell(w, def) : load_shear_cell(saved, "checkpoint (shear_cell state)")) {}

std::vector<HistoryColumn> ShearCellProtocol::history_columns() const {
  return {{"stage", "", "relax, compress, shear or done"},
          {"shear_angle", "deg", "omega (t - t0), t0 the start of shearing: the upper piston's and the cylinder's turn"},
          {"normal_stress", "Pa", "the particles' push on the lower piston along +z / (pi R^2)"},
          {"piston_gap", "m", "upper piston's face - lower piston's face"},
          {"lower_face", "m", "z of the lower piston's face (where its vanes stand)"},
          {"solid_fraction", "-", "volume of the particles whose centres lie between the faces / the chamber's (pi R^2 gap less the vanes)"},
          {"particles_inside", "-", "particles whose centres lie between the faces"},
          {"lower_force_z", "N", "force of the particles on the lower piston, z"},
          {"upper_force_z", "N", "force of the particles on the upper piston, z"},
          {"lower_torque_z", "N m", "torque of the particles on the lower piston about the axis"},
          {"upper_torque_z", "N m", "torque of the particles on the upper piston about the axis"},
          {"cylinder_torque_z", "N m", "torque of the particles on the cylinder about the axis"}};
}

std::string ShearCellProtocol::history_values(const World& w) const {
  const ShearCellMeasures m = measure_shear_cell(w, def_, st_);
  const Wall &lo = w.walls[def_.lower], &up = w.walls[def_.upper], &cyl = w.walls[def_.cylinder];
  return fmt::format(",{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", stage_name(st_.stage),
                     m.angle, m.sigma, m.gap, lo.point.z, m.solid_fraction, m.inside, lo.force.z, up.force.z, lo.torque.z,
                     up.torque.z, cyl.torque.z);
}

bool ShearCellProtocol::wants_frame(const World& w, bool last) {
  if (st_.stage != ShearCellStage::Shear && st_.stage != ShearCellStage::Done) return false;
  if (def_.frame_every_angle <= 0) return false;
  return frame_at_multiple(measure_shear_cell(w, def_, st_).angle, def_.frame_every_angle, st_.frame_slot, last);
}

Progress ShearCellProtocol::progress(const World& w) const {
  Progress p;
  p.stage = stage_name(st_.stage);
  if (st_.stage == ShearCellStage::Compress) {
    p.measure = "normal stress [Pa]";
    p.value = st_.lower_load.force / section(def_);
    p.target = def_.normal_stress;
  } else if (st_.stage == ShearCellStage::Shear || st_.stage == ShearCellStage::Done) {
    p.measure = "shear angle [deg]";
    p.value = measure_shear_cell(w, def_, st_).angle;
    p.target = def_.target_angle;
    p.fraction = std::clamp(p.value / p.target, 0.0, 1.0);
  }
  return p;
}

std::string ShearCellProtocol::summary(const World& w) const {
  const ShearCellMeasures m = measure_shear_cell(w, def_, st_);
  return fmt::format("shear cell done at {:.4g} deg: normal stress {:.4g} Pa, solid fraction {:.4g}, lower piston torque {:.4g} N m, "
                     "quasi-static number omega sqrt(rho x50^2 / sigma) = {:.3g}",
                     m.angle, m.sigma, m.solid_fraction, w.walls[def_.lower].torque.z, st_.omega * shear_cell_time_scale(w, def_));
}

}  // namespace grainlab::protocols
