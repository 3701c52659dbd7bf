// [[generate]] polygon = {...}: 2D grains that are random polygons (eqs 1-4 of the
// crushable-polygon study), each its own clump of the discs of its mesh with the polygon's mass
// properties, sized by the block's distribution of the area-equivalent radius, placed apart by
// their bounding circles; the same on threads and across a restart; bad keys refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "helpers.hpp"

namespace grainlab::test {
namespace {

constexpr double kPi = 3.141592653589793;

// 60 convex polygons of d* 9-21 mm (the study's range) in a 0.3 m x 0.3 m box.
const char* kPolygons = R"([simulation]
dimension = 2
steps = 400
gravity = [0, -9.81, 0]
seed = 4
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e8
restitution = 0.5
friction = 0.5
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
material = "rock"
[[generate]]
count = 60
material = "rock"
radius_range = [0.0045, 0.0105]
region = "box"
min = [0, 0, 0]
max = [0.3, 0.3, 0]
polygon = { vertices = [5, 9], angle_noise = 0.4, radial_noise = 0.0, mesh_size = 0.008 }
)";

TEST(PolygonGrains, EachGrainIsTheClumpOfItsPolygon) {
  auto sc = scenario(kPolygons);
  World& w = sc.world;
  ASSERT_EQ(w.clumps.size(), 60u);
  ASSERT_EQ(w.clump_shapes.size(), 60u);
  std::vector<std::uint32_t> shapes_used;
  double members = 0;
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) {
    const ClumpShape& cs = w.clump_shapes[w.clumps.body.shape[c]];
    shapes_used.push_back(w.clumps.body.shape[c]);
    // The polygon's area: d* / 2 within the range; mass = density x area x thickness.
    const double r_eq = std::sqrt(cs.volume / kPi);
    EXPECT_GE(r_eq, 0.0045 * (1 - 1e-12));
    EXPECT_LE(r_eq, 0.0105 * (1 + 1e-12));
    EXPECT_NEAR(w.clumps.body.mass[c], 2650 * cs.volume, 1e-12 * w.clumps.body.mass[c]);
    // The discs tile it: their areas sum to the polygon's, and the body frame sits at its
    // centroid, so the area-weighted mean offset is zero.
    double area = 0;
    Vec3 moment;
    for (std::size_t k = 0; k < cs.radius.size(); ++k) {
      area += kPi * cs.radius[k] * cs.radius[k];
      moment += kPi * cs.radius[k] * cs.radius[k] * cs.offset[k];
    }
    EXPECT_NEAR(area / cs.volume, 1.0, 1e-12);
    EXPECT_LT(norm(moment) / area, 1e-12);
    members += double(cs.radius.size());
    EXPECT_EQ(w.clumps.body.pos[c].z, 0.0);
  }
  std::sort(shapes_used.begin(), shapes_used.end());
  EXPECT_EQ(std::unique(shapes_used.begin(), shapes_used.end()), shapes_used.end()) << "one shape per grain";
  EXPECT_GT(members / 60, 8.0);
  EXPECT_EQ(w.particles.size(), std::size_t(members));
  // Apart by their bounding circles, inside the box.
  for (std::uint32_t a = 0; a < w.clumps.size(); ++a) {
    const Vec3 xa = w.clumps.body.pos[a];
    const double ra = w.clumps.body.radius[a];
    EXPECT_GE(xa.x, ra - 1e-12);
    EXPECT_LE(xa.x, 0.3 - ra + 1e-12);
    for (std::uint32_t b = a + 1; b < w.clumps.size(); ++b)
      EXPECT_GE(norm(w.clumps.body.pos[b] - xa), ra + w.clumps.body.radius[b] - 1e-12) << a << " " << b;
  }
  // The same seed, the same grains; another seed, others.
  auto again = scenario(kPolygons);
  ASSERT_EQ(again.world.clump_shapes.size(), 60u);
  EXPECT_EQ(again.world.clump_shapes[17].offset, w.clump_shapes[17].offset);
  EXPECT_EQ(again.world.clumps.body.pos[17], w.clumps.body.pos[17]);
  auto other = scenario(kPolygons, {"simulation.seed=5"});
  EXPECT_NE(other.world.clump_shapes[17].offset, w.clump_shapes[17].offset);
}

TEST(PolygonGrains, SameBitsOnThreadsAndAcrossARestart) {
  expect_same_bits_on_threads_and_restart(kPolygons, 150, "polygon_grains");
}

TEST(PolygonGrains, SizedByAGradingCurve) {
  // grading = [[d*, passing], ...]: 60 polygons between 9 and 21 mm, half their area finer
  // than 16 mm (to the sampling scatter of 60 grains).
  std::string text = kPolygons;
  text.replace(text.find("radius_range = [0.0045, 0.0105]"), std::string("radius_range = [0.0045, 0.0105]").size(),
               "grading = [[0.009, 0], [0.016, 0.5], [0.021, 1]]");
  auto sc = scenario(text);
  const World& w = sc.world;
  ASSERT_EQ(w.clumps.size(), 60u);
  double area = 0, finer = 0;
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) {
    const double a = w.clumps.volume[c] / w.thickness, d = 2 * std::sqrt(a / kPi);
    EXPECT_GE(d, 0.009 * (1 - 1e-9));
    EXPECT_LE(d, 0.021 * (1 + 1e-9));
    area += a;
    finer += d < 0.016 ? a : 0.0;
  }
  EXPECT_NEAR(finer / area, 0.5, 0.15);
  auto refuses = [&](const std::vector<std::string>& sets, const char* expected) {
    try {
      scenario(text, sets);
      ADD_FAILURE() << "no error for " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refuses({"generate.0.grading=[[0.009, 0], [0.016, 0.5]]"}, "must start at fraction 0");
  refuses({"generate.0.grading=[[0.009, 0], [0.008, 1]]"}, "diameters must increase");
  refuses({"generate.0.grading=[[0.009, 0], [0.016, 1.5], [0.02, 1]]"}, "a fraction in [0, 1]");
  refuses({"generate.0.radius=0.01"}, "give a grading or a size distribution, not both");
}

TEST(PolygonGrains, BadKeysAreRefused) {
  auto refuses = [](const std::vector<std::string>& sets, const char* expected) {
    try {
      scenario(kPolygons, sets);
      ADD_FAILURE() << "no error for " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refuses({"generate.0.polygon.vertices=[2, 9]"}, "3 <= n_min <= n_max");
  refuses({"generate.0.polygon.vertices=[5.5, 9]"}, "whole numbers");
  refuses({"generate.0.polygon.angle_noise=1.2"}, "delta of eq 2 must be in [0, 1)");
  refuses({"generate.0.polygon.radial_noise=-0.1"}, "lambda of eq 4");
  refuses({"generate.0.polygon.mesh_size=0"}, "mesh_size");
  refuses({"generate.0.polygon.sides=4"}, "sides");
  refuses({"simulation.dimension=3", "simulation.gravity=[0, 0, -9.81]"}, "random polygons are 2D grains");
}

}  // namespace
}  // namespace grainlab::test
