// Drives a scenario to its end and writes OUT: run.json, history.csv, frames/ + frames.pvd
// (+ contacts.pvd), checkpoints/. Interruption (SIGINT/SIGTERM) writes a checkpoint first;
// a blow-up keeps the last good checkpoint and leaves every output readable.
#pragma once
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "app/scenario.hpp"
#include "protocols/protocol.hpp"
#include "sim/checkpoint.hpp"

namespace grainlab::app {

struct RunOptions {
  std::string out_dir = "out";
  int threads = 0;                  // 0: OpenMP default
  bool progress = true;             // progress line / log lines on stderr
  std::optional<Checkpoint> restart;
  std::uint64_t stop_after = 0;     // testing aid: stop (as if interrupted) after this many steps, 0 = never
};

enum class RunStatus { Completed, Interrupted, BlownUp };

struct RunResult {
  RunStatus status = RunStatus::Completed;
  std::string message;
  double wall_seconds = 0;
  std::uint64_t steps_done = 0;
  double particle_steps_per_second = 0;
};

RunResult run_scenario(Scenario& sc, const RunOptions& opt);

// The lab test of a scenario (nullptr if it is none), started, or resumed from a checkpoint.
std::unique_ptr<protocols::Protocol> make_protocol(const Scenario& sc, const World& w, const Checkpoint* restart);

// The ETA of the progress line from the recent rate of progress: samples of (elapsed wall
// time, fraction done) over a window of the last quarter of the elapsed time (5 s to 5 min),
// so that a run that slows down (a packing that densifies, a costlier stage) is not promised
// its early pace.
class EtaClock {
 public:
  void add(double elapsed, double fraction);
  // Seconds until the fraction reaches 1 at the window's rate; < 0 if it did not grow.
  double eta() const;
  void reset() { samples_.clear(); }

 private:
  std::deque<std::pair<double, double>> samples_;
};

// Installs SIGINT/SIGTERM handlers that ask the running loop to checkpoint and stop.
void install_signal_handlers();

}  // namespace grainlab::app
