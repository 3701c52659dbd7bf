// The grainlab command: run, check, default, keys, templates, export, analyze.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "analysis/analyze.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "app/keys.hpp"
#include "app/preflight.hpp"
#include "app/runner.hpp"
#include "app/scenario.hpp"
#include "io/vtu.hpp"
#include "shapes/level_set.hpp"
#include "sim/step.hpp"

namespace fs = std::filesystem;
using namespace grainlab;

namespace {

int cmd_run(const std::string& file, const std::string& out, int threads, const std::vector<std::string>& sets,
            const std::string& restart, bool quiet, std::uint64_t stop_after) {
  app::RunOptions opt;
  opt.out_dir = out;
  opt.threads = threads;
  opt.progress = !quiet;
  opt.stop_after = stop_after;
  if (threads > 0) set_threads(threads);
  app::Scenario sc;
  if (!restart.empty()) {
    opt.restart = read_checkpoint(restart);
    if (file.empty()) sc = app::load_scenario(opt.restart->scenario_text, restart + " (scenario)", sets, &*opt.restart);
    else {
      std::ifstream f(file);
      if (!f) throw InputError(file + ": cannot open scenario file");
      std::stringstream s;
      s << f.rdbuf();
      sc = app::load_scenario(s.str(), file, sets, &*opt.restart);
    }
  } else if (file.empty()) {
    sc = app::load_scenario(app::default_scenario_text(), "<built-in default>", sets);
  } else {
    sc = app::load_scenario_file(file, sets);
  }
  if (!quiet)
    std::fprintf(stderr, "grainlab %s: %s, %zu particles, %zu walls, dt = %.4g s, %llu steps, %d threads -> %s\n",
                 GRAINLAB_VERSION, sc.name.c_str(), sc.world.particles.size(), sc.world.walls.size(), sc.world.dt,
                 static_cast<unsigned long long>(sc.total_steps), max_threads(), out.c_str());
  app::install_signal_handlers();
  const app::RunResult r = app::run_scenario(sc, opt);
  if (!quiet || r.status != app::RunStatus::Completed)
    std::fprintf(stderr, "%s: %llu steps in %.2f s (%.3g particle-steps/s)%s%s\n",
                 r.status == app::RunStatus::Completed ? "done" : "stopped",
                 static_cast<unsigned long long>(r.steps_done), r.wall_seconds, r.particle_steps_per_second,
                 r.message.empty() ? "" : "; ", r.message.c_str());
  switch (r.status) {
    case app::RunStatus::Completed: return 0;
    case app::RunStatus::Interrupted: return 130;
    case app::RunStatus::BlownUp: return 3;
  }
  return 0;
}

int cmd_check(const std::string& file, const std::vector<std::string>& sets) {
  app::Scenario sc = file.empty() ? app::load_scenario(app::default_scenario_text(), "<built-in default>", sets)
                                 : app::load_scenario_file(file, sets);
  prepare(sc.world);  // contacts at the start, for the overlap test
  const std::vector<app::Finding> findings = app::preflight(sc);
  const auto& t = sc.time_step;
  const World& w = sc.world;
  const bool refused = std::any_of(findings.begin(), findings.end(), [](const app::Finding& f) { return f.error; });
  std::printf("%s: %s\n", sc.name.c_str(), refused ? "refused (see the errors below)" : "valid");
  std::printf("  particles              %zu\n", w.particles.size());
  if (w.dimension == 2) std::printf("  dimension              2 (discs of thickness %g m, motion in x-y)\n", w.thickness);
  if (w.clumps.size() > 0)
    std::printf("  clumps                 %zu (%zu member spheres, %zu shapes)\n", w.clumps.size(), w.clumps.members(),
                w.clump_shapes.size());
  std::printf("  walls                  %zu\n", w.walls.size());
  std::printf("  materials              %zu\n", w.materials.size());
  std::printf("  total mass             %.6g kg\n", t.total_mass);
  std::printf("  reference impact speed %.6g m/s\n", t.reference_speed);
  std::printf("  critical time step     %.6g s (%s)\n", t.critical, t.stiffest.c_str());
  if (t.rayleigh > 0) std::printf("  Rayleigh time step     %.6g s\n", t.rayleigh);
  std::printf("  expected contact time  %.6g s\n", t.contact_time);
  std::printf("  time step              %.6g s (%s", w.dt, sc.dt_from_file ? "from file" : "derived");
  if (t.critical > 0) std::printf(", %.3g of critical", w.dt / t.critical);
  if (t.contact_time > 0) std::printf(", %.1f steps per contact", t.contact_time / w.dt);
  std::printf(")\n");
  std::printf("  steps                  %llu (%.6g s)\n", static_cast<unsigned long long>(sc.total_steps),
              double(sc.total_steps) * w.dt);
  std::printf("  neighbour skin         %.6g m\n", w.neighbors.skin);
  if (!w.templates.empty()) {
    std::size_t bytes = 0, nodes = 0, grains = 0;
    for (const auto& tpl : w.templates) { bytes += tpl.bytes(); nodes += tpl.nodes.size(); }
    for (std::uint32_t s : w.particles.shape) grains += s != ParticleStore::kSphere;
    std::printf("  level-set templates    %zu (%zu surface nodes, %.3g MB in all, %.3g kB per template)\n",
                w.templates.size(), nodes, bytes / 1e6, bytes / 1e3 / double(w.templates.size()));
    std::printf("  level-set grains       %zu (templates shared; per grain %zu bytes of state)\n", grains,
                std::size_t(sizeof(Vec3) * 6 + sizeof(Quat) + sizeof(double) * 3 + sizeof(std::uint32_t) * 3 + 1));
  }
  if (const auto e = app::level_set_patches(sc))
    std::printf("  level-set contacts     at %.3g Pa: overlap %.3g m, patch radius %.3g m = %.3g node spacings (%.3g m), "
                "~%.3g nodes in a patch (medians over templates; least %.3g spacings, \"%s\")\n",
                e->stress, e->overlap, e->patch_radius, e->spacings, e->spacing, e->nodes, e->least_spacings,
                e->least_template.c_str());
  for (const app::Finding& f : findings) std::printf("%s: %s\n", f.error ? "error" : "warning", f.message.c_str());
  return refused ? 2 : 0;
}

// Builds the [[template]] shapes of a file (nothing else in it is read), prints one line each
// and optionally writes them as a template library (load it with kind = "file": no rebuilding).
int cmd_templates(const std::string& file, const std::vector<std::string>& sets, const std::string& library) {
  const std::vector<shapes::LevelSetShape> ts = app::load_templates_file(file, sets);
  std::printf("%-24s %12s %12s %12s %7s %14s %9s\n", "name", "volume[m3]", "r_eq[m]", "r_bound[m]", "nodes", "grid", "kB");
  std::size_t bytes = 0;
  for (const auto& t : ts) {
    bytes += t.bytes();
    std::printf("%-24s %12.5g %12.5g %12.5g %7zu %4dx%4dx%4d %9.1f\n", t.name.c_str(), t.volume, t.equivalent_radius,
                t.bounding_radius, t.nodes.size(), t.grid.n[0], t.grid.n[1], t.grid.n[2], t.bytes() / 1e3);
  }
  std::printf("%zu templates, %.3g MB (%.3g kB each)\n", ts.size(), bytes / 1e6, bytes / 1e3 / double(ts.size()));
  if (!library.empty()) {
    shapes::write_template_library(library, ts);
    std::printf("wrote %s\n", library.c_str());
  }
  return 0;
}

std::vector<std::pair<std::uint64_t, fs::path>> list_frames(const std::string& out) {
  std::vector<std::pair<std::uint64_t, fs::path>> frames;
  const fs::path dir = fs::path(out) / "frames";
  if (!fs::exists(dir)) throw InputError(out + ": no frames/ folder (is this a grainlab output folder?)");
  const std::regex name("particles_(\\d+)\\.vtu");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string fn = e.path().filename().string();
    if (std::regex_match(fn, m, name)) frames.push_back({std::stoull(m[1]), e.path()});
  }
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) throw InputError(out + ": no particle frames in frames/");
  return frames;
}

int cmd_export(const std::string& out, const std::string& frame, const std::string& format, const std::string& dest,
               bool orientation) {
  const auto frames = list_frames(out);
  fs::path chosen;
  std::uint64_t step = 0;
  if (frame == "last") {
    std::tie(step, chosen) = frames.back();
  } else {
    std::uint64_t want;
    try { want = std::stoull(frame); } catch (...) { throw InputError("--frame " + frame + ": give a step number or 'last'"); }
    for (const auto& [s, p] : frames)
      if (s == want) { step = s; chosen = p; }
    if (chosen.empty())
      throw InputError(fmt::format("--frame {}: no frame at that step; frames exist at steps {} ... {} ({} frames)", frame,
                                   frames.front().first, frames.back().first, frames.size()));
  }
  const io::VtuArrays a = io::read_vtu(chosen.string());
  for (const char* k : {"id", "velocity", "angular_velocity", "radius", "Points"})
    if (!a.data.count(k)) throw InputError(chosen.string() + ": frame lacks array " + k);
  const auto& id = a.data.at("id");
  const auto& x = a.data.at("Points");
  const auto& v = a.data.at("velocity");
  const auto& wv = a.data.at("angular_velocity");
  const auto& r = a.data.at("radius");
  std::FILE* f = stdout;
  if (!dest.empty() && dest != "-") {
    f = std::fopen(dest.c_str(), "w");
    if (!f) throw InputError("cannot write " + dest);
  }
  if (format == "csv") {
    // --orientation appends the pose and size of grains: quaternion (body -> world) and the
    // equivalent-volume radius (= radius for spheres; radius is the bounding radius).
    const std::vector<double>* q = a.data.count("orientation") ? &a.data.at("orientation") : nullptr;
    const std::vector<double>* req = a.data.count("equivalent_radius") ? &a.data.at("equivalent_radius") : nullptr;
    if (orientation && (!q || !req)) throw InputError(chosen.string() + ": frame lacks orientation / equivalent_radius");
    // Units in the names, "x [m]" (pandas keeps them, numpy's names=True reads x_m); `analyze
    // --tables` reads the names without them.
    std::fprintf(f, "id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s],radius [m]%s\n",
                 orientation ? ",qw,qx,qy,qz,equivalent_radius [m]" : "");
    for (std::size_t i = 0; i < a.n_points; ++i) {
      std::fprintf(f, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", (long long)id[i], x[3 * i],
                   x[3 * i + 1], x[3 * i + 2], v[3 * i], v[3 * i + 1], v[3 * i + 2], wv[3 * i], wv[3 * i + 1],
                   wv[3 * i + 2], r[i]);
      if (orientation)
        std::fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g", (*q)[4 * i], (*q)[4 * i + 1], (*q)[4 * i + 2], (*q)[4 * i + 3],
                     (*req)[i]);
      std::fprintf(f, "\n");
    }
  } else {
    // ASCII VTU: the same arrays, readable by any VTK reader without the appended block.
    std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                    "<UnstructuredGrid>\n<Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", a.n_points, a.n_points);
    auto arr = [&](const char* name, const char* type, const std::vector<double>& vals, int comps) {
      std::fprintf(f, "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n", type, name, comps);
      for (double d : vals) type[0] == 'F' ? std::fprintf(f, "%.17g ", d) : std::fprintf(f, "%lld ", (long long)d);
      std::fprintf(f, "\n</DataArray>\n");
    };
    std::fprintf(f, "<Points>\n");
    arr("Points", "Float64", x, 3);
    std::fprintf(f, "</Points>\n<PointData>\n");
    for (const auto& [name, vals] : a.data)
      if (name != "Points" && name != "connectivity" && name != "offsets" && name != "types")
        arr(name.c_str(), (name == "id" || name == "material" || name == "shape") ? "Int64" : "Float64", vals,
            a.components.at(name));
    std::fprintf(f, "</PointData>\n<Cells>\n");
    std::vector<double> conn(a.n_points), offs(a.n_points), types(a.n_points, 1);
    for (std::size_t i = 0; i < a.n_points; ++i) { conn[i] = double(i); offs[i] = double(i + 1); }
    arr("connectivity", "Int64", conn, 1);
    arr("offsets", "Int64", offs, 1);
    arr("types", "UInt8", types, 1);
    std::fprintf(f, "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
  }
  if (f != stdout) std::fclose(f);
  (void)step;
  return 0;
}

// Words on the command line that name no command or option: reported by name with exit 2, like
// other bad input (returns 0 if there are none). Left to CLI11, an unknown command is a missing
// one (106), an unknown option an extra argument (109), and --help or --version win over both,
// so `grainlab nonsense --help` would print help and succeed. CLI11 files away every word it
// cannot place before it acts on help, so the leftovers are checked whatever it threw: at the
// top level (no positionals) a plain word is a mistyped command; a command's surplus positional
// arguments stay CLI11's extras error (109).
int report_unknown(const CLI::App& app) {
  const auto all = app.get_subcommands(std::function<bool(const CLI::App*)>{});
  auto is_option = [](const std::string& w) { return w.size() > 1 && w[0] == '-'; };
  auto name = [](const std::string& w) { return w.substr(0, w.find('=')); };  // --opt=value
  const auto top = app.remaining();
  for (const std::string& w : top)
    if (!is_option(w)) {
      std::string commands;
      for (const CLI::App* sub : all) commands += (commands.empty() ? "" : ", ") + sub->get_name();
      std::fprintf(stderr, "grainlab: unknown command '%s' (commands: %s; see grainlab --help)\n", w.c_str(),
                   commands.c_str());
      return 2;
    }
  if (!top.empty()) {
    std::fprintf(stderr, "grainlab: unknown option '%s' (see grainlab --help)\n", name(top.front()).c_str());
    return 2;
  }
  for (const CLI::App* sub : all)
    for (const std::string& w : sub->remaining())
      if (is_option(w)) {
        const std::string cmd = "grainlab " + sub->get_name();
        std::fprintf(stderr, "%s: unknown option '%s' (see %s --help)\n", cmd.c_str(), name(w).c_str(), cmd.c_str());
        return 2;
      }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grainlab: discrete element laboratory for granular shear bands"};
  app.set_version_flag("--version", std::string("grainlab ") + GRAINLAB_VERSION);
  app.require_subcommand(1);

  std::string file, out = "out", restart, frame = "last", format = "csv", dest;
  int threads = 0;
  bool quiet = false;
  std::uint64_t stop_after = 0;
  std::vector<std::string> sets;

  auto* run = app.add_subcommand("run", "run a scenario (the built-in default if no file is given)");
  run->add_option("scenario", file, "scenario file (TOML); omit for the built-in default");
  run->add_option("-o,--out", out, "output folder")->capture_default_str();
  run->add_option("-j,--threads", threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);
  run->add_option("--set", sets, "override a scenario key: --set simulation.duration=0.01")->allow_extra_args(false);
  run->add_option("--restart", restart, "continue from a checkpoint file");
  run->add_flag("-q,--quiet", quiet, "no progress output");
  run->add_option("--stop-after", stop_after, "stop (with a checkpoint) after this many steps")->group("");

  auto* check = app.add_subcommand("check", "validate a scenario and print derived figures");
  check->add_option("scenario", file, "scenario file (TOML); omit for the built-in default");
  check->add_option("--set", sets, "override a scenario key")->allow_extra_args(false);

  auto* def = app.add_subcommand("default", "print the built-in scenario (the main job) as TOML, to copy and edit");

  std::string keys_table;
  auto* keys = app.add_subcommand("keys", "list the scenario tables, or one table's keys with types, defaults, ranges, units");
  keys->add_option("table", keys_table, "a table: simulation, output, material, wall, triaxial.membrane, ...");

  std::string library;
  auto* tpl = app.add_subcommand("templates", "build the scenario's level-set templates, list them, save a library");
  tpl->add_option("scenario", file, "file with [[template]] tables (other tables are not read)")->required();
  tpl->add_option("--set", sets, "override a scenario key")->allow_extra_args(false);
  tpl->add_option("-o,--output", library, "write the templates to this library file (read it with kind = \"file\")");

  auto* exp = app.add_subcommand("export", "export a frame of an output folder");
  exp->add_option("out", out, "output folder of a run")->required();
  exp->add_option("--frame", frame, "step number of the frame, or 'last'")->capture_default_str();
  exp->add_option("--format", format, "csv | vtu")->check(CLI::IsMember({"csv", "vtu"}))->capture_default_str();
  exp->add_option("-o,--output", dest, "file to write (default: standard output)");
  bool orientation = false;
  exp->add_flag("--orientation", orientation, "csv: append qw,qx,qy,qz,equivalent_radius");

  analysis::AnalyzeOptions an;
  auto* ana = app.add_subcommand("analyze", "shear-band analysis of a run's frames (3D, or a 2D biaxial run's measures) or of measured grain tables");
  ana->add_option("out", an.out, "output folder of a run");
  ana->add_option("--tables", an.tables, "CSV grain tables (id,x,y,z[,qw,qx,qy,qz][,volume|radius]) in time order");
  ana->add_option("--increment", an.increment, "pair frames every this much axial strain (default 0.01 for a triaxial run)");
  ana->add_option("--frames", an.frames, "analyse this pair of frames: FROM TO (steps)")->expected(2);
  ana->add_option("--strains", an.strains, "analyse the shear frames nearest to these axial strains: FROM TO")->expected(2);
  ana->add_option("-o,--output", an.dest, "folder to write (default OUT/analysis, or ./analysis for tables)");
  ana->add_option("--k", an.k, "band grains: field above mean + k standard deviations")->capture_default_str();
  ana->add_option("--d50", an.d50, "median grain diameter [length unit of the input] (default: from volumes or radii)");
  ana->add_option("--band-field", an.band_field,
                  "field that marks the band: eps_s | rotation | effective_strain (default eps_s; 2D runs: rotation)")
      ->check(CLI::IsMember({"eps_s", "rotation", "effective_strain"}));
  ana->add_option("--sieves", an.sieves,
                  "2D runs: the fractal fits' sieve range LO HI [m] (default: the smallest grain to the largest)")
      ->expected(2);
  ana->add_option("--friction", an.friction,
                  "2D runs: the friction coefficient of the friction mobilisation |f_t| / (mu f_n) (default: the grains' "
                  "material's, from OUT/run.json)")
      ->check(CLI::NonNegativeNumber);
  ana->add_option("--band-thickness", an.band_thickness,
                  "band volume: grains within half this many D50 of the band (0: its measured half width; the LS-DEM study: 10)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  ana->add_option("--slice-thickness", an.slice_thickness,
                  "write slice_<from>_<to>.csv: every contact with both centres within half this of the section [length] "
                  "(the LS-DEM study: 1.4 mm)")
      ->check(CLI::NonNegativeNumber);
  ana->add_flag("--peak-band", an.peak_band,
                "use the band found at the peak stress ratio as the band volume of the increments before it (the LS-DEM study)");
  ana->add_option("--effective-rotation", an.effective_rotation,
                  "the pair rotation of the effective strain: smallest | spherical (the PFC3D study's, from the branch's "
                  "spherical angles)")
      ->check(CLI::IsMember({"smallest", "spherical"}))
      ->capture_default_str();
  ana->add_flag("--cumulative", an.cumulative,
                "every increment starts at the first shear frame (strain since shearing began), not at the previous one");
  ana->add_option("--spheres", an.spheres, "CSV x,y,z,radius of porosity measurement spheres (default: three on the axis)");
  ana->add_option("--figures", an.figures, "PNG figures: last (increment) | all | none")
      ->check(CLI::IsMember({"last", "all", "none"}))
      ->capture_default_str();
  ana->add_option("--angles", an.angles, "shear cell tables: the shear angle (the upper piston's turn) of each table [deg]");
  ana->add_option("--lower-angles", an.lower_angles, "shear cell tables: the lower piston's turn at each table [deg] (default 0)");
  ana->add_option("--vane-top", an.vane_tops,
                  "shear cell tables: z of the upper edge of the lower piston's vanes (the measures' z = 0), one for all or one per "
                  "table [length] (default 0)");
  ana->add_option("--cell-radius", an.cell_radius, "shear cell: R [length] (a run: its [shear_cell] radius)")
      ->check(CLI::PositiveNumber);
  ana->add_option("--cg-width", an.cg_widths,
                  "shear cell: coarse-graining widths [length] (default 0.29 and 0.5 x50: the study's 8.8 and 14.9 um)");
  ana->add_option("--radial-bin", an.radial_bin, "shear cell: the band fit's radial bins [length] (default x50: the study's 0.03 mm)")
      ->check(CLI::PositiveNumber);
  ana->add_option("--slab-top", an.slab_top,
                  "shear cell: radial profiles and solid fraction over 0 < z < this above the lower face [length] (default 23 x50: "
                  "the study's 0.7 mm)")
      ->check(CLI::PositiveNumber);
  ana->add_option("-j,--threads", threads, "threads (default: all cores)");
  ana->add_flag("-q,--quiet", an.quiet, "no summary lines");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const int rc = report_unknown(app)) return rc;
    return app.exit(e);
  }
  try {
    if (*run) {
      // A restart without -o continues in the checkpoint's own output folder (OUT/checkpoints/…).
      if (!restart.empty() && run->count("--out") == 0) {
        const std::filesystem::path dir = std::filesystem::path(restart).parent_path();
        if (dir.filename() == "checkpoints") out = dir.parent_path().empty() ? "." : dir.parent_path().string();
      }
      return cmd_run(file, out, threads, sets, restart, quiet, stop_after);
    }
    if (*check) return cmd_check(file, sets);
    if (*def) {
      std::fputs(app::default_scenario_text(), stdout);
      return 0;
    }
    if (*keys) {
      std::fputs(app::describe_keys(app::scenario_key_tables(), keys_table).c_str(), stdout);
      return 0;
    }
    if (*tpl) return cmd_templates(file, sets, library);
    if (*exp) return cmd_export(out, frame, format, dest, orientation);
    if (*ana) {
      if (threads > 0) set_threads(threads);
      analysis::analyze(an, std::cerr);
      return 0;
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const BlowUpError& e) {
    std::fprintf(stderr, "error: simulation blew up: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
