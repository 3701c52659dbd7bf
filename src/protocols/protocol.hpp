// A lab test as the run loop sees it (docs/protocols.md): control before and after each step,
// named stages with their end conditions, its own history.csv columns, when to write frames,
// progress in the test's own terms, and its state in checkpoints. The run loop (app/runner)
// knows no test by name; a test is one implementation of this interface (triaxial.hpp).
// The calls are per step, never per contact: a virtual call costs nothing here.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace grainlab::protocols {

// Where a test stands, in its own terms. The progress line shows `stage` and, if `measure` is
// given, "measure value / target"; the percentage and the ETA follow `fraction`.
struct Progress {
  std::string stage;     // the current stage
  std::string measure;   // what the stage counts, e.g. "axial strain"; empty: nothing to show
  double value = 0;      // of the measure, reached so far
  double target = 0;     // of the measure, at the end of the stage
  double fraction = -1;  // of the whole test, in [0, 1]; < 0: unknown yet (the ETA is then a bound from the step limit)
};

// A column of history.csv: its name, unit ("-": dimensionless, "": text) and meaning, as
// listed in history_units.csv.
struct HistoryColumn {
  std::string name, unit, meaning;
};

// A frame at each multiple of `every` of a test's measure (a strain, an angle): true when the
// measure has passed a multiple beyond `slot`, the last one a frame was written at (updated),
// or at the run's last step.
inline bool frame_at_multiple(double measure, double every, double& slot, bool last) {
  const double s = std::floor(measure / every + 1e-9);
  if (s > slot || last) {
    slot = s;
    return true;
  }
  return false;
}

class Protocol {
 public:
  virtual ~Protocol() = default;
  // The test's name ("triaxial"): run.json reports the stages' times as <name>_stages.
  virtual const char* name() const = 0;
  // Before each step: servos, prescribed motions, stage changes.
  virtual void before_step(World& w) = 0;
  // After each step (default: nothing).
  virtual void after_step(World& /*w*/) {}
  // Between two steps the set of bodies changed (simulation.lost = "remove" took some away,
  // grains broke into fragments): bring what the test keeps about it up to date (default: nothing).
  virtual void bodies_changed(World& /*w*/) {}
  // The test has ended: the run stops after this step is recorded.
  virtual bool done() const = 0;
  virtual std::string stage() const = 0;
  // Extra history.csv columns after the engine's, and their values in the current state (in
  // the same order, each with a leading comma).
  virtual std::vector<HistoryColumn> history_columns() const = 0;
  virtual std::string history_values(const World& w) const = 0;
  // Called after every step: true for a frame by the test's own rule (e.g. at each 1 % of
  // strain), on top of output.frame_every. `last`: the run's last step.
  virtual bool wants_frame(const World& w, bool last) = 0;
  virtual Progress progress(const World& w) const = 0;
  // The state for checkpoints (opaque bytes; the test's factory reads them back).
  virtual std::string save() const = 0;
  // After done(): one line for the log and run.json.
  virtual std::string summary(const World& w) const = 0;
  // After the run: reports (plots) into the output folder; warnings on stderr. `completed`:
  // the run reached its end (done() or the step limit), not interrupted or blown up.
  virtual void finish(const std::string& /*out_dir*/, bool /*completed*/) const {}
};

}  // namespace grainlab::protocols
