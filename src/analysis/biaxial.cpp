#include "analysis/biaxial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/band.hpp"
#include "analysis/csv.hpp"
#include "analysis/grains.hpp"
#include "analysis/response.hpp"
#include "analysis/stress.hpp"
#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "core/fractal.hpp"
#include "io/vtu.hpp"

namespace grainlab::analysis {

namespace {
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSplitBin = 0.005;  // the study's bins of axial strain for the broken grains

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string(); }
}  // namespace

double planar_rotation(const Quat& a, const Quat& b) {
  const Quat r = b * conj(a);
  // r = (cos(t/2), 0, 0, sin(t/2)) up to sign: t = 2 atan2(r.z, r.w), folded into (-pi, pi].
  double t = 2 * std::atan2(r.z, r.w);
  if (t > kPi) t -= 2 * kPi;
  if (t <= -kPi) t += 2 * kPi;
  return t;
}

bool Outline::inside(const Vec3& x) const {
  bool in = false;
  const std::size_t n = vertex.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec3 &a = vertex[i], &b = vertex[j];
    if ((a.y > x.y) != (b.y > x.y) && x.x < (b.x - a.x) * (x.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double Outline::distance(const Vec3& x) const {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = vertex.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = vertex[i], e = vertex[(i + 1) % n] - a;
    const double t = std::clamp(dot(x - a, e) / std::max(norm2(e), 1e-300), 0.0, 1.0);
    best = std::min(best, norm(x - (a + t * e)));
  }
  return best;
}

Outline specimen_outline(const std::vector<Vec3>& boundary, const std::vector<double>& boundary_radius,
                         const std::vector<Vec3>& discs, const std::vector<double>& disc_radius) {
  Outline o;
  if (boundary.size() >= 4) {
    double mid = 0;
    for (const Vec3& p : boundary) mid += p.x;
    mid /= double(boundary.size());
    std::vector<std::size_t> right, left;
    for (std::size_t i = 0; i < boundary.size(); ++i) (boundary[i].x > mid ? right : left).push_back(i);
    std::sort(right.begin(), right.end(), [&](std::size_t a, std::size_t b) { return boundary[a].y < boundary[b].y; });
    std::sort(left.begin(), left.end(), [&](std::size_t a, std::size_t b) { return boundary[a].y > boundary[b].y; });
    // inwards: the sign of the chain's offset in x; ahead: its direction in y.
    auto put = [&](const std::vector<std::size_t>& chain, double inwards, double ahead) {
      for (std::size_t k = 0; k < chain.size(); ++k) {
        const double r = boundary_radius[chain[k]];
        const Vec3 q{boundary[chain[k]].x + inwards * r, boundary[chain[k]].y, 0};
        if (k == 0) o.vertex.push_back({q.x, q.y - ahead * r, 0});
        o.vertex.push_back(q);
        if (k + 1 == chain.size()) o.vertex.push_back({q.x, q.y + ahead * r, 0});
      }
    };
    put(right, -1.0, +1.0);
    put(left, +1.0, -1.0);
    return o;
  }
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    x0 = std::min(x0, discs[i].x - disc_radius[i]);
    x1 = std::max(x1, discs[i].x + disc_radius[i]);
    y0 = std::min(y0, discs[i].y - disc_radius[i]);
    y1 = std::max(y1, discs[i].y + disc_radius[i]);
  }
  o.vertex = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
  return o;
}

Vec3 SquareMap::centre(std::size_t k) const {
  return {x0 + (double(k % std::size_t(nx)) + 0.5) * cell, y0 + (double(k / std::size_t(nx)) + 0.5) * cell, 0};
}

long SquareMap::index_of(const Vec3& x) const {
  const double fx = std::floor((x.x - x0) / cell), fy = std::floor((x.y - y0) / cell);
  if (fx < 0 || fy < 0 || fx >= nx || fy >= ny) return -1;
  return long(fy) * nx + long(fx);
}

SquareMap square_map(const Outline& o, double cell) {
  SquareMap m;
  if (o.vertex.empty() || !(cell > 0)) return m;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  m.x0 = m.y0 = std::numeric_limits<double>::infinity();
  for (const Vec3& v : o.vertex) {
    m.x0 = std::min(m.x0, v.x);
    m.y0 = std::min(m.y0, v.y);
    x1 = std::max(x1, v.x);
    y1 = std::max(y1, v.y);
  }
  m.cell = cell;
  m.nx = std::max(1, int(std::ceil((x1 - m.x0) / cell - 1e-9)));
  m.ny = std::max(1, int(std::ceil((y1 - m.y0) / cell - 1e-9)));
  m.inside.assign(m.size(), 0);
  for (std::size_t k = 0; k < m.size(); ++k) {
    const Vec3 c = m.centre(k);
    const double h = 0.5 * cell * (1 - 1e-9);  // (corners on the outline count as inside)
    m.inside[k] = o.inside({c.x - h, c.y - h, 0}) && o.inside({c.x + h, c.y - h, 0}) && o.inside({c.x + h, c.y + h, 0}) &&
                  o.inside({c.x - h, c.y + h, 0});
  }
  return m;
}

std::vector<double> porosity_map(const SquareMap& m, const std::vector<Vec3>& centre, const std::vector<double>& area, int window) {
  std::vector<double> solid(m.size(), 0.0), out(m.size(), kNaN);
  for (std::size_t i = 0; i < centre.size(); ++i)
    if (const long k = m.index_of(centre[i]); k >= 0) solid[std::size_t(k)] += area[i];
  const int h = window / 2;
  for (int iy = 0; iy < m.ny; ++iy)
    for (int ix = 0; ix < m.nx; ++ix) {
      double s = 0;
      bool inside = true;
      for (int dy = -h; dy <= h && inside; ++dy)
        for (int dx = -h; dx <= h && inside; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          const std::size_t k = std::size_t(jy) * std::size_t(m.nx) + std::size_t(jx);
          if (jx < 0 || jy < 0 || jx >= m.nx || jy >= m.ny || !m.inside[k]) inside = false;
          else s += solid[k];
        }
      if (inside) out[std::size_t(iy) * std::size_t(m.nx) + std::size_t(ix)] = 1 - s / (double(window * window) * m.cell * m.cell);
    }
  return out;
}

std::vector<double> mean_map(const SquareMap& m, const std::vector<Vec3>& x, const std::vector<double>& value) {
  std::vector<double> sum(m.size(), 0.0), n(m.size(), 0.0);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (const long k = m.index_of(x[i]); k >= 0 && std::isfinite(value[i])) {
      sum[std::size_t(k)] += value[i];
      n[std::size_t(k)] += 1;
    }
  for (std::size_t k = 0; k < m.size(); ++k) sum[k] = n[k] > 0 ? sum[k] / n[k] : kNaN;
  return sum;
}

std::vector<double> count_map(const SquareMap& m, const std::vector<Vec3>& x) {
  std::vector<double> n(m.size(), 0.0);
  for (const Vec3& p : x)
    if (const long k = m.index_of(p); k >= 0) n[std::size_t(k)] += 1;
  return n;
}

double strong_force_threshold(const std::vector<double>& fn) {
  if (fn.empty()) return kNaN;
  double sum = 0, fmax = -std::numeric_limits<double>::infinity();
  for (const double f : fn) {
    sum += f;
    fmax = std::max(fmax, f);
  }
  const double mean = sum / double(fn.size());
  return mean + 2 * (fmax - mean) / 10;
}

double friction_mobilisation(const Vec3& force, const Vec3& normal, double mu) {
  const double fn = dot(force, normal);
  if (!(fn > 0) || !(mu > 0)) return kNaN;
  return norm(force - fn * normal) / (mu * fn);
}

std::vector<std::size_t> per_strain_bin(const std::vector<double>& strain, double bin, double upto) {
  std::vector<std::size_t> n(std::size_t(std::max(1.0, std::ceil(upto / bin - 1e-9))), 0);
  for (const double e : strain) {
    if (!std::isfinite(e) || e < 0) continue;
    n[std::min(n.size() - 1, std::size_t(e / bin))]++;
  }
  return n;
}

namespace {

// The discs of a particle frame: every particle, its grain (a clump member's body id, a free
// disc's own id) and whether it is a flexible boundary's disc.
struct Discs {
  std::vector<std::int64_t> id, grain;
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<std::uint8_t> boundary;
};

Discs read_discs(const std::string& path) {
  const io::VtuArrays a = io::read_vtu(path);
  auto need = [&](const char* n, int comps) -> const std::vector<double>& { return io::point_array(a, n, comps, path, "particle frame"); };
  const auto &pts = need("Points", 3), &id = need("id", 1), &r = need("radius", 1);
  const std::vector<double>* body = a.data.count("body") ? &need("body", 1) : nullptr;
  const std::vector<double>* boundary = a.data.count("boundary") ? &need("boundary", 1) : nullptr;
  Discs d;
  for (std::size_t i = 0; i < a.n_points; ++i) {
    d.id.push_back(std::int64_t(id[i]));
    d.grain.push_back(body && (*body)[i] >= 0 ? std::int64_t((*body)[i]) : std::int64_t(id[i]));
    d.pos.push_back({pts[3 * i], pts[3 * i + 1], 0});
    d.radius.push_back(r[i]);
    d.boundary.push_back(boundary && (*boundary)[i] != 0);
  }
  return d;
}

struct Frame {
  std::int64_t step = 0;
  std::string particles, contacts;
  double axial_strain = kNaN;
};

// Axial strain at a step: interpolated between the history's shear rows; before the first of
// them, back from the first two along the platens' constant speed (down to zero: shearing
// began between the last other row and the first shear row, or before the history's first row
// for a member restarted from a prepared specimen); NaN before shearing or after the last row.
double strain_at(const TriaxialHistory& h, double step) {
  std::size_t first = 0;
  while (first < h.step.size() && !h.shearing[first]) ++first;
  if (first + 1 >= h.step.size()) return first < h.step.size() && step == h.step[first] ? h.axial[first] : kNaN;
  if (step < h.step[first]) {
    if (first > 0 && step <= h.step[first - 1]) return kNaN;  // (an earlier stage)
    const double slope = (h.axial[first + 1] - h.axial[first]) / (h.step[first + 1] - h.step[first]);
    const double e = h.axial[first] - slope * (h.step[first] - step);
    return e > -1e-9 ? std::max(e, 0.0) : kNaN;
  }
  for (std::size_t r = first; r + 1 < h.step.size(); ++r)
    if (h.step[r] <= step && step <= h.step[r + 1]) {
      const double t = h.step[r + 1] > h.step[r] ? (step - h.step[r]) / (h.step[r + 1] - h.step[r]) : 1.0;
      return h.axial[r] + t * (h.axial[r + 1] - h.axial[r]);
    }
  return step == h.step.back() ? h.axial.back() : kNaN;
}

// The frames of OUT/frames with their axial strain, interpolated in steps between history rows.
std::vector<Frame> shear_frames(const fs::path& out, const TriaxialHistory& h) {
  const fs::path dir = out / "frames";
  if (!fs::is_directory(dir)) throw InputError(out.string() + ": no frames/ folder (is it the OUT folder of a grainlab run?)");
  std::vector<Frame> all;
  const std::regex name("particles_(\\d+)\\.vtu");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string f = e.path().filename().string();
    if (!std::regex_match(f, m, name)) continue;
    Frame fr;
    fr.step = std::stoll(m[1]);
    fr.particles = e.path().string();
    const fs::path c = dir / ("contacts_" + std::string(m[1]) + ".vtu");
    if (fs::exists(c)) fr.contacts = c.string();
    all.push_back(fr);
  }
  std::sort(all.begin(), all.end(), [](const Frame& a, const Frame& b) { return a.step < b.step; });
  std::vector<Frame> shear;
  for (Frame& f : all) {
    f.axial_strain = strain_at(h, double(f.step));
    if (std::isfinite(f.axial_strain)) shear.push_back(f);
  }
  return shear;
}

// The grains' friction coefficient from OUT/run.json: the material of the generated grains
// (or, without [[generate]], the one material other than a flexible boundary's).
double friction_from_run(const fs::path& out) {
  const fs::path p = out / "run.json";
  std::ifstream f(p);
  const char* fix = "; give --friction";
  if (!f) throw InputError(p.string() + ": missing (the grains' friction for I_m)" + std::string(fix));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    throw InputError(p.string() + ": not JSON (" + e.what() + ")" + fix);
  }
  const auto& cfg = j.value("configuration", nlohmann::json::object());
  const auto& mats = cfg.value("material", nlohmann::json::array());
  std::set<std::string> names;
  for (const auto& g : cfg.value("generate", nlohmann::json::array()))
    if (g.contains("material")) names.insert(g["material"].get<std::string>());
  if (names.empty() && mats.size() == 2 && cfg.contains("biaxial"))
    for (const auto& m : mats)
      if (m.value("name", "") != cfg["biaxial"].value("membrane_material", "")) names.insert(m.value("name", ""));
  if (names.size() != 1) throw InputError(p.string() + ": the grains' material is not one material" + std::string(fix));
  for (const auto& m : mats)
    if (m.value("name", "") == *names.begin()) return m.value("friction", 0.5);
  throw InputError(p.string() + ": no material '" + *names.begin() + "'" + fix);
}

// child -> parent of every split in OUT/breakage.csv, and the axial strain of each split.
struct Splits {
  std::unordered_map<std::int64_t, std::int64_t> parent;
  std::vector<double> strain;
};
Splits read_splits(const fs::path& path, const TriaxialHistory& h) {
  Splits s;
  std::ifstream f(path);
  if (!f) return s;
  std::string line;
  std::vector<std::string> cols;
  int c_step = -1, c_parent = -1, c_a = -1, c_b = -1;
  for (std::size_t lineno = 1; std::getline(f, line); ++lineno) {
    if (skip_csv_line(line)) continue;
    const auto fields = split_csv(line);
    if (cols.empty()) {
      cols.assign(fields.begin(), fields.end());
      auto at = [&](const char* n) {
        const int c = csv_column(cols, n);
        if (c < 0) throw InputError(fmt::format("{}: no column '{}'", path.string(), n));
        return c;
      };
      c_step = at("step"), c_parent = at("parent"), c_a = at("fragment_a"), c_b = at("fragment_b");
      continue;
    }
    if (fields.size() != cols.size())
      throw InputError(fmt::format("{}:{}: {} fields, the header has {}", path.string(), lineno, fields.size(), cols.size()));
    auto number = [&](int c) { return csv_number(fields[std::size_t(c)], path.string(), lineno, cols[std::size_t(c)]); };
    const auto parent = std::int64_t(number(c_parent));
    s.parent[std::int64_t(number(c_a))] = parent;
    s.parent[std::int64_t(number(c_b))] = parent;
    s.strain.push_back(strain_at(h, number(c_step)));
  }
  return s;
}

// Mass-median area-equivalent diameter of a 2D frame's grains.
double d50_2d(const GrainSet& g) {
  std::vector<std::pair<double, double>> dv;
  double total = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    dv.push_back({2 * std::sqrt(g.volume[i] / (kPi * g.thickness)), g.volume[i]});
    total += g.volume[i];
  }
  std::sort(dv.begin(), dv.end());
  double run = 0;
  for (const auto& [d, v] : dv)
    if ((run += v) >= 0.5 * total) return d;
  return dv.empty() ? 0.0 : dv.back().first;
}

}  // namespace

AnalyzeSummary analyze_biaxial(const AnalyzeOptions& opt, std::ostream& log) {
  const auto t_all = std::chrono::steady_clock::now();
  const fs::path out(opt.out);
  const TriaxialHistory h = read_triaxial_history(out / "history.csv");
  if (h.step.empty())
    throw InputError((out / "history.csv").string() + ": no biaxial columns (stage, axial_strain, volumetric_strain, "
                                                      "sigma_axial, sigma_lateral): grainlab analyze measures a 2D run "
                                                      "only as a [biaxial] test");
  std::vector<Frame> frames = shear_frames(out, h);
  if (frames.empty())
    throw InputError(fmt::format("{}: no frames while shearing (set biaxial.frame_every_strain > 0)", (out / "frames").string()));
  if (!opt.frames.empty() || !opt.strains.empty() || opt.increment > 0 || opt.cumulative || !opt.tables.empty() ||
      opt.peak_band || !opt.spheres.empty() || opt.slice_thickness > 0 || opt.band_thickness > 0)
    throw InputError("a 2D run's analysis takes every shear frame, accumulated from the first; --frames, --strains, "
                     "--increment, --cumulative, --tables, --peak-band, --spheres, --slice-thickness and --band-thickness "
                     "are 3D options");
  if (!opt.band_field.empty() && opt.band_field != "rotation")
    throw InputError("--band-field " + opt.band_field + ": a 2D run's band is found on the grains' rotation (the study's descriptor)");
  const double mu = opt.friction >= 0 ? opt.friction : friction_from_run(out);
  if (!opt.sieves.empty() && (opt.sieves.size() != 2 || !(opt.sieves[0] > 0) || !(opt.sieves[1] > opt.sieves[0])))
    throw InputError("--sieves takes the fits' range LO HI in metres, 0 < LO < HI");
  const double sieve_lo = opt.sieves.empty() ? 0.0 : opt.sieves[0], sieve_hi = opt.sieves.empty() ? 0.0 : opt.sieves[1];
  const Splits splits = read_splits(out / "breakage.csv", h);
  if (const auto lost = std::count_if(splits.strain.begin(), splits.strain.end(), [](double e) { return !std::isfinite(e); }))
    log << fmt::format("warning: {} split(s) of breakage.csv lie outside the history's shearing rows: not in breakage_bins.csv\n", lost);
  const Macroscopic macro = macroscopic_response(h);
  const fs::path dest = opt.dest.empty() ? out / "analysis" : fs::path(opt.dest);
  fs::create_directories(dest);
  {
    auto j = [](double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string("null"); };
    write_file_atomic((dest / "macroscopic.json").string(),
                      fmt::format("{{\n  \"input\": \"frames\",\n  \"dimension\": 2,\n  \"peak_deviator_stress_pa\": {},\n"
                                  "  \"axial_strain_at_peak_deviator\": {},\n  \"peak_stress_ratio\": {},\n"
                                  "  \"axial_strain_at_peak\": {},\n  \"friction_angle_deg\": {},\n  \"dilatancy_angle_deg\": {},\n"
                                  "  \"axial_strain_at_max_dilatancy\": {},\n  \"mohr_coulomb_band_deg\": {},\n  \"roscoe_band_deg\": {},\n"
                                  "  \"friction\": {},\n  \"splits\": {},\n  \"history\": \"{}\"\n}}\n",
                                  j(macro.peak_deviator), j(macro.peak_deviator_strain), j(macro.peak_ratio), j(macro.peak_strain),
                                  j(macro.phi_deg), j(macro.psi_deg), j(macro.psi_strain), j(macro.mohr_coulomb_deg()),
                                  j(macro.roscoe_deg()), j(mu), splits.strain.size(),
                                  fs::absolute(out / "history.csv").string()));
  }
  {  // broken grains per 0.5 % of axial strain
    double upto = kSplitBin;
    for (std::size_t r = 0; r < h.step.size(); ++r)
      if (h.shearing[r] && std::isfinite(h.axial[r])) upto = std::max(upto, h.axial[r]);
    const std::vector<std::size_t> n = per_strain_bin(splits.strain, kSplitBin, upto);
    std::string csv = "axial_strain_lo,axial_strain_hi,splits,cumulative\n";
    std::size_t run = 0;
    for (std::size_t b = 0; b < n.size(); ++b)
      csv += fmt::format("{},{},{},{}\n", num(double(b) * kSplitBin), num(double(b + 1) * kSplitBin), n[b], run += n[b]);
    write_file_atomic((dest / "breakage_bins.csv").string(), csv);
  }

  std::string fractal = "step,axial_strain,grains,fragments,d_lo,d_hi,sieves,psd_mass_slope,fractal_dimension,mass_r2,"
                        "fractal_number_dimension,number_r2\n";
  std::string psd = "step,axial_strain,sieve,passing\n";
  std::string bands = "step,axial_strain,kind,band,inclination_deg,orientation_deg,thickness_d50,n_band_grains,nx,ny,cx,cy,"
                      "threshold,explained,contrast,core_share,mohr_coulomb_deg,roscoe_deg,d50\n";
  std::string mob = "step,axial_strain,friction,im_all,im_band,im_outside,contacts_all,contacts_band,contacts_outside\n";
  std::string chains = "step,axial_strain,contacts,f_mean,f_max,threshold,strong\n";
  std::string speeds = "step,axial_strain,grains,fragments,speed_all,speed_fragments,spin_all,spin_fragments\n";

  std::unordered_set<std::int64_t> initial;               // the reference (first shear) frame's grains
  std::unordered_map<std::int64_t, double> acc;           // accumulated rotation since it [rad]
  std::unordered_map<std::int64_t, Quat> last_ori;        // at the previous frame
  double d50 = opt.d50;
  AnalyzeSummary sum;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const Frame& fr = frames[k];
    const auto t0 = std::chrono::steady_clock::now();
    const GrainSet g = read_grain_frame(fr.particles);
    if (g.dimension != 2) throw InputError(fr.particles + ": not a 2D frame");
    const Discs dd = read_discs(fr.particles);
    const std::size_t n = g.size();
    if (k == 0) {
      initial.insert(g.id.begin(), g.id.end());
      if (!(d50 > 0)) d50 = d50_2d(g);
      if (!(d50 > 0)) throw InputError(fr.particles + ": no grain sizes; give --d50");
    }
    // Rotations accumulated frame to frame; a fragment starts from its nearest ancestor's at the
    // frame before it appeared (its turn between that frame and its split is not seen).
    const std::unordered_map<std::int64_t, double> acc_before = acc;
    std::vector<double> rot_deg(n), abs_rot(n);
    std::vector<std::uint8_t> fragment(n);
    std::size_t large_turns = 0;  // grains that turned by over 90 degrees since the last frame
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t id = g.id[i];
      double a = 0;
      if (const auto it = last_ori.find(id); it != last_ori.end()) {
        const double turn = planar_rotation(it->second, g.orientation[i]);
        large_turns += std::fabs(turn) > 0.5 * kPi;
        a = acc_before.at(id) + turn;
      } else if (k > 0) {
        std::int64_t up = id;
        for (int depth = 0; depth < 64; ++depth) {
          const auto p = splits.parent.find(up);
          if (p == splits.parent.end()) break;
          up = p->second;
          if (const auto q = acc_before.find(up); q != acc_before.end()) {
            a = q->second;
            break;
          }
        }
      }
      acc[id] = a;
      rot_deg[i] = a * 180 / kPi;
      abs_rot[i] = std::fabs(rot_deg[i]);
      fragment[i] = !initial.count(id);
    }
    last_ori.clear();
    for (std::size_t i = 0; i < n; ++i) last_ori[g.id[i]] = g.orientation[i];

    // The outline, the usable grains (farther than d50 from it), the maps.
    std::vector<Vec3> bpos, dpos;
    std::vector<double> brad, drad, darea;
    for (std::size_t i = 0; i < dd.pos.size(); ++i) {
      if (dd.boundary[i]) {
        bpos.push_back(dd.pos[i]);
        brad.push_back(dd.radius[i]);
      } else {
        dpos.push_back(dd.pos[i]);
        drad.push_back(dd.radius[i]);
        darea.push_back(kPi * dd.radius[i] * dd.radius[i]);
      }
    }
    const Outline outline = specimen_outline(bpos, brad, dpos, drad);
    std::vector<std::uint8_t> usable(n);
    for (std::size_t i = 0; i < n; ++i) usable[i] = outline.inside(g.pos[i]) && outline.distance(g.pos[i]) > d50;
    const SquareMap map = square_map(outline, d50);
    const std::vector<double> porosity = porosity_map(map, dpos, darea);
    const std::vector<double> rotation = mean_map(map, g.pos, abs_rot);
    std::vector<Vec3> frag_pos;
    for (std::size_t i = 0; i < n; ++i)
      if (fragment[i]) frag_pos.push_back(g.pos[i]);
    const std::vector<double> fragments = count_map(map, frag_pos);
    {
      std::string csv = "ix,iy,x,y,inside,porosity,rotation_deg,fragments\n";
      for (std::size_t c = 0; c < map.size(); ++c) {
        const Vec3 p = map.centre(c);
        csv += fmt::format("{},{},{},{},{},{},{},{}\n", c % std::size_t(map.nx), c / std::size_t(map.nx), num(p.x), num(p.y),
                           int(map.inside[c]), num(porosity[c]), num(map.inside[c] ? rotation[c] : kNaN),
                           map.inside[c] ? num(fragments[c]) : std::string());
      }
      write_file_atomic((dest / fmt::format("maps_{}.csv", fr.step)).string(), csv);
    }

    // The band(s) on the accumulated rotation (from the second frame: the first has none).
    BandOptions bo;
    bo.k = opt.k;
    bo.d50 = d50;
    bo.planar = true;
    const BandResult band = k > 0 ? find_bands(g.pos, abs_rot, usable, bo) : BandResult{};
    std::vector<std::uint8_t> in_band = band.in_band;
    in_band.resize(n, 0);
    auto band_row = [&](const BandSurface* s, std::size_t index) {
      bands += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", fr.step, num(fr.axial_strain),
                           band_kind_name(band.kind), s ? std::to_string(index + 1) : "", s ? num(s->inclination_deg) : "",
                           s ? num(s->orientation_deg) : "", s ? num(s->thickness / d50) : "", band.n_band_grains,
                           s ? num(s->normal.x) : "", s ? num(s->normal.y) : "", s ? num(s->point.x) : "", s ? num(s->point.y) : "",
                           num(band.threshold), num(band.explained), num(band.contrast), num(band.core_share),
                           num(macro.mohr_coulomb_deg()), num(macro.roscoe_deg()), num(d50));
    };
    if (band.surfaces.empty()) band_row(nullptr, 0);
    for (std::size_t s = 0; s < band.surfaces.size(); ++s) band_row(&band.surfaces[s], s);

    // Contacts between grains: friction mobilisation inside and outside the band, strong chains.
    std::size_t n_contacts = 0;
    if (!fr.contacts.empty()) {
      const ContactSet cs = read_contact_frame(fr.contacts);
      std::unordered_map<std::int64_t, std::size_t> disc_of, grain_of;
      for (std::size_t i = 0; i < dd.id.size(); ++i) disc_of.emplace(dd.id[i], i);
      for (std::size_t i = 0; i < n; ++i) grain_of.emplace(g.id[i], i);
      struct Touch { std::size_t q, da, db, ga, gb; double fn; };
      std::vector<Touch> touches;
      std::vector<double> fn;
      for (std::size_t q = 0; q < cs.size(); ++q) {
        if (cs.wall[q]) continue;
        const auto a = disc_of.find(cs.id_a[q]), b = disc_of.find(cs.id_b[q]);
        if (a == disc_of.end() || b == disc_of.end() || dd.boundary[a->second] || dd.boundary[b->second]) continue;
        const auto ga = grain_of.find(dd.grain[a->second]), gb = grain_of.find(dd.grain[b->second]);
        if (ga == grain_of.end() || gb == grain_of.end() || ga->second == gb->second) continue;
        const double f = dot(cs.force[q], cs.normal[q]);
        if (!(f > 0)) continue;
        touches.push_back({q, a->second, b->second, ga->second, gb->second, f});
        fn.push_back(f);
      }
      n_contacts = touches.size();
      double s_all = 0, s_in = 0, s_out = 0;
      std::size_t c_all = 0, c_in = 0, c_out = 0;
      for (const Touch& t : touches) {
        const double im = friction_mobilisation(cs.force[t.q], cs.normal[t.q], mu);
        if (!std::isfinite(im)) continue;
        s_all += im;
        ++c_all;
        if (in_band[t.ga] || in_band[t.gb]) {
          s_in += im;
          ++c_in;
        } else if (usable[t.ga] && usable[t.gb]) {
          s_out += im;
          ++c_out;
        }
      }
      auto mean = [](double s, std::size_t c) { return c ? s / double(c) : kNaN; };
      mob += fmt::format("{},{},{},{},{},{},{},{},{}\n", fr.step, num(fr.axial_strain), num(mu), num(mean(s_all, c_all)),
                         num(mean(s_in, c_in)), num(mean(s_out, c_out)), c_all, c_in, c_out);
      const double threshold = strong_force_threshold(fn);
      double f_mean = 0, f_max = 0;
      for (const double f : fn) {
        f_mean += f;
        f_max = std::max(f_max, f);
      }
      f_mean = fn.empty() ? kNaN : f_mean / double(fn.size());
      std::string strong = "xa,ya,xb,yb,normal_force,in_band\n";
      std::vector<Vec3> ends;
      std::vector<double> strong_f;
      for (const Touch& t : touches) {
        if (!(t.fn > threshold)) continue;
        const Vec3 a = g.pos[t.ga], b = g.pos[t.gb];  // (a chain joins grains: their centroids, as the study draws them)
        strong += fmt::format("{},{},{},{},{},{}\n", num(a.x), num(a.y), num(b.x), num(b.y), num(t.fn), int(in_band[t.ga] || in_band[t.gb]));
        ends.push_back(a);
        ends.push_back(b);
        strong_f.push_back(t.fn);
      }
      write_file_atomic((dest / fmt::format("strong_{}.csv", fr.step)).string(), strong);
      io::write_lines_vtu((dest / fmt::format("strong_{}.vtu", fr.step)).string(), ends, {{"normal_force", 1, strong_f}});
      chains += fmt::format("{},{},{},{},{},{},{}\n", fr.step, num(fr.axial_strain), fn.size(), num(f_mean), num(f_max),
                            num(threshold), strong_f.size());
    }

    // Speeds of the fragments against all grains.
    std::size_t n_frag = 0;
    for (std::size_t i = 0; i < n; ++i) n_frag += fragment[i];
    if (!g.velocity.empty()) {
      double v_all = 0, v_frag = 0, w_all = 0, w_frag = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = std::hypot(g.velocity[i].x, g.velocity[i].y), w = std::fabs(g.angular_velocity[i].z);
        v_all += v;
        w_all += w;
        if (fragment[i]) {
          v_frag += v;
          w_frag += w;
        }
      }
      speeds += fmt::format("{},{},{},{},{},{},{},{}\n", fr.step, num(fr.axial_strain), n, n_frag, num(v_all / double(n)),
                            n_frag ? num(v_frag / double(n_frag)) : "", num(w_all / double(n)), n_frag ? num(w_frag / double(n_frag)) : "");
    }

    // The size distribution.
    std::vector<double> d(n), m(n);
    for (std::size_t i = 0; i < n; ++i) {
      d[i] = 2 * std::sqrt(g.volume[i] / (kPi * g.thickness));
      m[i] = g.volume[i];
    }
    const FractalFit ff = fractal_fit(d, m, sieve_lo, sieve_hi);
    fractal += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", fr.step, num(fr.axial_strain), n, n_frag, num(ff.d_lo),
                           num(ff.d_hi), ff.sieves, num(ff.mass_slope), num(ff.dimension()), num(ff.mass_r2),
                           num(ff.number_dimension), num(ff.number_r2));
    if (ff.d_hi > ff.d_lo) {
      const std::vector<double> sieve = sieve_sizes(ff.d_lo, ff.d_hi, kFractalSieves);
      const std::vector<double> pass = mass_finer(d, m, sieve);
      for (std::size_t s = 0; s < sieve.size(); ++s) psd += fmt::format("{},{},{},{}\n", fr.step, num(fr.axial_strain), num(sieve[s]), num(pass[s]));
    }
    {  // per grain, for maps of one's own
      std::string csv = "id,x,y,rotation_deg,fragment,usable,in_band,diameter\n";
      for (std::size_t i = 0; i < n; ++i)
        csv += fmt::format("{},{},{},{},{},{},{},{}\n", g.id[i], num(g.pos[i].x), num(g.pos[i].y), num(rot_deg[i]), int(fragment[i]),
                           int(usable[i]), int(in_band[i]), num(d[i]));
      write_file_atomic((dest / fmt::format("grains_{}.csv", fr.step)).string(), csv);
    }
    // (after every frame: the tables so far stay readable if the analysis is interrupted)
    write_file_atomic((dest / "fractal.csv").string(), fractal);
    write_file_atomic((dest / "psd.csv").string(), psd);
    write_file_atomic((dest / "bands.csv").string(), bands);
    write_file_atomic((dest / "mobilisation.csv").string(), mob);
    write_file_atomic((dest / "chains.csv").string(), chains);
    write_file_atomic((dest / "speeds.csv").string(), speeds);
    ++sum.increments;
    if (large_turns > 0)
      log << fmt::format("warning: step {}: {} grain(s) turned by over 90 degrees since the last frame; a turn is read within "
                         "(-180, 180], so frames this far apart can alias the accumulated rotation: write them every 1 % of "
                         "axial strain or less (biaxial.frame_every_strain)\n", fr.step, large_turns);
    if (!opt.quiet) {
      std::string what = band_kind_name(band.kind);
      for (const auto& s : band.surfaces) what += fmt::format("; {:.1f} deg ({:.1f} from +x)", s.inclination_deg, s.orientation_deg);
      log << fmt::format("step {} (axial strain {:.4g}): {} grains, {} fragments, {} contacts, D (mass slope) {:.4g}, band: {}  [{:.2f} s]\n",
                         fr.step, fr.axial_strain, n, n_frag, n_contacts, ff.mass_slope, what,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  if (opt.figures != "none") {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_biaxial.py' '{}' {} > '{}' 2>&1", GRAINLAB_SCRIPTS_DIR,
                                        dest.string(), opt.figures, (dest / "plot.log").string());
    if (std::system(cmd.c_str()) != 0)
      log << "warning: figures not made (needs /usr/bin/python3 with matplotlib; see " << (dest / "plot.log").string() << ")\n";
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  if (!opt.quiet) log << fmt::format("{} frame(s) in {:.2f} s -> {}\n", sum.increments, sum.seconds, dest.string());
  return sum;
}

}  // namespace grainlab::analysis
