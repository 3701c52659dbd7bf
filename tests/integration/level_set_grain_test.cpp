// Level-set grains in the engine: a level-set sphere reproduces the analytic sphere impact
// (on a plane and head-on with another), and an ellipsoid dropped on a plane comes to rest on
// its flattest side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fmt/format.h>

#include "core/parallel.hpp"
#include "helpers.hpp"

namespace grainlab::test {
namespace {

struct Impact {
  double restitution, max_overlap;
  std::uint64_t contact_steps;
};

// A soft (E = 1 MPa) sphere of 10 mm: overlaps of ~3 % of the radius, so the contact patch
// spans several node spacings (the area-weighted reduction needs that; docs/models/levelset.md).
// The template "ball" is that sphere as a level set; each test completes material "m".
const char* kSoftBall = R"([simulation]
dt = 5e-6
steps = 1
gravity = [0, 0, 0]
[[template]]
name = "ball"
kind = "sphere"
radius = 0.01
grid_spacing = 0.00025
surface_nodes = 4000
[[material]]
name = "m"
youngs_modulus = 1e6
poisson_ratio = 0.3
density = 2699
)";

std::string drop(const char* body, double vz) {
  return fmt::format(R"({}restitution = 0.5
friction = 0.3
{}
[[particle]]
material = "m"
{}
position = [0, 0, 0.0100001]
velocity = [0, 0, {}]
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "rigid"
)",
                     kSoftBall, kRigidMaterial, body, vz);
}

Impact run_drop(const std::string& toml) {
  auto sc = scenario(toml);
  World& w = sc.world;
  prepare(w);
  const double v0 = std::fabs(w.particles.vel[0].z);
  Impact r{0, 0, 0};
  for (int s = 0; s < 4000; ++s) {
    step(w);
    if (w.wall_contacts.size() && w.wall_contacts.overlap[0] > 0) {
      ++r.contact_steps;
      r.max_overlap = std::max(r.max_overlap, w.wall_contacts.overlap[0]);
    }
  }
  r.restitution = w.particles.vel[0].z / v0;
  return r;
}

TEST(LevelSetGrains, SphereImpactOnPlaneMatchesAnalyticSphere) {
  const Impact sphere = run_drop(drop("radius = 0.01", -0.2));
  const Impact grain = run_drop(drop("template = \"ball\"", -0.2));
  EXPECT_NEAR(sphere.restitution, 0.5, 0.005);
  EXPECT_NEAR(grain.restitution, sphere.restitution, 0.01);
  EXPECT_NEAR(grain.max_overlap / sphere.max_overlap, 1.0, 0.02);
  EXPECT_NEAR(double(grain.contact_steps) / double(sphere.contact_steps), 1.0, 0.02);
}

TEST(LevelSetGrains, HeadOnPairMatchesAnalyticSpheres) {
  auto pair = [](const char* body, const char* body2) {
    return fmt::format(R"({2}restitution = 0.7
friction = 0.3
[[particle]]
material = "m"
{0}
position = [-0.0100001, 0, 0]
velocity = [0.3, 0, 0]
orientation = [0.9, 0.3, -0.2, 0.1]
[[particle]]
material = "m"
{1}
position = [0.0100001, 0, 0]
velocity = [-0.3, 0, 0]
)", body, body2, kSoftBall);
  };
  double v_out[3], max_ov[3];
  int k = 0;
  // sphere-sphere, grain-grain, and a grain against a sphere
  for (auto [body, body2] : {std::pair{"radius = 0.01", "radius = 0.01"}, std::pair{"template = \"ball\"", "template = \"ball\""},
                             std::pair{"template = \"ball\"", "radius = 0.01"}}) {
    auto sc = scenario(pair(body, body2));
    const auto& P = sc.world.particles;
    const double p0 = P.mass[0] * P.vel[0].x + P.mass[1] * P.vel[1].x;
    prepare(sc.world);
    max_ov[k] = 0;
    for (int s = 0; s < 4000; ++s) {
      step(sc.world);
      for (double o : sc.world.contacts.overlap) max_ov[k] = std::max(max_ov[k], o);
    }
    v_out[k] = sc.world.particles.vel[1].x;
    EXPECT_NEAR(P.mass[0] * P.vel[0].x + P.mass[1] * P.vel[1].x, p0, 1e-15);  // momentum
    ++k;
  }
  EXPECT_NEAR(v_out[0], 0.7 * 0.3, 0.003);
  for (int c = 1; c < 3; ++c) {
    EXPECT_NEAR(v_out[c] / v_out[0], 1.0, 0.01) << c;
    EXPECT_NEAR(max_ov[c] / max_ov[0], 1.0, 0.02) << c;
  }
}

TEST(LevelSetGrains, EllipsoidComesToRestOnItsFlattestSide) {
  // Semi-axes 6, 4, 2.5 mm, dropped tilted; with friction and damping it settles with its
  // shortest axis (the flattest side down) vertical.
  auto sc = scenario(fmt::format(R"([simulation]
dt = 2e-5
steps = 1
gravity = [0, 0, -9.81]
local_damping = 0.3
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [0.006, 0.004, 0.0025]
surface_nodes = 1500
[[material]]
name = "m"
youngs_modulus = 2e6
poisson_ratio = 0.3
density = 2500
restitution = 0.3
friction = 0.5
{}
[[particle]]
material = "m"
template = "egg"
position = [0, 0, 0.008]
orientation = [0.92, 0.25, 0.3, 0.05]
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "rigid"
)", kRigidMaterial));
  World& w = sc.world;
  prepare(w);
  // Body axes sorted by inertia: the largest moment is about the shortest semi-axis.
  const auto& I = w.particles.inertia[0];
  const int shortest = I.x > I.y ? (I.x > I.z ? 0 : 2) : (I.y > I.z ? 1 : 2);
  Vec3 axis{};
  axis[shortest] = 1;
  ASSERT_LT(std::fabs(rotate(w.particles.ori[0], axis).z), 0.8) << "the test must start tilted";
  for (int s = 0; s < 60000; ++s) step(w);
  const Vec3 up = rotate(w.particles.ori[0], axis);
  EXPECT_GT(std::fabs(up.z), 0.98) << "shortest axis not vertical";
  EXPECT_LT(norm(w.particles.vel[0]), 1e-3);
  EXPECT_NEAR(w.particles.pos[0].z, 0.0025, 0.0003);  // centre about one short semi-axis up
}

}  // namespace
}  // namespace grainlab::test

namespace grainlab::test {
namespace {

// count grains in a cylinder of radius R, generation height H (bounding spheres fill ~1/4).
std::string grain_box(std::size_t count, double R, double H) {
  return fmt::format(R"([simulation]
dt = 1e-5
steps = 1
seed = 5
gravity = [0, 0, -9.81]
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [0.0015, 0.001, 0.0008]
surface_nodes = 400
[[template]]
name = "box"
kind = "superellipsoid"
semi_axes = [0.0012, 0.0012, 0.0009]
exponents = [0.5, 0.5]
surface_nodes = 400
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e6
friction = 0.5
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[wall]]
type = "cylinder"
radius = {1}
length = {2}
material = "m"
[[generate]]
count = {0}
material = "m"
template = ["egg", "box"]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = {1}
height = {2}
)", count, R, H);
}

TEST(LevelSetGrains, GeneratedSpecimenOfTwoTemplates) {
  auto sc = scenario(grain_box(300, 0.0118, 0.06));
  const ParticleStore& ps = sc.world.particles;
  ASSERT_EQ(ps.size(), 300u);
  std::size_t per_template[2] = {0, 0};
  Vec3 mean_axis{};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_NE(ps.shape[i], ParticleStore::kSphere);
    ++per_template[ps.shape[i]];
    const Quat& q = ps.ori[i];
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-12);
    mean_axis += rotate(q, Vec3{1, 0, 0});
    for (std::size_t j = 0; j < i; ++j)  // bounding spheres apart
      EXPECT_GE(norm(ps.pos[i] - ps.pos[j]), ps.radius[i] + ps.radius[j]);
  }
  EXPECT_GT(per_template[0], 100u);
  EXPECT_GT(per_template[1], 100u);
  EXPECT_LT(norm(mean_axis) / 300.0, 0.2) << "orientations should be spread";
}

// The pile on 1 and 2 threads, with near-node lists (the default skin and a wide one) and
// without (every pair in full every step): the same bits; the lists look up fewer nodes.
TEST(LevelSetGrains, SettlingGrainsGiveTheSameBitsOnAnyThreadCountWithAndWithoutNodeLists) {
  struct Run { int threads; const char* skin; std::uint64_t hash = 0, node_checks = 0; };
  Run runs[] = {{1, "0"}, {2, "0.25"}, {1, "2"}};
  std::size_t touching = 0;
  for (Run& r : runs) {
    set_threads(r.threads);
    auto sc = scenario(grain_box(2100, 0.025, 0.05),
                       {"generate.0.velocity=[0, 0, -0.5]", std::string("simulation.node_skin=") + r.skin});
    prepare(sc.world);
    for (int s = 0; s < 1500; ++s) step(sc.world);
    r.hash = state_hash(sc.world);
    r.node_checks = sc.world.timers.node_checks;
    touching = 0;
    for (double o : sc.world.contacts.overlap) touching += o > 0;
    for (double o : sc.world.wall_contacts.overlap) touching += o > 0;
  }
  set_threads(max_threads());
  EXPECT_GT(touching, 100u);
  EXPECT_EQ(runs[1].hash, runs[0].hash);
  EXPECT_EQ(runs[2].hash, runs[0].hash);
  EXPECT_LT(runs[1].node_checks, runs[0].node_checks);
  std::printf("node checks: full %llu, skin 0.25 %llu, skin 2 %llu\n", (unsigned long long)runs[0].node_checks,
              (unsigned long long)runs[1].node_checks, (unsigned long long)runs[2].node_checks);
}

}  // namespace
}  // namespace grainlab::test
