#include "app/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "app/frames.hpp"
#include "app/preflight.hpp"
#include "io/vtu.hpp"
#include "core/simd.hpp"
#include "sim/step.hpp"
#include "sim/topology.hpp"

namespace grainlab::app {

namespace fs = std::filesystem;
using io::write_pvd;

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

// The columns of history.csv with their units: the engine's, the 2D or periodic cell's, then
// the lab test's (same order as history_row).
std::vector<protocols::HistoryColumn> history_columns(const World& w, const protocols::Protocol* test) {
  std::vector<protocols::HistoryColumn> c = {
      {"step", "-", "time step number"},
      {"time", "s", "simulated time"},
      {"kinetic_energy", "J", "translational kinetic energy of the bodies"},
      {"rotational_energy", "J", "rotational kinetic energy of the bodies"},
      {"potential_energy", "J", "gravitational potential energy relative to the origin"},
      {"n_contacts", "-", "touching pairs and wall contacts"},
      {"max_overlap", "m", "largest contact overlap"}};
  const char* axes[3] = {"x", "y", "z"};
  for (const Wall& wall : w.walls) {
    for (int k = 0; k < 3; ++k)
      c.push_back({wall.name + "_f" + axes[k], "N", "force of the particles on wall " + wall.name + ", " + axes[k]});
    for (int k = 0; k < 3; ++k)
      c.push_back({wall.name + "_t" + axes[k], "N m", "torque on wall " + wall.name + " about its point, " + axes[k]});
  }
  const char* love = "Love-Weber stress of the cell, compression positive, ";
  if (w.dimension == 2) {
    c.push_back({"cell_area", "m^2", "area of the 2D cell (x and y extents)"});
    c.push_back({"porosity", "-", "1 - area of the discs and clumps / cell area"});
    for (const char* k : {"xx", "yy", "xy"}) c.push_back({std::string("cell_stress_") + k, "Pa", love + std::string(k)});
  } else if (w.periodic.any()) {
    c.push_back({"cell_volume", "m^3", "volume of the periodic cell"});
    for (const char* k : {"xx", "yy", "zz", "xy", "yz", "zx"})
      c.push_back({std::string("cell_stress_") + k, "Pa", love + std::string(k)});
  }
  if (test)
    for (auto& t : test->history_columns()) c.push_back(std::move(t));
  return c;
}

std::string history_header(const std::vector<protocols::HistoryColumn>& columns) {
  std::string h;
  for (const auto& c : columns) h += (h.empty() ? "" : ",") + c.name;
  return h + "\n";
}

// history_units.csv: column,unit,meaning (no commas inside a field: none are quoted).
void write_history_units(const fs::path& path, const std::vector<protocols::HistoryColumn>& columns) {
  std::ofstream f(path, std::ios::trunc);
  auto plain = [](std::string s) {
    std::replace(s.begin(), s.end(), ',', ';');
    return s;
  };
  f << "column,unit,meaning\n";
  for (const auto& c : columns) f << c.name << "," << (c.unit.empty() ? "text" : c.unit) << "," << plain(c.meaning) << "\n";
}

std::string history_row(const World& w, const Diagnostics& d, const protocols::Protocol* test) {
  std::string r = fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g}", w.step, w.time, d.kinetic_energy,
                              d.rotational_energy, d.potential_energy, d.n_contacts, d.max_overlap);
  for (const Wall& wall : w.walls)
    r += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", wall.force.x, wall.force.y, wall.force.z,
                     wall.torque.x, wall.torque.y, wall.torque.z);
  if (w.dimension == 2) {
    const CellStress c = cell_stress(w);
    r += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", c.area, c.porosity, c.xx, c.yy, c.xy);
  } else if (w.periodic.any()) {
    const CellStress c = cell_stress(w);
    r += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", c.volume, c.xx, c.yy, c.zz, c.xy, c.yz, c.zx);
  }
  if (test) r += test->history_values(w);
  return r + "\n";
}

// Keep the lines of an existing history up to `step` (restart into the same OUT).
void truncate_history(const std::string& path, std::uint64_t step, const std::string& header) {
  std::ifstream f(path);
  std::string kept = header, line;
  while (std::getline(f, line)) {
    // Rows start with their step; the header (and the "# units" line of older versions) not.
    if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0]))) continue;
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    if (std::stoull(line.substr(0, comma)) > step) break;
    kept += line + "\n";
  }
  f.close();
  std::ofstream o(path, std::ios::trunc);
  o << kept;
}

// A CSV of events, one row each (bodies lost, grains split), appended as they happen; on a
// restart into the same OUT its rows up to the restart step are kept.
struct EventLog {
  std::FILE* file = nullptr;
  std::uint64_t rows = 0;  // in the file
  void open(const fs::path& path, const std::string& header, bool restart, std::uint64_t start_step) {
    const std::string p = path.string();
    if (restart && fs::exists(p)) truncate_history(p, start_step, header);
    else { std::ofstream(p, std::ios::trunc) << header; }
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) rows += !line.empty() && std::isdigit(static_cast<unsigned char>(line[0]));
    file = std::fopen(p.c_str(), "a");
    if (!file) throw InputError("cannot write " + p);
  }
  void flush(std::size_t added) {
    std::fflush(file);
    rows += added;
  }
  void close() {
    if (file) std::fclose(file);
    file = nullptr;
  }
  ~EventLog() { close(); }
  EventLog() = default;
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
};

std::vector<std::pair<double, std::string>> existing_frames(const fs::path& dir, const char* prefix,
                                                            std::uint64_t up_to) {
  std::vector<std::pair<std::uint64_t, std::pair<double, std::string>>> found;
  if (!fs::exists(dir)) return {};
  const std::regex name(std::string(prefix) + "_(\\d+)\\.vtu");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string fn = e.path().filename().string();
    if (!std::regex_match(fn, m, name)) continue;
    const std::uint64_t s = std::stoull(m[1]);
    if (s > up_to) { fs::remove(e.path()); continue; }
    std::ifstream f(e.path());
    std::string head(4096, '\0');
    f.read(head.data(), std::streamsize(head.size()));
    std::smatch t;
    double time = 0;
    if (std::regex_search(head, t, std::regex("Name=\"TIME\"[^>]*>([^<]+)<"))) time = std::stod(t[1]);
    found.push_back({s, {time, "frames/" + fn}});
  }
  std::sort(found.begin(), found.end());
  std::vector<std::pair<double, std::string>> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--:--";
  const long t = long(s + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
}

}  // namespace

void EtaClock::add(double elapsed, double fraction) {
  samples_.emplace_back(elapsed, fraction);
  const double window = std::clamp(0.25 * elapsed, 5.0, 300.0);
  // Keep the newest sample at least a window old as the base.
  while (samples_.size() > 2 && elapsed - samples_[1].first >= window) samples_.pop_front();
}

double EtaClock::eta() const {
  if (samples_.size() < 2) return -1;
  const auto& [t0, f0] = samples_.front();
  const auto& [t1, f1] = samples_.back();
  if (f1 >= 1) return 0;
  if (!(f1 > f0) || !(t1 > t0)) return -1;
  return (1 - f1) * (t1 - t0) / (f1 - f0);
}

std::unique_ptr<protocols::Protocol> make_protocol(const Scenario& sc, const World& w, const Checkpoint* restart) {
  if (sc.triaxial)
    return std::make_unique<protocols::TriaxialProtocol>(w, *sc.triaxial, restart ? restart->controller : std::string());
  if (sc.biaxial)
    return std::make_unique<protocols::BiaxialProtocol>(w, *sc.biaxial, restart ? restart->controller : std::string());
  if (sc.shear_cell)
    return std::make_unique<protocols::ShearCellProtocol>(w, *sc.shear_cell, restart ? restart->controller : std::string());
  if (sc.plane_shear)
    return std::make_unique<protocols::PlaneShearProtocol>(w, *sc.plane_shear, restart ? restart->controller : std::string());
  if (sc.settle) return std::make_unique<protocols::SettleProtocol>(*sc.settle, restart ? restart->controller : std::string());
  return nullptr;
}

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

RunResult run_scenario(Scenario& sc, const RunOptions& opt) {
  using clock = std::chrono::steady_clock;
  World& w = sc.world;
  if (opt.threads > 0) set_threads(opt.threads);
  const fs::path out(opt.out_dir);

  std::uint64_t start_step = 0;
  if (opt.restart) {
    restore(w, *opt.restart);
    start_step = w.step;
  } else {
    prepare(w);
    // Start in spatial order (bodies close in space close in memory): the input's order may be
    // any. Changes no result (ADR 0003).
    if (w.sort_every > 0) {
      sort_storage(w);
      evaluate_forces_at_rest(w);
    }
  }
  // What `grainlab check` reports: warnings are printed, errors refuse the run before any output.
  for (const Finding& f : preflight(sc, !opt.restart)) {
    if (f.error) throw InputError(sc.name + ": " + f.message);
    std::fprintf(stderr, "warning: %s\n", f.message.c_str());
  }
  fs::create_directories(out / "frames");
  fs::create_directories(out / "checkpoints");
  const std::uint64_t end_step = sc.total_steps;
  // A lab test: its controller runs before every step.
  std::unique_ptr<protocols::Protocol> test = make_protocol(sc, w, opt.restart ? &*opt.restart : nullptr);
  const auto columns = history_columns(w, test.get());
  const std::string header = history_header(columns);
  const std::string history_path = (out / "history.csv").string();
  write_history_units(out / "history_units.csv", columns);
  if (opt.restart && fs::exists(history_path)) truncate_history(history_path, start_step, header);
  else { std::ofstream(history_path, std::ios::trunc) << header; }
  std::FILE* history = std::fopen(history_path.c_str(), "a");
  if (!history) throw InputError("cannot write " + history_path);
  // simulation.lost = "remove": one row per body removed on leaving the domain.
  EventLog lost;
  if (w.remove_lost) lost.open(out / "lost.csv", "step,time,id,x,y,z,vx,vy,vz,size\n", opt.restart.has_value(), start_step);
  auto remove_lost_bodies = [&] {
    const std::vector<LostBody> gone = remove_lost(w);
    if (gone.empty()) return;
    for (const LostBody& b : gone) {
      std::fprintf(lost.file, "%llu,%.9g,%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", static_cast<unsigned long long>(w.step),
                   w.time, b.id, b.position.x, b.position.y, b.position.z, b.velocity.x, b.velocity.y, b.velocity.z, b.size);
      if (opt.progress)
        std::fprintf(stderr, "\nbody %u left the domain at step %llu (position %.4g, %.4g, %.4g m) and was removed\n", b.id,
                     static_cast<unsigned long long>(w.step), b.position.x, b.position.y, b.position.z);
    }
    lost.flush(gone.size());
    if (test) test->bodies_changed(w);
  };
  // [breakage]: one row per grain split (step() splits them).
  EventLog broken;
  if (w.breakage.enabled)
    broken.open(out / "breakage.csv",
                "step,time,parent,fragment_a,fragment_b,discs_a,discs_b,x,y,diameter,tau,strength,direction_x,direction_y\n",
                opt.restart.has_value(), start_step);
  auto log_splits = [&] {
    const std::vector<breakage::Split>& splits = w.breakage.last;
    if (splits.empty()) return;
    for (const breakage::Split& b : splits)
      std::fprintf(broken.file, "%llu,%.9g,%u,%u,%u,%u,%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                   static_cast<unsigned long long>(b.step), b.time, b.parent, b.fragments[0], b.fragments[1], b.discs[0],
                   b.discs[1], b.position.x, b.position.y, b.diameter, b.tau, b.strength, b.direction.x, b.direction.y);
    broken.flush(splits.size());
    if (test) test->bodies_changed(w);
  };

  // Frames of an earlier run into the same OUT: kept up to the restart step, else removed.
  if (!opt.restart)
    for (const auto& e : fs::directory_iterator(out / "frames")) fs::remove(e.path());
  if (!opt.restart)
    for (const char* p : {"frames.pvd", "contacts.pvd", "surfaces.pvd", "bodies.pvd", "walls.pvd", "discs.pvd"}) fs::remove(out / p);
  auto frames = existing_frames(out / "frames", "particles", start_step);
  auto contact_frames = existing_frames(out / "frames", "contacts", start_step);
  auto surface_frames = existing_frames(out / "frames", "surfaces", start_step);
  auto body_frames = existing_frames(out / "frames", "bodies", start_step);
  auto wall_frames = existing_frames(out / "frames", "walls", start_step);
  auto disc_frames = existing_frames(out / "frames", "discs", start_step);
  if (opt.restart) {  // the collections must not list frames removed above
    if (!frames.empty()) write_pvd((out / "frames.pvd").string(), frames);
    if (!contact_frames.empty()) write_pvd((out / "contacts.pvd").string(), contact_frames);
    if (!surface_frames.empty()) write_pvd((out / "surfaces.pvd").string(), surface_frames);
    if (!body_frames.empty()) write_pvd((out / "bodies.pvd").string(), body_frames);
    if (!wall_frames.empty()) write_pvd((out / "walls.pvd").string(), wall_frames);
    if (!disc_frames.empty()) write_pvd((out / "discs.pvd").string(), disc_frames);
  }

  nlohmann::json info;
  info["program"] = "grainlab";
  info["version"] = GRAINLAB_VERSION;
  info["scenario"] = sc.name;
  {
    std::ostringstream js;
    js << toml::json_formatter{toml::parse(sc.text)};
    info["configuration"] = nlohmann::json::parse(js.str());
  }
  info["seed"] = sc.seed;
  info["history"] = {{"file", "history.csv"}, {"units", "history_units.csv"}};
  for (const auto& [slot_name, choice] : contact::describe(w.law)) info["contact_law"][slot_name] = choice;
  if (w.law.levelset.law == contact::LevelSetLaw::NodeVolume) info["contact_law"]["levelset_node_area"] = w.law.levelset.node_area;
  info["threads"] = max_threads();
  // How sphere pairs were evaluated (the same bits either way, ADR 0004).
  info["pair_kernel"] = w.pair_options.kernel == contact::PairKernel::Simd
                            ? fmt::format("simd ({} lanes, {})", simd::kWidth, simd::kIsa)
                            : std::string("scalar");
  info["particles"] = w.particles.size();
  if (w.clumps.size() > 0) info["clumps"] = w.clumps.size();
  info["walls"] = w.walls.size();
  info["dt"] = w.dt;
  info["dt_from_file"] = sc.dt_from_file;
  info["steps"] = end_step;
  info["restart_step"] = start_step;
  info["time_step_report"] = {{"critical_time_step", sc.time_step.critical},
                              {"rayleigh_time_step", sc.time_step.rayleigh},
                              {"rotational_time_step", sc.time_step.rotational},
                              {"set_by", sc.time_step.stiffest},
                              {"contact_time", sc.time_step.contact_time},
                              {"reference_speed", sc.time_step.reference_speed},
                              {"total_mass", sc.time_step.total_mass}};
  auto write_info = [&](const char* status) {
    info["status"] = status;
    std::ofstream(out / "run.json", std::ios::trunc) << info.dump(2) << "\n";
  };
  write_info("running");

  // Checkpoints already in OUT: a fresh run starts clean; a restart keeps those up to its step.
  std::vector<std::string> kept_checkpoints;
  {
    std::vector<std::pair<std::uint64_t, std::string>> found;
    const std::regex ck_name("step_(\\d+)\\.ckpt");
    for (const auto& e : fs::directory_iterator(out / "checkpoints")) {
      std::smatch m;
      const std::string fn = e.path().filename().string();
      if (!std::regex_match(fn, m, ck_name)) continue;
      const std::uint64_t s = std::stoull(m[1]);
      if (!opt.restart || s > start_step) fs::remove(e.path());
      else found.push_back({s, e.path().string()});
    }
    std::sort(found.begin(), found.end());
    for (auto& f : found) kept_checkpoints.push_back(f.second);
  }
  // Level-set templates once per folder, next to the checkpoints that refer to them by hash:
  // the scenario's (a grown specimen's at full size; its test keeps the size they have).
  const std::vector<shapes::LevelSetShape>& library =
      sc.triaxial && sc.triaxial->grown_specimen ? sc.triaxial->full_templates : w.templates;
  std::uint64_t templates_hash = 0;
  std::size_t templates_saved = library.size();
  if (!library.empty()) {
    templates_hash = shapes::template_library_hash(library);
    const std::string lib = templates_file((out / "checkpoints").string());
    if (!opt.restart || opt.restart->templates.empty() || !fs::exists(lib)) shapes::write_template_library(lib, library);
  }
  auto checkpoint = [&]() {
    if (library.size() != templates_saved) {  // shapes made during the run: a library of their own
      templates_hash = shapes::template_library_hash(library);
      shapes::write_template_library(templates_file((out / "checkpoints").string(), templates_hash), library);
      templates_saved = library.size();
    }
    const std::string p = (out / "checkpoints" / fmt::format("step_{:012}.ckpt", w.step)).string();
    write_checkpoint(capture(w, sc.text, sc.name, templates_hash, test ? test->save() : std::string()), p);
    kept_checkpoints.push_back(p);
    while (int(kept_checkpoints.size()) > sc.output.checkpoints_kept) {
      fs::remove(kept_checkpoints.front());
      kept_checkpoints.erase(kept_checkpoints.begin());
    }
  };
  auto frame = [&]() {
    const std::string f = fmt::format("particles_{:012}.vtu", w.step);
    write_particles_vtu(w, (out / "frames" / f).string());
    frames.push_back({w.time, "frames/" + f});
    write_pvd((out / "frames.pvd").string(), frames);
    if (const std::string d = fmt::format("discs_{:012}.vtu", w.step); write_discs_vtu(w, (out / "frames" / d).string())) {
      disc_frames.push_back({w.time, "frames/" + d});
      write_pvd((out / "discs.pvd").string(), disc_frames);
    }
    if (const std::string m = fmt::format("walls_{:012}.vtu", w.step); write_mesh_walls_vtu(w, (out / "frames" / m).string())) {
      wall_frames.push_back({w.time, "frames/" + m});
      write_pvd((out / "walls.pvd").string(), wall_frames);
    }
    if (const std::string b = fmt::format("bodies_{:012}.vtu", w.step); write_bodies_vtu(w, (out / "frames" / b).string())) {
      body_frames.push_back({w.time, "frames/" + b});
      write_pvd((out / "bodies.pvd").string(), body_frames);
    }
    if (const std::string g = fmt::format("surfaces_{:012}.vtu", w.step);
        write_grain_surfaces_vtu(w, (out / "frames" / g).string())) {
      surface_frames.push_back({w.time, "frames/" + g});
      write_pvd((out / "surfaces.pvd").string(), surface_frames);
    }
    if (sc.output.contacts) {
      const std::string c = fmt::format("contacts_{:012}.vtu", w.step);
      write_contacts_vtu(w, (out / "frames" / c).string());
      contact_frames.push_back({w.time, "frames/" + c});
      write_pvd((out / "contacts.pvd").string(), contact_frames);
    }
  };
  auto record = [&](const Diagnostics& d) {
    const std::string row = history_row(w, d, test.get());
    std::fputs(row.c_str(), history);
  };

  RunResult res;
  const bool tty = isatty(STDERR_FILENO);
  const auto t0 = clock::now();
  auto last_print = t0;
  // Wall time and steps of each stage of the lab test in this run (output included), and the
  // part of it inside step() by engine stage, for run.json.
  struct StageClock {
    double wall = 0;
    std::uint64_t steps = 0;
    StageTimes engine;
  };
  std::map<std::string, StageClock> stage_clock;
  auto stage_mark = t0;
  StageTimes engine_mark = w.timers;
  std::string clock_stage = test ? test->stage() : std::string();
  auto close_stage_clock = [&](const std::string& next) {
    const auto now = clock::now();
    StageClock& c = stage_clock[clock_stage];
    c.wall += std::chrono::duration<double>(now - stage_mark).count();
    c.engine.add_between(engine_mark, w.timers);
    stage_mark = now;
    engine_mark = w.timers;
    clock_stage = next;
  };
  g_signal.store(0);
  const std::size_t n = w.particles.size();
  // The ETA follows the recent rate of the test's own progress (restarted with each stage),
  // or of the steps.
  std::string eta_stage;
  EtaClock eta_clock;
  // frame_interval: the multiple of it that the last frame's time reached.
  double frame_slot = sc.output.frame_interval > 0 ? std::floor(w.time / sc.output.frame_interval + 1e-9) : 0;
  Diagnostics shown;  // the last diagnostics, for the progress line
  try {
    {
      const Diagnostics d = diagnose(w);
      check_sanity(w, d);
      shown = d;
      if (!opt.restart) {
        record(d);
        if (sc.output.frame_every > 0 || sc.output.frame_interval > 0) frame();
        checkpoint();  // a restart point exists from the start
      }
    }
    while (w.step < end_step) {
      if (test) {
        test->before_step(w);
        if (test->stage() != clock_stage) close_stage_clock(test->stage());  // this step starts a stage
      }
      step(w);
      if (test) {
        test->after_step(w);
        ++stage_clock[clock_stage].steps;
      }
      // Every step (one pass over the bodies), so that when a body goes does not depend on
      // the output settings or on where a run was interrupted and restarted.
      if (broken.file) log_splits();
      if (lost.file) remove_lost_bodies();
      const std::uint64_t s = w.step;
      // A finished lab test ends the run (its last state is recorded in full).
      const bool done = test && test->done();
      const bool last = s == end_step || done;
      const bool want_history = s % sc.output.history_every == 0 || last;
      bool want_frame = sc.output.frame_every > 0 && (s % sc.output.frame_every == 0 || last);
      if (sc.output.frame_interval > 0) {  // each multiple of the interval crossed by this step, and the last
        const double slot = std::floor(w.time / sc.output.frame_interval + 1e-9);
        want_frame |= slot > frame_slot || last;
        frame_slot = slot;
      }
      if (test) want_frame |= test->wants_frame(w, last);
      const bool want_ckpt = (sc.output.checkpoint_every > 0 && s % sc.output.checkpoint_every == 0) || last;
      const bool stop = g_signal.load() != 0 || (opt.stop_after > 0 && s - start_step >= opt.stop_after);
      if (want_history || want_frame || want_ckpt || stop || s % 50 == 0) {
        sync_member_velocities(w);  // (what the outputs show of clump members)
        const Diagnostics d = diagnose(w);
        check_sanity(w, d);
        shown = d;
        if (want_history) record(d);
      }
      if (want_frame) frame();
      if (want_ckpt || stop) checkpoint();
      if (stop) {
        res.status = RunStatus::Interrupted;
        res.message = fmt::format("interrupted at step {}; checkpoint written to {}; continue with: grainlab run --restart {}",
                                  s, kept_checkpoints.back(), kept_checkpoints.back());
        break;
      }
      if (opt.progress) {
        const auto now = clock::now();
        const double since = std::chrono::duration<double>(now - last_print).count();
        if ((tty && since > 0.5) || (!tty && since > sc.output.log_every) || last) {
          last_print = now;
          const double el = std::chrono::duration<double>(now - t0).count();
          const double rate = double(s - start_step) / std::max(el, 1e-9);
          const double bound = double(end_step - s) / std::max(rate, 1e-9);  // by the step limit
          std::string head;
          double fraction = 0;
          if (test) {
            const protocols::Progress p = test->progress(w);
            if (p.stage != eta_stage) { eta_stage = p.stage; eta_clock.reset(); }
            head = fmt::format("{} {}: ", test->name(), p.stage);
            if (!p.measure.empty()) head += fmt::format("{} {:.4g} / {:.4g}, ", p.measure, p.value, p.target);
            head += fmt::format("{:.1f} %  step {}", 100.0 * std::max(p.fraction, 0.0), s);
            fraction = p.fraction;
          } else {
            head = fmt::format("step {}/{} ({:.1f} %)", s, end_step,
                               100.0 * double(s) / double(std::max<std::uint64_t>(end_step, 1)));
            fraction = double(s - start_step) / double(std::max<std::uint64_t>(end_step - start_step, 1));
          }
          if (fraction >= 0) eta_clock.add(el, fraction);
          const double left = eta_clock.eta();
          const std::string eta = last || fraction >= 1 ? format_duration(0)
                                  : left >= 0          ? format_duration(left)
                                                       : "<= " + format_duration(bound);
          const std::string line =
              fmt::format("{}  t = {:.6g} s  KE {:.3g} J  {} contacts  {:.3g} particle-steps/s  elapsed {}  ETA {}", head,
                          w.time, shown.kinetic_energy + shown.rotational_energy, shown.n_contacts, rate * double(n),
                          format_duration(el), eta);
          if (tty) std::fprintf(stderr, "\r%s   ", line.c_str());
          else std::fprintf(stderr, "%s\n", line.c_str());
          std::fflush(stderr);
        }
      }
      if (done) {
        res.message = test->summary(w);
        break;
      }
    }
  } catch (const BlowUpError& e) {
    res.status = RunStatus::BlownUp;
    res.message = std::string("simulation blew up: ") + e.what() +
                  (kept_checkpoints.empty() ? std::string("; no checkpoint was written (it blew up before the first)")
                                            : "; the last good checkpoint is " + kept_checkpoints.back());
  } catch (const InputError& e) {
    // Bad input found by the lab test mid-run (e.g. a membrane too soft for its pressure):
    // the run can go on from its last checkpoint once the input is fixed.
    std::fclose(history);
    const std::string m = kept_checkpoints.empty()
                              ? std::string(e.what())
                              : std::string(e.what()) + "; to go on from the last checkpoint with the fix: grainlab run --restart " +
                                    kept_checkpoints.back() + " --set KEY=VALUE";
    info["message"] = m;
    write_info("failed");
    throw InputError(m);
  } catch (const std::exception& e) {
    std::fclose(history);
    info["message"] = e.what();
    write_info("failed");
    throw;
  }
  if (opt.progress && tty) std::fprintf(stderr, "\n");
  std::fclose(history);
  if (test) {
    close_stage_clock(test->stage());  // the reports below are no stage's
    test->finish(out.string(), res.status == RunStatus::Completed);
  }
  res.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  res.steps_done = w.step - start_step;
  res.particle_steps_per_second = double(res.steps_done) * double(n) / std::max(res.wall_seconds, 1e-9);
  info["wall_time"] = res.wall_seconds;
  info["steps_done"] = res.steps_done;
  info["particle_steps_per_second"] = res.particle_steps_per_second;
  info["neighbor_rebuilds"] = w.neighbors.rebuilds;
  // The stage times as run.json writes them (`stages`, and each lab-test stage's `engine`).
  auto stage_seconds = [](const StageTimes& t) {
    return nlohmann::json{{"integrate_s", t.integrate},     {"neighbors_s", t.neighbors}, {"pair_forces_s", t.pair_forces},
                          {"wall_forces_s", t.wall_forces}, {"scatter_s", t.scatter},     {"bonds_s", t.bonds},
                          {"breakage_s", t.breakage}};
  };
  {
    const StageTimes& t = w.timers;
    std::size_t touching = 0;
    for (double o : w.contacts.overlap) touching += o > 0;
    for (double o : w.wall_contacts.overlap) touching += o > 0;
    info["stages"] = stage_seconds(t);
    info["stages"]["steps"] = t.steps;
    info["stages"]["candidate_evaluations"] = t.contact_evaluations;
    info["stages"]["node_checks"] = t.node_checks;
    info["stages"]["final_contacts"] = touching;
    // Time inside step() only (no set-up, output or checkpoints): what peers call loop time.
    info["loop_time"] = t.in_step();
  }
  if (test)
    for (const auto& [name, c] : stage_clock) {
      nlohmann::json engine = stage_seconds(c.engine);
      engine["outside_step_s"] = c.wall - c.engine.in_step();
      info[std::string(test->name()) + "_stages"][name] = {{"wall_time", c.wall}, {"steps", c.steps}, {"engine", engine}};
    }
  if (lost.file) info["lost"] = {{"file", "lost.csv"}, {"bodies", lost.rows}};
  if (broken.file) info["breakage"] = {{"file", "breakage.csv"}, {"splits", broken.rows}};
  lost.close();
  broken.close();
  info["final_step"] = w.step;
  info["final_time"] = w.time;
  if (!res.message.empty()) info["message"] = res.message;
  write_info(res.status == RunStatus::Completed ? "completed"
             : res.status == RunStatus::Interrupted ? "interrupted"
                                                    : "blown_up");
  return res;
}

}  // namespace grainlab::app
