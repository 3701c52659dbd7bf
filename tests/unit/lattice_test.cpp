// Close-packed lattice packings (scenarios/lattice.hpp, [[generate]] lattice = ...): the
// porosity of a whole number of periods, 12 touching neighbours, FCC and HCP told apart by their
// stacking and second shells, the cylinder filled to its wall, no overlaps with noise, and the
// PFC3D membrane study's specimen.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/scenario.hpp"
#include "core/error.hpp"
#include "scenarios/generate.hpp"
#include "scenarios/lattice.hpp"

namespace grainlab::scenarios {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Neighbours of site i at distance dist (relative tolerance 1e-9), by brute force.
int neighbours_at(const std::vector<Vec3>& x, std::size_t i, double dist) {
  int n = 0;
  for (std::size_t j = 0; j < x.size(); ++j)
    if (j != i && std::abs(norm(x[j] - x[i]) - dist) < 1e-9 * dist) ++n;
  return n;
}

// Sites of a box 8 x 8 x 8 spacings, and those at least 2 spacings from its faces.
struct Block {
  std::vector<Vec3> x;
  std::vector<std::size_t> inner;
  explicit Block(Lattice kind, double d = 1.0) {
    const Vec3 lo{0, 0, 0}, hi{8 * d, 8 * d, 8 * d};
    x = lattice_sites_box(kind, d, d / 2, lo, hi);
    for (std::size_t i = 0; i < x.size(); ++i) {
      bool in = true;
      for (int k = 0; k < 3; ++k) in = in && x[i][k] > lo[k] + 2.5 * d && x[i][k] < hi[k] - 2.5 * d;
      if (in) inner.push_back(i);
    }
  }
};

TEST(Lattice, PorosityOfWholePeriodsIsTheClosePackedOne) {
  const double d = 2e-3;
  for (Lattice kind : {Lattice::Fcc, Lattice::Hcp}) {
    // Periods: d along x, two rows (d sqrt 3) along y, 3 (FCC) or 2 (HCP) layers along z.
    const double px = d, py = d * std::sqrt(3.0), pz = (kind == Lattice::Fcc ? 3 : 2) * d * std::sqrt(2.0 / 3.0);
    const std::vector<Vec3> x = lattice_sites_box(kind, d, d / 2, {0, 0, 0}, {30 * d, 30 * d, 30 * d});
    const Vec3 lo{5 * d, 5 * d, 5 * d}, size{10 * px, 6 * py, 4 * pz};
    std::size_t n = 0;
    for (const Vec3& p : x) {
      bool in = true;
      for (int k = 0; k < 3; ++k) in = in && p[k] >= lo[k] - 1e-12 * d && p[k] < lo[k] + size[k] - 1e-12 * d;
      n += in;
    }
    const double solid = double(n) * 4.0 / 3.0 * kPi * std::pow(d / 2, 3) / (size.x * size.y * size.z);
    EXPECT_NEAR(1 - solid, kClosePackedPorosity, 1e-12) << (kind == Lattice::Fcc ? "fcc" : "hcp") << ", " << n << " sites";
    EXPECT_NEAR(kClosePackedPorosity, 1 - kPi / (3 * std::sqrt(2.0)), 1e-11);
  }
}

TEST(Lattice, TwelveTouchingNeighboursAndTheSecondShellTellsFccFromHcp) {
  for (Lattice kind : {Lattice::Fcc, Lattice::Hcp}) {
    const Block b(kind);
    ASSERT_GT(b.inner.size(), 20u);
    for (std::size_t i : b.inner) {
      EXPECT_EQ(neighbours_at(b.x, i, 1.0), 12);
      // FCC: 6 at sqrt 2 d, none at sqrt(8/3) d; HCP: 6 at sqrt 2 d and 2 at sqrt(8/3) d
      // (the sites straight above and below, two layers away).
      EXPECT_EQ(neighbours_at(b.x, i, std::sqrt(2.0)), 6);
      EXPECT_EQ(neighbours_at(b.x, i, std::sqrt(8.0 / 3.0)), kind == Lattice::Hcp ? 2 : 0);
      // And none closer than d: no overlaps.
      for (std::size_t j = 0; j < b.x.size(); ++j) {
        if (j != i) { ASSERT_GE(norm(b.x[j] - b.x[i]), 1.0 - 1e-12); }
      }
    }
  }
}

TEST(Lattice, CylinderIsFilledToItsWallAndNothingCrossesIt) {
  const double r = 1e-3, R = 19e-3, H = 80.5e-3;
  for (Lattice kind : {Lattice::Fcc, Lattice::Hcp}) {
    const std::vector<Vec3> x = lattice_sites_cylinder(kind, 2 * r, r, {0, 0, 0}, R, H);
    double z_min = 1, z_max = 0;
    for (const Vec3& p : x) {
      EXPECT_LE(std::hypot(p.x, p.y), R - r + 1e-12);
      z_min = std::min(z_min, p.z);
      z_max = std::max(z_max, p.z);
    }
    EXPECT_NEAR(z_min, r, 1e-15);  // the lowest layer on the bottom face
    EXPECT_LE(z_max, H - r + 1e-12);
    EXPECT_GT(z_max, H - r - 2 * r * std::sqrt(2.0 / 3.0));  // and the highest within a layer of the top
    // Every point of the wall has a sphere's surface within one diameter.
    for (int a = 0; a < 720; ++a)
      for (double z : {0.1 * H, 0.37 * H, 0.5 * H, 0.81 * H}) {
        const Vec3 w{R * std::cos(a * kPi / 360), R * std::sin(a * kPi / 360), z};
        double gap = 1;
        for (const Vec3& p : x) gap = std::min(gap, norm(p - w) - r);
        ASSERT_LT(gap, 2 * r) << "angle " << a / 2.0 << " deg, z " << z;
      }
  }
}

// The study's specimen (pfc3d-triaxial-membranes: 2 mm spheres, 38 mm x 80.5 mm with 14,064
// of them, porosity 0.2595 as packed): the close-packed lattices of that cylinder hold 14,333
// (FCC) and 14,437 (HCP), the study's count within 3 % (it does not say how its lattice was
// oriented or cut); the wall layer makes the cylinder's porosity higher than the lattice's.
TEST(Lattice, ThePfc3dStudysSpecimen) {
  const double r = 1e-3, R = 19e-3, H = 80.5e-3;
  for (Lattice kind : {Lattice::Fcc, Lattice::Hcp}) {
    const std::size_t n = lattice_sites_cylinder(kind, 2 * r, r, {0, 0, 0}, R, H).size();
    EXPECT_EQ(n, kind == Lattice::Fcc ? 14333u : 14437u);
    EXPECT_NEAR(double(n), 14064.0, 0.03 * 14064) << (kind == Lattice::Fcc ? "fcc" : "hcp");
    const double porosity = 1 - double(n) * 4.0 / 3.0 * kPi * r * r * r / (kPi * R * R * H);
    EXPECT_GT(porosity, kClosePackedPorosity + 0.05);
  }
}

TEST(Lattice, NoiseKeepsSpheresApartAndIsSeeded) {
  GenerateDef def;
  def.lattice = Lattice::Fcc;
  def.region = Region::Box;
  def.box_min = {0, 0, 0};
  def.box_max = {0.012, 0.012, 0.012};
  def.radius_min = def.radius_max = 1e-3;
  def.density = 2500;
  def.position_noise = 0.1;
  def.radius_noise = 0.2;
  def.seed = 7;
  ParticleStore a, b;
  generate_particles(def, a);
  generate_particles(def, b);
  const std::vector<Vec3> sites = lattice_sites_box(Lattice::Fcc, 2e-3, 1e-3, def.box_min, def.box_max);
  ASSERT_EQ(a.size(), sites.size());
  double r_lo = 1, r_hi = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.pos[i], b.pos[i]);
    EXPECT_EQ(a.radius[i], b.radius[i]);
    r_lo = std::min(r_lo, a.radius[i]);
    r_hi = std::max(r_hi, a.radius[i]);
    double moved = 1;  // from its nearest site: at most position_noise radii
    for (const Vec3& s : sites) moved = std::min(moved, norm(a.pos[i] - s));
    EXPECT_LE(moved, 0.1e-3 + 1e-15);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(norm(a.pos[i] - a.pos[j]), a.radius[i] + a.radius[j]);
  }
  EXPECT_GE(r_lo, 0.9e-3 * 0.8 - 1e-15);
  EXPECT_LE(r_hi, 0.9e-3 + 1e-15);
  EXPECT_LT(r_lo, 0.9e-3 * 0.82);  // the range is drawn over, not only its top
  EXPECT_GT(r_hi, 0.9e-3 * 0.98);
}

const std::string kScenario = R"([simulation]
steps = 10
[[material]]
name = "glass"
density = 2500
youngs_modulus = 1e8
[[generate]]
material = "glass"
lattice = "hcp"
radius = 0.001
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.008
height = 0.016
)";

std::string error_of(const std::string& toml) {
  try {
    app::load_scenario(toml, "case.toml", {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Lattice, FromAScenarioAndItsErrors) {
  const app::Scenario sc = app::load_scenario(kScenario, "case.toml", {});
  EXPECT_EQ(sc.world.particles.size(),
            lattice_sites_cylinder(Lattice::Hcp, 2e-3, 1e-3, {0, 0, 0}, 0.008, 0.016).size());
  auto with = [&](const std::string& line) {
    std::string s = kScenario;
    return s.insert(s.find("radius = 0.001"), line + "\n");
  };
  EXPECT_NE(error_of(with("count = 100")).find("remove count"), std::string::npos);
  EXPECT_NE(error_of(with("radius_range = [0.001, 0.002]")).find("one radius"), std::string::npos);
  EXPECT_NE(error_of(with("position_noise = 0.7")).find("position_noise"), std::string::npos);
  std::string random = kScenario;
  random.replace(random.find("lattice = \"hcp\""), 15, "count = 10\nradius_noise = 0.1");
  EXPECT_NE(error_of(random).find("only for a lattice"), std::string::npos);
  std::string bad = kScenario;
  bad.replace(bad.find("\"hcp\""), 5, "\"bcc\"");
  EXPECT_NE(error_of(bad).find("fcc"), std::string::npos);
  const std::string msg = error_of(with("count = 100"));
  EXPECT_NE(msg.find("case.toml:"), std::string::npos) << msg;  // names the file and line
}

}  // namespace
}  // namespace grainlab::scenarios
