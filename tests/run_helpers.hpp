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

// history.csv as rows of named columns.
inline std::vector<std::map<std::string, std::string>> read_history(const std::string& out) {
  std::ifstream f(std::filesystem::path(out) / "history.csv");
  std::string line;
  std::getline(f, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string c; std::getline(ls, c, ',') && k < names.size(); ++k) row[names[k]] = c;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace grainlab::test
