#include "analysis/analyze.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <unordered_map>

#include <fmt/format.h>

#include "analysis/band.hpp"
#include "analysis/biaxial.hpp"
#include "analysis/csv.hpp"
#include "analysis/response.hpp"
#include "analysis/shear_cell.hpp"
#include "analysis/delaunay.hpp"
#include "analysis/grains.hpp"
#include "analysis/rotation.hpp"
#include "analysis/strain.hpp"
#include "analysis/stress.hpp"
#include "analysis/tessellation.hpp"
#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "io/vtu.hpp"

namespace grainlab::analysis {
namespace {

namespace fs = std::filesystem;
using clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

// One input of an increment: a frame (step, file) or a table.
struct Source {
  std::string name;   // in file names: the step, or the table's stem
  std::string path;
  double axial_strain = kNaN;
  bool table = false;
  Vec3 platen_lateral{kNaN, kNaN, kNaN};  // the top platen's horizontal travel at the frame (history.csv) [m]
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
void attach_axial_strain(const TriaxialHistory& h, std::vector<Source>& frames) {
  std::vector<std::pair<double, double>> shear;  // step, strain (steps strictly ascending)
  double last_other = -1;                        // last step of an earlier stage
  for (std::size_t r = 0; r < h.step.size(); ++r) {
    if (!h.shearing[r]) last_other = h.step[r];
    else if (std::isfinite(h.axial[r]) && (shear.empty() || h.step[r] > shear.back().first)) shear.push_back({h.step[r], h.axial[r]});
  }
  // The platen's travel at each frame, interpolated between the rows around its step.
  for (Source& s : frames) {
    const double step = std::stod(s.name);
    for (std::size_t r = 1; r < h.step.size(); ++r)
      if (h.step[r - 1] <= step && step <= h.step[r] && h.step[r] > h.step[r - 1]) {
        const double f = (step - h.step[r - 1]) / (h.step[r] - h.step[r - 1]);
        s.platen_lateral = {h.lateral_x[r - 1] + f * (h.lateral_x[r] - h.lateral_x[r - 1]),
                            h.lateral_y[r - 1] + f * (h.lateral_y[r] - h.lateral_y[r - 1]), 0};
        break;
      }
  }
  if (shear.size() < 2) return;
  // Shearing starts where the first rows' strain extrapolates to zero.
  const auto [a0, b0] = shear[0];
  const auto [a1, b1] = shear[1];
  const double start = b1 > b0 ? a0 - b0 * (a1 - a0) / (b1 - b0) : a0;
  for (Source& s : frames) {
    const double step = std::stod(s.name);
    if (step <= last_other || step < start - 0.5) continue;  // before shearing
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

void write_text(const fs::path& p, const std::string& text) { write_file_atomic(p.string(), text); }

struct Increment {
  Source from, to;
};

// With what the analysis read: a run's frames (lengths in metres) or grain tables (in their
// own unit, not known here: null), for the figures' axes.
void write_macroscopic(const fs::path& p, const Macroscopic& m, bool tables) {
  auto j = [](double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string("null"); };
  write_text(p, fmt::format("{{\n  \"input\": \"{}\",\n  \"length_unit\": {},\n  \"triaxial\": {},\n  \"peak_stress_ratio\": {},\n  \"axial_strain_at_peak\": {},\n"
                            "  \"friction_angle_deg\": {},\n  \"dilatancy_angle_deg\": {},\n  \"axial_strain_at_max_dilatancy\": {},\n"
                            "  \"mohr_coulomb_band_deg\": {},\n  \"roscoe_band_deg\": {},\n  \"arthur_band_deg\": {}\n}}\n",
                            tables ? "tables" : "frames", tables ? "null" : "\"m\"", m.triaxial ? "true" : "false", j(m.peak_ratio), j(m.peak_strain), j(m.phi_deg), j(m.psi_deg),
                            j(m.psi_strain), j(m.mohr_coulomb_deg()), j(m.roscoe_deg()), j(m.arthur_deg())));
}

// The CSV tables that grow by one block per increment.
struct Tables {
  std::string bands = "from,to,kind,inclination_deg,orientation_deg,thickness_d50,n_band_grains,nx,ny,nz,cx,cy,cz,"
                      "axial_strain_from,axial_strain_to,threshold,cone_offset,cone_slope,d50,matched,appeared,vanished,"
                      "explained,contrast,core_share,platen_dx,platen_dy,platen_azimuth_deg,orientation_from_platen_deg\n";
  std::string stress = "from,to,region,n_grains,volume,n_contacts,sxx,syy,szz,sxy,sxz,syz,sigma1,sigma2,sigma3,"
                       "sigma1_inclination_deg,p,q,porosity,fabric_xx,fabric_yy,fabric_zz,fabric_xy,fabric_xz,fabric_yz,"
                       "fabric_anisotropy,coordination,d1x,d1y,d1z,d3x,d3y,d3z,phi_deg,psi_deg,mohr_coulomb_deg,roscoe_deg,"
                       "band_source\n";
  std::string porosity = "frame,axial_strain,sphere,x,y,z,radius,porosity,n_grains\n";
  std::set<std::string> porosity_frames;  // each frame once
  std::vector<std::array<double, 4>> spheres;  // measurement spheres, fixed for all frames
};

// Measurement spheres: the user's (CSV x,y,z,radius), or three on the axis of the grains'
// bounding cylinder (in the first frame analysed) at 1/4, 1/2 and 3/4 of its height, radius
// min(0.45 R, H / 8). Either way fixed in space for every frame, as PFC's measurement spheres.
std::vector<std::array<double, 4>> measurement_spheres(const AnalyzeOptions& opt, const std::vector<Vec3>& x) {
  std::vector<std::array<double, 4>> s;
  if (!opt.spheres.empty()) {
    std::ifstream f(opt.spheres);
    if (!f) throw InputError(opt.spheres + ": cannot open measurement spheres");
    std::string line;
    std::size_t lineno = 0;
    while (std::getline(f, line)) {
      ++lineno;
      if (skip_csv_line(line) || line.rfind("x,", 0) == 0) continue;  // comments, a header
      const auto fields = split_csv(line);
      if (fields.size() != 4) throw InputError(fmt::format("{}:{}: expected x,y,z,radius", opt.spheres, lineno));
      std::array<double, 4> v{};
      const char* names[4] = {"x", "y", "z", "radius"};
      for (std::size_t k = 0; k < 4; ++k) v[k] = csv_number(fields[k], opt.spheres, lineno, names[k]);
      if (!(v[3] > 0)) throw InputError(fmt::format("{}:{}: radius must be > 0", opt.spheres, lineno));
      s.push_back(v);
    }
    if (s.empty()) throw InputError(opt.spheres + ": no measurement spheres");
    return s;
  }
  Vec3 c;
  double zmin = x[0].z, zmax = x[0].z;
  for (const Vec3& p : x) { c += p; zmin = std::min(zmin, p.z); zmax = std::max(zmax, p.z); }
  c = c / double(x.size());
  double R = 0;
  for (const Vec3& p : x) R = std::max(R, std::hypot(p.x - c.x, p.y - c.y));
  const double H = zmax - zmin, r = std::min(0.45 * R, H / 8);
  for (double f : {0.25, 0.5, 0.75}) s.push_back({c.x, c.y, zmin + f * H, r});
  return s;
}

// One increment; its band volume from `peak` (the surfaces of the peak increment's band) if
// given, else from its own band. Returns its own band's surfaces.
std::vector<BandSurface> analyze_increment(const AnalyzeOptions& opt, const Increment& inc, const fs::path& dest, Tables& tables,
                                           std::ostream& log, const std::vector<BandSurface>* peak = nullptr) {
  const auto t0 = clock::now();
  const GrainSet A = inc.from.table ? read_grain_table(inc.from.path) : read_grain_frame(inc.from.path);
  const GrainSet B = inc.to.table ? read_grain_table(inc.to.path) : read_grain_frame(inc.to.path);
  const Pairing pr = pair_by_id(A, B);
  if (pr.a.size() < 4)
    throw InputError(fmt::format("{} and {}: only {} grains in common by id ({} appeared, {} vanished)",
                                 A.source, B.source, pr.a.size(), pr.appeared.size(), pr.vanished.size()));
  const std::size_t n = pr.a.size();
  std::vector<Vec3> x0(n), x1(n);
  std::vector<std::int64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) {
    x0[i] = A.pos[pr.a[i]];
    x1[i] = B.pos[pr.b[i]];
    ids[i] = A.id[pr.a[i]];
  }
  const bool rotations = !A.orientation.empty() && !B.orientation.empty();
  const double d50 = opt.d50 > 0 ? opt.d50 : d50_by_volume(A);
  if (!(d50 > 0)) throw InputError(A.source + ": no grain volumes or radii; give --d50");
  // Volume-equivalent radii in each frame (D50 / 2 without volumes).
  std::vector<double> radius0(n, d50 / 2), radius(n, d50 / 2);
  for (std::size_t i = 0; i < n; ++i) {
    if (!A.volume.empty()) radius0[i] = std::cbrt(3 * A.volume[pr.a[i]] / (4 * kPi));
    if (!B.volume.empty()) radius[i] = std::cbrt(3 * B.volume[pr.b[i]] / (4 * kPi));
  }
  const double t_read = seconds_since(t0);

  // Kinematics over the increment, on the Delaunay neighbourhoods of the first frame.
  const auto t1 = clock::now();
  const Neighbourhood nb = delaunay_neighbours(x0);
  const double t_tri = seconds_since(t1);
  const auto t2 = clock::now();
  const LocalStrain st = best_fit_strain(nb, x0, x1);
  const std::vector<double> eff = effective_strain(
      nb, x0, x1, opt.effective_rotation == "spherical" ? PairRotation::Spherical : PairRotation::Smallest);
  std::vector<double> rot_deg(n, kNaN);
  std::vector<Vec3> rot_axis(n);
  if (rotations)
    for (std::size_t i = 0; i < n; ++i) {
      const AxisAngle r = incremental_rotation(A.orientation[pr.a[i]], B.orientation[pr.b[i]]);
      rot_deg[i] = r.angle * 180 / kPi;
      rot_axis[i] = r.axis;
    }
  const double t_strain = seconds_since(t2);

  // The band.
  const auto t3 = clock::now();
  std::vector<std::uint8_t> usable(n);
  for (std::size_t i = 0; i < n; ++i) usable[i] = !nb.boundary[i] && st.valid[i];
  if (opt.band_field == "rotation" && !rotations)
    throw InputError(A.source + ": --band-field rotation needs orientations in both frames");
  const std::vector<double>& field = opt.band_field == "rotation" ? rot_deg : opt.band_field == "effective_strain" ? eff : st.eps_s;
  BandOptions bo;
  bo.k = opt.k;
  bo.d50 = d50;
  bo.thickness_d50 = opt.band_thickness;
  const BandResult band = find_bands(x0, field, usable, bo);
  // The band volume: the regions, in_band of the grains and contacts, the histograms.
  const std::vector<std::uint8_t> in_band_of = peak ? band_volume(*peak, x0, usable, bo) : band.in_band;
  const char* band_source = peak ? "peak" : "own";
  const double t_band = seconds_since(t3);

  // State at the end of the increment: Laguerre cells (porosity), stress and fabric.
  const auto t4 = clock::now();
  const std::vector<double> cell = laguerre_volumes(x1, radius);
  std::vector<double> porosity(n, kNaN);
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i] && cell[i] > 0 && !B.volume.empty()) porosity[i] = 1 - B.volume[pr.b[i]] / cell[i];
  const double t_cells = seconds_since(t4);
  const auto t5 = clock::now();
  const std::string tag = inc.from.name + "_" + inc.to.name;
  // The band-aligned vertical section: through the band's point, containing the horizontal
  // projection of its normal (the dip direction); without a tilted plane band, the x-z plane
  // through the grains' centroid.
  Vec3 centroid;
  for (const Vec3& p : x0) centroid += p;
  centroid = centroid / double(n);
  Vec3 sec_point = centroid, sec_u{1, 0, 0};
  if (!band.surfaces.empty() && !band.surfaces[0].cone && std::hypot(band.surfaces[0].normal.x, band.surfaces[0].normal.y) > 1e-6) {
    sec_point = band.surfaces[0].point;
    sec_u = normalized(Vec3{band.surfaces[0].normal.x, band.surfaces[0].normal.y, 0});
  }
  const Vec3 sec_n = cross(Vec3{0, 0, 1}, sec_u);  // section normal (horizontal)
  // The contact frame written with the particle frame (particles_<step>.vtu -> contacts_<step>.vtu).
  std::string contacts_path;
  if (!inc.to.table) {
    const fs::path pf(inc.to.path);
    contacts_path = (pf.parent_path() / ("contacts_" + pf.filename().string().substr(std::string("particles_").size()))).string();
  }
  std::size_t n_contacts_read = 0;
  if (!contacts_path.empty() && fs::exists(contacts_path)) {
    const ContactSet cs = read_contact_frame(contacts_path);
    n_contacts_read = cs.size();
    std::unordered_map<std::int64_t, std::size_t> where;
    for (std::size_t i = 0; i < n; ++i) where.emplace(ids[i], i);
    const std::vector<Sym3> moments = force_moments(ids, x1, cs);
    // Regions: 0 specimen, 1 band, 2 outside.
    const char* region_name[3] = {"specimen", "band", "outside"};
    std::vector<std::uint8_t> mask[3];
    for (auto& m : mask) m.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!usable[i] || !std::isfinite(cell[i])) continue;
      mask[0][i] = 1;
      mask[in_band_of[i] ? 1 : 2][i] = 1;
    }
    // Grain-grain contacts by region (band if either grain is in it, outside if both are
    // outside grains), and the strong network (above the mean force).
    std::vector<Vec3> normals[3];
    std::vector<double> forces[3];
    std::size_t grain_contacts = 0;
    double mean_force = 0;
    struct Pair { std::size_t a, b, q; };
    std::vector<Pair> pairs;
    for (std::size_t q = 0; q < cs.size(); ++q) {
      if (cs.wall[q]) continue;
      const auto ia = where.find(cs.id_a[q]), ib = where.find(cs.id_b[q]);
      if (ia == where.end() || ib == where.end()) continue;  // membrane sphere
      pairs.push_back({ia->second, ib->second, q});
      mean_force += norm(cs.force[q]);
      ++grain_contacts;
    }
    mean_force /= double(std::max<std::size_t>(grain_contacts, 1));
    std::size_t region_contacts[3] = {0, 0, 0};
    for (const Pair& pc : pairs) {
      const bool in_a = mask[0][pc.a], in_b = mask[0][pc.b];
      if (!in_a && !in_b) continue;
      const Vec3 nrm = cs.normal[pc.q];
      const double f = norm(cs.force[pc.q]);
      auto put = [&](int r) { normals[r].push_back(nrm); forces[r].push_back(f); ++region_contacts[r]; };
      put(0);
      if (mask[1][pc.a] || mask[1][pc.b]) put(1);
      else if (mask[2][pc.a] && mask[2][pc.b]) put(2);
    }
    std::string rose = "region,cos_theta_lo,cos_theta_hi,theta_deg,phi_deg,count,force_sum,count_density,force_density\n";
    for (int r = 0; r < 3; ++r) {
      double vol = 0;
      const Sym3 sig = average_stress(moments, cell, mask[r], &vol);
      const PrincipalStress ps = principal(sig);
      const Sym3 fab = fabric(normals[r]);
      const PrincipalStress pf = principal(fab);
      double solid = 0;
      std::size_t grains = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (mask[r][i]) { solid += B.volume.empty() ? kNaN : B.volume[pr.b[i]]; ++grains; }
      if (grains == 0) {  // an empty region (no band): a row of blanks
        tables.stress += fmt::format("{},{},{},0,0,0{}{}\n", inc.from.name, inc.to.name, region_name[r], std::string(32, ','),
                                     band_source);
        continue;
      }
      // The region's angles (the LS-DEM study's eqs 3-4 on the band volume): the mobilised
      // friction from its average stress, sin phi = (s1 - s3) / (s1 + s3), and the dilatancy
      // from its best-fit strain increment as one body, sin psi = -(e1 + e3) / (e1 - e3)
      // (compression positive; the plane-strain form, as a band deforms), so that
      // theta_MC = 45 + phi / 2 and theta_R = 45 + psi / 2.
      const double phi = std::asin(std::clamp((ps.s1 - ps.s3) / (ps.s1 + ps.s3), -1.0, 1.0)) * 180 / kPi;
      const double psi = dilatancy_angle_deg(region_strain(x0, x1, mask[r]));
      tables.stress += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", inc.from.name, inc.to.name,
          region_name[r], grains, num(vol), region_contacts[r], num(sig[0]), num(sig[1]), num(sig[2]), num(sig[3]), num(sig[4]),
          num(sig[5]), num(ps.s1), num(ps.s2), num(ps.s3), num(ps.s1_inclination_deg), num(ps.p), num(ps.q),
          num(vol > 0 ? 1 - solid / vol : kNaN), num(fab[0]), num(fab[1]), num(fab[2]), num(fab[3]), num(fab[4]), num(fab[5]),
          num(normals[r].empty() ? kNaN : pf.s1 - pf.s3), num(grains ? 2.0 * double(region_contacts[r]) / double(grains) : kNaN),
          num(ps.dir1.x), num(ps.dir1.y), num(ps.dir1.z), num(ps.dir3.x), num(ps.dir3.y), num(ps.dir3.z), num(phi), num(psi),
          num(45 + phi / 2), num(45 + psi / 2), band_source);
      const DirectionHistogram h = direction_histogram(normals[r], forces[r]);
      for (int ic = 0; ic < h.n_cos; ++ic)
        for (int ip = 0; ip < h.n_phi; ++ip) {
          const std::size_t b = std::size_t(ic * h.n_phi + ip);
          const double lo = double(ic) / h.n_cos, hi = double(ic + 1) / h.n_cos;
          const double norm_v = vol > 0 ? h.solid_angle * vol : kNaN;
          rose += fmt::format("{},{},{},{},{},{},{},{},{}\n", region_name[r], num(lo), num(hi),
                              num(std::acos(0.5 * (lo + hi)) * 180 / kPi), num((ip + 0.5) * 360.0 / h.n_phi), h.count[b],
                              num(h.force[b]), num(h.count[b] / norm_v), num(h.force[b] / norm_v));
        }
    }
    write_text(dest / ("rose_" + tag + ".csv"), rose);
    // Strong force network: VTU of all strong grain contacts, CSV of those in the section.
    std::vector<Vec3> ends;
    std::vector<double> strong_force;
    std::string slice = "ua,za,ub,zb,force,in_band\n";
    // With --slice-thickness: every grain-grain contact with both centres in the slab about the section.
    std::string all = "ua,za,ub,zb,force,force_over_mean,in_band\n";
    for (const Pair& pc : pairs) {
      const double f = norm(cs.force[pc.q]);
      if (opt.slice_thickness > 0) {
        const double half = 0.5 * opt.slice_thickness;
        const double da = dot(x1[pc.a] - sec_point, sec_n), db = dot(x1[pc.b] - sec_point, sec_n);
        if (std::fabs(da) < half && std::fabs(db) < half)
          all += fmt::format("{},{},{},{},{},{},{}\n", num(dot(x1[pc.a] - sec_point, sec_u)), num(x1[pc.a].z),
                             num(dot(x1[pc.b] - sec_point, sec_u)), num(x1[pc.b].z), num(f), num(f / mean_force),
                             int(in_band_of[pc.a] || in_band_of[pc.b]));
      }
      if (f <= mean_force) continue;
      ends.push_back(x1[pc.a]);
      ends.push_back(x1[pc.b]);
      strong_force.push_back(f);
      const double da = dot(x1[pc.a] - sec_point, sec_n), db = dot(x1[pc.b] - sec_point, sec_n);
      if (std::fabs(da) < d50 && std::fabs(db) < d50)
        slice += fmt::format("{},{},{},{},{},{}\n", num(dot(x1[pc.a] - sec_point, sec_u)), num(x1[pc.a].z),
                             num(dot(x1[pc.b] - sec_point, sec_u)), num(x1[pc.b].z), num(f / mean_force),
                             int(in_band_of[pc.a] || in_band_of[pc.b]));
    }
    io::write_lines_vtu((dest / ("strong_" + tag + ".vtu")).string(), ends, {{"force", 1, strong_force}});
    write_text(dest / ("strong_section_" + tag + ".csv"), slice);
    if (opt.slice_thickness > 0) write_text(dest / ("slice_" + tag + ".csv"), all);
  }
  // Porosity in measurement spheres, at each frame once.
  if (tables.spheres.empty()) tables.spheres = measurement_spheres(opt, x0);
  auto sphere_rows = [&](const Source& src, const std::vector<Vec3>& x, const std::vector<double>& r) {
    if (!tables.porosity_frames.insert(src.name).second) return;
    for (std::size_t s = 0; s < tables.spheres.size(); ++s) {
      const auto& m = tables.spheres[s];
      std::size_t k = 0;
      const double ph = sphere_porosity({m[0], m[1], m[2]}, m[3], x, r, &k);
      tables.porosity += fmt::format("{},{},{},{},{},{},{},{},{}\n", src.name, num(src.axial_strain), s + 1, num(m[0]), num(m[1]),
                                     num(m[2]), num(m[3]), num(ph), k);
    }
  };
  sphere_rows(inc.from, x0, radius0);
  sphere_rows(inc.to, x1, radius);
  const double t_stress = seconds_since(t5);

  // Per-grain outputs.
  {
    // Grains in one frame only (split or removed during a run, lost or found by a scan's
    // segmentation) take no part in the measures above; the list tells a real change of the
    // packing from a bad pairing.
    std::string c = "id,change\n";
    for (std::int64_t id : pr.appeared) c += fmt::format("{},appeared\n", id);
    for (std::int64_t id : pr.vanished) c += fmt::format("{},vanished\n", id);
    write_text(dest / ("ids_changed_" + tag + ".csv"), c);
  }
  {
    std::string g = "id,x,y,z,eps_s,eps_v,effective_strain,rotation_deg,in_band,boundary,porosity,section_u,section_d\n";
    g.reserve(n * 150);
    for (std::size_t i = 0; i < n; ++i)
      g += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", ids[i], num(x0[i].x), num(x0[i].y), num(x0[i].z), num(st.eps_s[i]),
                       num(st.eps_v[i]), num(eff[i]), num(rot_deg[i]), int(in_band_of[i]), int(nb.boundary[i]), num(porosity[i]),
                       num(dot(x0[i] - sec_point, sec_u)), num(dot(x0[i] - sec_point, sec_n)));
    write_text(dest / ("grains_" + tag + ".csv"), g);
  }
  {
    auto scalar = [&](const char* name, const std::vector<double>& v) { return io::PointArray{name, 1, v}; };
    std::vector<double> id(n), in_band(n), boundary(n), axis(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      id[i] = double(ids[i]);
      in_band[i] = in_band_of[i];
      boundary[i] = nb.boundary[i];
      for (int c = 0; c < 3; ++c) axis[3 * i + std::size_t(c)] = rot_axis[i][c];
    }
    std::vector<io::PointArray> arrays{scalar("id", id), scalar("eps_s", st.eps_s), scalar("eps_v", st.eps_v),
                                       scalar("effective_strain", eff), scalar("in_band", in_band),
                                       scalar("boundary", boundary), scalar("porosity", porosity)};
    if (rotations) {
      arrays.push_back(scalar("rotation_deg", rot_deg));
      arrays.push_back({"rotation_axis", 3, axis});
    }
    io::write_points_vtu((dest / ("grains_" + tag + ".vtu")).string(), x0, arrays);
  }
  {  // Histograms of strain and rotation inside and outside the band volume.
    std::string hist = "field,bin_lo,bin_hi,inside,outside,inside_fraction,outside_fraction\n";
    auto put = [&](const char* name, const std::vector<double>& f) {
      const BandHistogram h = band_histogram(f, usable, in_band_of);
      std::size_t ni = 0, no = 0;
      for (std::size_t b = 0; b < h.inside.size(); ++b) { ni += h.inside[b]; no += h.outside[b]; }
      for (std::size_t b = 0; b < h.inside.size(); ++b)
        hist += fmt::format("{},{},{},{},{},{},{}\n", name, num(h.edges[b]), num(h.edges[b + 1]), h.inside[b], h.outside[b],
                            num(ni ? double(h.inside[b]) / double(ni) : kNaN), num(no ? double(h.outside[b]) / double(no) : kNaN));
    };
    put("eps_s", st.eps_s);
    if (rotations) put("rotation_deg", rot_deg);
    write_text(dest / ("histograms_" + tag + ".csv"), hist);
  }
  {
    std::string p = "band,distance,distance_d50,count,eps_s,eps_v,effective_strain,rotation_deg\n";
    for (std::size_t s = 0; s < band.surfaces.size(); ++s) {
      const auto mask = nearest_to(band, s, x0, usable);
      const double bin = d50 / 2, range = 20 * d50;
      const Profile pe = band_profile(band.surfaces[s], x0, st.eps_s, mask, bin, range);
      const Profile pv = band_profile(band.surfaces[s], x0, st.eps_v, mask, bin, range);
      const Profile pf = band_profile(band.surfaces[s], x0, eff, mask, bin, range);
      const Profile pr2 = band_profile(band.surfaces[s], x0, rot_deg, mask, bin, range);
      for (std::size_t b = 0; b < pe.distance.size(); ++b)
        p += fmt::format("{},{},{},{},{},{},{},{}\n", s + 1, num(pe.distance[b]), num(pe.distance[b] / d50), pe.count[b],
                         num(pe.mean[b]), num(pv.mean[b]), num(pf.mean[b]), num(pr2.mean[b]));
    }
    write_text(dest / ("profiles_" + tag + ".csv"), p);
  }
  const std::string kind = band_kind_name(band.kind);
  // The band's orientation against the top platen's lateral motion over the increment (the
  // LS-DEM study's Section 6.2): the azimuth of that motion, modulo 180, and the angle from it
  // to the band's orientation, folded into [0, 90].
  const Vec3 platen = inc.to.platen_lateral - inc.from.platen_lateral;
  const double platen_azimuth = std::hypot(platen.x, platen.y) > 0
                                    ? std::fmod(std::atan2(platen.y, platen.x) * 180 / kPi + 360.0, 180.0)
                                    : kNaN;
  auto orientation_gap = [&](double orientation) {
    const double d = std::fmod(std::fabs(orientation - platen_azimuth), 180.0);
    return std::min(d, 180 - d);
  };
  auto row = [&](const BandSurface* s) {
    tables.bands += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", inc.from.name, inc.to.name, kind,
                                s ? num(s->inclination_deg) : "", s ? num(s->orientation_deg) : "",
                                s ? num(s->thickness / d50) : "", s ? s->n_grains : band.n_band_grains,
                                s ? num(s->normal.x) : "", s ? num(s->normal.y) : "", s ? num(s->normal.z) : "",
                                s ? num(s->point.x) : "", s ? num(s->point.y) : "", s ? num(s->point.z) : "",
                                num(inc.from.axial_strain), num(inc.to.axial_strain), num(band.threshold),
                                s && s->cone ? num(s->cone_offset) : "", s && s->cone ? num(s->cone_slope) : "", num(d50), n,
                                pr.appeared.size(), pr.vanished.size(), num(band.explained), num(band.contrast),
                                num(band.core_share), num(platen.x), num(platen.y), num(platen_azimuth),
                                s ? num(orientation_gap(s->orientation_deg)) : "");
  };
  if (band.surfaces.empty()) row(nullptr);
  for (const auto& s : band.surfaces) row(&s);
  if (!opt.quiet) {
    std::string what = kind;
    for (const auto& s : band.surfaces)
      what += fmt::format("; inclination {:.1f} deg, orientation {}, thickness {:.1f} D50", s.inclination_deg,
                          std::isfinite(s.orientation_deg) ? fmt::format("{:.1f} deg", s.orientation_deg) : "-", s.thickness / d50);
    log << fmt::format("{} -> {}: {} grains matched by id, {} appeared, {} vanished ({} boundary), {} contacts, band: {}  "
                       "[read {:.3f} s, triangulation {:.3f} s, strain {:.3f} s, band {:.3f} s, cells {:.3f} s, stress {:.3f} s, "
                       "total {:.3f} s]\n",
                       inc.from.name, inc.to.name, n, pr.appeared.size(), pr.vanished.size(),
                       std::count(nb.boundary.begin(), nb.boundary.end(), 1), n_contacts_read, what,
                       t_read, t_tri, t_strain, t_band, t_cells, t_stress, seconds_since(t0));
  }
  return band.surfaces;
}

// The dimension of a run's frames (its first particle frame's DIMENSION field; 3 without).
int read_frame_dimension(const fs::path& out) {
  const fs::path dir = fs::path(out) / "frames";
  if (!fs::is_directory(dir)) return 3;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind("particles_", 0) != 0 || e.path().extension() != ".vtu") continue;
    const io::VtuArrays a = io::read_vtu(e.path().string());
    const auto d = a.field.find("DIMENSION");
    return d != a.field.end() && d->second == 2 ? 2 : 3;
  }
  return 3;
}

}  // namespace

AnalyzeSummary analyze(const AnalyzeOptions& given, std::ostream& log) {
  const auto t_all = clock::now();
  if (is_shear_cell_analysis(given)) return analyze_shear_cell(given, log);
  if (!given.angles.empty() || !given.lower_angles.empty() || !given.vane_tops.empty() || given.cell_radius > 0 ||
      !given.cg_widths.empty() || given.radial_bin > 0 || given.slab_top > 0)
    throw InputError("--angles, --lower-angles, --vane-top, --cell-radius, --cg-width, --radial-bin and --slab-top are for "
                     "a torsional shear cell (a [shear_cell] run, or tables with --angles)");
  if (given.tables.empty() && !given.out.empty() && read_frame_dimension(given.out) == 2) return analyze_biaxial(given, log);
  AnalyzeOptions opt = given;
  if (opt.band_field.empty()) opt.band_field = "eps_s";
  if (opt.friction >= 0) throw InputError("--friction is for 2D runs (their friction mobilisation)");
  if (!opt.sieves.empty()) throw InputError("--sieves is for 2D runs (their size distribution's fractal fits)");
  if (opt.band_field != "eps_s" && opt.band_field != "rotation" && opt.band_field != "effective_strain")
    throw InputError("--band-field: '" + opt.band_field + "' is not one of eps_s, rotation, effective_strain");
  if (opt.effective_rotation != "smallest" && opt.effective_rotation != "spherical")
    throw InputError("--effective-rotation: '" + opt.effective_rotation + "' is not one of smallest, spherical");
  if (opt.cumulative && (!opt.frames.empty() || !opt.strains.empty() || !opt.tables.empty()))
    throw InputError("--cumulative pairs a run's shear frames by --increment; not with --frames, --strains or --tables");
  if (!(opt.k > 0)) throw InputError("--k must be > 0");
  if (opt.d50 < 0) throw InputError("--d50 must be > 0");
  if (!opt.frames.empty() && opt.frames.size() != 2) throw InputError("--frames takes two steps: FROM TO");
  if (!opt.strains.empty() && opt.strains.size() != 2) throw InputError("--strains takes two axial strains: FROM TO");
  if (int(!opt.frames.empty()) + int(!opt.strains.empty()) + int(opt.increment > 0) > 1)
    throw InputError("give one of --frames, --strains and --increment");
  // The increments.
  std::vector<Increment> incs;
  TriaxialHistory history;
  fs::path dest = opt.dest;
  if (!opt.tables.empty()) {
    if (!opt.out.empty()) throw InputError("give an OUT folder or --tables, not both");
    if (opt.tables.size() < 2) throw InputError("--tables needs at least two grain tables");
    if (opt.increment > 0 || !opt.frames.empty() || !opt.strains.empty())
      throw InputError("--increment, --frames and --strains need an OUT folder; tables pair in order");
    for (std::size_t i = 0; i + 1 < opt.tables.size(); ++i) {
      Source a{fs::path(opt.tables[i]).stem().string(), opt.tables[i], kNaN, true};
      Source b{fs::path(opt.tables[i + 1]).stem().string(), opt.tables[i + 1], kNaN, true};
      incs.push_back({a, b});
    }
    if (dest.empty()) dest = "analysis";
  } else {
    if (opt.out.empty()) throw InputError("give an OUT folder of a run, or --tables");
    auto frames = list_frames(opt.out);
    history = read_triaxial_history(fs::path(opt.out) / "history.csv");
    attach_axial_strain(history, frames);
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
    } else if (!opt.strains.empty()) {
      // The shear frames nearest to the two axial strains.
      auto nearest = [&](double e) {
        const Source* best = nullptr;
        for (const auto& f : frames)
          if (std::isfinite(f.axial_strain) && (!best || std::fabs(f.axial_strain - e) < std::fabs(best->axial_strain - e)))
            best = &f;
        if (!best)
          throw InputError(fmt::format("{}: --strains needs frames during a triaxial shear stage (none found)", opt.out));
        return *best;
      };
      incs.push_back({nearest(opt.strains[0]), nearest(opt.strains[1])});
      if (incs.back().from.name == incs.back().to.name)
        throw InputError(fmt::format("{}: axial strains {} and {} fall on the same frame (step {})", opt.out, opt.strains[0],
                                     opt.strains[1], incs.back().from.name));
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
        if (opt.cumulative) {
          // From the first shear frame to the frame nearest to each multiple of the increment.
          const double e0 = sheared[0].axial_strain;
          std::size_t last = 0;
          for (int k = 1; e0 + (k - 0.5) * inc <= sheared.back().axial_strain; ++k) {
            std::size_t best = last;
            for (std::size_t b = last + 1; b < sheared.size(); ++b)
              if (std::fabs(sheared[b].axial_strain - e0 - k * inc) < std::fabs(sheared[best].axial_strain - e0 - k * inc)) best = b;
            if (best == last) continue;  // frames sparser than the increment
            incs.push_back({sheared[0], sheared[best]});
            last = best;
          }
        } else {
          std::size_t a = 0;
          for (std::size_t b = 1; b < sheared.size(); ++b)
            if (sheared[b].axial_strain >= sheared[a].axial_strain + 0.9 * inc) {
              incs.push_back({sheared[a], sheared[b]});
              a = b;
            }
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
  const Macroscopic macro = macroscopic_response(history);
  write_macroscopic(dest / "macroscopic.json", macro, !opt.tables.empty());

  // --peak-band: the band of the increment holding the peak stress ratio is the band volume of
  // the increments before it (found first; its own rows come in order below).
  std::size_t peak_at = incs.size();
  std::vector<BandSurface> peak_surfaces;
  if (opt.peak_band) {
    if (!std::isfinite(macro.peak_strain))
      throw InputError("--peak-band needs a triaxial run's history.csv (the axial strain at the peak stress ratio)");
    for (std::size_t k = 0; k < incs.size() && peak_at == incs.size(); ++k)
      if (incs[k].from.axial_strain <= macro.peak_strain && macro.peak_strain <= incs[k].to.axial_strain) peak_at = k;
    if (peak_at == incs.size())
      throw InputError(fmt::format("--peak-band: no increment holds the peak (axial strain {:.4g})", macro.peak_strain));
    Tables scratch;
    std::ostringstream quiet;
    peak_surfaces = analyze_increment(opt, incs[peak_at], dest, scratch, quiet);
    if (peak_surfaces.empty())
      log << fmt::format("warning: --peak-band: no band at the peak (increment {} -> {}); the earlier increments keep their own\n",
                         incs[peak_at].from.name, incs[peak_at].to.name);
  }
  Tables tables;
  AnalyzeSummary sum;
  for (std::size_t k = 0; k < incs.size(); ++k) {
    const Increment& inc = incs[k];
    analyze_increment(opt, inc, dest, tables, log, k < peak_at && !peak_surfaces.empty() ? &peak_surfaces : nullptr);
    // After every increment: the tables so far stay readable if the run is interrupted.
    write_text(dest / "bands.csv", tables.bands);
    write_text(dest / "stress.csv", tables.stress);
    write_text(dest / "porosity.csv", tables.porosity);
    ++sum.increments;
  }
  if (opt.figures != "none") {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_analysis.py' '{}' {} > '{}' 2>&1", GRAINLAB_SCRIPTS_DIR,
                                        dest.string(), opt.figures, (dest / "plot.log").string());
    if (std::system(cmd.c_str()) != 0)
      log << "warning: figures not made (needs /usr/bin/python3 with matplotlib; see " << (dest / "plot.log").string() << ")\n";
  }
  sum.seconds = seconds_since(t_all);
  if (!opt.quiet) log << fmt::format("{} increment(s) in {:.2f} s -> {}\n", sum.increments, sum.seconds, dest.string());
  return sum;
}

}  // namespace grainlab::analysis
