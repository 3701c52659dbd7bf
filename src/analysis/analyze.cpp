#include "analysis/analyze.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "analysis/band.hpp"
#include "analysis/delaunay.hpp"
#include "analysis/grains.hpp"
#include "analysis/rotation.hpp"
#include "analysis/strain.hpp"
#include "core/error.hpp"
#include "io/vtu.hpp"

namespace grainlab::analysis {
namespace {

namespace fs = std::filesystem;
using clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

// One input of an increment: a frame (step, file) or a table.
struct Source {
  std::string name;   // in file names: the step, or the table's stem
  std::string path;
  double axial_strain = kNaN;
  bool table = false;
};

std::vector<Source> list_frames(const fs::path& out) {
  const fs::path dir = out / "frames";
  if (!fs::is_directory(dir)) throw InputError(out.string() + ": no frames/ folder (is it the OUT folder of a grainlab run?)");
  std::vector<std::pair<std::int64_t, Source>> found;
  const std::regex name("particles_(\\d+)\\.vtu");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string f = e.path().filename().string();
    if (std::regex_match(f, m, name)) {
      Source s;
      s.name = std::to_string(std::stoll(m[1]));
      s.path = e.path().string();
      found.push_back({std::stoll(m[1]), s});
    }
  }
  if (found.size() < 2) throw InputError(fmt::format("{}: {} particle frame(s); analysis needs two", dir.string(), found.size()));
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Source> v;
  for (auto& [step, s] : found) v.push_back(s);
  return v;
}

// Axial strain of the shear stage at each frame's step, interpolated linearly in steps
// between the history's shear rows (the platen moves at constant speed); NaN before shearing.
void attach_axial_strain(const fs::path& out, std::vector<Source>& frames) {
  std::ifstream f(out / "history.csv");
  if (!f) return;
  std::string line;
  std::vector<std::string> cols;
  std::vector<std::pair<double, double>> shear;  // step, strain
  double last_other = -1;                        // last step of an earlier stage
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) fields.push_back(c);
    if (cols.empty()) { cols = fields; continue; }
    const auto at = [&](const char* n) -> const std::string* {
      const auto it = std::find(cols.begin(), cols.end(), n);
      if (it == cols.end() || std::size_t(it - cols.begin()) >= fields.size()) return nullptr;
      return &fields[std::size_t(it - cols.begin())];
    };
    const std::string *st = at("stage"), *eps = at("axial_strain"), *step = at("step");
    if (!st || !eps || !step) return;  // not a triaxial run
    if (*st == "shear" || *st == "done") shear.push_back({std::stod(*step), std::stod(*eps)});
    else last_other = std::stod(*step);
  }
  if (shear.size() < 2) return;
  for (Source& s : frames) {
    const double step = std::stod(s.name);
    if (step <= last_other) continue;
    std::size_t k = 1;
    while (k + 1 < shear.size() && shear[k].first < step) ++k;
    const auto [s0, e0] = shear[k - 1];
    const auto [s1, e1] = shear[k];
    if (step > s1 + 0.5) continue;  // beyond the last row
    s.axial_strain = std::max(0.0, e0 + (e1 - e0) * (step - s0) / (s1 - s0));
  }
}

// CSV field: NaN as empty.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string(); }

void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw InputError(p.string() + ": cannot write");
    f << text;
  }
  fs::rename(tmp, p);
}

struct Increment {
  Source from, to;
};

}  // namespace

AnalyzeSummary analyze(const AnalyzeOptions& opt, std::ostream& log) {
  const auto t_all = clock::now();
  if (opt.band_field != "eps_s" && opt.band_field != "rotation")
    throw InputError("--band-field: '" + opt.band_field + "' is not one of eps_s, rotation");
  if (!(opt.k > 0)) throw InputError("--k must be > 0");
  if (opt.d50 < 0) throw InputError("--d50 must be > 0");
  if (!opt.frames.empty() && opt.frames.size() != 2) throw InputError("--frames takes two steps: FROM TO");
  if (!opt.frames.empty() && opt.increment > 0) throw InputError("give --frames or --increment, not both");
  // The increments.
  std::vector<Increment> incs;
  fs::path dest = opt.dest;
  if (!opt.tables.empty()) {
    if (!opt.out.empty()) throw InputError("give an OUT folder or --tables, not both");
    if (opt.tables.size() < 2) throw InputError("--tables needs at least two grain tables");
    if (opt.increment > 0 || !opt.frames.empty()) throw InputError("--increment and --frames need an OUT folder; tables pair in order");
    for (std::size_t i = 0; i + 1 < opt.tables.size(); ++i) {
      Source a{fs::path(opt.tables[i]).stem().string(), opt.tables[i], kNaN, true};
      Source b{fs::path(opt.tables[i + 1]).stem().string(), opt.tables[i + 1], kNaN, true};
      incs.push_back({a, b});
    }
    if (dest.empty()) dest = "analysis";
  } else {
    if (opt.out.empty()) throw InputError("give an OUT folder of a run, or --tables");
    auto frames = list_frames(opt.out);
    attach_axial_strain(opt.out, frames);
    if (dest.empty()) dest = fs::path(opt.out) / "analysis";
    if (!opt.frames.empty()) {
      auto find = [&](std::int64_t step) {
        for (const auto& f : frames)
          if (f.name == std::to_string(step)) return f;
        std::string have;
        for (const auto& f : frames) have += (have.empty() ? "" : ", ") + f.name;
        throw InputError(fmt::format("{}: no frame at step {} (frames: {})", opt.out, step, have));
      };
      incs.push_back({find(opt.frames[0]), find(opt.frames[1])});
    } else {
      std::vector<Source> sheared;
      for (const auto& f : frames)
        if (std::isfinite(f.axial_strain)) sheared.push_back(f);
      const double inc = opt.increment > 0 ? opt.increment : (sheared.size() >= 2 ? 0.01 : 0.0);
      if (inc > 0) {
        if (sheared.size() < 2)
          throw InputError(fmt::format("{}: --increment needs frames during a triaxial shear stage (history.csv "
                                       "with stage and axial_strain; {} frame(s) found in shearing)",
                                       opt.out, sheared.size()));
        std::size_t a = 0;
        for (std::size_t b = 1; b < sheared.size(); ++b)
          if (sheared[b].axial_strain >= sheared[a].axial_strain + 0.9 * inc) {
            incs.push_back({sheared[a], sheared[b]});
            a = b;
          }
        if (incs.empty())
          throw InputError(fmt::format("{}: no two shear frames {} of axial strain apart (last at {:.4g}); "
                                       "use a smaller --increment",
                                       opt.out, inc, sheared.back().axial_strain));
      } else {
        for (std::size_t i = 0; i + 1 < frames.size(); ++i) incs.push_back({frames[i], frames[i + 1]});
      }
    }
  }
  fs::create_directories(dest);

  std::string bands = "from,to,kind,inclination_deg,orientation_deg,thickness_d50,n_band_grains,nx,ny,nz,cx,cy,cz,"
                      "axial_strain_from,axial_strain_to,threshold,cone_offset,cone_slope\n";
  AnalyzeSummary sum;
  for (const Increment& inc : incs) {
    const auto t0 = clock::now();
    const GrainSet A = inc.from.table ? read_grain_table(inc.from.path) : read_grain_frame(inc.from.path);
    const GrainSet B = inc.to.table ? read_grain_table(inc.to.path) : read_grain_frame(inc.to.path);
    const Pairing pr = pair_by_id(A, B);
    if (pr.a.size() < 4)
      throw InputError(fmt::format("{} and {}: only {} grains in common (by id)", A.source, B.source, pr.a.size()));
    const std::size_t n = pr.a.size();
    std::vector<Vec3> x0(n), x1(n);
    for (std::size_t i = 0; i < n; ++i) {
      x0[i] = A.pos[pr.a[i]];
      x1[i] = B.pos[pr.b[i]];
    }
    const bool rotations = !A.orientation.empty() && !B.orientation.empty();
    const double t_read = seconds_since(t0);
    const auto t1 = clock::now();
    const Neighbourhood nb = delaunay_neighbours(x0);
    const double t_tri = seconds_since(t1);
    const auto t2 = clock::now();
    const LocalStrain st = best_fit_strain(nb, x0, x1);
    const std::vector<double> eff = effective_strain(nb, x0, x1);
    std::vector<double> rot_deg(n, kNaN);
    std::vector<Vec3> rot_axis(n);
    if (rotations)
      for (std::size_t i = 0; i < n; ++i) {
        const AxisAngle r = incremental_rotation(A.orientation[pr.a[i]], B.orientation[pr.b[i]]);
        rot_deg[i] = r.angle * 180 / 3.14159265358979323846;
        rot_axis[i] = r.axis;
      }
    const double t_strain = seconds_since(t2);
    const auto t3 = clock::now();
    std::vector<std::uint8_t> usable(n);
    for (std::size_t i = 0; i < n; ++i) usable[i] = !nb.boundary[i] && st.valid[i];
    if (opt.band_field == "rotation" && !rotations)
      throw InputError(A.source + ": --band-field rotation needs orientations in both frames");
    const std::vector<double>& field = opt.band_field == "rotation" ? rot_deg : st.eps_s;
    BandOptions bo;
    bo.k = opt.k;
    bo.d50 = opt.d50 > 0 ? opt.d50 : d50_by_volume(A);
    if (!(bo.d50 > 0)) throw InputError(A.source + ": no grain volumes or radii; give --d50");
    const BandResult band = find_bands(x0, field, usable, bo);
    const double t_band = seconds_since(t3);

    // Outputs.
    const std::string tag = inc.from.name + "_" + inc.to.name;
    {
      std::string g = "id,x,y,z,eps_s,eps_v,effective_strain,rotation_deg,in_band,boundary\n";
      g.reserve(n * 120);
      for (std::size_t i = 0; i < n; ++i)
        g += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", A.id[pr.a[i]], num(x0[i].x), num(x0[i].y), num(x0[i].z), num(st.eps_s[i]),
                         num(st.eps_v[i]), num(eff[i]), num(rot_deg[i]), int(band.in_band[i]), int(nb.boundary[i]));
      write_text(dest / ("grains_" + tag + ".csv"), g);
    }
    {
      auto scalar = [&](const char* name, const std::vector<double>& v) { return io::PointArray{name, 1, v}; };
      std::vector<double> id(n), in_band(n), boundary(n), axis(3 * n);
      for (std::size_t i = 0; i < n; ++i) {
        id[i] = double(A.id[pr.a[i]]);
        in_band[i] = band.in_band[i];
        boundary[i] = nb.boundary[i];
        for (int c = 0; c < 3; ++c) axis[3 * i + std::size_t(c)] = rot_axis[i][c];
      }
      std::vector<io::PointArray> arrays{scalar("id", id), scalar("eps_s", st.eps_s), scalar("eps_v", st.eps_v),
                                         scalar("effective_strain", eff), scalar("in_band", in_band),
                                         scalar("boundary", boundary)};
      if (rotations) {
        arrays.push_back(scalar("rotation_deg", rot_deg));
        arrays.push_back({"rotation_axis", 3, axis});
      }
      io::write_points_vtu((dest / ("grains_" + tag + ".vtu")).string(), x0, arrays);
    }
    {
      std::string p = "band,distance,distance_d50,count,eps_s,eps_v,effective_strain,rotation_deg\n";
      for (std::size_t s = 0; s < band.surfaces.size(); ++s) {
        const auto mask = nearest_to(band, s, x0, usable);
        const double bin = bo.d50 / 2, range = 20 * bo.d50;
        const Profile pe = band_profile(band.surfaces[s], x0, st.eps_s, mask, bin, range);
        const Profile pv = band_profile(band.surfaces[s], x0, st.eps_v, mask, bin, range);
        const Profile pf = band_profile(band.surfaces[s], x0, eff, mask, bin, range);
        const Profile pr2 = band_profile(band.surfaces[s], x0, rot_deg, mask, bin, range);
        for (std::size_t b = 0; b < pe.distance.size(); ++b)
          p += fmt::format("{},{},{},{},{},{},{},{}\n", s + 1, num(pe.distance[b]), num(pe.distance[b] / bo.d50), pe.count[b],
                           num(pe.mean[b]), num(pv.mean[b]), num(pf.mean[b]), num(pr2.mean[b]));
      }
      write_text(dest / ("profiles_" + tag + ".csv"), p);
    }
    const std::string kind = band_kind_name(band.kind);
    auto row = [&](const BandSurface* s) {
      bands += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", inc.from.name, inc.to.name, kind,
                           s ? num(s->inclination_deg) : "", s ? num(s->orientation_deg) : "",
                           s ? num(s->thickness / bo.d50) : "", s ? s->n_grains : band.n_band_grains,
                           s ? num(s->normal.x) : "", s ? num(s->normal.y) : "", s ? num(s->normal.z) : "",
                           s ? num(s->point.x) : "", s ? num(s->point.y) : "", s ? num(s->point.z) : "",
                           num(inc.from.axial_strain), num(inc.to.axial_strain), num(band.threshold),
                           s && s->cone ? num(s->cone_offset) : "", s && s->cone ? num(s->cone_slope) : "");
    };
    if (band.surfaces.empty()) row(nullptr);
    for (const auto& s : band.surfaces) row(&s);
    write_text(dest / "bands.csv", bands);  // after every increment: readable if interrupted
    ++sum.increments;
    if (!opt.quiet) {
      std::string what = kind;
      for (const auto& s : band.surfaces)
        what += fmt::format("; inclination {:.1f} deg, orientation {}, thickness {:.1f} D50", s.inclination_deg,
                            std::isfinite(s.orientation_deg) ? fmt::format("{:.1f} deg", s.orientation_deg) : "-",
                            s.thickness / bo.d50);
      log << fmt::format("{} -> {}: {} grains ({} boundary), band: {}  [read {:.2f} s, triangulation {:.2f} s, strain {:.2f} s, "
                         "band {:.2f} s]\n",
                         inc.from.name, inc.to.name, n, std::count(nb.boundary.begin(), nb.boundary.end(), 1), what, t_read,
                         t_tri, t_strain, t_band);
    }
  }
  sum.seconds = seconds_since(t_all);
  if (!opt.quiet) log << fmt::format("{} increment(s) in {:.2f} s -> {}\n", sum.increments, sum.seconds, dest.string());
  return sum;
}

}  // namespace grainlab::analysis
