#include "analysis/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <limits>
#include <chrono>
#include <numbers>
#include <regex>
#include <string>

#include <fmt/format.h>

#include "analysis/coarse_grain.hpp"
#include "analysis/csv.hpp"
#include "core/binary_io.hpp"
#include "core/error.hpp"

namespace grainlab::analysis {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string(); }

// 0, h, 2h, ... up to `top` (at least two points).
std::vector<double> grid(double lo, double top, double h) {
  std::vector<double> g;
  for (double x = lo; x <= top + 1e-9 * h; x += h) g.push_back(x);
  if (g.size() < 2) g = {lo, top};
  return g;
}

// The grains relative to the cell: positions with z up from the lower face, their volumes.
struct Relative {
  std::vector<Vec3> x;
  std::vector<double> volume;
  double z_top = 0;  // the highest grain's top
};
Relative relative(const CellSnapshot& s) {
  Relative rel;
  const GrainSet& g = s.grains;
  for (std::size_t i = 0; i < g.size(); ++i) {
    rel.x.push_back({g.pos[i].x, g.pos[i].y, g.pos[i].z - s.vane_top});
    rel.volume.push_back(g.volume[i]);
    rel.z_top = std::max(rel.z_top, rel.x.back().z + std::cbrt(3 * g.volume[i] / (4 * kPi)));
  }
  return rel;
}

// The normalised angular velocity of a grain between two snapshots, and where it was.
struct Turn {
  std::int64_t id;
  double r, z, v;
};
std::vector<Turn> turns(const CellSnapshot& a, const CellSnapshot& b, const CellAnalysisOptions& opt) {
  const double up = (b.angle - a.angle) * kDeg, low = (b.lower_angle - a.lower_angle) * kDeg;
  std::vector<Turn> t;
  if (!(std::fabs(up - low) > 0)) return t;
  const Pairing p = pair_by_id(a.grains, b.grains);
  for (std::size_t k = 0; k < p.a.size(); ++k) {
    const Vec3 &xa = a.grains.pos[p.a[k]], &xb = b.grains.pos[p.b[k]];
    const double ta = std::atan2(xa.y - opt.axis_y, xa.x - opt.axis_x), tb = std::atan2(xb.y - opt.axis_y, xb.x - opt.axis_x);
    const double turn = std::remainder(tb - ta, 2 * kPi);  // (in (-pi, pi]: increments below half a turn)
    const double r = 0.5 * (std::hypot(xa.x - opt.axis_x, xa.y - opt.axis_y) + std::hypot(xb.x - opt.axis_x, xb.y - opt.axis_y));
    const double z = 0.5 * (xa.z - a.vane_top + xb.z - b.vane_top);
    t.push_back({a.grains.id[p.a[k]], r, z, (up - turn) / (up - low)});
  }
  return t;
}

// v(z) of the grains, smoothed by a Gaussian of width w on the grid z, where at least half a
// grain's weight lies: the profile the band is fitted to.
void smoothed_profile(const std::vector<Turn>& t, const std::vector<double>& z, double w, std::vector<double>& zs,
                      std::vector<double>& vs) {
  zs.clear();
  vs.clear();
  for (double zk : z) {
    double s = 0, sv = 0;
    for (const Turn& g : t) {
      const double d = (zk - g.z) / w;
      if (std::fabs(d) > 6) continue;
      const double e = std::exp(-0.5 * d * d);
      s += e;
      sv += e * g.v;
    }
    if (s >= 0.5) {
      zs.push_back(zk);
      vs.push_back(sv / s);
    }
  }
}

}  // namespace

CellAnalysisSummary analyze_cell_snapshots(const std::vector<CellSnapshot>& snaps, const CellAnalysisOptions& given,
                                           const std::string& dest) {
  if (snaps.empty()) throw InputError("shear cell analysis: no snapshots");
  if (!(given.radius > 0)) throw InputError("shear cell analysis: the cell's radius is needed (> 0)");
  for (const CellSnapshot& s : snaps)
    if (s.grains.volume.size() != s.grains.size() || s.grains.size() == 0)
      throw InputError(s.grains.source + ": the shear cell analysis needs grains with volumes (a volume or radius column)");
  CellAnalysisOptions opt = given;
  CellAnalysisSummary sum;
  sum.x50 = opt.x50 > 0 ? opt.x50 : d50_by_volume(snaps.front().grains);
  const double x50 = sum.x50;
  if (opt.widths.empty()) opt.widths = {8.8 / 30 * x50, 14.9 / 30 * x50};
  if (!(opt.radial_bin > 0)) opt.radial_bin = x50;
  if (!(opt.slab_top > 0)) opt.slab_top = 0.7e-3 / 30e-6 * x50;
  const double w_min = *std::min_element(opt.widths.begin(), opt.widths.end());
  if (!(opt.grid > 0)) opt.grid = 0.5 * w_min;
  fs::create_directories(dest);
  const fs::path out(dest);
  const Vec3 axis{opt.axis_x, opt.axis_y, 0};
  const std::vector<double> rs = grid(0, opt.radius, opt.grid);

  // Profiles and the solid fraction, every snapshot and width.
  std::string axial = "snapshot,angle_deg,w,z,number_density,solid_fraction\n";
  std::string radial = "snapshot,angle_deg,w,r,number_density,solid_fraction\n";
  std::string solid = "snapshot,angle_deg,grains,solid_fraction_slab,slab_top\n";
  for (const CellSnapshot& s : snaps) {
    const Relative rel = relative(s);
    const std::vector<double> zs = grid(0, rel.z_top, opt.grid);
    for (double w : opt.widths) {
      const auto n = axial_profile(rel.x, {}, opt.radius, zs, w);
      const auto phi = axial_profile(rel.x, rel.volume, opt.radius, zs, w);
      for (std::size_t k = 0; k < zs.size(); ++k)
        axial += fmt::format("{},{},{},{},{},{}\n", s.name, num(s.angle), num(w), num(zs[k]), num(n[k]), num(phi[k]));
      const auto nr = radial_profile(rel.x, {}, axis, rs, 0, opt.slab_top, w);
      const auto phir = radial_profile(rel.x, rel.volume, axis, rs, 0, opt.slab_top, w);
      for (std::size_t k = 0; k < rs.size(); ++k)
        radial += fmt::format("{},{},{},{},{},{}\n", s.name, num(s.angle), num(w), num(rs[k]), num(nr[k]), num(phir[k]));
    }
    // The slab's solid fraction: the grains' volume in it (each spread by the widest kernel
    // along z, so that a grain cut by the slab's faces counts in part) over pi R^2 slab_top.
    const std::vector<double> zslab = grid(0, opt.slab_top, opt.grid);
    const auto phi = axial_profile(rel.x, rel.volume, opt.radius, zslab, w_min);
    double mean = 0;
    for (std::size_t k = 0; k < zslab.size(); ++k) mean += phi[k] * ((k == 0 || k + 1 == zslab.size()) ? 0.5 : 1.0);
    mean /= double(zslab.size() - 1);
    solid += fmt::format("{},{},{},{},{}\n", s.name, num(s.angle), s.grains.size(), num(mean), num(opt.slab_top));
    ++sum.snapshots;
  }
  write_file_atomic((out / "profiles_axial.csv").string(), axial);
  write_file_atomic((out / "profiles_radial.csv").string(), radial);
  write_file_atomic((out / "solid_fraction.csv").string(), solid);

  // 2D maps of the first and the last snapshot, on a grid of each width.
  std::vector<const CellSnapshot*> ends{&snaps.front()};
  if (snaps.size() > 1) ends.push_back(&snaps.back());
  for (const CellSnapshot* s : ends) {
    const Relative rel = relative(*s);
    std::string map = "w,r,z,number_density,solid_fraction\n";
    for (double w : opt.widths) {
      const std::vector<double> r = grid(0, opt.radius, w), z = grid(0, rel.z_top, w);
      const auto n = axisymmetric_field(rel.x, {}, axis, r, z, w);
      const auto phi = axisymmetric_field(rel.x, rel.volume, axis, r, z, w);
      for (std::size_t a = 0; a < r.size(); ++a)
        for (std::size_t b = 0; b < z.size(); ++b)
          map += fmt::format("{},{},{},{},{}\n", num(w), num(r[a]), num(z[b]), num(n[a * z.size() + b]), num(phi[a * z.size() + b]));
    }
    write_file_atomic((out / ("maps_" + s->name + ".csv")).string(), map);
  }

  // The band between consecutive snapshots: per radial bin and over the whole section.
  std::string band = "from,to,angle_from_deg,angle_to_deg,r_lo,r_hi,grains,z_sb,se_z_sb,w_sb,se_w_sb,z_sb_x50,two_w_sb_x50,rms,ok\n";
  std::vector<Turn> last;
  std::string last_name;
  const int bins = std::max(1, int(std::ceil(opt.radius / opt.radial_bin - 1e-9)));
  for (std::size_t k = 0; k + 1 < snaps.size(); ++k) {
    const std::vector<Turn> t = turns(snaps[k], snaps[k + 1], opt);
    if (t.empty()) continue;
    double z_lo = 0, z_top = 0;  // (grains between the vanes, below z = 0, move with the lower piston: they count)
    for (const Turn& g : t) { z_lo = std::min(z_lo, g.z); z_top = std::max(z_top, g.z); }
    const std::vector<double> zs = grid(z_lo, z_top, opt.grid);
    auto row = [&](double r_lo, double r_hi) {
      std::vector<Turn> in;
      for (const Turn& g : t)
        if (g.r >= r_lo && g.r < r_hi) in.push_back(g);
      std::vector<double> zf, vf;
      smoothed_profile(in, zs, w_min, zf, vf);
      const ErfFit f = fit_erf_band(zf, vf);
      band += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", snaps[k].name, snaps[k + 1].name, num(snaps[k].angle),
                          num(snaps[k + 1].angle), num(r_lo), num(r_hi), in.size(), f.ok ? num(f.z_sb) : "",
                          f.ok ? num(f.se_z) : "", f.ok ? num(f.w_sb) : "", f.ok ? num(f.se_w) : "",
                          f.ok ? num(f.z_sb / x50) : "", f.ok ? num(2 * f.w_sb / x50) : "", f.ok ? num(f.rms) : "", f.ok ? 1 : 0);
    };
    row(0, std::numeric_limits<double>::infinity());  // (the whole section, grains in the gap too: r_hi empty)
    for (int b = 0; b < bins; ++b) row(b * opt.radial_bin, std::min((b + 1) * opt.radial_bin, opt.radius * (1 + 1e-9)));
    ++sum.increments;
    last = t;
    last_name = snaps[k].name + "_" + snaps[k + 1].name;
  }
  write_file_atomic((out / "band.csv").string(), band);
  if (!last.empty()) {
    std::string v = "id,r,z,v\n";
    for (const Turn& g : last) v += fmt::format("{},{},{},{}\n", g.id, num(g.r), num(g.z), num(g.v));
    write_file_atomic((out / ("velocity_" + last_name + ".csv")).string(), v);
  }
  return sum;
}

namespace {

// history.csv's rows: step, shear angle, stage, lower face.
struct CellHistory {
  std::vector<double> step, angle, lower_face;
  std::vector<std::string> stage;
};

std::vector<std::string> header_of(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  if (!f || !std::getline(f, line)) return {};
  std::vector<std::string> h;
  for (std::string_view v : split_csv(line)) h.emplace_back(csv_column_name(v));
  return h;
}

CellHistory read_cell_history(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw InputError(p.string() + ": missing (the shear angle of each frame)");
  const std::vector<std::string> h = header_of(p);
  const int cs = csv_column(h, "step"), ca = csv_column(h, "shear_angle"), cg = csv_column(h, "stage"),
            cl = csv_column(h, "lower_face");
  for (auto [c, name] : {std::pair{cs, "step"}, {ca, "shear_angle"}, {cg, "stage"}, {cl, "lower_face"}})
    if (c < 0) throw InputError(p.string() + ": no column '" + name + "' (a [shear_cell] run of an older grainlab?)");
  CellHistory ch;
  std::string line;
  std::getline(f, line);
  for (std::size_t n = 2; std::getline(f, line); ++n) {
    if (skip_csv_line(line)) continue;
    const auto v = split_csv(line);
    if (int(v.size()) <= std::max({cs, ca, cg, cl})) throw InputError(fmt::format("{}:{}: too few columns", p.string(), n));
    ch.step.push_back(csv_number(v[cs], p.string(), n, "step"));
    ch.angle.push_back(csv_number(v[ca], p.string(), n, "shear_angle"));
    ch.lower_face.push_back(csv_number(v[cl], p.string(), n, "lower_face"));
    ch.stage.emplace_back(v[cg]);
  }
  return ch;
}

// R and the vane height of the run's [shear_cell] (run.json's configuration).
std::pair<double, double> cell_of_run(const fs::path& out) {
  const fs::path p = out / "run.json";
  std::ifstream f(p);
  const char* fix = "; give --cell-radius";
  if (!f) throw InputError(p.string() + ": missing (the cell's radius)" + std::string(fix));
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    const nlohmann::json& c = j.at("configuration").at("shear_cell");  // (the scenario as it ran, --set applied)
    return {c.at("radius").get<double>(), c.at("vane_height").get<double>()};
  } catch (const std::exception& e) {
    throw InputError(p.string() + ": cannot read the scenario's [shear_cell] radius (" + e.what() + ")" + fix);
  }
}

}  // namespace

bool is_shear_cell_analysis(const AnalyzeOptions& opt) {
  if (!opt.tables.empty()) return !opt.angles.empty();
  if (opt.out.empty()) return false;
  return csv_column(header_of(fs::path(opt.out) / "history.csv"), "shear_angle") >= 0;
}

AnalyzeSummary analyze_shear_cell(const AnalyzeOptions& opt, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  for (auto [set, name] : {std::pair{opt.increment > 0, "--increment"}, {!opt.frames.empty(), "--frames"},
                           {!opt.strains.empty(), "--strains"}, {opt.cumulative, "--cumulative"}, {opt.peak_band, "--peak-band"},
                           {!opt.spheres.empty(), "--spheres"}})
    if (set) throw InputError(std::string(name) + " is for triaxial runs; a shear cell pairs consecutive snapshots");
  CellAnalysisOptions co;
  co.radius = opt.cell_radius;
  co.widths = opt.cg_widths;
  co.radial_bin = opt.radial_bin;
  co.slab_top = opt.slab_top;
  co.x50 = opt.d50;
  for (double w : co.widths)
    if (!(w > 0)) throw InputError("--cg-width: the widths must be > 0");
  std::vector<CellSnapshot> snaps;
  fs::path dest = opt.dest;
  if (!opt.tables.empty()) {
    if (!opt.out.empty()) throw InputError("give an OUT folder or --tables, not both");
    const std::size_t n = opt.tables.size();
    if (opt.angles.size() != n) throw InputError(fmt::format("--angles: give one shear angle per table ({} tables, {} angles)", n, opt.angles.size()));
    if (!opt.lower_angles.empty() && opt.lower_angles.size() != n)
      throw InputError(fmt::format("--lower-angles: give one per table ({} tables)", n));
    if (!opt.vane_tops.empty() && opt.vane_tops.size() != 1 && opt.vane_tops.size() != n)
      throw InputError(fmt::format("--vane-top: give one for all tables or one per table ({} tables)", n));
    if (!(co.radius > 0)) throw InputError("--cell-radius: the cell's radius R (in the tables' length unit) is needed for tables");
    for (std::size_t k = 0; k < n; ++k) {
      CellSnapshot s;
      s.name = fs::path(opt.tables[k]).stem().string();
      s.grains = read_grain_table(opt.tables[k]);
      s.angle = opt.angles[k];
      s.lower_angle = opt.lower_angles.empty() ? 0.0 : opt.lower_angles[k];
      s.vane_top = opt.vane_tops.empty() ? 0.0 : opt.vane_tops[opt.vane_tops.size() == 1 ? 0 : k];
      snaps.push_back(std::move(s));
    }
    if (dest.empty()) dest = "analysis";
  } else {
    const fs::path out(opt.out);
    if (!opt.angles.empty() || !opt.lower_angles.empty() || !opt.vane_tops.empty())
      throw InputError("--angles, --lower-angles and --vane-top are for tables; a run's come from its history.csv");
    const auto [radius, vane_height] = cell_of_run(out);
    if (!(co.radius > 0)) co.radius = radius;
    const CellHistory h = read_cell_history(out / "history.csv");
    if (h.step.empty()) throw InputError((out / "history.csv").string() + ": no rows");
    const fs::path dir = out / "frames";
    if (!fs::is_directory(dir)) throw InputError(out.string() + ": no frames/ folder (is it the OUT folder of a grainlab run?)");
    std::vector<std::pair<std::int64_t, std::string>> frames;
    const std::regex name("particles_(\\d+)\\.vtu");
    for (const auto& e : fs::directory_iterator(dir)) {
      std::smatch m;
      const std::string f = e.path().filename().string();
      if (std::regex_match(f, m, name)) frames.push_back({std::stoll(m[1]), e.path().string()});
    }
    std::sort(frames.begin(), frames.end());
    for (const auto& [step, path] : frames) {
      // (the run's last step writes a frame, often one step after the test's own last one)
      // The history rows around the frame: the angle and the face interpolated, the stage the
      // next row's (a frame at a stage's first step belongs to it).
      std::size_t r = 0;
      while (r + 1 < h.step.size() && h.step[r] < double(step)) ++r;
      if (h.stage[r] != "shear" && h.stage[r] != "done") continue;
      const double f = r > 0 && h.step[r] > h.step[r - 1] ? std::clamp((double(step) - h.step[r - 1]) / (h.step[r] - h.step[r - 1]), 0.0, 1.0) : 1.0;
      const bool from_prev = r > 0 && (h.stage[r - 1] == "shear" || h.stage[r - 1] == "done");
      double angle = from_prev ? h.angle[r - 1] + f * (h.angle[r] - h.angle[r - 1]) : h.angle[r];
      if (!from_prev && double(step) < h.step[r] && r + 1 < h.step.size() && h.step[r + 1] > h.step[r]) {
        // (before the first shear row: back along the constant turn of the next two rows, to 0)
        const double slope = (h.angle[r + 1] - h.angle[r]) / (h.step[r + 1] - h.step[r]);
        angle = std::max(0.0, h.angle[r] - slope * (h.step[r] - double(step)));
      }
      CellSnapshot s;
      s.name = std::to_string(step);
      s.grains = read_grain_frame(path);
      s.angle = angle;
      s.vane_top = vane_height + (r > 0 ? h.lower_face[r - 1] + f * (h.lower_face[r] - h.lower_face[r - 1]) : h.lower_face[r]);
      if (!snaps.empty() && std::fabs(s.angle - snaps.back().angle) < 1e-3) continue;  // (within 0.001 deg of the last: a duplicate)
      snaps.push_back(std::move(s));
    }
    if (snaps.empty()) throw InputError(dir.string() + ": no frames from the shear stage on (frame_every_angle > 0 writes them)");
    if (dest.empty()) dest = out / "analysis";
  }
  const CellAnalysisSummary cs = analyze_cell_snapshots(snaps, co, dest.string());
  AnalyzeSummary sum;
  sum.increments = cs.increments;
  if (opt.figures != "none") {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_shear_cell.py' '{}' > '{}' 2>&1", GRAINLAB_SCRIPTS_DIR,
                                        dest.string(), (dest / "plot.log").string());
    if (std::system(cmd.c_str()) != 0)
      log << "warning: figures not made (needs /usr/bin/python3 with matplotlib; see " << (dest / "plot.log").string() << ")\n";
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!opt.quiet)
    log << fmt::format("shear cell: {} snapshots, {} increments, x50 {:.4g}; wrote {} ({:.1f} s)\n", cs.snapshots, cs.increments,
                       cs.x50, dest.string(), sum.seconds);
  return sum;
}

}  // namespace grainlab::analysis
