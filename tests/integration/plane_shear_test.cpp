// Plane shear between rough walls ([plane_shear], protocols/plane_shear.hpp): the walls it
// builds, the steady macroscopic friction rising with the contacts' friction, a restart in the
// same bits, and the table's errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>

#include "helpers.hpp"
#include "run_helpers.hpp"
#include "protocols/plane_shear.hpp"

namespace grainlab::test {
namespace {

// A small cell of the study's beads (x50 ~ 30 um), Hertz-Mindlin with E softened to 15 MPa
// (the cell does not depend on the law; the study's, with its stiff linear tangential spring,
// takes a 2.5 x finer step): 0.2 x 0.2 mm periodic, ~400 beads filled loosely (solid fraction
// ~0.3) between the walls, 15 kPa, sheared fast (I = 1e-2) to a strain of `strain`.
std::string cell(double friction, int count = 400, double strain = 1.5, const std::string& extra = "") {
  return fmt::format(R"([simulation]
duration = 1.0
gravity = [0, 0, 0]
periodic = ["x", "y"]
domain_min = [0, 0, -0.1e-3]
domain_max = [0.2e-3, 0.2e-3, 0.6e-3]
[output]
history_every = 200
checkpoint_every = 2000
frame_every = 0
[contact]
normal = "hertz"
[[material]]
name = "bead"
density = 2230
youngs_modulus = 15e6
poisson_ratio = 0.2
friction = {0}
restitution = 0.3
[plane_shear]
normal_stress = 15e3
inertial_number = 1e-2
target_strain = {2}
settle_steps = 500
wall_radius = 15e-6
bottom = 0.0
top = 0.5e-3
material = "bead"
max_wall_speed = 0.2
{3}
[[generate]]
count = {1}
material = "bead"
distribution = "lognormal"
radius_median = 14.5e-6
radius_sigma = 0.124
radius_range = [12.5e-6, 25e-6]
region = "box"
min = [0, 0, 0.03e-3]
max = [0.2e-3, 0.2e-3, 0.47e-3]
)",
                     friction, count, strain, extra);
}

TEST(PlaneShear, BuildsTwoRoughWallsThatTileTheBox) {
  const auto sc = scenario(cell(0.5, 10));
  const ParticleStore& ps = sc.world.particles;
  ASSERT_TRUE(sc.plane_shear.has_value());
  const auto& d = *sc.plane_shear;
  // A triangular lattice of spacing 2.5 x 15 um on 0.2 mm: 5 beads along x (5.3), 6 rows (6.2).
  for (auto [group, z] : {std::pair{d.bottom_group, 0.0}, {d.top_group, 0.5e-3}}) {
    std::vector<std::size_t> beads;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.group[i] == group) beads.push_back(i);
    ASSERT_EQ(beads.size(), 30u) << group;
    double lo = 1, hi = -1;
    for (std::size_t i : beads) {
      EXPECT_EQ(ps.fixed[i], kFixAll);
      EXPECT_EQ(ps.radius[i], 15e-6);
      lo = std::min(lo, ps.pos[i].z - z);
      hi = std::max(hi, ps.pos[i].z - z);
      // Each bead's nearest neighbour in the plane (minimum image): the lattice closes its period.
      double nearest = 1;
      for (std::size_t j : beads)
        if (j != i) {
          Vec3 s = sc.world.periodic.minimum_image(ps.pos[j] - ps.pos[i]);
          nearest = std::min(nearest, std::hypot(s.x, s.y));
        }
      EXPECT_NEAR(nearest, std::hypot(0.2e-3 / 10, 0.2e-3 / 6), 1e-9);  // (to the next row; along a row 40 um)
    }
    EXPECT_GE(lo, -0.5 * 15e-6);  // the scatter: roughness 0.5 of the radius, both ways
    EXPECT_LE(hi, 0.5 * 15e-6);
    EXPECT_GT(hi - lo, 0.5 * 15e-6);
  }
  EXPECT_NE(d.bottom_group, d.top_group);
  EXPECT_EQ(ps.size(), 10u + 2 * 30u);
}

// mu_macro over the steady part of a shear at each contact friction mu.
double steady_mu(double friction, const std::string& name) {
  auto sc = scenario(cell(friction));
  const std::string out = out_dir(name.c_str());
  EXPECT_EQ(run(sc, out).status, app::RunStatus::Completed);
  const auto rows = read_history(out);
  std::filesystem::remove_all(out);
  EXPECT_EQ(rows.back().at("stage"), "done");
  EXPECT_NEAR(std::stod(rows.back().at("shear_strain")), 1.5, 0.01);
  const double mu = std::stod(rows.back().at("mu_macro_steady"));
  std::printf("plane shear, mu = %g: steady mu_macro = %.4f\n", friction, mu);  // (the figure the report quotes)
  return mu;
}

TEST(PlaneShear, MacroscopicFrictionRisesWithTheContactsFriction) {
  // The study's calibration curve on a small cell: mu_macro(mu) rises and saturates (da Cruz et
  // al. 2005 at I = 1e-2: frictionless spheres ~0.1, mu = 0.1 ~0.2, mu = 0.5 ~0.3; a cell 9
  // grains high and 7 wide runs a little above).
  const double m0 = steady_mu(0.0, "grainlab_plane_shear_0");
  const double m1 = steady_mu(0.1, "grainlab_plane_shear_1");
  const double m2 = steady_mu(0.5, "grainlab_plane_shear_2");
  EXPECT_LT(m0, m1);
  EXPECT_LT(m1, m2);
  EXPECT_GT(m0, 0.05);
  EXPECT_LT(m0, 0.2);
  EXPECT_GT(m2, 0.25);
  EXPECT_LT(m2, 0.5);
}

TEST(PlaneShear, RestartsInTheSameBits) {
  const std::vector<std::string> sets = {"plane_shear.target_strain=0.3", "output.checkpoint_every=1000"};
  auto straight = scenario(cell(0.5), sets);
  const std::string out = out_dir("grainlab_plane_shear_straight");
  ASSERT_EQ(run(straight, out).status, app::RunStatus::Completed);
  const auto rows = read_history(out);
  const std::uint64_t shear_begins = first_step_of_stage(rows, "shear");
  ASSERT_GT(shear_begins, 0u);
  const std::string out2 = out_dir("grainlab_plane_shear_restart");
  const auto again = interrupted_and_restarted(cell(0.5), sets, shear_begins + 1500, out2);
  EXPECT_EQ(again.world.step, straight.world.step);
  EXPECT_EQ(state_hash(again.world), state_hash(straight.world));
  const auto rows2 = read_history(out2);
  EXPECT_EQ(rows2.back().at("mu_macro_steady"), rows.back().at("mu_macro_steady"));
  std::filesystem::remove_all(out);
  std::filesystem::remove_all(out2);
}

TEST(PlaneShear, TableErrors) {
  expect_error(replace(cell(0.5, 10), "periodic = [\"x\", \"y\"]", "periodic = [\"x\"]"),
               {"plane_shear", "periodic along x and y"});
  expect_error(replace(cell(0.5, 10), "inertial_number = 1e-2", "inertial_number = 1e-2\nwall_speed = 0.1"),
               {"plane_shear.wall_speed", "one of them"});
  expect_error(replace(cell(0.5, 10), "top = 0.5e-3", "top = 0.4e-3"), {"plane_shear.bottom", "between the walls"});
  expect_error(replace(cell(0.5, 10), "top = 0.5e-3", "top = 0.61e-3"), {"plane_shear.top", "domain_min / domain_max"});
  expect_error(cell(0.5, 10, 1.5, "steady_strain = 2"), {"plane_shear.steady_strain", "below target_strain"});
  expect_error(replace(cell(0.5, 10), "wall_radius = 15e-6", "wall_radius = 15e-6\nwall_spacing = 0.1e-3"),
               {"plane_shear.wall_spacing", "too few beads"});
  expect_error(replace(cell(0.5, 10), "wall_radius = 15e-6", "wall_radius = 15e-6\nwall_spacing = 55e-6"),
               {"plane_shear.wall_spacing", "passes through"});
}

}  // namespace
}  // namespace grainlab::test
