#include "protocols/settle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "sim/step.hpp"

namespace grainlab::protocols {

namespace {
constexpr std::uint8_t kStateTag = 'S', kStateVersion = 1;
}

SettleProtocol::SettleProtocol(const SettleDef& def, const std::string& saved) : def_(def) {
  if (saved.empty()) return;
  const std::string what = "checkpoint (settle state)";
  BinaryReader r{saved, 0, what};
  if (r.pod<std::uint8_t>() != kStateTag || r.pod<std::uint8_t>() != kStateVersion)
    throw InputError(what + ": not the state of a [settle] run of this grainlab version; restart from the scenario");
  settled_ = r.pod<std::uint8_t>() != 0;
  in_a_row_ = r.pod<std::uint64_t>();
  first_ = r.pod<double>();
  last_unbalanced_ = r.pod<double>();
  last_energy_ = r.pod<double>();
  last_check_ = r.pod<std::uint64_t>();
}

std::string SettleProtocol::save() const {
  BinaryWriter w;
  w.pod(kStateTag);
  w.pod(kStateVersion);
  w.pod(std::uint8_t(settled_));
  w.pod(in_a_row_);
  w.pod(first_);
  w.pod(last_unbalanced_);
  w.pod(last_energy_);
  w.pod(last_check_);
  return std::move(w.buf);
}

double SettleProtocol::measure(double unbalanced, double energy) const {
  return def_.unbalanced_force > 0 ? unbalanced : energy;
}

void SettleProtocol::after_step(World& w) {
  if (settled_ || w.step < def_.min_steps || w.step % def_.check_every != 0) return;
  const Diagnostics d = diagnose(w);
  last_unbalanced_ = unbalanced_force(w);
  last_energy_ = d.kinetic_energy + d.rotational_energy;
  last_check_ = w.step;
  const double m = measure(last_unbalanced_, last_energy_);
  if (!(first_ > 0) && std::isfinite(m)) first_ = m;
  // Without a touching contact nothing is settled yet (grains still falling, or apart).
  const bool met = d.n_contacts > 0 && (def_.unbalanced_force <= 0 || last_unbalanced_ < def_.unbalanced_force) &&
                   (def_.kinetic_energy <= 0 || last_energy_ < def_.kinetic_energy);
  in_a_row_ = met ? in_a_row_ + 1 : 0;
  settled_ = in_a_row_ >= def_.confirm;
}

std::vector<HistoryColumn> SettleProtocol::history_columns() const {
  return {{"unbalanced_force", "-",
           "mean net force on the free bodies / mean contact force (YADE's unbalancedForce; inf without contacts)"}};
}

std::string SettleProtocol::history_values(const World& w) const { return fmt::format(",{:.17g}", unbalanced_force(w)); }

Progress SettleProtocol::progress(const World& /*w*/) const {
  Progress p;
  p.stage = stage();
  const bool by_force = def_.unbalanced_force > 0;
  p.measure = by_force ? "unbalanced force" : "kinetic energy [J]";
  p.target = by_force ? def_.unbalanced_force : def_.kinetic_energy;
  p.value = measure(last_unbalanced_, last_energy_);
  if (last_check_ == 0) p.measure.clear();  // nothing measured yet (0 would read as met)
  // On a log scale from the first check down to the target (the measure decays roughly
  // exponentially as the packing comes to rest).
  if (settled_) p.fraction = 1;
  else if (first_ > p.target && std::isfinite(p.value) && p.value > 0)
    p.fraction = std::clamp(std::log(first_ / p.value) / std::log(first_ / p.target), 0.0, 0.99);
  else p.fraction = -1;
  return p;
}

std::string SettleProtocol::summary(const World& w) const {
  return fmt::format("settled at step {} (t = {:.6g} s): unbalanced force {:.3g}, kinetic energy {:.3g} J at {} checks in a row",
                     w.step, w.time, last_unbalanced_, last_energy_, def_.confirm);
}

void SettleProtocol::finish(const std::string& /*out_dir*/, bool completed) const {
  if (!completed || settled_) return;
  const std::string targets = def_.unbalanced_force > 0 ? fmt::format("unbalanced_force < {:.3g}", def_.unbalanced_force)
                                                        : fmt::format("kinetic_energy < {:.3g} J", def_.kinetic_energy);
  const std::string state =
      last_check_ == 0 ? fmt::format("no check was made (settle.min_steps = {}, check_every = {})", def_.min_steps,
                                     def_.check_every)
                       : fmt::format("at step {} the unbalanced force was {:.3g} and the kinetic energy {:.3g} J", last_check_,
                                     last_unbalanced_, last_energy_);
  std::fprintf(stderr,
               "warning: not settled within the step limit: %s (targets: %s); raise simulation.duration or steps, or "
               "continue with --restart CKPT --set simulation.duration=<longer>\n",
               state.c_str(), targets.c_str());
}

}  // namespace grainlab::protocols
