// Run until settled ([settle]): the run ends when the packing is at rest by YADE's
// unbalanced-force ratio or by its kinetic energy, each below a threshold, at `confirm`
// checks in a row every `check_every` steps (docs/protocols.md#settle). The step limit of
// [simulation] still bounds the run; a run that reaches it unsettled says so.
#pragma once
#include <cstdint>
#include <string>

#include "protocols/protocol.hpp"

namespace grainlab::protocols {

struct SettleDef {
  double unbalanced_force = 0;    // [-]; 0: not a criterion
  double kinetic_energy = 0;      // [J] translational + rotational; 0: not a criterion
  std::uint64_t check_every = 100;  // [steps]
  std::uint64_t confirm = 3;      // checks in a row that must meet every criterion given
  std::uint64_t min_steps = 0;    // no check before this step
};

class SettleProtocol final : public Protocol {
 public:
  SettleProtocol(const SettleDef& def, const std::string& saved = {});
  const char* name() const override { return "settle"; }
  void before_step(World& /*w*/) override {}
  void after_step(World& w) override;
  bool done() const override { return settled_; }
  std::string stage() const override { return settled_ ? "settled" : "settling"; }
  std::vector<HistoryColumn> history_columns() const override;
  std::string history_values(const World& w) const override;
  bool wants_frame(const World& /*w*/, bool /*last*/) override { return false; }
  Progress progress(const World& w) const override;
  std::string save() const override;
  std::string summary(const World& w) const override;
  void finish(const std::string& out_dir, bool completed) const override;

 private:
  // The measure the progress follows: the unbalanced force if it is a criterion, else the energy.
  double measure(double unbalanced, double energy) const;
  SettleDef def_;
  bool settled_ = false;
  std::uint64_t in_a_row_ = 0;
  double first_ = 0;                  // the measure at the first check (progress on a log scale)
  double last_unbalanced_ = 0, last_energy_ = 0;  // at the last check
  std::uint64_t last_check_ = 0;
};

}  // namespace grainlab::protocols
