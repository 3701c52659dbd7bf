// [biaxial]: the 2D biaxial test of the crushable-polygon study. Compression between four
// rigid walls, the flexible boundary of bonded discs along the sides, recompression under it,
// shearing by the platens; the boundary holds the confining stress; the same run across a
// restart; bad tables refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/analyze.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"
#include "helpers.hpp"
#include "run_helpers.hpp"
#include "protocols/biaxial.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

// 60 convex polygons (d* 9-21 mm) in a 0.1 x 0.2 m box, p = 100 kPa, sheared to 3 %.
const char* kBiaxial = R"([simulation]
dimension = 2
duration = 1.0
gravity = [0, 0, 0]
seed = 2
local_damping = 0.1
[output]
history_every = 50
frame_every = 0
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e10
restitution = 0.5
friction = 0.5
[[material]]
name = "membrane"
density = 1000
normal_stiffness_per_radius = 1e10
restitution = 0.5
friction = 0.0
[[wall]]
name = "left"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
material = "rock"
[[wall]]
name = "right"
type = "plane"
point = [0.1, 0, 0]
normal = [-1, 0, 0]
material = "rock"
[[wall]]
name = "bottom"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
material = "rock"
[[wall]]
name = "top"
type = "plane"
point = [0, 0.2, 0]
normal = [0, -1, 0]
material = "rock"
[[generate]]
count = 60
material = "rock"
radius_range = [0.0045, 0.0105]
region = "box"
min = [0, 0, 0]
max = [0.1, 0.2, 0]
polygon = { vertices = [5, 9], angle_noise = 0.3, radial_noise = 0.0, mesh_size = 0.008 }
[biaxial]
confining_pressure = 1e5
platen_speed = 0.05
target_axial_strain = 0.03
max_wall_speed = 0.5
servo_factor = 0.05
settle_steps = 200
membrane_material = "membrane"
membrane_density = 4000
)";


// The scenario (with `sets`) interrupted after `stop` steps and restarted from its last
// checkpoint ends in the state of the run straight through, `straight`.
void expect_restart_ends_the_same(const std::vector<std::string>& sets, std::uint64_t stop, const World& straight,
                                  const char* name) {
  auto sc = scenario(kBiaxial, sets);
  const std::string out = out_dir(name);
  ASSERT_EQ(run(sc, out, stop).status, app::RunStatus::Interrupted);
  const std::string ckpt = last_checkpoint(out);
  Checkpoint c = read_checkpoint(ckpt);
  auto again = app::load_scenario(c.scenario_text, ckpt, {}, &c);
  const app::RunResult r = run(again, out, 0, std::move(c));
  ASSERT_EQ(r.status, app::RunStatus::Completed) << r.message;
  EXPECT_EQ(again.world.step, straight.step);
  EXPECT_EQ(state_hash(again.world), state_hash(straight));
  fs::remove_all(out);
}


TEST(Biaxial, FlexibleBoundaryHoldsTheConfiningStressThroughRecompressionAndShear) {
  auto sc = scenario(kBiaxial);
  const std::string out = out_dir("grainlab_biaxial");
  const app::RunResult r = run(sc, out);
  ASSERT_EQ(r.status, app::RunStatus::Completed) << r.message;
  const World& w = sc.world;
  // The boundary: two chains of discs of a sixth of the smallest grain's diameter (>= 9 mm),
  // bonded neighbour to neighbour, the side walls off, the end discs riding on the platens.
  ASSERT_EQ(w.chains.chains(), 2u);
  EXPECT_EQ(w.bonds.size(), w.chains.size() - 2);
  EXPECT_FALSE(w.walls[0].active);
  EXPECT_FALSE(w.walls[1].active);
  const double r_disc = w.particles.radius[w.chains.slot[0]];
  EXPECT_GE(r_disc, 0.009 / 6 * (1 - 1e-9));
  EXPECT_LE(r_disc, 0.011 / 6);
  EXPECT_TRUE(w.particles.fixed[w.chains.slot[0]] & kFixY);
  // The switched-off side walls touch nothing (the discs behind them included).
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q)
    if (w.wall_contacts.wall[q] < 2) {
      EXPECT_EQ(w.wall_contacts.overlap[q], 0.0) << "wall " << w.wall_contacts.wall[q];
    }
  EXPECT_FALSE(w.particles.fixed[w.chains.slot[1]] & kFixY);
  // The stages in order; while the boundary holds the specimen (recompression's last window
  // and all of shearing) the grains push on it with the confining stress: the mean within 2 %,
  // every row within 5 %.
  const auto rows = read_history(out);
  ASSERT_GT(rows.size(), 20u);
  std::vector<std::string> stages;
  double sum = 0, axial_end = 0;
  int n = 0;
  for (const auto& row : rows) {
    const std::string& s = row.at("stage");
    if (stages.empty() || stages.back() != s) stages.push_back(s);
    if (s == "shear" || s == "done") {
      const double lateral = std::stod(row.at("sigma_lateral"));
      EXPECT_NEAR(lateral, 1e5, 5e3) << "step " << row.at("step");
      sum += lateral;
      ++n;
      axial_end = std::stod(row.at("axial_strain"));
    }
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"compression", "recompression", "shear", "done"}));
  ASSERT_GT(n, 10);
  EXPECT_NEAR(sum / n, 1e5, 2e3);
  EXPECT_NEAR(axial_end, 0.03, 0.002);
  // Shearing loads the specimen: the deviator stress grows from about zero.
  EXPECT_GT(std::stod(rows.back().at("deviator_stress")), 3e4);
  EXPECT_EQ(rows.back().at("grains"), "60");

  // Interrupted in recompression and restarted: the same end state.
  std::uint64_t stop = 0;
  for (const auto& row : rows)
    if (row.at("stage") == "recompression") { stop = std::stoull(row.at("step")) + 20; break; }
  ASSERT_GT(stop, 0u);
  expect_restart_ends_the_same({}, stop, w, "grainlab_biaxial_restart");
  fs::remove_all(out);
}

TEST(Biaxial, GrainsPlacedSmallGrowInPlaceAcrossARestart) {
  // growth_from = 0.6: the polygons are placed at 0.6 of their size and grow to it, the walls
  // held; then compression as before. Interrupted while growing and restarted: the same state.
  const std::vector<std::string> grow = {"biaxial.growth_from=0.6", "biaxial.growth_steps=10000", "biaxial.target_axial_strain=0.005"};
  auto sc = scenario(kBiaxial, grow);
  World& w = sc.world;
  // The grains are meshed at their own size and placed scaled down: the same discs as without
  // growth, at 0.6 of their size.
  const auto full = scenario(kBiaxial);
  ASSERT_EQ(w.particles.size(), full.world.particles.size());
  for (std::size_t k = 0; k < w.clump_shapes.size(); ++k)
    for (std::size_t j = 0; j < w.clump_shapes[k].radius.size(); ++j)
      ASSERT_NEAR(w.clump_shapes[k].radius[j], 0.6 * full.world.clump_shapes[k].radius[j], 1e-12) << k;
  double placed = 0;
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) placed += w.clumps.volume[c];
  const std::string out = out_dir("grainlab_biaxial_growth");
  const app::RunResult r = run(sc, out);
  ASSERT_EQ(r.status, app::RunStatus::Completed) << r.message;
  double grown = 0;
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c) grown += w.clumps.volume[c];
  EXPECT_NEAR(grown / placed, 1 / (0.6 * 0.6), 1e-9);
  for (std::size_t k = 0; k < w.clump_shapes.size(); ++k)
    for (std::size_t j = 0; j < w.clump_shapes[k].radius.size(); ++j)
      ASSERT_NEAR(w.clump_shapes[k].radius[j], full.world.clump_shapes[k].radius[j], 1e-12) << k;
  // The shapes grew with their clumps: each clump's mass is its shape's volume times its density.
  for (std::uint32_t c = 0; c < w.clumps.size(); ++c)
    EXPECT_NEAR(w.clumps.body.mass[c], 2650 * w.clump_shapes[w.clumps.body.shape[c]].volume, 1e-9 * w.clumps.body.mass[c]);
  const auto rows = read_history(out);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front().at("stage"), "growth");
  EXPECT_EQ(rows.back().at("stage"), "done");
  std::uint64_t stop = 0;
  for (const auto& row : rows)
    if (row.at("stage") == "growth") stop = std::stoull(row.at("step"));
  ASSERT_GT(stop, 200u);
  expect_restart_ends_the_same(grow, stop / 2, w, "grainlab_biaxial_growth_restart");
  fs::remove_all(out);
}

TEST(Biaxial, ContactStressJoinsTheBodiesCentroids) {
  // Two dumbbell clumps (discs of 10 mm at +-10 mm) end to end along x, overlapping by 75 um:
  // the branch vector of their one contact joins the bodies' centroids (40 mm apart), not the
  // touching discs' centres (20 mm): tr(sigma) / 2 = F . (X_a - X_b) / (2 A t), F the force on
  // a, summed on its body.
  auto sc = scenario(R"([simulation]
dimension = 2
steps = 1
dt = 1e-6
gravity = [0, 0, 0]
[contact]
normal = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e10
restitution = 0.5
friction = 0.5
[[clump]]
name = "dumbbell"
members = [[-0.01, 0, 0.01], [0.01, 0, 0.01]]
[[particle]]
clump = "dumbbell"
position = [0, 0, 0]
material = "rock"
[[particle]]
clump = "dumbbell"
position = [0.0399, 0.001, 0]
material = "rock"
)");
  World& w = sc.world;
  prepare(w);
  const ParticleStore& b = w.clumps.body;
  ASSERT_EQ(b.size(), 2u);
  ASSERT_GT(norm(b.force[0]), 0);
  const double area = 0.01;
  const double expected = dot(b.force[0], b.pos[0] - b.pos[1]) / (2 * area * w.thickness);
  EXPECT_GT(expected, 0);
  EXPECT_NEAR(protocols::contact_mean_stress(w, area), expected, 1e-9 * expected);
}

TEST(Biaxial, TheBoundaryEnclosesTheWallsBox) {
  // Built on the walls: the area inside the chains (their offset centre loop with the strips
  // at the platens) is the walls' box, and the chains' pressure acts on the whole height.
  auto sc = scenario(kBiaxial);
  World& w = sc.world;
  prepare(w);
  protocols::BiaxialState st = protocols::start_biaxial(w, *sc.biaxial);
  const double box = 0.1 * 0.2;
  EXPECT_NEAR(protocols::measure_biaxial(w, *sc.biaxial, st).area, box, 1e-12);
  protocols::build_flexible_boundary(w, *sc.biaxial, st);
  EXPECT_NEAR(protocols::measure_biaxial(w, *sc.biaxial, st).area, box, 1e-9 * box);
  double right = 0;  // the right chain's pressure force, along -x (inwards)
  for (std::uint32_t k = w.chains.start[0]; k < w.chains.start[1]; ++k) right += w.chains.force[k].x;
  EXPECT_NEAR(-right, 1e5 * 0.2 * w.thickness, 1e-9 * 1e5 * 0.2 * w.thickness);
}

TEST(Biaxial, AnalyzeMeasuresTheStudysQuantitiesOfACrushingRun) {
  // Weak grains (tau_f^0 = 0.2 MPa at 100 kPa) break while shearing to 3 %, frames every 0.5 %
  // with contacts: grainlab analyze's 2D measures agree with the run and obey their bounds.
  auto sc = scenario(std::string(kBiaxial) + "frame_every_strain = 0.005\n[breakage]\nstrength = 2e5\nweibull_modulus = 3\n"
                                               "size_exponent = 1\nreference_diameter = 0.016\n",
                     {"output.contacts=true"});
  const std::string out = out_dir("grainlab_biaxial_analyze");
  ASSERT_EQ(run(sc, out).status, app::RunStatus::Completed);
  const std::uint64_t splits = sc.world.breakage.splits;
  ASSERT_GT(splits, 3u);
  analysis::AnalyzeOptions opt;
  opt.out = out;
  opt.figures = "none";
  opt.quiet = true;
  std::ostringstream log;
  const analysis::AnalyzeSummary sum = analysis::analyze(opt, log);
  EXPECT_GE(sum.increments, 6u);  // the shear frames
  auto table = [&](const char* name) {
    std::ifstream f(fs::path(out) / "analysis" / name);
    EXPECT_TRUE(f.good()) << name;
    std::string line;
    std::getline(f, line);
    std::vector<std::string> names;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
    std::vector<std::map<std::string, double>> rows;
    while (std::getline(f, line)) {
      std::stringstream ls(line);
      std::map<std::string, double> row;
      std::size_t k = 0;
      for (std::string c; std::getline(ls, c, ',') && k < names.size(); ++k) row[names[k]] = c.empty() || !std::isdigit(c.back()) ? NAN : std::stod(c);
      rows.push_back(row);
    }
    return rows;
  };
  // Broken grains per 0.5 %: all the run's splits; the last frame holds 60 + splits grains.
  const auto bins = table("breakage_bins.csv");
  ASSERT_FALSE(bins.empty());
  EXPECT_EQ(bins.back().at("cumulative"), double(splits));
  const auto fractal = table("fractal.csv");
  ASSERT_EQ(fractal.size(), sum.increments);
  EXPECT_EQ(fractal.back().at("grains"), 60.0 + double(splits));
  EXPECT_EQ(fractal.front().at("fragments"), 0.0);
  EXPECT_GT(fractal.back().at("fragments"), 0.0);
  // Crushing makes fines: the mass slope falls (the study's D: 2.903 -> 2.645-2.715).
  EXPECT_LT(fractal.back().at("psd_mass_slope"), fractal.front().at("psd_mass_slope"));
  // Coulomb: |f_t| <= mu f_n at every contact, so every mean is within [0, 1].
  for (const auto& r : table("mobilisation.csv")) {
    EXPECT_GE(r.at("im_all"), 0.0);
    EXPECT_LE(r.at("im_all"), 1.0 + 1e-9);
    EXPECT_EQ(r.at("friction"), 0.5);
  }
  for (const auto& r : table("chains.csv")) {
    EXPECT_GT(r.at("strong"), 0.0);
    EXPECT_LT(r.at("strong"), r.at("contacts"));
    EXPECT_NEAR(r.at("threshold"), r.at("f_mean") + 0.2 * (r.at("f_max") - r.at("f_mean")), 1e-6 * r.at("f_max"));
  }
  // The maps: porosities of a packing, and no more fragments than there are.
  const auto maps = table(("maps_" + std::to_string(sc.world.step) + ".csv").c_str());
  double fragments = 0;
  std::size_t porous = 0;
  for (const auto& r : maps) {
    if (std::isfinite(r.at("porosity"))) {
      EXPECT_GT(r.at("porosity"), 0.0);
      EXPECT_LT(r.at("porosity"), 0.6);
      ++porous;
    }
    if (r.at("inside") == 1) fragments += r.at("fragments");
  }
  EXPECT_GT(porous, 0u);
  EXPECT_LE(fragments, fractal.back().at("fragments"));
  EXPECT_EQ(table("speeds.csv").size(), sum.increments);
  // The fits over a given sieve range.
  opt.sieves = {0.011, 0.021};
  analysis::analyze(opt, log);
  for (const auto& r : table("fractal.csv")) {
    EXPECT_EQ(r.at("d_lo"), 0.011);
    EXPECT_EQ(r.at("d_hi"), 0.021);
  }
  opt.sieves = {0.02, 0.01};
  EXPECT_THROW(analysis::analyze(opt, log), InputError);
  opt.sieves.clear();
  // 3D options are refused on a 2D run.
  opt.frames = {1, 2};
  EXPECT_THROW(analysis::analyze(opt, log), InputError);
  fs::remove_all(out);
}

TEST(Biaxial, AMemberRestartedFromAPreparedSpecimenFramesItsStart) {
  // prepare_only ends where shearing begins; a member restarting from that checkpoint shears
  // and writes its first frame at its start (strain 0), then one at each 1 %.
  auto sc = scenario(kBiaxial, {"biaxial.prepare_only=true", "biaxial.frame_every_strain=0.01"});
  const std::string out = out_dir("grainlab_biaxial_prepared");
  ASSERT_EQ(run(sc, out).status, app::RunStatus::Completed);
  const std::uint64_t prepared = sc.world.step;
  EXPECT_EQ(read_history(out).back().at("stage"), "shear");
  const std::string ckpt = last_checkpoint(out);
  Checkpoint c = read_checkpoint(ckpt);
  auto member = app::load_scenario(c.scenario_text, ckpt, {"biaxial.prepare_only=false"}, &c);
  const std::string mout = out_dir("grainlab_biaxial_member");
  ASSERT_EQ(run(member, mout, 0, std::move(c)).status, app::RunStatus::Completed);
  std::vector<std::uint64_t> frames;
  for (const auto& e : fs::directory_iterator(fs::path(mout) / "frames")) {
    const std::string f = e.path().filename().string();
    if (f.rfind("particles_", 0) == 0) frames.push_back(std::stoull(f.substr(10)));
  }
  std::sort(frames.begin(), frames.end());
  ASSERT_GE(frames.size(), 4u);  // 0, 1, 2, 3 % (and the last)
  EXPECT_EQ(frames.front(), prepared + 1);
  fs::remove_all(out);
  fs::remove_all(mout);
}

TEST(Biaxial, CompactionFrictionPacksDenserAndGivesTheGrainsTheirOwnBack) {
  // Frictionless grains pack denser than grains of friction 0.5; the friction is back to 0.5
  // once the flexible boundary is built (the materials and the contacts' pair table).
  auto porosity_at_boundary = [&](const std::vector<std::string>& sets, const char* name) {
    std::vector<std::string> all = sets;
    all.push_back("biaxial.prepare_only=true");
    auto sc = scenario(kBiaxial, all);
    const std::string out = out_dir(name);
    EXPECT_EQ(run(sc, out).status, app::RunStatus::Completed);
    EXPECT_EQ(sc.world.materials[0].friction, 0.5);
    EXPECT_EQ(sc.world.pair_table(0, 0).friction, 0.5);
    double phi = -1;
    for (const auto& row : read_history(out))
      if (row.at("stage") == "compression") phi = std::stod(row.at("porosity"));  // (the walls' box: the last compression row)
    fs::remove_all(out);
    return phi;
  };
  const double own = porosity_at_boundary({}, "grainlab_biaxial_own_friction");
  const double dense = porosity_at_boundary({"biaxial.compaction_friction=0"}, "grainlab_biaxial_compaction_friction");
  EXPECT_GT(own, 0.1);
  EXPECT_LT(dense, own - 0.01) << "frictionless packing " << dense << ", own friction " << own;
}

TEST(Biaxial, BadTablesAreRefused) {
  auto says = [](const std::vector<std::string>& sets, const std::string& text, const char* what) {
    try {
      scenario(text, sets);
      ADD_FAILURE() << "accepted: " << (sets.empty() ? text.substr(0, 40) : sets.front());
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(scenario(kBiaxial));
  says({"biaxial.confining_pressure=-1"}, kBiaxial, "confining_pressure");
  says({"biaxial.membrane_material=\"clay\""}, kBiaxial, "unknown material");
  says({"biaxial.left_wall=\"west\""}, kBiaxial, "no [[wall]] named \"west\"");
  says({"biaxial.left_wall=\"right\""}, kBiaxial, "normal [1, 0, 0]");
  says({"wall.3.normal=[0,1,0]"}, kBiaxial, "top_platen");
  says({"biaxial.target_axial_strain=2"}, kBiaxial, "target_axial_strain");
  says({"biaxial.platen_sped=1"}, kBiaxial, "platen_sped");
  says({"settle.unbalanced_force=0.01"}, kBiaxial, "settles its specimen itself");
  says({"biaxial.growth_from=0"}, kBiaxial, "growth_from");
  // Growth scales every body: bodies placed at their own size are refused with it.
  says({"biaxial.growth_from=0.6"}, std::string(kBiaxial) + "[[particle]]\nposition = [0.05, 0.1, 0]\nradius = 0.005\nmaterial = \"rock\"\n",
       "no [[particle]] or [[load]] bodies");
  // Boundary discs too light for the run's time step: refused before the run, with the fix.
  auto light = scenario(kBiaxial, {"biaxial.membrane_density=10"});
  try {
    run(light, out_dir("grainlab_biaxial_light"));
    ADD_FAILURE() << "a boundary too light for dt was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("raise biaxial.membrane_density to at least"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grainlab::test
