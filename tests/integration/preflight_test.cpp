// What `grainlab check` and the start of a run test beyond the keys' ranges (app/preflight):
// the membrane rule with the stiffness it needs, contacts overlapping at the start named by
// particle and wall or partner, particles outside the domain, and the plausibility warnings
// (container size, density, contacts too soft for the loads). The exact messages are checked.
#include <gtest/gtest.h>

#include <filesystem>

#include <fmt/format.h>

#include "app/preflight.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"
#include "protocols/triaxial.hpp"
#include "sim/step.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

struct Checked {
  app::Scenario sc;
  std::vector<app::Finding> findings;
};

Checked check(const std::string& text, const std::vector<std::string>& sets = {}) {
  Checked c{app::load_scenario(text, "case.toml", sets), {}};
  prepare(c.sc.world);
  c.findings = app::preflight(c.sc);
  return c;
}

// The one finding whose message contains `needle` (none or several: a failure).
const app::Finding* find(const std::vector<app::Finding>& fs, const std::string& needle) {
  const app::Finding* hit = nullptr;
  int n = 0;
  for (const auto& f : fs)
    if (f.message.find(needle) != std::string::npos) { hit = &f; ++n; }
  EXPECT_EQ(n, 1) << "findings with '" << needle << "'";
  return n == 1 ? hit : nullptr;
}

std::string all(const std::vector<app::Finding>& fs) {
  std::string s;
  for (const auto& f : fs) s += (f.error ? "error: " : "warning: ") + f.message + "\n";
  return s;
}

const std::string kDefault = app::default_scenario_text();

TEST(Preflight, MembraneRuleNamesTheStiffnessNeeded) {
  // The built-in job (100 N/m bonds, 0.25 mm spheres): fine at 100 kPa, close to the limit at
  // 180 kPa (a warning), refused at 250 kPa with the stiffness it needs.
  EXPECT_TRUE(check(kDefault).findings.empty()) << all(check(kDefault).findings);
  const Checked near = check(kDefault, {"triaxial.cell_pressure=1.8e5"});
  const app::Finding* w = find(near.findings, "membrane");
  ASSERT_TRUE(w);
  EXPECT_FALSE(w->error);
  EXPECT_NE(w->message.find("close to its stability limit"), std::string::npos) << w->message;

  const Checked soft = check(kDefault, {"triaxial.cell_pressure=2.5e5"});
  const double s = protocols::estimated_membrane_spacing(soft.sc.world, *soft.sc.triaxial);
  EXPECT_GT(s, 3.5e-4);  // a 6000-sphere lattice around a 13 mm specimen, ~21 mm high
  EXPECT_LT(s, 5.5e-4);
  const app::Finding* e = find(soft.findings, "membrane");
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->error);
  const std::string needed = fmt::format("{:.3g}", 1.25 * 2.5e5 * s);
  EXPECT_EQ(e->message,
            fmt::format("the membrane is too soft to hold the cell pressure (it would wrinkle and let grains through): bond "
                        "stiffness 100 N/m < cell pressure x sphere spacing = 2.5e+05 Pa x {:.3g} m (estimated) = {:.3g} N/m; "
                        "the rule (docs/models/membrane.md#stability) asks for k_n >= 1.25 x p x spacing = {} N/m: set "
                        "triaxial.membrane.bond_normal_stiffness (and bond_shear_stiffness) to {} or more, or lower the "
                        "cell pressure",
                        s, 2.5e5 * s, needed, needed));
  // Stiffer bonds pass.
  for (const auto& f : check(kDefault, {"triaxial.cell_pressure=2.5e5", "triaxial.membrane.bond_normal_stiffness=" + needed})
                          .findings)
    EXPECT_EQ(f.message.find("membrane"), std::string::npos) << f.message;
}

TEST(Preflight, RunStartRefusesTheRuleAndWritesNoCheckpoint) {
  app::Scenario sc = app::load_scenario(kDefault, "case.toml", {"triaxial.cell_pressure=2.5e5"});
  app::RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / "grainlab_preflight_run").string();
  fs::remove_all(opt.out_dir);
  opt.progress = false;
  try {
    app::run_scenario(sc, opt);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("case.toml: the membrane is too soft"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(opt.out_dir) / "checkpoints"));
  fs::remove_all(opt.out_dir);
}

TEST(Preflight, GenerationWiderThanItsContainerNamesParticleAndWall) {
  // The generation cylinder 1.5 mm wider than the mould: grains across the wall at step 0.
  const Checked c = check(kDefault, {"generate.0.cylinder_radius=0.008"});
  const app::Finding* f = find(c.findings, "at the start particle");
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->error);
  const WorstOverlap o = worst_overlap(c.sc.world);
  ASSERT_TRUE(o.wall);
  EXPECT_EQ(c.sc.world.walls[o.partner].name, "mould");
  EXPECT_EQ(f->message.substr(0, f->message.find(", and ")),
            fmt::format("at the start particle {} overlaps wall \"mould\" by {:.3g} m ({:.3g} % of its radius)", o.id,
                        o.overlap, 100 * o.ratio));
  EXPECT_NE(f->message.find("beyond simulation.max_overlap_ratio = 0.5, the run would blow up at once; keep [[generate]] "
                            "regions and [[particle]] positions inside the walls"),
            std::string::npos)
      << f->message;
}

const char* kTwo = R"([simulation]
steps = 10
dt = 1e-7
[[material]]
name = "glass"
density = 2500
youngs_modulus = 5e7
[[particle]]
material = "glass"
radius = 1e-3
position = [0, 0, 0]
[[particle]]
material = "glass"
radius = 1e-3
position = [0.0012, 0, 0]
)";

TEST(Preflight, OverlappingParticlesAndParticlesOutsideTheDomainAreNamed) {
  const Checked c = check(kTwo);
  ASSERT_EQ(c.findings.size(), 1u) << all(c.findings);
  EXPECT_TRUE(c.findings[0].error);
  EXPECT_EQ(c.findings[0].message.substr(0, c.findings[0].message.find(':')),
            "at the start particles 0 and 1 overlap by 0.0008 m (80 % of the smaller radius)");
  // Overlapping by 10 % of the radius: a warning.
  const Checked w = check(kTwo, {"particle.1.position=[0.0019, 0, 0]"});
  ASSERT_EQ(w.findings.size(), 1u) << all(w.findings);
  EXPECT_FALSE(w.findings[0].error);
  EXPECT_NE(w.findings[0].message.find("the first steps will push them apart violently"), std::string::npos);
  // Apart: nothing to say.
  EXPECT_TRUE(check(kTwo, {"particle.1.position=[0.003, 0, 0]"}).findings.empty());
  const Checked d = check(kTwo, {"particle.1.position=[0.003, 0, 0]", "simulation.domain_min=[-0.01, -0.01, -0.01]",
                                 "simulation.domain_max=[0.002, 0.01, 0.01]"});
  ASSERT_EQ(d.findings.size(), 1u) << all(d.findings);
  EXPECT_TRUE(d.findings[0].error);
  EXPECT_EQ(d.findings[0].message,
            "at the start particle 1 is outside the domain (position 0.003, 0, 0 m; domain -0.01, -0.01, -0.01 to 0.002, "
            "0.01, 0.01 m): enlarge simulation.domain_min / domain_max or move the particles");
}

// A clump member's overlap counts against its clump's equivalent radius: a small disc at the
// edge of a grain sunk 60 % of its own radius into a neighbour is 7 % of the grain's size (a
// warning), where two free discs so overlapping would blow up.
TEST(Preflight, AClumpMembersOverlapIsMeasuredAgainstItsGrain) {
  const char* text = R"([simulation]
dimension = 2
steps = 10
dt = 1e-7
gravity = [0, 0, 0]
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e11
[[clump]]
name = "grain"
members = [[0, 0, 0.01], [0.011, 0, 0.002]]
[[particle]]
clump = "grain"
position = [0, 0, 0]
material = "rock"
[[particle]]
radius = 0.02
position = [0.0322, 0, 0]
material = "rock"
)";
  const Checked c = check(text);
  const WorstOverlap o = worst_overlap(c.sc.world);
  ASSERT_FALSE(o.wall);
  EXPECT_NEAR(o.overlap, 0.0008, 1e-12);  // the small member (r 2 mm) against the free disc
  const World& w = c.sc.world;
  const double r_grain = w.overlap_scale(w.particles.find(2));
  EXPECT_GT(r_grain, 0.01);  // the union of the two discs: over the large one's radius
  EXPECT_NEAR(o.ratio, 0.0008 / r_grain, 1e-12);
  EXPECT_DOUBLE_EQ(w.overlap_scale(w.particles.find(3)), 0.02);  // a free disc: its own radius
  ASSERT_EQ(c.findings.size(), 1u) << all(c.findings);
  EXPECT_FALSE(c.findings[0].error) << c.findings[0].message;
  // The same small disc free: 0.8 mm is 40 % of its radius (a warning); 1.2 mm, 60 %: an error.
  std::string free_discs = text;
  free_discs.replace(free_discs.find("[[clump]]"), free_discs.find("[[particle]]\nradius") - free_discs.find("[[clump]]"),
                     "[[particle]]\nradius = 0.002\nposition = [0.011, 0, 0]\nmaterial = \"rock\"\n");
  const Checked d = check(free_discs, {"particle.1.position=[0.0318, 0, 0]"});
  const app::Finding* e = find(d.findings, "(60 % of the smaller radius)");
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->error);
}

const char* kBox = R"([simulation]
steps = 10
gravity = [0, 0, -9.81]
[[material]]
name = "sand"
density = 2650
youngs_modulus = 1e8
[[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "sand"
[[wall]]
name = "tube"
type = "cylinder"
radius = 0.005
length = 0.02
material = "sand"
[[generate]]
count = 200
material = "sand"
radius_range = [4e-4, 6e-4]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.005
height = 0.02
)";

TEST(Preflight, UnitSlipsAreWarnedWithTheirValues) {
  EXPECT_TRUE(check(kBox).findings.empty()) << all(check(kBox).findings);
  // A wall radius of 10 m around 0.5 mm grains.
  const Checked big = check(kBox, {"wall.tube.radius=10", "generate.0.cylinder_radius=0.005"});
  const app::Finding* f = find(big.findings, "grain radii across");
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->error);
  EXPECT_EQ(f->message.rfind("wall \"tube\" is 3.", 0), 0u) << f->message;  // 20 m / ~0.5 mm
  EXPECT_NE(f->message.find("e+04 grain radii across (radius 10 m; the grains' median radius is "), std::string::npos)
      << f->message;
  // A density in g/cm^3.
  const Checked light = check(kBox, {"material.sand.density=2.5"});
  const app::Finding* d = find(light.findings, "density");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->message, "material \"sand\": density = 2.5 kg/m^3 is outside 100 to 25000 kg/m^3 (g/cm^3 for kg/m^3?)");
  // A Young's modulus of 10 Pa: contacts far too soft for the column's weight.
  const Checked soft = check(kBox, {"material.sand.youngs_modulus=10"});
  const app::Finding* e = find(soft.findings, "too soft for the loads");
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("(the weight of the grains' column, "), std::string::npos) << e->message;
  EXPECT_NE(e->message.find("with its Young's modulus 10 Pa"), std::string::npos) << e->message;
}

// A column of level-set balls (radius 5 mm) on a plane under gravity, law and nodes set by
// --set. The patch estimate follows from the column's weight 0.6 rho g H, the mean contact
// force 4 R^2 of that, and the law's overlap of two balls (R* = R/2).
const char* kBalls = R"([simulation]
dt = 1e-6
steps = 1
[contact]
normal = "linear"
tangential = "none"
[[template]]
name = "ball"
kind = "sphere"
radius = 0.005
surface_nodes = 8000
[[material]]
name = "m"
density = 2500
normal_stiffness = 400
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[particle]]
material = "m"
template = "ball"
position = [0, 0, 0.005]
[[particle]]
material = "m"
template = "ball"
position = [0, 0, 0.015]
[[particle]]
material = "m"
template = "ball"
position = [0, 0, 0.025]
)";

TEST(Preflight, LevelSetPatchAgainstNodeSpacingIsReportedAndWarnedWhenUnderResolved) {
  for (const char* law : {"equivalent_sphere", "node_springs", "node_volume"}) {
    const Checked c = check(kBalls, {std::string("contact.levelset=\"") + law + "\""});
    const auto e = app::level_set_patches(c.sc);
    ASSERT_TRUE(e) << law;
    const shapes::LevelSetShape& t = c.sc.world.templates[0];
    double area = 0;
    for (const auto& n : t.nodes) area += n.area;
    const double node_area = area / double(t.nodes.size()), r = t.equivalent_radius, r_eff = r / 2;
    const double stress = 0.6 * 2500 * 9.81 * 0.03, force = stress * 4 * r * r;
    // equivalent sphere: F = kn delta; node laws: F = kn V / A, V = pi R* delta^2 (A_ref = the node area)
    double overlap = force / 400;
    if (std::string(law) != "equivalent_sphere") overlap = std::sqrt(force * node_area / (400 * 3.14159265358979 * r_eff));
    EXPECT_NEAR(e->stress / stress, 1.0, 0.02) << law;  // (the column's height from the balls' radii)
    EXPECT_NEAR(e->overlap / overlap, 1.0, 0.03) << law;
    EXPECT_NEAR(e->patch_radius, std::sqrt(r_eff * e->overlap), 1e-12) << law;
    EXPECT_NEAR(e->spacing, std::sqrt(node_area), 1e-12) << law;
    EXPECT_NEAR(e->spacings, e->patch_radius / e->spacing, 1e-9) << law;
    EXPECT_EQ(e->least_template, "ball");
  }
  // Soft contacts (kn 400 N/m: an overlap of 2 % of the radius) with 8000 nodes: resolved;
  // with 500 the patch is under two spacings: warned, with the factor of nodes that fixes it.
  EXPECT_TRUE(check(kBalls).findings.empty()) << all(check(kBalls).findings);
  const Checked few = check(kBalls, {"template.0.surface_nodes=500"});
  const app::Finding* f = find(few.findings, "under-resolved");
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->error);
  EXPECT_NE(f->message.find("template \"ball\""), std::string::npos) << f->message;
  EXPECT_NE(f->message.find("give the templates more surface_nodes"), std::string::npos) << f->message;
}

}  // namespace
}  // namespace grainlab::test

namespace grainlab::test {
namespace {

TEST(Preflight, MembraneVerdictOnMeasuredValues) {
  // The verdict the triaxial test gives on its built membrane: refused below p x spacing,
  // warned below 1.25 p x spacing, silent above.
  auto verdict = [](double k) {
    bonds::MembraneStability s;
    s.pressure = 1e5;
    s.spacing = 6e-4;  // p s = 60 N/m
    s.bond_stiffness = k;
    s.needed = bonds::membrane_bond_stiffness_needed(s.pressure, s.spacing);
    return protocols::judge_membrane(s, false);
  };
  EXPECT_TRUE(verdict(59).error);
  EXPECT_EQ(verdict(59).message.find(" (estimated)"), std::string::npos);
  EXPECT_NE(verdict(59).message.find("bond stiffness 59 N/m < cell pressure x sphere spacing = 1e+05 Pa x 0.0006 m = 60 N/m; "
                                     "the rule (docs/models/membrane.md#stability) asks for k_n >= 1.25 x p x spacing = 75 N/m"),
            std::string::npos)
      << verdict(59).message;
  EXPECT_FALSE(verdict(61).error);
  EXPECT_NE(verdict(61).message.find("close to its stability limit: bond stiffness 61 N/m is within 25 % of cell pressure"),
            std::string::npos)
      << verdict(61).message;
  EXPECT_TRUE(verdict(75).message.empty());
}

TEST(Preflight, BlowUpByOverlapNamesTheContact) {
  // Pushed into each other after the start: the blow-up names both particles and the overlap.
  Checked c = check(kTwo, {"particle.1.position=[0.003, 0, 0]"});
  World& w = c.sc.world;
  w.particles.pos[w.particles.find(1)] = {0.0012, 0, 0};
  prepare(w);
  try {
    check_sanity(w, diagnose(w));
    ADD_FAILURE() << "no blow-up";
  } catch (const BlowUpError& e) {
    EXPECT_EQ(std::string(e.what()),
              "at step 0 particles 0 and 1 overlap by 0.0008 m (80 % of the smaller radius), beyond "
              "simulation.max_overlap_ratio = 0.5: the time step is too large or the stiffness too low for the loads");
  }
}

}  // namespace
}  // namespace grainlab::test
