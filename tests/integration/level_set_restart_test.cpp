// Level-set templates travel with checkpoints: a restart takes them from
// checkpoints/templates.gllib (no rebuilding, no source files needed) and continues bitwise;
// without that file they are rebuilt from the scenario and checked against the checkpoint.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "helpers.hpp"
#include "imaging/label_volume.hpp"
#include "sim/checkpoint.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

TEST(LevelSetRestart, TemplatesComeFromTheCheckpointFolder) {
  const fs::path dir = fs::path(::testing::TempDir()) / "grainlab_ls_restart";
  fs::remove_all(dir);
  fs::create_directories(dir / "checkpoints");
  // Two voxel grains (a ball and an elongated blob) from a TIFF stack.
  const imaging::LabelVolume vol = two_voxel_grains(1, 2, 1.4);
  const fs::path tif = dir / "grains.tif";
  imaging::write_tiff_stack(tif.string(), vol, 8);
  const std::string toml = R"([simulation]
steps = 400
dt = 2e-6
[[material]]
name = "m"
density = 2650
youngs_modulus = 1e7
restitution = 0.5
friction = 0.4
[[template]]
name = "ct"
kind = "voxels"
path = "grains.tif"
label = "all"
voxel_size = 5e-5
surface_nodes = 300
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[particle]]
material = "m"
template = "ct#1"
position = [0, 0, 0.0004]
velocity = [0, 0, -0.2]
[[particle]]
material = "m"
template = "ct#2"
position = [0.0003, 0.0001, 0.0012]
orientation = [0.9, 0.1, 0.3, 0.2]
velocity = [0, 0, -0.3]
)";
  const std::string name = (dir / "case.toml").string();
  auto straight = app::load_scenario(toml, name, {});
  prepare(straight.world);
  for (int s = 0; s < 400; ++s) step(straight.world);

  auto first = app::load_scenario(toml, name, {});
  prepare(first.world);
  for (int s = 0; s < 200; ++s) step(first.world);
  const std::uint64_t hash = shapes::template_library_hash(first.world.templates);
  shapes::write_template_library(templates_file((dir / "checkpoints").string()), first.world.templates);
  const std::string ckpt = (dir / "checkpoints" / "step.ckpt").string();
  write_checkpoint(capture(first.world, first.text, first.name, hash), ckpt);
  fs::remove(tif);  // the source is gone

  const Checkpoint c = read_checkpoint(ckpt);
  ASSERT_EQ(c.templates.size(), 2u);
  auto second = app::load_scenario(c.scenario_text, name, {}, &c);
  restore(second.world, c);
  for (int s = 0; s < 200; ++s) step(second.world);
  EXPECT_EQ(state_hash(second.world), state_hash(straight.world));

  // Without the templates file and without the source: an error that names the source.
  fs::remove(templates_file((dir / "checkpoints").string()));
  const Checkpoint bare = read_checkpoint(ckpt);
  EXPECT_TRUE(bare.templates.empty());
  try {
    app::load_scenario(bare.scenario_text, name, {}, &bare);
    ADD_FAILURE() << "restart without templates or source";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grains.tif"), std::string::npos) << e.what();
  }
  // A changed [[template]] key: the rebuilt templates differ from the checkpoint's.
  imaging::write_tiff_stack(tif.string(), vol, 8);
  try {
    app::load_scenario(bare.scenario_text, name, {"template.0.surface_nodes=301"}, &bare);
    ADD_FAILURE() << "changed templates accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("differ from those the checkpoint was made with"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(LevelSetRestart, SizeClassCopiesComeBackFromTheCheckpoint) {
  // [[generate]] with a size distribution makes scaled copies of the templates; a restart must
  // use the checkpoint's copies (not rebuild them from the library's bases) and go on bitwise.
  const fs::path dir = fs::path(::testing::TempDir()) / "grainlab_ls_restart_classes";
  fs::remove_all(dir);
  fs::create_directories(dir / "checkpoints");
  const std::string toml = R"([simulation]
steps = 200
dt = 2e-6
seed = 3
[[material]]
name = "m"
density = 2650
youngs_modulus = 1e7
restitution = 0.5
friction = 0.4
[[template]]
name = "sand"
kind = "sand"
semi_axes = [6e-4, 5e-4, 4e-4]
variants = 2
surface_nodes = 200
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[generate]]
count = 20
material = "m"
template = "sand"
radius_range = [3e-4, 5e-4]
size_classes = 3
region = "box"
min = [-0.003, -0.003, 0]
max = [0.003, 0.003, 0.006]
velocity = [0, 0, -0.3]
)";
  const std::string name = (dir / "case.toml").string();
  auto straight = app::load_scenario(toml, name, {});
  ASSERT_EQ(straight.world.templates.size(), 2u + 2u * 3u);
  prepare(straight.world);
  for (int s = 0; s < 200; ++s) step(straight.world);

  auto first = app::load_scenario(toml, name, {});
  prepare(first.world);
  for (int s = 0; s < 100; ++s) step(first.world);
  shapes::write_template_library(templates_file((dir / "checkpoints").string()), first.world.templates);
  const std::string ckpt = (dir / "checkpoints" / "step.ckpt").string();
  write_checkpoint(capture(first.world, first.text, first.name, shapes::template_library_hash(first.world.templates)), ckpt);

  const Checkpoint c = read_checkpoint(ckpt);
  auto second = app::load_scenario(c.scenario_text, name, {}, &c);
  restore(second.world, c);
  for (int s = 0; s < 100; ++s) step(second.world);
  EXPECT_EQ(state_hash(second.world), state_hash(straight.world));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::test
