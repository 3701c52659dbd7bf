// A triaxial specimen grown in place ([triaxial] start = "grown"): level-set grains placed at a
// fraction of their size grow to their templates' full size in the mould, to the target
// porosity, moving only locally; a restart during the growth continues in the same bits.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "helpers.hpp"
#include "protocols/triaxial.hpp"

namespace grainlab::test {
namespace {

// 150 sand grains (equivalent radius 0.18-0.22 mm) placed at 0.6 of their size in a mould of
// radius 1 mm, in the height (no `height` given) they fill at full size at porosity 0.45. Soft contacts
// (the growth, not the grains' stiffness, is under test) keep it a few seconds' run.
const char* kGrown = R"([simulation]
steps = 1
dt = 1.5e-6
gravity = [0, 0, 0]
local_damping = 0.5
seed = 7
[contact]
normal = "linear"
damping = "none"
tangential = "linear"
[[template]]
name = "sand"
kind = "sand"
semi_axes = [2.6e-4, 2.2e-4, 1.8e-4]
roughness = 0.05
angularity = 0.5
variants = 2
grid_spacing = 3e-5
surface_nodes = 150
[[material]]
name = "grain"
density = 2650
normal_stiffness = 1e3
friction = 0.5
[[material]]
name = "skin"
density = 5000
normal_stiffness = 1e3
friction = 0.0
[[wall]]
name = "bottom"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
material = "grain"
[[wall]]
name = "top"
type = "plane"
point = [0, 0, 0.004]
normal = [0, 0, -1]
material = "grain"
[[wall]]
name = "mould"
type = "cylinder"
point = [0, 0, -0.001]
radius = 0.001
length = 0.006
material = "skin"
[[generate]]
count = 150
material = "grain"
template = "sand"
radius_range = [1.8e-4, 2.2e-4]
size_classes = 2
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.001
[triaxial]
cell_pressure = 1e4
max_platen_speed = 0.2
start = "grown"
growth_from = 0.6
growth_steps = 2000
target_porosity = 0.45
compaction_friction = 0.1
tolerance = 0.05
[triaxial.membrane]
sphere_radius = 1e-4
density = 5000
material = "skin"
bond_normal_stiffness = 8
bond_shear_stiffness = 8
)";

constexpr double kPi = 3.14159265358979323846;

TEST(GrownSpecimen, GrainsGrowInPlaceToTheirFullSizeAndTheTargetPorosity) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a minute under the address sanitizer; the Release run covers it";
#endif
  auto sc = scenario(kGrown);
  World& w = sc.world;
  ASSERT_TRUE(sc.triaxial);
  protocols::TriaxialDef def = *sc.triaxial;
  ASSERT_EQ(def.full_templates.size(), w.templates.size());
  const ParticleStore& ps = w.particles;
  ASSERT_EQ(ps.size(), 150u);
  // Placed at 0.6 of their size: radius, mass and inertia of the scaled templates.
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const shapes::LevelSetShape& full = def.full_templates[ps.shape[i]];
    EXPECT_NEAR(ps.radius[i] / full.bounding_radius, 0.6, 1e-6);
    EXPECT_NEAR(ps.mass[i] / (2650 * full.volume), 0.216, 1e-12);
  }
  std::vector<Vec3> x0(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) x0[ps.id[i]] = ps.pos[i];
  double solid = 0, z_top = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    solid += def.full_templates[ps.shape[i]].volume;
    z_top = std::max(z_top, ps.pos[i].z + ps.radius[i]);
  }
  const double height = solid / ((1 - def.target_porosity) * kPi * 1e-6);
  EXPECT_LT(z_top, height) << "placed in the height of the specimen at the target porosity";
  EXPECT_GT(z_top, 0.9 * height);
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Growth);
  prepare(w);
  protocols::control_triaxial(w, def, st);
  EXPECT_NEAR(w.walls[1].point.z / height, 1.0, 1e-9) << "the top platen where they fill the mould at the target";
  double grown_porosity = 0, last_scale = def.growth_from;
  std::uint64_t growth_end = 0, increments = 0;
  for (int s = 0; s < 60000 && st.stage != protocols::TriaxialStage::Isotropic; ++s) {
    if (s > 0) {
      protocols::after_triaxial_step(w, def, st);
      protocols::control_triaxial(w, def, st);
    }
    if (st.growth_scale != last_scale) {  // an increment: every kGrowthEvery steps, of equal size
      EXPECT_EQ(w.step % protocols::kGrowthEvery, 0u);
      EXPECT_NEAR(st.growth_scale - last_scale, std::min(0.4 * 20 / 2000, 1 - last_scale), 1e-12);
      last_scale = st.growth_scale;
      ++increments;
    }
    if (!growth_end && st.stage != protocols::TriaxialStage::Growth) {
      growth_end = w.step;
      grown_porosity = protocols::measure_triaxial(w, def, st).porosity;
      // Full size: the templates are the full ones, and every grain's size, mass and inertia
      // are theirs (to the rounding of the increments' products).
      EXPECT_EQ(shapes::template_library_hash(w.templates), shapes::template_library_hash(def.full_templates));
      for (std::size_t i = 0; i < ps.size(); ++i) {
        const shapes::LevelSetShape& full = def.full_templates[ps.shape[i]];
        EXPECT_EQ(ps.radius[i], full.bounding_radius);
        EXPECT_NEAR(ps.mass[i] / (2650 * full.volume), 1.0, 1e-12);
        EXPECT_NEAR(ps.inertia[i].z / (2650 * full.inertia_per_density.z), 1.0, 1e-12);
      }
      // In place: the grains moved less than a grain diameter on average while growing.
      double moved = 0;
      for (std::size_t i = 0; i < ps.size(); ++i) moved += norm(ps.pos[i] - x0[ps.id[i]]) / double(ps.size());
      EXPECT_LT(moved, 2 * 2e-4);
      std::printf("grown: %llu steps, porosity %.4f, mean move %.3g m\n", static_cast<unsigned long long>(growth_end),
                  grown_porosity, moved);
    }
    step(w);
  }
  EXPECT_EQ(increments, def.growth_steps / protocols::kGrowthEvery);
  EXPECT_GE(growth_end, def.growth_steps) << "(increments wait while sigma_axial > p)";
  // The top platen started where the full-size grains fill the mould at the target porosity;
  // held, it leaves them there unless they push it back (then looser).
  EXPECT_NEAR(grown_porosity, def.target_porosity, 0.03);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Isotropic) << "the grown specimen never compacted";
  EXPECT_NEAR(st.solid_volume / solid, 1.0, 1e-3) << "porosity counts the full-size grains";
}

// Steps the world under the test's control.
void advance(World& w, protocols::TriaxialProtocol& test, std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) {
    test.before_step(w);
    step(w);
    test.after_step(w);
  }
}

TEST(GrownSpecimen, ARestartDuringGrowthContinuesInTheSameBits) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  const std::uint64_t stop = 1234, end = 2600;  // mid-increment, then past the last increment (into the relaxation)
  auto whole = scenario(kGrown);
  protocols::TriaxialProtocol t1(whole.world, *whole.triaxial);
  prepare(whole.world);
  advance(whole.world, t1, end);

  auto first = scenario(kGrown);
  protocols::TriaxialProtocol t2(first.world, *first.triaxial);
  prepare(first.world);
  advance(first.world, t2, stop);
  const std::string path = (std::filesystem::temp_directory_path() / "grainlab_grown_restart.ckpt").string();
  // (as the runner does: the library of the templates at full size; the test keeps the size)
  write_checkpoint(capture(first.world, first.text, first.name, shapes::template_library_hash(first.triaxial->full_templates),
                           t2.save()),
                   path);
  const Checkpoint c = read_checkpoint(path);
  std::remove(path.c_str());
  // The scenario rebuilds the templates at full size (it checks the hash) and scales them to
  // the size the test had reached.
  auto second = app::load_scenario(c.scenario_text, "restart", {}, &c);
  EXPECT_EQ(shapes::template_library_hash(second.triaxial->full_templates), c.templates_hash);
  EXPECT_EQ(shapes::template_library_hash(second.world.templates), shapes::template_library_hash(first.world.templates));
  restore(second.world, c);
  protocols::TriaxialProtocol resumed(second.world, *second.triaxial, c.controller);
  advance(second.world, resumed, end - stop);
  EXPECT_EQ(t1.state().growth_scale, 1.0) << "the increments end between the restart and the end";
  EXPECT_EQ(resumed.state().growth_scale, 1.0);
  EXPECT_EQ(resumed.stage(), t1.stage());
  EXPECT_EQ(state_hash(second.world), state_hash(whole.world)) << "across a restart during growth";
}

TEST(GrownSpecimen, ScenarioErrorsNameTheFix) {
  auto message = [](const std::vector<std::string>& sets, const std::string& extra = {}) {
    try {
      (void)scenario(std::string(kGrown) + extra, sets);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"triaxial.growth_from=1.5"}).find("growth_from"), std::string::npos);
  EXPECT_NE(message({"triaxial.start=\"compaction\""}).find("belongs to start = \"grown\""), std::string::npos);
  EXPECT_NE(message({}, "[[particle]]\nposition = [0, 0, 0.0035]\nradius = 1e-4\nmaterial = \"grain\"\n")
                .find("takes no [[particle]]"),
            std::string::npos);
}

}  // namespace
}  // namespace grainlab::test
