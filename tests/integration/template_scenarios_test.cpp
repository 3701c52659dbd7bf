// [[template]] kinds and groups in scenarios: sand variants, voxel labels "all", template
// libraries, size distributions from one template (scaled copies), grain files for [[load]],
// and the errors for each.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "helpers.hpp"
#include "imaging/label_volume.hpp"

namespace grainlab::test {
namespace {

const std::string kTmp = ::testing::TempDir();

const std::string kHead = R"([simulation]
steps = 0
[[material]]
name = "sand"
density = 2650
youngs_modulus = 1e7
)";

// (the scenario as a file in the temporary folder, where its templates are)
void expect_error_here(const std::string& toml, std::initializer_list<const char*> fragments) {
  test::expect_error(toml, fragments, {}, kTmp + "case.toml");
}

TEST(TemplateScenarios, SandVariantsAndAScaledSizeDistribution) {
  const std::string toml = kHead + R"(
[[template]]
name = "sand"
kind = "sand"
semi_axes = [1e-3, 8e-4, 6e-4]
variants = 3
surface_nodes = 300
[[generate]]
count = 300
material = "sand"
template = "sand"
distribution = "lognormal"
radius_median = 5e-4
radius_sigma = 0.2
size_classes = 9
region = "box"
min = [0, 0, 0]
max = [0.03, 0.03, 0.03]
)";
  const app::Scenario sc = app::load_scenario(toml, kTmp + "case.toml", {});
  const World& w = sc.world;
  // 3 variants + 3 x 9 scaled copies.
  ASSERT_EQ(w.templates.size(), 30u);
  EXPECT_EQ(w.templates[1].name, "sand#1");
  ASSERT_EQ(w.particles.size(), 300u);
  // Equivalent radii follow the distribution: median of ln r near ln 5e-4, spread near 0.2.
  std::vector<double> lr;
  std::map<std::uint32_t, int> used;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    const auto& t = w.templates[w.particles.shape[i]];
    EXPECT_GE(w.particles.shape[i], 3u) << "only scaled copies are placed";
    lr.push_back(std::log(t.equivalent_radius));
    ++used[w.particles.shape[i]];
    EXPECT_NEAR(w.particles.mass[i], 2650 * t.volume, 1e-12 * w.particles.mass[i]);
  }
  std::sort(lr.begin(), lr.end());
  EXPECT_NEAR(lr[lr.size() / 2], std::log(5e-4), 0.05);  // classes 0.13 wide in ln r
  double m = 0, v = 0;
  for (double x : lr) m += x / double(lr.size());
  for (double x : lr) v += (x - m) * (x - m) / double(lr.size());
  EXPECT_NEAR(std::sqrt(v), 0.2, 0.05);
  EXPECT_GT(used.size(), 12u) << "several classes of all variants";
  // Equal seeds, equal specimens.
  const app::Scenario again = app::load_scenario(toml, kTmp + "case.toml", {});
  EXPECT_EQ(state_hash(again.world), state_hash(w));
}

TEST(TemplateScenarios, VoxelLabelsAllAndALibraryRoundTrip) {
  const imaging::LabelVolume vol = two_voxel_grains(4, 9, 1.3);
  imaging::write_tiff_stack(kTmp + "two_grains.tif", vol, 8);
  const std::string toml = kHead + R"(
[[template]]
name = "ct"
kind = "voxels"
path = "two_grains.tif"
label = "all"
voxel_size = 2e-5
surface_nodes = 400
[[particle]]
material = "sand"
template = "ct#9"
position = [0, 0, 0]
)";
  const app::Scenario sc = app::load_scenario(toml, kTmp + "case.toml", {});
  ASSERT_EQ(sc.world.templates.size(), 2u);
  EXPECT_EQ(sc.world.templates[0].name, "ct#4");
  const double h = 2e-5;
  // Label 4: a ball of radius 7 voxels about voxel (9.5, 9.5, 9.5).
  EXPECT_NEAR(sc.world.templates[0].equivalent_radius / (7 * h), 1.0, 0.02);
  EXPECT_LT(norm(sc.world.templates[0].source_centroid - h * Vec3{9.5, 9.5, 9.5}), 0.1 * h);
  EXPECT_EQ(sc.world.particles.shape[0], 1u);
  // Save as a library and load it back by kind = "file".
  shapes::write_template_library(kTmp + "ct.gllib", sc.world.templates);
  const app::Scenario lib = app::load_scenario(kHead + R"(
[[template]]
name = "lib"
kind = "file"
path = "ct.gllib"
[[particle]]
material = "sand"
template = "lib#ct#9"
position = [0, 0, 0]
)", kTmp + "case.toml", {});
  ASSERT_EQ(lib.world.templates.size(), 2u);
  EXPECT_EQ(lib.world.templates[1].volume, sc.world.templates[1].volume);
  EXPECT_EQ(lib.world.particles.mass[0], sc.world.particles.mass[0]);
  expect_error_here(kHead + R"(
[[template]]
name = "ct"
kind = "voxels"
path = "two_grains.tif"
label = 5
voxel_size = 2e-5
)", {"case.toml", "label", "label 5 is not in"});
  expect_error_here(kHead + R"(
[[template]]
name = "ct"
kind = "voxels"
path = "two_grains.tif"
label = "all"
voxel_size = 2e-5
[[particle]]
material = "sand"
template = "ct"
position = [0, 0, 0]
)", {"template", "group of 2 templates", "ct#4"});
}

TEST(TemplateScenarios, GrainFilesForLoad) {
  {
    std::ofstream f(kTmp + "grains.txt");
    f << "# x y z qw qx qy qz template\n"
         "0 0 0.002 1 0 0 0 egg\n"
         "0.004 0 0.002 0.7071067811865476 0 0.7071067811865476 0 egg\n"
         "0.008 0 0.002 1 0 0 0 ball\n";
  }
  const std::string templates = R"(
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [1.5e-3, 1e-3, 8e-4]
surface_nodes = 200
[[template]]
name = "ball"
kind = "sphere"
radius = 1e-3
surface_nodes = 200
)";
  const app::Scenario sc = app::load_scenario(kHead + templates + R"(
[[load]]
file = "grains.txt"
format = "grains"
material = "sand"
)", kTmp + "case.toml", {});
  const ParticleStore& ps = sc.world.particles;
  ASSERT_EQ(ps.size(), 3u);
  int balls = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    balls += ps.shape[i] == 1;
    if (std::fabs(ps.pos[i].x - 0.004) < 1e-12) {
      EXPECT_NEAR(ps.ori[i].y, 0.7071067811865476, 1e-12);
    }
  }
  EXPECT_EQ(balls, 1);
  auto bad_line = [&](const std::string& line, std::initializer_list<const char*> fragments) {
    {
      std::ofstream f(kTmp + "bad_grains.txt");
      f << "0 0 0.002 1 0 0 0 egg\n" << line << "\n";
    }
    expect_error_here(kHead + templates + R"(
[[load]]
file = "bad_grains.txt"
format = "grains"
material = "sand"
)", fragments);
  };
  bad_line("0 0 0.006 1 0 0 0 pebble", {"bad_grains.txt:2", "unknown template \"pebble\"", "\"egg\""});
  bad_line("0 0 0.006 2 0 0 0 egg", {"bad_grains.txt:2", "unit quaternion"});
  bad_line("0 0 0.006 1 0 0 egg", {"bad_grains.txt:2", "x y z qw qx qy qz template"});
  bad_line("0 0 0.006 1 0 0 0 egg 7", {"bad_grains.txt:2", "x y z qw qx qy qz template"});
  bad_line("0x 0 0.006 1 0 0 0 egg", {"bad_grains.txt:2", "x y z qw qx qy qz template"});
}

TEST(TemplateScenarios, KeysOfOtherKindsAreErrors) {
  expect_error_here(kHead + R"(
[[template]]
name = "g"
kind = "sand"
semi_axes = [1e-3, 8e-4, 6e-4]
exponents = [0.5, 0.5]
)", {"exponents", "not a parameter of kind = \"sand\""});
  expect_error_here(kHead + R"(
[[generate]]
count = 3
material = "sand"
radius = 1e-3
size_classes = 4
region = "box"
min = [0, 0, 0]
max = [0.01, 0.01, 0.01]
)", {"size_classes", "only for level-set grains"});
  expect_error_here(kHead + R"(
[[template]]
name = "g"
kind = "stl"
path = "missing.stl"
)", {"case.toml", "path", "missing.stl"});
  expect_error_here(kHead + R"(
[[template]]
name = "g"
kind = "sphere"
radius = 1e-3
[[generate]]
count = 3
material = "sand"
template = "g"
size_classes = 4
region = "box"
min = [0, 0, 0]
max = [0.01, 0.01, 0.01]
)", {"size_classes", "needs a size distribution"});
}

}  // namespace
}  // namespace grainlab::test
