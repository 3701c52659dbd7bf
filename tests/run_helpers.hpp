// Test helpers for whole runs through the run loop (app/runner): a clean output folder, a run
// with options, history.csv as rows of named columns.
#pragma once
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/runner.hpp"
#include "helpers.hpp"

namespace grainlab::test {

// An empty folder of this name in the temporary directory.
inline std::string out_dir(const char* name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(p);
  return p.string();
}

// The run on 2 threads, quiet; stopped as if interrupted after `stop_after` steps (0: never).
inline app::RunResult run(app::Scenario& sc, const std::string& out, std::uint64_t stop_after = 0,
                          std::optional<Checkpoint> restart = std::nullopt) {
  app::RunOptions opt;
  opt.out_dir = out;
  opt.progress = false;
  opt.threads = 2;
  opt.stop_after = stop_after;
  opt.restart = std::move(restart);
  return app::run_scenario(sc, opt);
}

// The last checkpoint in out/checkpoints (by name: they are numbered by step).
inline std::string last_checkpoint(const std::string& out) {
  std::string ckpt;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out) / "checkpoints"))
    if (e.path().extension() == ".ckpt" && e.path().string() > ckpt) ckpt = e.path().string();
  return ckpt;
}

// A CSV file as rows of named columns (a missing trailing field reads as empty).
inline std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::string c;
      if (!std::getline(ls, c, ',')) c.clear();
      row[names[k]] = c;
    }
    rows.push_back(row);
  }
  return rows;
}

// history.csv as rows of named columns.
inline std::vector<std::map<std::string, std::string>> read_history(const std::string& out) {
  return read_csv((std::filesystem::path(out) / "history.csv").string());
}

// The step of the first history row in `stage` (0: none).
inline std::uint64_t first_step_of_stage(const std::vector<std::map<std::string, std::string>>& rows, const std::string& stage) {
  for (const auto& r : rows)
    if (r.at("stage") == stage) return std::stoull(r.at("step"));
  return 0;
}

// The scenario run into `out`, interrupted after `stop_after` steps and restarted from its last
// checkpoint to its end (the restarted scenario, to compare with an uninterrupted run).
inline app::Scenario interrupted_and_restarted(const std::string& text, const std::vector<std::string>& sets,
                                               std::uint64_t stop_after, const std::string& out) {
  auto first = scenario(text, sets);
  EXPECT_EQ(run(first, out, stop_after).status, app::RunStatus::Interrupted);
  const std::string ckpt = last_checkpoint(out);
  Checkpoint c = read_checkpoint(ckpt);
  auto again = app::load_scenario(c.scenario_text, ckpt, {}, &c);
  EXPECT_EQ(run(again, out, 0, std::move(c)).status, app::RunStatus::Completed);
  return again;
}

}  // namespace grainlab::test
