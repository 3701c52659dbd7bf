// The 2D mode against closed forms: a disc hitting a line with the linear law (contact time
// pi / sqrt(k/m - (gamma / 2m)^2), restitution), with a stiffness proportional to its radius;
// a disc rolling down an incline at 2/3 g sin(theta) while tan(theta) <= 3 mu and sliding at
// g (sin - mu cos) beyond; the porosity and stress of a compressed hexagonal packing; clumps of
// discs; determinism; the 3D-only laws and shapes refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "helpers.hpp"
#include "sim/checkpoint.hpp"

namespace grainlab::test {
namespace {

std::string material(const std::string& stiffness, double friction = 0.3, double restitution = 0.5) {
  return fmt::format("[contact]\nnormal = \"linear\"\ntangential = \"linear\"\n[[material]]\nname = \"m\"\ndensity = 2500\n"
                     "{}\nrestitution = {}\nfriction = {}\n",
                     stiffness, restitution, friction);
}

std::string line_and_disc(const std::string& sim, const std::string& mat, const std::string& disc) {
  return fmt::format("[simulation]\ndimension = 2\n{}\n{}[[wall]]\nname = \"line\"\ntype = \"plane\"\nnormal = [0, 1, 0]\n"
                     "material = \"m\"\n[[particle]]\nmaterial = \"m\"\n{}\n",
                     sim, mat, disc);
}

TEST(TwoD, DiscImpactOnALineHasTheLinearContactTimeAndRestitution) {
  // Without a dashpot the contact lasts pi sqrt(m / k); with one the rebound is e v.
  const double r = 1e-3, rho = 2500;
  for (const auto& [stiffness, k] : {std::pair{std::string("normal_stiffness = 1e5"), 1e5},
                                     std::pair{std::string("normal_stiffness_per_radius = 5e7"), 2 * 5e7 * r}}) {
    for (double t : {1.0, 0.01}) {
      for (double e : {1.0, 0.5}) {
        auto sc = scenario(line_and_disc(fmt::format("dt = 1e-7\nsteps = 1\ngravity = [0, 0, 0]\nthickness = {}", t),
                                         material(stiffness, 0.3, e),
                                         fmt::format("radius = {}\nposition = [0, {}, 0]\nvelocity = [0, -0.5, 0]", r, r + 1e-9)));
        World& w = sc.world;
        const double m = rho * M_PI * r * r * t;
        EXPECT_DOUBLE_EQ(w.particles.mass[0], m) << "a disc's mass per thickness";
        EXPECT_DOUBLE_EQ(w.particles.inertia[0].z, 0.5 * m * r * r) << "a disc's moment";
        prepare(w);
        int first = -1, last = -1;
        for (int s = 0; s < 200000 && (first < 0 || last < 0); ++s) {
          step(w);
          const bool touching = w.wall_contacts.size() > 0 && w.wall_contacts.overlap[0] > 0;
          if (touching && first < 0) first = s;
          if (!touching && first >= 0 && last < 0) last = s;
        }
        ASSERT_GT(last, first);
        if (e == 1.0) {
          EXPECT_NEAR((last - first) * w.dt, M_PI * std::sqrt(m / k), 2 * w.dt) << stiffness << " t " << t;
        }
        EXPECT_NEAR(w.particles.vel[0].y / 0.5, e, 2e-3) << stiffness << " t " << t;
        EXPECT_EQ(w.particles.pos[0].z, 0.0);
        EXPECT_EQ(w.particles.vel[0].z, 0.0);
      }
    }
  }
}

// A disc on the line y = 0 under gravity tilted by theta (downhill +x).
double incline_acceleration(double theta_deg, double mu) {
  const double th = theta_deg * M_PI / 180, g = 9.81, r = 1e-3;
  auto sc = scenario(line_and_disc(fmt::format("dt = 2e-7\nsteps = 1\ngravity = [{}, {}, 0]", g * std::sin(th), -g * std::cos(th)),
                                   material("normal_stiffness = 1e6", mu),
                                   fmt::format("radius = {}\nposition = [0, {}, 0]", r, r * (1 - 1e-4))));
  World& w = sc.world;
  prepare(w);
  for (int s = 0; s < 20000; ++s) step(w);
  const double v1 = w.particles.vel[0].x, t1 = w.time;
  for (int s = 0; s < 50000; ++s) step(w);
  EXPECT_EQ(w.particles.omega[0].x, 0.0);
  EXPECT_EQ(w.particles.omega[0].y, 0.0);
  return (w.particles.vel[0].x - v1) / (w.time - t1);
}

TEST(TwoD, DiscRollsDownAnInclineAtTwoThirdsOfGSinTheta) {
  // Rolling without slip needs tan(theta) <= 3 mu (I = m r^2 / 2): a = 2/3 g sin(theta).
  const double a = incline_acceleration(20, 0.3);
  EXPECT_NEAR(a, 2.0 / 3.0 * 9.81 * std::sin(20 * M_PI / 180), 1e-4 * 9.81);
  // Beyond it, sliding: a = g (sin - mu cos).
  const double s = incline_acceleration(50, 0.3);
  EXPECT_NEAR(s, 9.81 * (std::sin(50 * M_PI / 180) - 0.3 * std::cos(50 * M_PI / 180)), 1e-4 * 9.81);
}

TEST(TwoD, HexagonalPackingHasTheHandComputedPorosityAndStress) {
  // Discs of radius r on a hexagonal lattice of spacing a < 2 r in a box periodic in x and y:
  // each has six contacts of force k (2r - a); per disc (area sqrt(3)/2 a^2) three pairs at
  // 0, 60, 120 degrees, sum n (x) n = 3/2 I, so sigma = sqrt(3) k (2r - a) / (a t) I, and the
  // porosity is 1 - pi r^2 / (sqrt(3)/2 a^2).
  const double r = 5e-4, a = 0.999 * 2 * r, k = 1e5;
  const int nx = 8, ny = 8;
  for (double t : {1.0, 0.5}) {
    std::string discs;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        discs += fmt::format("[[particle]]\nmaterial = \"m\"\nradius = {}\nposition = [{}, {}, 0]\n", r,
                             a * (i + 0.25 + 0.5 * (j % 2)), a * std::sqrt(3.0) / 2 * (j + 0.5));
    auto sc = scenario(fmt::format("[simulation]\ndimension = 2\nthickness = {}\ndt = 1e-7\nsteps = 1\ngravity = [0, 0, 0]\n"
                                   "skin = 1e-4\nperiodic = [\"x\", \"y\"]\ndomain_min = [0, 0, -0.001]\ndomain_max = [{}, {}, 0.001]\n{}{}",
                                   t, nx * a, ny * a * std::sqrt(3.0) / 2, material(fmt::format("normal_stiffness = {}", k)), discs));
    World& w = sc.world;
    prepare(w);
    std::size_t touching = 0;
    for (double o : w.contacts.overlap) touching += o > 0;
    EXPECT_EQ(touching, std::size_t(3 * nx * ny));
    const CellStress s = cell_stress(w);
    const double sigma = std::sqrt(3.0) * k * (2 * r - a) / (a * t);
    EXPECT_NEAR(s.area, nx * ny * std::sqrt(3.0) / 2 * a * a, 1e-12 * s.area);
    EXPECT_NEAR(s.porosity, 1 - M_PI * r * r / (std::sqrt(3.0) / 2 * a * a), 1e-12);
    EXPECT_NEAR(s.xx, sigma, 1e-9 * sigma);
    EXPECT_NEAR(s.yy, sigma, 1e-9 * sigma);
    EXPECT_NEAR(s.xy, 0.0, 1e-9 * sigma);
  }
}

TEST(TwoD, ClumpOfDiscsTakesItsPolygonsMassAndTurnsAboutZOnly) {
  // A square of side 2 mm as a clump of 4 discs (one per quarter, the cell's area): the given
  // mass properties are the square's, A = 4e-6 m^2 and J = A (s^2 + s^2) / 12 per thickness.
  const std::string clump =
      "[[clump]]\nname = \"sq\"\nmembers = [[-5e-4, -5e-4, 5.64e-4], [5e-4, -5e-4, 5.64e-4], [-5e-4, 5e-4, 5.64e-4], "
      "[5e-4, 5e-4, 5.64e-4]]\nmass_properties = \"polygon\"\npolygon = [[-1e-3, -1e-3], [1e-3, -1e-3], [1e-3, 1e-3], [-1e-3, 1e-3]]\n";
  auto sc = scenario(fmt::format("[simulation]\ndimension = 2\ndt = 2e-7\nsteps = 1\ngravity = [0, -9.81, 0]\n{}{}[[wall]]\ntype = \"plane\"\nnormal = [0, 1, 0]\n"
                                 "material = \"m\"\n[[particle]]\nmaterial = \"m\"\nclump = \"sq\"\nposition = [0, 0.003, 0]\n"
                                 "orientation = [0.9238795325112867, 0, 0, 0.3826834323650898]\nangular_velocity = [0, 0, 20]\n",
                                 material("normal_stiffness = 1e6"), clump));
  World& w = sc.world;
  ASSERT_EQ(w.clumps.size(), 1u);
  const double A = 4e-6, J = A * (4e-6 + 4e-6) / 12;
  EXPECT_NEAR(w.clumps.body.mass[0], 2500 * A, 1e-15);
  EXPECT_NEAR(w.clumps.body.inertia[0].z, 2500 * J, 1e-9 * 2500 * J);
  prepare(w);
  for (int s = 0; s < 30000; ++s) step(w);
  EXPECT_GT(w.clumps.body.vel[0].y * w.clumps.body.vel[0].y + 1.0, 1.0);  // it fell and bounced
  const Vec3 z = rotate(w.clumps.body.ori[0], Vec3{0, 0, 1});
  EXPECT_LT(norm(z - Vec3{0, 0, 1}), 1e-12) << "a 2D body turns about z only";
  for (std::size_t i = 0; i < w.particles.size(); ++i) EXPECT_NEAR(w.particles.pos[i].z, 0.0, 1e-15);
}

// Two halves of a rectangle of discs and disc clumps thrown at each other between walls.
std::string biaxial() {
  return R"([simulation]
dimension = 2
dt = 5e-6
steps = 1
seed = 2
gravity = [0, 0, 0]
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "m"
density = 2650
normal_stiffness_per_radius = 1e8
restitution = 0.3
friction = 0.5
[[clump]]
name = "tri"
members = [[0, 0, 5e-4], [7e-4, 0, 4e-4], [0, 7e-4, 4e-4]]
[[wall]]
type = "plane"
normal = [1, 0, 0]
material = "m"
[[wall]]
type = "plane"
point = [0.05, 0, 0]
normal = [-1, 0, 0]
material = "m"
[[wall]]
type = "plane"
normal = [0, 1, 0]
material = "m"
[[wall]]
type = "plane"
point = [0, 0.1, 0]
normal = [0, -1, 0]
material = "m"
[[generate]]
count = 100
material = "m"
clump = "tri"
region = "box"
min = [0, 0, 0]
max = [0.025, 0.1, 0]
velocity = [2, 0, 0]
[[generate]]
count = 1200
material = "m"
radius_range = [3e-4, 6e-4]
region = "box"
min = [0, 0, 0]
max = [0.025, 0.1, 0]
velocity = [2, 0, 0]
[[generate]]
count = 1200
material = "m"
radius_range = [3e-4, 6e-4]
region = "box"
min = [0.025, 0, 0]
max = [0.05, 0.1, 0]
velocity = [-2, 0, 0]
)";
}

TEST(TwoD, BiaxialSpecimenIdenticalForAnyThreadCountAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::size_t most = 0;
  expect_same_bits_on_threads_and_restart(biaxial(), 2000, "biaxial_2d", [&](const World& w, int) {
    most = std::max(most, touching(w));
    for (const Vec3& x : w.particles.pos) ASSERT_EQ(x.z, 0.0);
  });
  EXPECT_GT(most, 1000u) << "the halves should collide";
}

TEST(TwoD, ThreeDimensionalAssumptionsAreRefused) {
  auto error = [](const std::string& text) {
    try {
      scenario(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string disc = "radius = 1e-3\nposition = [0, 0.01, 0]";
  EXPECT_NE(error(line_and_disc("dt = 1e-7\nsteps = 1\ngravity = [0, -9.81, 0]",
                                "[contact]\nnormal = \"hertz\"\n[[material]]\nname = \"m\"\ndensity = 2500\nyoungs_modulus = 1e8\n",
                                disc))
                .find("Hertz is the law of two spheres"),
            std::string::npos);
  EXPECT_NE(error(line_and_disc("dt = 1e-7\nsteps = 1", material("normal_stiffness = 1e5"), disc)).find("gravity"),
            std::string::npos);
  EXPECT_NE(error(line_and_disc("dt = 1e-7\nsteps = 1\ngravity = [0, -9.81, 0]", material("normal_stiffness = 1e5"),
                                "radius = 1e-3\nposition = [0, 0.01, 0.002]"))
                .find("is not in the plane of a 2D run"),
            std::string::npos);
  EXPECT_NE(error("[simulation]\ndimension = 2\ndt = 1e-7\nsteps = 1\ngravity = [0, -9.81, 0]\n" + material("normal_stiffness = 1e5") +
                  "[[wall]]\ntype = \"plane\"\nnormal = [0, 0, 1]\nmaterial = \"m\"\n[[particle]]\nmaterial = \"m\"\n" + disc)
                .find("must lie in the x-y plane"),
            std::string::npos);
  EXPECT_NE(error("[simulation]\ndt = 1e-7\nsteps = 1\nthickness = 2\n" + material("normal_stiffness = 1e5") +
                  "[[particle]]\nmaterial = \"m\"\n" + disc)
                .find("only for 2D runs"),
            std::string::npos);
}

}  // namespace
}  // namespace grainlab::test
