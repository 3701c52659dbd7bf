// Periodic cells: a simple cubic lattice under homogeneous strain has the continuum stress
// (every particle touching its neighbours through the boundaries); a pair colliding across a
// boundary keeps its contact and history as if there were none; a plane-shear cell (periodic
// in x and y, walls in z) conserves momentum; a particle is wrapped on crossing; bad cells are
// refused with the rule.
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

const char* kLinear = R"(
[contact]
normal = "linear"
tangential = "linear"
damping = "none"
[[material]]
name = "m"
density = 2500
normal_stiffness = 1e4
friction = 0.5
)";

TEST(Periodic, LatticeUnderHomogeneousStrainHasTheContinuumStress) {
  // N^3 spheres of radius r on a simple cubic lattice of spacing a = 2r, strained by
  // (ex, ey, ez): contacts along x overlap by a ex and are a (1 - ex) long, so
  //   sigma_xx = kn ex / (a (1 - ey) (1 - ez))   (and likewise), no shear stress.
  const int N = 6;
  const double r = 5e-4, a = 2 * r, kn = 1e4;
  const Vec3 e{2e-3, 1e-3, 3e-3};
  std::string particles;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      for (int k = 0; k < N; ++k)
        particles += fmt::format("[[particle]]\nmaterial = \"m\"\nradius = {}\nposition = [{}, {}, {}]\n", r,
                                 a * (i + 0.5) * (1 - e.x), a * (j + 0.5) * (1 - e.y), a * (k + 0.5) * (1 - e.z));
  auto sc = scenario(fmt::format("[simulation]\ndt = 1e-6\nsteps = 1\ngravity = [0, 0, 0]\nskin = 1e-4\n"
                                 "periodic = [\"x\", \"y\", \"z\"]\ndomain_min = [0, 0, 0]\ndomain_max = [{}, {}, {}]\n{}{}",
                                 N * a * (1 - e.x), N * a * (1 - e.y), N * a * (1 - e.z), kLinear, particles));
  World& w = sc.world;
  prepare(w);
  std::size_t touching = 0;
  for (double o : w.contacts.overlap) touching += o > 0;
  EXPECT_EQ(touching, std::size_t(3 * N * N * N)) << "every sphere touches six neighbours, through the boundaries too";
  const CellStress s = cell_stress(w);
  EXPECT_NEAR(s.volume, std::pow(N * a, 3) * (1 - e.x) * (1 - e.y) * (1 - e.z), 1e-12 * s.volume);
  EXPECT_NEAR(s.xx, kn * e.x / (a * (1 - e.y) * (1 - e.z)), 1e-9 * kn * e.x / a);
  EXPECT_NEAR(s.yy, kn * e.y / (a * (1 - e.x) * (1 - e.z)), 1e-9 * kn * e.x / a);
  EXPECT_NEAR(s.zz, kn * e.z / (a * (1 - e.x) * (1 - e.y)), 1e-9 * kn * e.x / a);
  for (double o : {s.xy, s.yz, s.zx}) EXPECT_NEAR(o, 0.0, 1e-9 * kn * e.x / a);
  // Momentum: the forces sum to zero, and no particle feels a net force on a perfect lattice.
  for (std::size_t i = 0; i < w.particles.size(); ++i) EXPECT_LT(norm(w.particles.force[i]), 1e-12) << i;
}

// Two spheres colliding obliquely (sliding along z while they touch) as they travel along +x
// (and +y): in a periodic cell they cross the corner of the box during the contact; the
// reference is the same collision in an open domain.
struct Collision {
  std::vector<Vec3> rel, shear;  // x_a - x_b and the contact's shear spring, per step
  std::vector<int> pairs;        // touching pairs per step
  Vec3 final_a;
};
Collision collide(bool periodic) {
  const double r = 1e-3, L = 0.008;
  const std::string sim =
      periodic ? fmt::format("periodic = [\"x\", \"y\"]\ndomain_min = [0, 0, 0]\ndomain_max = [{0}, {0}, {0}]", L)
               : std::string("domain_min = [-0.1, -0.1, -0.1]\ndomain_max = [0.1, 0.1, 0.1]");
  auto sc = scenario(fmt::format(
      "[simulation]\ndt = 2e-7\nsteps = 1\ngravity = [0, 0, 0]\nskin = 2e-4\n{}\n{}"
      "[[particle]]\nmaterial = \"m\"\nradius = {}\nposition = [{}, {}, 0.004]\nvelocity = [1, 1, 0.05]\n"
      "[[particle]]\nmaterial = \"m\"\nradius = {}\nposition = [{}, {}, 0.004]\nvelocity = [1, 1.2, -0.05]\n",
      sim, kLinear, r, L - 5e-5, L - 5e-5, r, L - 5e-5, L - 5e-5 - 2 * r - 5e-6));
  World& w = sc.world;
  prepare(w);
  Collision c;
  for (int s = 0; s < 2000; ++s) {
    step(w);
    int touching = 0;
    Vec3 shear;
    for (std::size_t q = 0; q < w.contacts.size(); ++q)
      if (w.contacts.overlap[q] > 0) { ++touching; shear = w.contacts.history.shear[q]; }
    c.pairs.push_back(touching);
    c.rel.push_back(w.periodic.minimum_image(w.particles.pos[0] - w.particles.pos[1]));
    c.shear.push_back(shear);
  }
  c.final_a = w.particles.pos[0];
  return c;
}

TEST(Periodic, PairCollidingAcrossTheBoundaryKeepsItsContactAndHistory) {
  const Collision open = collide(false), cell = collide(true);
  int touching_steps = 0;
  double worst_rel = 0, worst_shear = 0, shear_scale = 0;
  for (std::size_t s = 0; s < open.rel.size(); ++s) {
    ASSERT_EQ(cell.pairs[s], open.pairs[s]) << "step " << s;
    touching_steps += open.pairs[s];
    worst_rel = std::max(worst_rel, norm(cell.rel[s] - open.rel[s]));
    worst_shear = std::max(worst_shear, norm(cell.shear[s] - open.shear[s]));
    shear_scale = std::max(shear_scale, norm(open.shear[s]));
  }
  EXPECT_GT(touching_steps, 100) << "the collision should last a while";
  EXPECT_GT(shear_scale, 0.0);
  EXPECT_LT(worst_rel, 1e-15);       // [m], rounding of the wrap only
  EXPECT_LT(worst_shear, 1e-9 * shear_scale);
  // The periodic run wrapped the particles back into the box, the open one did not.
  EXPECT_LT(cell.final_a.x, 0.008);
  EXPECT_GT(open.final_a.x, 0.008);
}

std::string shear_cell(int count = 3000) {
  return fmt::format(R"([simulation]
dt = 2e-6
steps = 1
seed = 3
gravity = [0, 0, 0]
periodic = ["x", "y"]
domain_min = [0, 0, -0.001]
domain_max = [0.012, 0.012, 0.011]
[contact]
normal = "hertz"
tangential = "mindlin"
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e7
restitution = 0.5
friction = 0.4
[[wall]]
name = "bottom"
type = "plane"
normal = [0, 0, 1]
velocity = [-0.2, 0, 0]
material = "m"
[[wall]]
name = "top"
type = "plane"
point = [0, 0, 0.010]
normal = [0, 0, -1]
velocity = [0.2, 0, -0.5]
material = "m"
[[generate]]
count = {}
material = "m"
radius_range = [2.5e-4, 3.5e-4]
region = "box"
min = [0, 0, 0]
max = [0.012, 0.012, 0.010]
)",
                     count);
}

TEST(Periodic, ShearedPlaneCellConservesMomentum) {
  // Plane shear: periodic in x and y, the walls in z sliding past each other (and the top one
  // pressing). The particles' forces and the walls' loads sum to zero (no image is counted
  // twice or missed), and the cell stress is finite and compressive.
  auto sc = scenario(shear_cell());
  World& w = sc.world;
  prepare(w);
  for (int s = 0; s < 4000; ++s) step(w);
  Vec3 sum, scale_sum;
  double scale = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    sum += w.particles.force[i];
    scale = std::max(scale, norm(w.particles.force[i]));
  }
  for (const Wall& wl : w.walls) sum += wl.force;
  std::size_t touching = 0;
  for (double o : w.contacts.overlap) touching += o > 0;
  EXPECT_GT(touching, 1000u) << "the test needs a dense, sheared packing";
  EXPECT_LT(norm(sum), 1e-10 * scale * double(w.particles.size()));
  const CellStress st = cell_stress(w);
  EXPECT_GT(st.zz, 0.0);
  EXPECT_NEAR(st.volume, 0.012 * 0.012 * std::fabs(w.walls[1].point.z - w.walls[0].point.z), 1e-15);
  // Every particle is inside the periodic box along x and y.
  for (const Vec3& x : w.particles.pos) {
    EXPECT_GE(x.x, 0.0);
    EXPECT_LT(x.x, 0.012);
    EXPECT_GE(x.y, 0.0);
    EXPECT_LT(x.y, 0.012);
  }
}

TEST(Periodic, ShearedCellIdenticalForAnyThreadCountAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::size_t most = 0;
  expect_same_bits_on_threads_and_restart(shear_cell(), 1500, "periodic", [&](const World& w, int) { most = std::max(most, touching(w)); });
  EXPECT_GT(most, 300u);
}

TEST(Periodic, BadCellsAreRefusedWithTheRule) {
  auto error = [](const std::string& sim, const std::string& wall = "") {
    try {
      scenario(fmt::format("[simulation]\ndt = 1e-6\nsteps = 1\n{}\n{}{}[[particle]]\nmaterial = \"m\"\nradius = 5e-4\n"
                           "position = [0.001, 0.001, 0.001]\n",
                           sim, kLinear, wall));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("periodic = [\"x\"]").find("needs domain_min and domain_max"), std::string::npos);
  EXPECT_NE(error("periodic = [\"w\"]\ndomain_min = [0, 0, 0]\ndomain_max = [1, 1, 1]").find("unknown axis \"w\""),
            std::string::npos);
  EXPECT_NE(error("periodic = [\"x\"]\ndomain_min = [0, 0, 0]\ndomain_max = [0.002, 1, 1]").find("at least 3 x"),
            std::string::npos);
  EXPECT_NE(error("periodic = [\"x\"]\ndomain_min = [0, 0, 0]\ndomain_max = [1, 1, 1]",
                  "[[wall]]\ntype = \"plane\"\nnormal = [1, 0, 0]\nmaterial = \"m\"\n")
                .find("must lie along the periodic axis x"),
            std::string::npos);
}

}  // namespace
}  // namespace grainlab::test
