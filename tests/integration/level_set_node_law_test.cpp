// The node-based level-set laws (contact.levelset = "node_springs" | "node_volume",
// contact/node_law.hpp): a flat face pressed into a plane gives kn times the summed depths of
// the nodes inside, the force scales with the node count (node_springs) or converges
// (node_volume), a head-on collision without damping conserves energy, a sliding box
// decelerates at mu g, and results are bitwise on 1 and 2 threads, across a restart (node
// springs included) and across storage re-sorts.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>

#include "core/parallel.hpp"
#include "helpers.hpp"
#include "sim/topology.hpp"

namespace grainlab::test {
namespace {

constexpr double kKn = 1e4;  // [N/m] per node

// A near-cube (superellipsoid with exponents 0.1) of half-edge 5 mm on the plane z = 0, its
// bottom face `depth` below it, at rest and held (fixed) unless `free`.
std::string box_on_plane(const char* law, double depth, int nodes, const std::string& extra = "") {
  return fmt::format(R"([simulation]
dt = 1e-6
steps = 1
gravity = [0, 0, 0]
[contact]
normal = "linear"
tangential = "linear"
damping = "none"
levelset = "{0}"
{4}
[[template]]
name = "box"
kind = "superellipsoid"
semi_axes = [0.005, 0.005, 0.005]
exponents = [0.1, 0.1]
grid_spacing = 0.0002
surface_nodes = {2}
[[material]]
name = "m"
density = 2500
normal_stiffness = {3}
friction = 0.3
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[particle]]
material = "m"
template = "box"
position = [0, 0, {1}]
)",
                     law, 0.005 - depth, nodes, kKn, extra);
}

// kn times the summed depths of the template's nodes below z = 0, from the nodes themselves.
double summed_depths(const World& w) {
  const ParticleStore& ps = w.particles;
  double sum = 0;
  for (const shapes::SurfaceNode& n : w.templates[ps.shape[0]].nodes) {
    const Vec3 x = ps.pos[0] + rotate(ps.ori[0], n.position());
    if (x.z < 0) sum += -x.z;
  }
  return sum;
}

std::size_t nodes_below(const World& w) {
  std::size_t k = 0;
  for (const shapes::SurfaceNode& n : w.templates[w.particles.shape[0]].nodes)
    k += w.particles.pos[0].z + rotate(w.particles.ori[0], n.position()).z < 0;
  return k;
}

TEST(LevelSetNodeLaw, FlatFaceOnAPlaneGivesKnTimesTheSummedDepths) {
  const double d = 2e-5;
  auto sc = scenario(box_on_plane("node_springs", d, 2000));
  prepare(sc.world);
  const World& w = sc.world;
  const double expected = kKn * summed_depths(w);
  const std::size_t inside = nodes_below(w);
  ASSERT_GT(inside, 100u);
  EXPECT_NEAR(w.particles.force[0].z, expected, 1e-12 * expected);
  EXPECT_NEAR(w.particles.force[0].x, 0.0, 1e-9 * expected);
  EXPECT_GT(w.wall_contacts.overlap[0], 0.99 * d);  // the deepest node: the face's
}

// The volume of the box below z = 0 with its bottom face `d` deep: the superellipsoid
// |x/a|^20 + |y/a|^20 + |z/a|^20 = 1 (exponents 0.1) has its lower surface at
// z = -a (1 - |x/a|^20 - |y/a|^20)^(1/20); midpoint rule over a quarter of the face.
double box_volume_below(double a, double d) {
  constexpr int n = 1000;
  const double h = a / n;
  double v = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = std::pow((i + 0.5) / n, 20) + std::pow((j + 0.5) / n, 20);
      if (u >= 1) continue;
      v += std::max(0.0, d - a + a * std::pow(1 - u, 0.05));
    }
  return 4 * v * h * h;
}

TEST(LevelSetNodeLaw, NodeSpringsScaleWithTheNodeCountAndTheVolumeLawConverges) {
  const double d = 2e-5;
  double springs[2], volume[2], counts[2];
  for (int k = 0; k < 2; ++k) {
    const int nodes = k == 0 ? 1500 : 6000;
    auto a = scenario(box_on_plane("node_springs", d, nodes));
    prepare(a.world);
    springs[k] = a.world.particles.force[0].z;
    counts[k] = double(nodes_below(a.world));
    auto b = scenario(box_on_plane("node_volume", d, nodes, "levelset_node_area = 1e-7"));
    prepare(b.world);
    volume[k] = b.world.particles.force[0].z;
  }
  EXPECT_NEAR(springs[1] / springs[0], counts[1] / counts[0], 0.02 * counts[1] / counts[0]);
  EXPECT_GT(springs[1] / springs[0], 3.0);
  // node_volume: kn / A_ref times the overlap volume (about 0.7 of the face (1 cm)^2 times d:
  // the face rounds off towards its edges).
  const double exact = kKn / 1e-7 * box_volume_below(0.005, d);
  EXPECT_NEAR(volume[0] / exact, 1.0, 0.05);
  EXPECT_NEAR(volume[1] / exact, 1.0, 0.05);
  EXPECT_NEAR(volume[1] / volume[0], 1.0, 0.03);
}

// Two level-set spheres head on, no damping, no friction: the kinetic energy after the
// contact is the energy before (the node forces derive from 1/2 kn sum phi^2).
TEST(LevelSetNodeLaw, HeadOnCollisionWithoutDampingConservesEnergy) {
  for (const char* law : {"node_springs", "node_volume"}) {
    auto sc = scenario(fmt::format(R"([simulation]
dt = 2e-6
steps = 1
gravity = [0, 0, 0]
[contact]
normal = "linear"
tangential = "none"
damping = "none"
levelset = "{}"
[[template]]
name = "ball"
kind = "sphere"
radius = 0.005
grid_spacing = 0.00025
surface_nodes = 3000
[[material]]
name = "m"
density = 2500
normal_stiffness = 200
[[particle]]
material = "m"
template = "ball"
position = [-0.0050001, 0, 0]
velocity = [0.05, 0, 0]
orientation = [0.9, 0.3, -0.2, 0.1]
[[particle]]
material = "m"
template = "ball"
position = [0.0050001, 0.0005, 0]
velocity = [-0.05, 0, 0]
)",
                                   law));
    World& w = sc.world;
    prepare(w);
    auto energy = [&]() {
      const ParticleStore& p = w.particles;
      double e = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 wb = rotate(conj(p.ori[i]), p.omega[i]);
        e += 0.5 * p.mass[i] * norm2(p.vel[i]) +
             0.5 * (p.inertia[i].x * wb.x * wb.x + p.inertia[i].y * wb.y * wb.y + p.inertia[i].z * wb.z * wb.z);
      }
      return e;
    };
    const double e0 = energy();
    bool touched = false;
    for (int s = 0; s < 20000 && !(touched && touching(w) == 0); ++s) {
      step(w);
      touched = touched || touching(w) > 0;
    }
    ASSERT_TRUE(touched) << law;
    ASSERT_EQ(touching(w), 0u) << law << ": still in contact";
    EXPECT_LT(w.particles.vel[0].x, 0.0) << law << ": rebounded";
    EXPECT_NEAR(energy() / e0, 1.0, 2e-3) << law;
  }
}

// A box sliding on its face: each node's Coulomb limit mu f_n, summed, is mu m g, so the box
// decelerates at mu g until it stops.
TEST(LevelSetNodeLaw, SlidingBoxDeceleratesAtMuG) {
  auto sc = scenario(box_on_plane("node_springs", 1.5e-8, 2000, ""),
                     {"simulation.gravity=[0, 0, -9.81]", "particle.0.velocity=[0.05, 0, 0]", "contact.damping=\"restitution\"",
                      "material.0.restitution=0.3"});
  World& w = sc.world;
  prepare(w);
  // Settle the normal contact first (about 20 contact periods), then time the slide.
  for (int s = 0; s < 3000; ++s) step(w);
  const double v0 = w.particles.vel[0].x, t0 = w.time;
  ASSERT_GT(v0, 0.03);
  for (int s = 0; s < 5000; ++s) step(w);
  const double a = (w.particles.vel[0].x - v0) / (w.time - t0);
  EXPECT_NEAR(a / (-0.3 * 9.81), 1.0, 0.03);
  EXPECT_NEAR(w.particles.force[0].z / (w.particles.mass[0] * 9.81), 1.0, 0.05);
}

std::string node_pile(const char* law) {
  return fmt::format(R"([simulation]
dt = 2e-5
steps = 1
seed = 3
gravity = [0, 0, -9.81]
[contact]
normal = "linear"
tangential = "linear"
levelset = "{}"
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [0.0015, 0.001, 0.0008]
surface_nodes = 300
[[material]]
name = "m"
density = 2500
normal_stiffness = 200
tangential_stiffness = 180
friction = 0.55
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[wall]]
type = "cylinder"
radius = 0.008
length = 0.08
material = "m"
[[generate]]
count = 150
material = "m"
template = "egg"
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.008
height = 0.06
velocity = [0, 0, -0.6]
)",
                     law);
}

TEST(LevelSetNodeLaw, SameBitsOnOneAndTwoThreadsAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  for (const char* law : {"node_springs", "node_volume"})
    expect_same_bits_on_threads_and_restart(node_pile(law), 1500, law, [&](const World& w, int s) {
      if (s == 3000) {
        std::size_t springs = 0;
        for (std::size_t q = 0; q < w.contacts.size(); ++q)
          if (w.contacts.overlap[q] > 0) springs += w.contacts.node_springs.of(q).size();
        EXPECT_GT(touching(w), 100u) << law;
        EXPECT_GT(springs, 200u) << law << ": the test needs node springs";
      }
    });
}

// The node springs outlive list rebuilds (forced every 100 steps) and storage re-sorts.
TEST(LevelSetNodeLaw, RebuildsAndStorageReSortsChangeNoBit) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::uint64_t h[3];
  for (int k = 0; k < 3; ++k) {
    auto sc = scenario(node_pile("node_springs"), {std::string("simulation.sort_every=") + (k == 2 ? "500" : "0")});
    World& w = sc.world;
    prepare(w);
    for (int s = 0; s < 2500; ++s) {
      if (k == 1 && s % 100 == 50) w.neighbors.invalidate();
      step(w);
    }
    h[k] = state_hash(w);
    if (k == 0) { EXPECT_GT(touching(w), 100u); }
  }
  EXPECT_EQ(h[1], h[0]) << "rebuilds";
  EXPECT_EQ(h[2], h[0]) << "re-sorts";
}

TEST(LevelSetNodeLaw, ScenarioErrors) {
  auto fails = [](const std::string& toml, const std::vector<std::string>& sets, const std::string& needle) {
    try {
      scenario(toml, sets);
      ADD_FAILURE() << "no error; expected one naming " << needle;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string box = box_on_plane("node_springs", 1e-5, 500);
  fails(box, {"contact.normal=\"hertz\"", "material.0.youngs_modulus=1e7"}, "normal = \"linear\"");
  fails(box, {"contact.rolling=\"epsd\"", "material.0.rolling_friction=0.1"}, "rolling = \"none\"");
  fails(box, {"contact.levelset_node_area=1e-7"}, "levelset_node_area");
  fails(box, {"contact.levelset=\"node_sprigs\""}, "node_springs");
}

}  // namespace
}  // namespace grainlab::test
