// The shear cell's measurements (analysis/shear_cell.hpp) on synthetic snapshots: a known
// erf band of angular velocity is found in every radial bin and over the whole section, the
// number density of a uniform column is its count over its volume, and the inputs' errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "analysis/shear_cell.hpp"
#include "core/error.hpp"
#include <fmt/format.h>
#include "run_helpers.hpp"

namespace grainlab::test {
namespace {

constexpr double kPi = std::numbers::pi;

// Grains on a cubic lattice of spacing a filling the cylinder r < R, 0 < z < H, each of
// diameter a (volume pi a^3 / 6).
analysis::GrainSet column(double R, double H, double a) {
  analysis::GrainSet g;
  std::int64_t id = 0;
  for (double z = 0.5 * a; z < H; z += a)
    for (double x = -R; x <= R; x += a)
      for (double y = -R; y <= R; y += a)
        if (std::hypot(x, y) < R - 0.5 * a) {
          g.id.push_back(id++);
          g.pos.push_back({x, y, z});
          g.volume.push_back(kPi * a * a * a / 6);
        }
  return g;
}

TEST(ShearCellAnalysis, AKnownErfBandIsFoundInEveryRadialBin) {
  // A cell in units of x50 = 1 (the study's is R = 30): R = 20, a column 30 high; the grains turn by
  // d (1 - v(z)) with v = 1/2 - 1/2 erf((z - 4) / 3.8): the study's z_sb = 0.12 mm and
  // 2 w_sb = 0.23 mm at x50 = 30 um.
  const double R = 20, zsb = 4, wsb = 3.8, d = 2.0;  // d: the upper piston's turn [deg]
  analysis::CellSnapshot a;
  a.name = "a";
  a.grains = column(R, 30, 1.0);
  analysis::CellSnapshot b = a;
  b.name = "b";
  b.angle = d;
  for (Vec3& x : b.grains.pos) {
    const double v = 0.5 - 0.5 * std::erf((x.z - zsb) / wsb);
    const double t = d * kPi / 180 * (1 - v), c = std::cos(t), s = std::sin(t);
    x = {c * x.x - s * x.y, s * x.x + c * x.y, x.z};
  }
  analysis::CellAnalysisOptions opt;
  opt.radius = R;
  const std::string dest = out_dir("grainlab_cell_band");
  const auto sum = analysis::analyze_cell_snapshots({a, b}, opt, dest);
  EXPECT_EQ(sum.snapshots, 2u);
  EXPECT_EQ(sum.increments, 1u);
  EXPECT_NEAR(sum.x50, 1.0, 1e-9);
  const auto band = read_csv(dest + "/band.csv");
  ASSERT_EQ(band.size(), 1u + 20u);  // the whole section, and 20 bins of x50
  int fitted = 0;
  for (const auto& r : band) {
    if (std::stoi(r.at("grains")) <= 40) continue;  // (the innermost bin holds a few lattice columns)
    ASSERT_EQ(r.at("ok"), "1") << r.at("r_lo");
    // The smoothed profile widens the band by the smoothing width (0.29 x50 in quadrature).
    EXPECT_NEAR(std::stod(r.at("z_sb")), zsb, 0.05) << r.at("r_lo");
    EXPECT_NEAR(std::stod(r.at("w_sb")), std::sqrt(wsb * wsb + 2 * 0.293 * 0.293), 0.05) << r.at("r_lo");
    ++fitted;
  }
  EXPECT_GE(fitted, 18);
  EXPECT_EQ(band.front().at("r_hi"), "");
  EXPECT_NEAR(std::stod(band.front().at("two_w_sb_x50")), 2 * std::sqrt(wsb * wsb + 2 * 0.293 * 0.293), 0.1);
  const auto v = read_csv(dest + "/velocity_a_b.csv");
  EXPECT_EQ(v.size(), a.grains.size());
  std::filesystem::remove_all(dest);
}

// The same band through `grainlab analyze --tables ... --angles ...` (scans' grain tables,
// the vanes' top at z = 2, lengths in x50).
TEST(ShearCellAnalysis, ScanTablesGoThroughAnalyzeWithTheirAngles) {
  const double R = 12, zsb = 6, wsb = 3, base = 2;
  const std::string dir = out_dir("grainlab_cell_tables");
  std::filesystem::create_directories(dir);
  analysis::GrainSet g = column(R, 20, 1.0);
  std::vector<std::string> tables;
  for (int k = 0; k < 3; ++k) {
    const double turn = 2.0 * k;  // [deg]
    std::string text = "id,x,y,z,radius\n";
    for (std::size_t i = 0; i < g.size(); ++i) {
      const Vec3 x = g.pos[i];
      const double v = 0.5 - 0.5 * std::erf((x.z - zsb) / wsb);
      const double t = turn * kPi / 180 * (1 - v), c = std::cos(t), s = std::sin(t);
      text += fmt::format("{},{:.12g},{:.12g},{:.12g},0.5\n", g.id[i], c * x.x - s * x.y, s * x.x + c * x.y, x.z + base);
    }
    tables.push_back(dir + fmt::format("/scan{}.csv", k));
    std::ofstream(tables.back()) << text;
  }
  analysis::AnalyzeOptions opt;
  opt.tables = tables;
  opt.angles = {0, 2, 4};
  opt.vane_tops = {base};
  opt.cell_radius = R;
  opt.dest = dir + "/analysis";
  opt.figures = "none";
  opt.quiet = true;
  std::ostringstream log;
  const auto sum = analysis::analyze(opt, log);
  EXPECT_EQ(sum.increments, 2u);
  const auto band = read_csv(dir + "/analysis/band.csv");
  ASSERT_FALSE(band.empty());
  for (const auto& r : band)
    if (r.at("r_hi").empty()) {  // the whole section, each increment
      ASSERT_EQ(r.at("ok"), "1");
      EXPECT_NEAR(std::stod(r.at("z_sb")), zsb, 0.05);
      EXPECT_NEAR(std::stod(r.at("w_sb")), std::sqrt(wsb * wsb + 2 * 0.293 * 0.293), 0.05);
    }
  // Errors: an angle per table; the tables' radius.
  opt.angles = {0, 2};
  EXPECT_THROW(analysis::analyze(opt, log), InputError);
  opt.angles = {0, 2, 4};
  opt.cell_radius = 0;
  EXPECT_THROW(analysis::analyze(opt, log), InputError);
  std::filesystem::remove_all(dir);
}

TEST(ShearCellAnalysis, AUniformColumnHasItsNumberDensityAndSolidFraction) {
  const double R = 20, H = 30;
  analysis::CellSnapshot s;
  s.name = "0";
  s.grains = column(R, H, 1.0);
  analysis::CellAnalysisOptions opt;
  opt.radius = R;
  opt.slab_top = 20;
  const std::string dest = out_dir("grainlab_cell_density");
  analysis::analyze_cell_snapshots({s}, opt, dest);
  // Inside the column, away from its ends, the axial profile is the count per section and
  // height: N / (pi R^2 H).
  const double n = double(s.grains.size()) / (kPi * R * R * H);
  for (const auto& r : read_csv(dest + "/profiles_axial.csv")) {
    const double z = std::stod(r.at("z"));
    if (z < 5 || z > H - 5 || std::stod(r.at("w")) < 0.4) continue;  // (the narrower kernel shows the lattice's layers)
    // (a Gaussian of width 0.5 on layers 1 apart ripples by 2 exp(-2 pi^2 0.5^2) = 1.4 %)
    EXPECT_NEAR(std::stod(r.at("number_density")) / n, 1.0, 0.02) << z;
    EXPECT_NEAR(std::stod(r.at("solid_fraction")) / (n * kPi / 6), 1.0, 0.02) << z;
  }
  // Radially, in the bulk, the lattice's own density (one grain per unit cube).
  for (const auto& r : read_csv(dest + "/profiles_radial.csv")) {
    const double rr = std::stod(r.at("r"));
    if (rr < 3 || rr > R - 4 || std::stod(r.at("w")) < 0.4) continue;  // (the wider kernel smooths the lattice)
    EXPECT_NEAR(std::stod(r.at("number_density")), 1.0, 0.03) << rr;
  }
  const auto sf = read_csv(dest + "/solid_fraction.csv");
  ASSERT_EQ(sf.size(), 1u);
  EXPECT_NEAR(std::stod(sf[0].at("solid_fraction_slab")) / (n * kPi / 6), 1.0, 0.02);
  EXPECT_TRUE(std::filesystem::exists(dest + "/maps_0.csv"));
  std::filesystem::remove_all(dest);
}

TEST(ShearCellAnalysis, InputErrors) {
  analysis::CellSnapshot s;
  s.name = "0";
  s.grains = column(5, 5, 1.0);
  analysis::CellAnalysisOptions opt;
  EXPECT_THROW(analysis::analyze_cell_snapshots({s}, opt, out_dir("grainlab_cell_err")), InputError);  // no radius
  opt.radius = 5;
  s.grains.volume.clear();
  s.grains.source = "scan.csv";
  try {
    analysis::analyze_cell_snapshots({s}, opt, out_dir("grainlab_cell_err"));
    ADD_FAILURE() << "no error without volumes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan.csv"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(out_dir("grainlab_cell_err"));
}

}  // namespace
}  // namespace grainlab::test
