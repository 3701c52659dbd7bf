// Triaxial control: compaction in a rigid mould, then a bonded membrane built around the
// specimen (method (a)) or made of its outer layer (method (b)), or the mould servo-controlled;
// the hydrostatic stage reaches the cell pressure in the measured axial and radial stresses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "helpers.hpp"
#include "protocols/triaxial.hpp"
#include "sim/topology.hpp"

namespace grainlab::test {
namespace {

// 500 spheres (r 0.45-0.55 mm) poured loosely into a mould of radius 4 mm between platens.
const char* kSpecimen = R"([simulation]
steps = 1
dt = 1e-5
gravity = [0, 0, 0]
local_damping = 0.7
seed = 3
[contact]
normal = "linear"
damping = "none"
tangential = "linear"
[[material]]
name = "grain"
density = 2650
normal_stiffness = 1e3
friction = 0.3
[[material]]
name = "skin"
density = 5000
normal_stiffness = 1e3
friction = 0.0
[[material_pair]]
materials = ["grain", "skin"]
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
point = [0, 0, 0.02]
normal = [0, 0, -1]
material = "grain"
[[wall]]
name = "mould"
type = "cylinder"
point = [0, 0, -0.001]
radius = 0.004
length = 0.022
material = "grain"
[[generate]]
count = 500
material = "grain"
radius_range = [4.5e-4, 5.5e-4]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.004
height = 0.02
)";

// Walls as in kSpecimen, 10 kPa, a platen fast enough for the loose specimen.
protocols::TriaxialDef base_def() {
  protocols::TriaxialDef def;
  def.bottom_platen = 0;
  def.top_platen = 1;
  def.mould = 2;
  def.cell_pressure = 1e4;
  def.max_platen_speed = 0.2;
  return def;
}

// Runs the controller until shearing starts (or the step budget ends).
void run_until_shear(World& w, const protocols::TriaxialDef& def, protocols::TriaxialState& st, std::uint64_t* compaction_end) {
  prepare(w);
  for (int s = 0; s < 60000 && st.stage != protocols::TriaxialStage::Shear; ++s) {
    protocols::control_triaxial(w, def, st);
    step(w);
    if (compaction_end && !*compaction_end && st.stage == protocols::TriaxialStage::Isotropic) *compaction_end = w.step;
  }
}

TEST(Triaxial, RemovedGrainsLeaveTheSpecimensSolidVolume) {
  // simulation.lost = "remove" takes grains out between steps: the test's porosity then counts
  // the grains that remain (bodies_changed), not those it started with.
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  const protocols::TriaxialDef def = base_def();
  protocols::TriaxialProtocol test(w, def);
  prepare(w);
  const double before = test.state().solid_volume;
  double removed = 0;
  TopologyChange change(w);
  for (std::uint32_t id : {7u, 100u, 321u}) {
    const double r = w.particles.radius[w.particles.find(id)];
    removed += 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
    change.remove(id);
  }
  change.commit();
  EXPECT_EQ(test.state().solid_volume, before);  // (nothing told it yet)
  test.bodies_changed(w);
  EXPECT_NEAR(test.state().solid_volume, before - removed, 1e-12 * before);
  EXPECT_GT(removed, 0.0);
}

TEST(Triaxial, HydrostaticStageReachesTheCellPressure) {
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  protocols::TriaxialDef def = base_def();
  def.membrane_spheres = 1200;
  def.membrane_sphere_radius = 2.5e-4;
  def.membrane_density = 5000;
  def.membrane_material = 1;
  // Bonds of 8 N/m: above the in-plane drive of the pressure (p x spacing = 3.7 N/m), so the
  // membrane is stable, with about the LS-DEM study's ratio (100 N/m at 100 kPa, 0.39 mm).
  def.bond_kn = def.bond_ks = 8;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  std::uint64_t compaction_end = 0;
  run_until_shear(w, def, st, &compaction_end);
  ASSERT_GT(compaction_end, 0u) << "compaction never settled";
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear) << "isotropic stage never settled";
  const auto m = protocols::measure_triaxial(w, def, st);
  std::printf("compaction until step %llu, isotropic until %llu: sigma_a %.4g, sigma_r %.4g, membrane %zu spheres\n",
              static_cast<unsigned long long>(compaction_end), static_cast<unsigned long long>(w.step), m.sigma_axial,
              m.sigma_radial, st.membrane.around * st.membrane.rows);
  EXPECT_NEAR(m.sigma_axial / def.cell_pressure, 1.0, 0.02);
  EXPECT_NEAR(m.sigma_radial / def.cell_pressure, 1.0, 0.02);
  // The specimen is dense and held: no grain outside the membrane or the platens.
  for (std::size_t i = 0; i < 500; ++i) {
    const Vec3 x = w.particles.pos[i];
    EXPECT_LT(std::hypot(x.x, x.y), 0.004 + 1e-3) << i;
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(x.z, w.walls[1].point.z);
  }
  EXPECT_FALSE(w.walls[2].active) << "the mould is off";
  // Held for 3,000 more steps (platen at rest), the state stays within the tolerance.
  def.strain_rate = 0;
  for (int s = 0; s < 3000; ++s) {
    protocols::control_triaxial(w, def, st);
    step(w);
  }
  const auto later = protocols::measure_triaxial(w, def, st);
  EXPECT_NEAR(later.sigma_axial / def.cell_pressure, 1.0, 0.02);
  EXPECT_NEAR(later.sigma_radial / def.cell_pressure, 1.0, 0.02);
  EXPECT_NEAR(later.volumetric_strain, 0.0, 1e-3);
  // No grain is outside the membrane until two are put beside it (at mid-height, and past the
  // top ring); one past the top ring at the axis is still inside the lateral surface.
  bonds::MembraneContainment scratch;
  EXPECT_EQ(protocols::grains_outside_membrane(w, def, st, scratch), 0u);
  w.particles.pos[0] = {0, -0.0065, 0.01};
  w.particles.pos[1] = {0.0065, 0, w.walls[1].point.z + 1e-3};
  w.particles.pos[2] = {0, 0, w.walls[1].point.z + 1e-3};
  EXPECT_EQ(protocols::grains_outside_membrane(w, def, st, scratch), 2u);
}

TEST(Triaxial, OuterLayerMembraneHoldsTheCellPressure) {
  // Method (b): the spheres within a mean radius of the mould become the membrane (about the
  // outer 40 % of this thin specimen), with breakable bonds. Bonds are at rest at the mould,
  // so when the core contracts under the cell pressure they take some hoop compression: the
  // grains feel p less the bonds' radial share. The hydrostatic stage reaches sigma_axial = p,
  // the measured sigma_radial balances the pressure less the bonds' share, and no grain leaves.
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  protocols::TriaxialDef def = base_def();
  def.outer_layer = true;
  def.membrane_material = 1;
  // 40 N/m: stable above p x spacing (10 N/m; 15 N/m was seen to wrinkle), soft enough that
  // the bonds carry a few % of the pressure.
  def.bond_kn = def.bond_ks = 40;
  def.bond_tensile_strength = def.bond_shear_strength = 100;
  def.tolerance = 0.05;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  run_until_shear(w, def, st, nullptr);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear) << "isotropic stage never settled";
  const auto m = protocols::measure_triaxial(w, def, st);
  EXPECT_EQ(w.particles.size(), 500u) << "no spheres added";
  EXPECT_GT(st.membrane.spheres, 120u);
  EXPECT_LT(st.membrane.spheres, 300u);
  EXPECT_NEAR(m.sigma_axial / def.cell_pressure, 1.0, def.tolerance);
  EXPECT_NEAR(m.sigma_radial / def.cell_pressure, 1.0, def.tolerance);
  // Radial balance of the membrane at rest: the grains' push equals the pressure's inward
  // force less the bonds' outward resultant (over the measured stress's area). The pressure
  // acts on the centre surface, larger than the core's by r_m / r_in (18 % here): without
  // hoop compression the core would feel more than p.
  const ParticleStore& ps = w.particles;
  bonds::evaluate_pressure(w.membrane, ps);
  auto radial = [&](std::uint32_t i) {
    const Vec3 x = ps.pos[i];
    return normalized(Vec3{x.x, x.y, 0});
  };
  double pressed = 0, held = 0;
  for (std::size_t f = 0; f < w.membrane.size(); ++f)
    for (std::uint32_t v : w.membrane.vertex[f]) pressed -= dot(w.membrane.force[f], radial(v));
  for (std::size_t q = 0; q < w.bonds.size(); ++q)
    held += dot(w.bonds.force[q], radial(w.bonds.a[q])) - dot(w.bonds.force[q], radial(w.bonds.b[q]));
  const double r_in = std::sqrt(m.volume / m.height / M_PI);
  const double balance = (pressed - held) / (2 * M_PI * r_in * m.height);
  std::printf("outer layer: %zu membrane spheres; sigma_a %.4g, sigma_r %.4g; pressure less bonds %.4g (bonds %.2g %%)\n",
              st.membrane.spheres, m.sigma_axial, m.sigma_radial, balance, 100 * held / pressed);
  EXPECT_NEAR(m.sigma_radial / balance, 1.0, 0.01);
  EXPECT_GT(held, 0.0) << "bonds in hoop compression push outwards";
  std::size_t broken = 0;
  for (std::uint8_t b : w.bonds.broken) broken += b;
  EXPECT_EQ(broken, 0u);
  for (std::size_t i = 0; i < 500; ++i) {
    const Vec3 x = ps.pos[i];
    EXPECT_LT(std::hypot(x.x, x.y), 0.004 + 2e-4) << i;
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(x.z, w.walls[1].point.z);
    if (ps.group[i] == 0) {
      EXPECT_LT(std::hypot(x.x, x.y), r_in + st.membrane.sphere_radius) << "grain " << i << " outside the membrane";
    }
  }
}

// The study's grip of the membrane on its platens (end_rows_fixed): through shearing with a
// tilting platen, the bottom row stays where it is and the top row moves rigidly with the top
// platen. Free radially, the same rows move out as the specimen bulges.
// An outer-layer membrane on the short specimen, sheared at 1 /s, end rows held or free.
protocols::TriaxialDef outer_layer_def(bool end_rows_fixed) {
  protocols::TriaxialDef def = base_def();
  def.outer_layer = true;
  def.membrane_material = 1;
  def.bond_kn = def.bond_ks = 40;
  // Held rows carry part of the pressure of this short specimen (sigma_r about 0.82 p):
  // the isotropic stage is let through at 25 %; the tests are about the rows' motion.
  def.tolerance = 0.25;
  def.strain_rate = 1.0;
  def.end_rows_fixed = end_rows_fixed;
  return def;
}

TEST(Triaxial, FixedEndRowsStayOnTheirPlatens) {
  double free_moved = 0;
  for (const bool fixed : {true, false}) {
    auto sc = scenario(kSpecimen);
    World& w = sc.world;
    protocols::TriaxialDef def = outer_layer_def(fixed);
    def.platen_rotation = true;
    def.pivot_arm = 0.004;
    def.platen_inertia = disk_inertia_about_face(0.006, 0.004, 2500);
    protocols::TriaxialState st = protocols::start_triaxial(w, def);
    run_until_shear(w, def, st, nullptr);
    ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear);
    const ParticleStore& ps = w.particles;
    const Wall& top = w.walls[1];
    std::vector<Vec3> bottom0, top0;  // bottom: positions; top: (distance to the pivot, height above the face, radius on it)
    auto top_frame = [&](std::uint32_t i) {
      const Vec3 r = ps.pos[i] - top.point;
      const double h = dot(r, top.normal);
      return Vec3{norm(ps.pos[i] - st.pivot.pivot), h, norm(r - h * top.normal)};
    };
    for (std::uint32_t i : w.membrane.bottom_ring) bottom0.push_back(ps.pos[i]);
    for (std::uint32_t i : w.membrane.top_ring) top0.push_back(top_frame(i));
    ASSERT_GT(bottom0.size(), 10u);
    for (int s = 0; s < 3000; ++s) {
      protocols::control_triaxial(w, def, st);
      step(w);
    }
    const auto m = protocols::measure_triaxial(w, def, st);
    EXPECT_GT(m.axial_strain, 0.02);
    double moved = 0, top_moved = 0;
    for (std::size_t k = 0; k < bottom0.size(); ++k) moved = std::max(moved, norm(ps.pos[w.membrane.bottom_ring[k]] - bottom0[k]));
    for (std::size_t k = 0; k < top0.size(); ++k) top_moved = std::max(top_moved, norm(top_frame(w.membrane.top_ring[k]) - top0[k]));
    if (fixed) {
      EXPECT_EQ(moved, 0.0) << "the bottom row is held by its platen at rest";
      EXPECT_LT(top_moved, 1e-9) << "the top row moves rigidly with the top platen";
      EXPECT_NEAR(m.stress_ratio_cell, m.sigma_axial / def.cell_pressure, 1e-12);
    } else {
      free_moved = moved;
    }
  }
  EXPECT_GT(free_moved, 1e-6) << "free radially, the bottom row moves out with the bulge";
}

// loading = "symmetric": both platens close the gap, each at half its speed, in every stage;
// the membrane's fixed bottom row rides up with its platen, and the specimen's middle stays.
TEST(Triaxial, SymmetricLoadingMovesBothPlatensByHalf) {
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  protocols::TriaxialDef def = outer_layer_def(true);
  def.symmetric_loading = true;
  const double top0 = w.walls[1].point.z, bottom0 = w.walls[0].point.z;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  run_until_shear(w, def, st, nullptr);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear);
  const Wall &top = w.walls[1], &bottom = w.walls[0];
  EXPECT_GT(bottom.point.z - bottom0, 1e-4) << "compaction moved the bottom platen up";
  EXPECT_NEAR(bottom.point.z - bottom0, top0 - top.point.z, 1e-12);
  const ParticleStore& ps = w.particles;
  std::vector<double> ring0;
  for (std::uint32_t i : w.membrane.bottom_ring) ring0.push_back(ps.pos[i].z);
  ASSERT_GT(ring0.size(), 10u);
  const double lift0 = bottom.point.z;
  for (int s = 0; s < 3000; ++s) {
    protocols::control_triaxial(w, def, st);
    step(w);
  }
  const auto m = protocols::measure_triaxial(w, def, st);
  EXPECT_NEAR(m.axial_strain, 3000 * 1e-5 * 1.0, 2e-3);  // the strain rate as with the top alone
  EXPECT_NEAR(bottom.point.z - bottom0, top0 - top.point.z, 1e-12);
  for (std::size_t k = 0; k < ring0.size(); ++k)
    EXPECT_NEAR(ps.pos[w.membrane.bottom_ring[k]].z - ring0[k], bottom.point.z - lift0, 1e-12) << "the fixed row rides up";
  double zc = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.material[i] == 0) { zc += ps.pos[i].z; ++n; }
  EXPECT_NEAR(zc / double(n), 0.5 * (top.point.z + bottom.point.z), 0.02 * (top.point.z - bottom.point.z));
}

// start = "given": a specimen compacted elsewhere (here: by a first test, its grains copied
// into a fresh world whose mould and top platen are far too wide and high) goes straight to
// the isotropic stage: platens and membrane fitted to it, the cell pressure reached.
TEST(Triaxial, GivenSpecimenGoesStraightToTheIsotropicStage) {
  std::vector<Vec3> x, v;
  {
    auto sc = scenario(kSpecimen);
    World& w = sc.world;
    protocols::TriaxialDef def = base_def();
    def.outer_layer = true;
    def.membrane_material = 1;
    def.bond_kn = def.bond_ks = 40;
    protocols::TriaxialState st = protocols::start_triaxial(w, def);
    prepare(w);
    for (int s = 0; s < 60000 && st.stage == protocols::TriaxialStage::Compaction; ++s) {
      protocols::control_triaxial(w, def, st);
      if (st.stage != protocols::TriaxialStage::Compaction) break;
      step(w);
    }
    ASSERT_NE(st.stage, protocols::TriaxialStage::Compaction);
    for (std::size_t i = 0; i < w.particles.size(); ++i) x.push_back(w.particles.pos[w.particles.find(std::uint32_t(i))]);
  }
  auto sc = scenario(kSpecimen, {"wall.mould.radius=0.006", "wall.top.point=[0, 0, 0.03]"});
  World& w = sc.world;
  for (std::size_t i = 0; i < x.size(); ++i) w.particles.pos[w.particles.find(std::uint32_t(i))] = x[i];
  protocols::TriaxialDef def = base_def();
  def.given_specimen = true;
  def.membrane_spheres = 1200;
  def.membrane_sphere_radius = 2.5e-4;
  def.membrane_density = 5000;
  def.membrane_material = 1;
  def.bond_kn = def.bond_ks = 8;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  prepare(w);
  protocols::control_triaxial(w, def, st);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Isotropic) << "no compaction";
  double z_hi = 0, r_out = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    z_hi = std::max(z_hi, x[i].z + w.particles.radius[w.particles.find(std::uint32_t(i))]);
    r_out = std::max(r_out, std::hypot(x[i].x, x[i].y) + w.particles.radius[w.particles.find(std::uint32_t(i))]);
  }
  EXPECT_DOUBLE_EQ(w.walls[1].point.z, z_hi) << "the top platen touches the specimen";
  EXPECT_DOUBLE_EQ(w.walls[2].radius, r_out) << "the membrane is fitted to the specimen";
  EXPECT_LT(r_out, 0.0045);
  std::uint64_t start = w.step;
  for (int s = 0; s < 60000 && st.stage != protocols::TriaxialStage::Shear; ++s) {
    protocols::control_triaxial(w, def, st);
    step(w);
  }
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear) << "isotropic stage never settled";
  const auto m = protocols::measure_triaxial(w, def, st);
  std::printf("given specimen: isotropic in %llu steps, sigma_a %.4g, sigma_r %.4g\n",
              static_cast<unsigned long long>(w.step - start), m.sigma_axial, m.sigma_radial);
  EXPECT_NEAR(m.sigma_axial / def.cell_pressure, 1.0, 0.02);
  EXPECT_NEAR(m.sigma_radial / def.cell_pressure, 1.0, 0.02);
}

TEST(Triaxial, CompactionToATargetPorosity) {
  // With its own friction (0.3) the specimen settles at porosity ~0.465 under 10 kPa; asked
  // for 0.45, compaction cuts the friction step by step until the settled porosity is below it
  // (by less than one step's worth), then restores the friction for the membrane stages.
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  protocols::TriaxialDef def = base_def();
  def.rigid_confinement = true;
  def.target_porosity = 0.45;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  EXPECT_EQ(st.compaction_friction, 0.3);
  prepare(w);
  double porosity = 1;
  for (int s = 0; s < 60000 && st.stage == protocols::TriaxialStage::Compaction; ++s) {
    porosity = protocols::measure_triaxial(w, def, st).porosity;
    protocols::control_triaxial(w, def, st);
    step(w);
  }
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Isotropic);
  std::printf("compaction friction %.3g, porosity %.4f\n", st.compaction_friction, porosity);
  EXPECT_LE(porosity, 0.45);
  EXPECT_GT(porosity, 0.43);
  EXPECT_LT(st.compaction_friction, 0.3);
  EXPECT_EQ(w.materials[0].friction, 0.3) << "restored";
  // Denser than zero friction can make: an error that names the porosity reached.
  auto sc2 = scenario(kSpecimen);
  def.compaction_friction = 0;
  def.target_porosity = 0.2;
  protocols::TriaxialState st2 = protocols::start_triaxial(sc2.world, def);
  prepare(sc2.world);
  try {
    for (int s = 0; s < 60000; ++s) {
      protocols::control_triaxial(sc2.world, def, st2);
      step(sc2.world);
    }
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("target_porosity 0.2 not reached"), std::string::npos) << e.what();
  }
}

TEST(Triaxial, BuiltMembraneSofterThanTheRuleIsRefused) {
  // The rule on the membrane as built (its bonds' rest lengths; here around the loose
  // specimen, 0.70 mm apart): 5 N/m bonds against 10 kPa x 0.70 mm is an error naming the
  // stiffness needed; 8 N/m is within 25 % (a warning, the membrane is built); 10 N/m passes.
  for (const double k : {5.0, 8.0, 10.0}) {
    auto sc = scenario(kSpecimen);
    World& w = sc.world;
    protocols::TriaxialDef def = base_def();
    def.membrane_spheres = 1200;
    def.membrane_sphere_radius = 2.5e-4;
    def.membrane_material = 1;
    def.bond_kn = def.bond_ks = k;
    protocols::TriaxialState st = protocols::start_triaxial(w, def);
    prepare(w);
    if (k == 5.0) {
      try {
        protocols::build_triaxial_membrane(w, def, st);
        ADD_FAILURE() << "no error";
      } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("the membrane is too soft to hold the cell pressure", 0), 0u) << m;
        EXPECT_NE(m.find("bond stiffness 5 N/m < cell pressure x sphere spacing = 1e+04 Pa x 0.000703 m = 7.03 N/m"),
                  std::string::npos)
            << m;
        EXPECT_EQ(m.find("(estimated)"), std::string::npos) << m;
      }
      continue;
    }
    protocols::build_triaxial_membrane(w, def, st);
    const bonds::MembraneStability ms = bonds::membrane_stability(w.bonds, w.membrane, w.particles);
    EXPECT_EQ(ms.stable(), k == 10.0) << ms.needed;
    EXPECT_GT(ms.bond_stiffness, 1e4 * ms.spacing);
  }
}

TEST(Triaxial, RigidServoCylinderReachesTheCellPressure) {
  // The comparison variant: no membrane; after compaction the mould's radius is servo-
  // controlled to sigma_radial = p (measured from its contacts), the platen to sigma_axial = p.
  auto sc = scenario(kSpecimen);
  World& w = sc.world;
  protocols::TriaxialDef def = base_def();
  def.rigid_confinement = true;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  run_until_shear(w, def, st, nullptr);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear);
  const auto m = protocols::measure_triaxial(w, def, st);
  EXPECT_NEAR(m.sigma_axial / def.cell_pressure, 1.0, 0.02);
  EXPECT_NEAR(m.sigma_radial / def.cell_pressure, 1.0, 0.02);
  EXPECT_TRUE(w.walls[2].active);
  EXPECT_LT(w.walls[2].radius, 0.004) << "the mould closed in on the specimen";
  EXPECT_EQ(w.particles.size(), 500u) << "no membrane";
}

// Level-set grains: 150 seeded sand grains (2 shapes, 150 surface nodes) in a mould of 1 mm
// radius, a membrane of touching spheres around them (method (a)) and a top platen free to
// tilt about the ram tip. The whole LS-DEM chain: compaction, hydrostatic stage to the cell
// pressure, and a short shear in which the specimen resists (sigma1/sigma3 > 1.5 at 2 %) and
// no grain leaves the membrane. Soft contacts (the platen's control, not the grains' stiffness,
// is under test) make it a few seconds' run; too slow under the address sanitizer, skipped there.
const char* kLevelSetSpecimen = R"([simulation]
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
[[material]]
name = "smooth"
density = 7850
normal_stiffness = 1e3
friction = 0.0
[[material_pair]]
materials = ["grain", "skin"]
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
point = [0, 0, 0.012]
normal = [0, 0, -1]
material = "grain"
[[wall]]
name = "mould"
type = "cylinder"
point = [0, 0, -0.001]
radius = 0.001
length = 0.014
material = "smooth"
[[generate]]
count = 150
material = "grain"
template = "sand"
radius_range = [1.8e-4, 2.2e-4]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.001
height = 0.012
)";

TEST(Triaxial, LevelSetGrainsWithMembraneAndTiltingPlaten) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "minutes under the address sanitizer; the Release run covers it";
#endif
  auto sc = scenario(kLevelSetSpecimen);
  World& w = sc.world;
  const std::size_t grains = w.particles.size();
  ASSERT_EQ(grains, 150u);
  protocols::TriaxialDef def = base_def();
  def.membrane_sphere_radius = 1e-4;  // spheres = 0: touching neighbours
  def.membrane_density = 5000;
  def.membrane_material = 1;
  def.bond_kn = def.bond_ks = 8;       // p x spacing = 2 N/m
  def.compaction_friction = 0.1;
  def.platen_rotation = true;
  def.tolerance = 0.05;
  def.strain_rate = 2;
  def.target_axial_strain = 0.02;
  protocols::TriaxialState st = protocols::start_triaxial(w, def);
  run_until_shear(w, def, st, nullptr);
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Shear) << "isotropic stage never settled";
  const auto m0 = protocols::measure_triaxial(w, def, st);
  // Node contacts make the stresses flicker by several % from step to step: held at rest, their
  // means over 1,000 steps are at the cell pressure.
  const double rate = def.strain_rate;
  def.strain_rate = 0;
  double mean_axial = 0, mean_radial = 0;
  for (int s = 0; s < 1000; ++s) {
    protocols::control_triaxial(w, def, st);
    step(w);
    const auto m = protocols::measure_triaxial(w, def, st);
    mean_axial += m.sigma_axial / 1000;
    mean_radial += m.sigma_radial / 1000;
  }
  def.strain_rate = rate;
  EXPECT_NEAR(mean_axial / def.cell_pressure, 1.0, def.tolerance);
  EXPECT_NEAR(mean_radial / def.cell_pressure, 1.0, def.tolerance);
  const double spacing = 2 * M_PI * (1e-3 + def.membrane_sphere_radius) / double(st.membrane.around);
  EXPECT_NEAR(spacing / (2 * def.membrane_sphere_radius), 1.0, 0.05) << "neighbours touching";
  double peak = 0;
  std::uint64_t shear_steps = 0;
  for (; shear_steps < 40000 && st.stage == protocols::TriaxialStage::Shear; ++shear_steps) {
    protocols::control_triaxial(w, def, st);
    step(w);
    if (shear_steps % 100 == 0) peak = std::max(peak, protocols::measure_triaxial(w, def, st).stress_ratio);
  }
  ASSERT_EQ(st.stage, protocols::TriaxialStage::Done);
  const auto m = protocols::measure_triaxial(w, def, st);
  const double tilt = std::acos(std::clamp(-w.walls[1].normal.z, -1.0, 1.0));
  std::printf("level-set triaxial: %zu membrane spheres, porosity %.3f at the start of shear, mean sigma_a %.4g, "
              "sigma_r %.4g at rest; %llu shear steps, peak sigma1/sigma3 %.3f, eps_v %.4f, tilt %.3g rad\n",
              st.membrane.spheres, m0.porosity, mean_axial, mean_radial, static_cast<unsigned long long>(shear_steps), peak, m.volumetric_strain,
              tilt);
  EXPECT_NEAR(m.axial_strain, def.target_axial_strain, 1e-3);
  EXPECT_GT(peak, 1.5) << "the grains resist shearing";
  EXPECT_LT(tilt, 0.05);
  EXPECT_NEAR(std::hypot(st.pivot.pivot.x, st.pivot.pivot.y), 0.0, 1e-12) << "the ram tip stays on the axis";
  const double r_in = std::sqrt(m.volume / m.height / M_PI);
  for (std::uint32_t id = 0; id < grains; ++id) {  // the grains' ids (the storage may have been re-sorted)
    const Vec3 x = w.particles.pos[w.particles.find(id)];
    EXPECT_LT(std::hypot(x.x, x.y), r_in + def.membrane_sphere_radius) << "grain " << id << " outside the membrane";
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(x.z, w.walls[1].point.z);
  }
}

}  // namespace
}  // namespace grainlab::test
