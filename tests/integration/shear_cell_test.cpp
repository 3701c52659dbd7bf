// The torsional vane shear cell ([shear_cell], protocols/shear_cell.hpp): the walls it builds,
// an empty cell turning without torque, a bead carried along by a vane, the normal-load servo
// on a rigid block, and the table's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <sstream>

#include "helpers.hpp"
#include "run_helpers.hpp"
#include "analysis/analyze.hpp"
#include "protocols/shear_cell.hpp"

namespace grainlab::test {
namespace {

using protocols::ShearCellStage;
constexpr double kPi = std::numbers::pi;

// The study's cell at a tenth of its height: R = 0.89 mm, gap 0.1 mm, six vanes 0.1 mm high,
// 50 um thick; stiff beads (E = 15 MPa) so that the tests run at a coarse step.
std::string cell(const std::string& particles, const std::string& extra = "") {
  return fmt::format(R"([simulation]
dt = 2e-7
steps = 1
gravity = [0, 0, 0]
[contact]
normal = "hertz"
damping = "viscoelastic"
tangential = "linear"
[[material]]
name = "bead"
density = 2230
youngs_modulus = 15e6
poisson_ratio = 0.25
tangential_stiffness = 3
friction = 0.5
[[material]]
name = "wall"
density = 2230
youngs_modulus = 15e6
poisson_ratio = 0.25
tangential_stiffness = 3
friction = 0.5
[shear_cell]
radius = 0.89e-3
gap = 0.1e-3
vane_height = 0.1e-3
vane_thickness = 0.05e-3
upper_face = 0.6e-3
material = "wall"
normal_stress = 500
angular_velocity = 10
target_angle = 30
{}
{})",
                     extra, particles);
}

// One step as the run loop takes it: control, the step, the measures after it.
void cell_step(World& w, const protocols::ShearCellDef& d, protocols::ShearCellState& st) {
  protocols::control_shear_cell(w, d, st);
  step(w);
  protocols::after_shear_cell_step(w, d, st);
}

// A state already shearing at omega [rad/s] (the tests below drive the stages themselves).
protocols::ShearCellState shearing(double omega) {
  protocols::ShearCellState st;
  st.stage = ShearCellStage::Shear;
  st.omega = omega;
  return st;
}

const char* kOneBead = R"([[particle]]
material = "bead"
radius = 15e-6
position = [0, 0, 0.3e-3]
)";

TEST(ShearCell, BuildsTheCylinderAndTwoVanePistons) {
  auto sc = scenario(cell(kOneBead));
  const World& w = sc.world;
  ASSERT_TRUE(sc.shear_cell.has_value());
  const protocols::ShearCellDef& d = *sc.shear_cell;
  ASSERT_EQ(w.walls.size(), 3u);
  EXPECT_EQ(w.walls[d.cylinder].name, "cylinder");
  EXPECT_EQ(w.walls[d.cylinder].kind, WallKind::Cylinder);
  EXPECT_DOUBLE_EQ(w.walls[d.cylinder].radius, 0.89e-3);
  EXPECT_EQ(w.walls[d.lower].kind, WallKind::Mesh);
  EXPECT_EQ(w.walls[d.upper].name, "upper_piston");
  EXPECT_DOUBLE_EQ(d.piston_radius, 0.79e-3);
  // The upper piston's vanes point down from its face, the lower's up from its own.
  const shapes::TriangleMesh& up = w.meshes[w.walls[d.upper].mesh].mesh;
  const shapes::TriangleMesh& lo = w.meshes[w.walls[d.lower].mesh].mesh;
  EXPECT_NEAR(up.lo.z, -0.1e-3, 1e-15);
  EXPECT_NEAR(lo.hi.z, 0.1e-3, 1e-15);
  EXPECT_FALSE(shapes::closed_mesh_problem(up).has_value());
}

TEST(ShearCell, EmptyCellTurnsWithoutTorque) {
  // One bead floating on the axis between the vanes (a scenario needs a particle) touches
  // nothing: the turning vanes meet nothing (walls do not touch walls), and the upper piston's
  // vertices turn rigidly about the axis by omega t.
  auto sc = scenario(cell(kOneBead));
  World& w = sc.world;
  prepare(w);
  const protocols::ShearCellDef& d = *sc.shear_cell;
  protocols::ShearCellState st = shearing(10);
  const Vec3 v0 = w.meshes[w.walls[d.upper].mesh].mesh.vertices[0];
  for (int s = 0; s < 5000; ++s) {
    cell_step(w, d, st);
    for (std::uint32_t k : {d.cylinder, d.lower, d.upper}) ASSERT_EQ(norm(w.walls[k].torque), 0.0);
  }
  const double turn = 10 * w.time;  // (5000 x 2e-7 s: 0.01 rad)
  const Vec3 v = rotate(w.walls[d.upper].orientation, v0);
  EXPECT_NEAR(std::atan2(v.y, v.x) - std::atan2(v0.y, v0.x), turn, 1e-9);
  EXPECT_NEAR(protocols::measure_shear_cell(w, d, st).angle, turn * 180 / kPi, 1e-9);
  EXPECT_EQ(w.walls[d.lower].angular_velocity.z, 0.0);
}

TEST(ShearCell, ABeadAgainstAVaneMovesWithIt) {
  // The cell upside down (gravity +z): a bead rests on the upper piston's face between two of
  // its vanes, touching the leading side of the vane along +x (the cell turns counter-clockwise
  // about +z). The vane pushes it round, the face carries it: it keeps the vane's pace.
  // Overdamped contacts (c_v = 20, restitution ~0) with the study's rolling resistance: with
  // the default damping the vane's first push throws the bead ahead at 1.6 times its speed,
  // and without rolling resistance it rolls on across the face, ahead and outwards. (A bead
  // at the rim, jammed against the cylinder, rolls along it ~10 % ahead.)
  const double r = 15e-6, rho = 0.5e-3, y = 25e-6 + r + 1e-8;
  auto sc = scenario(cell(fmt::format("[[particle]]\nmaterial = \"bead\"\nradius = {}\nposition = [{}, {}, {}]\n", r,
                                      std::sqrt(rho * rho - y * y), y, 0.6e-3 - r - 1e-8)),
                     {"simulation.gravity=[0, 0, 9.81]", "contact.viscous_damping=20", "contact.rolling=\"sds\"",
                      "contact.rolling_limit=\"contact_size\""});
  World& w = sc.world;
  prepare(w);
  const protocols::ShearCellDef& d = *sc.shear_cell;
  protocols::ShearCellState st = shearing(10);
  auto azimuth = [&] { return std::atan2(w.particles.pos[0].y, w.particles.pos[0].x); };
  auto turn_to = [&](double degrees) {
    while (10 * w.time < degrees * kPi / 180) {
      cell_step(w, d, st);
    }
  };
  turn_to(2);  // (engaged)
  const double start = azimuth(), t0 = w.time;
  turn_to(20);
  const double turned = azimuth() - start, vane = 10 * (w.time - t0);
  EXPECT_NEAR(turned, vane, 0.02 * vane);
  EXPECT_NEAR(std::hypot(w.particles.pos[0].x, w.particles.pos[0].y), rho, 0.05 * rho);
  EXPECT_GT(std::fabs(w.walls[d.upper].torque.z), 0.0);
}

TEST(ShearCell, ServoHoldsTheNormalLoadOnARigidBlock) {
  // A stiff sphere on the axis between the two stars of blades: the lower piston closes on
  // it until the push is sigma pi R^2, and holds it there while the cell turns.
  const std::string block = "[[particle]]\nmaterial = \"bead\"\nradius = 0.19e-3\nposition = [0, 0, 0.3e-3]\n";
  auto sc = scenario(cell(block, "settle_steps = 200\nmax_piston_speed = 0.05"));
  World& w = sc.world;
  prepare(w);
  const protocols::ShearCellDef& d = *sc.shear_cell;
  protocols::ShearCellState st = protocols::start_shear_cell(w, d);
  ASSERT_EQ(st.stage, ShearCellStage::Compress);
  const double target = 500 * kPi * 0.89e-3 * 0.89e-3;
  std::uint64_t s = 0;
  for (; s < 200000 && st.stage == ShearCellStage::Compress; ++s) {
    cell_step(w, d, st);
  }
  ASSERT_EQ(st.stage, ShearCellStage::Shear) << "not compressed after " << s << " steps";
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    cell_step(w, d, st);
    worst = std::max(worst, std::fabs(st.lower_load.force / target - 1));
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(protocols::measure_shear_cell(w, d, st).angle, 0.0);
}

TEST(ShearCell, RunsThroughItsStagesAndRestartsInTheSameBits) {
  // The rigid block through the run loop: compress, shear to 2 degrees, done; interrupted in
  // the shear stage and restarted from its checkpoint, it ends in the same state.
  const std::string block = "[[particle]]\nmaterial = \"bead\"\nradius = 0.19e-3\nposition = [0, 0, 0.3e-3]\n";
  const std::vector<std::string> sets = {"simulation.steps=200000", "output.checkpoint_every=1000", "output.frame_every=0",
                                         "shear_cell.target_angle=2", "shear_cell.frame_every_angle=0"};
  const std::string text = cell(block, "settle_steps = 200\nmax_piston_speed = 0.05");
  auto straight = scenario(text, sets);
  const std::string out = out_dir("grainlab_shear_cell");
  ASSERT_EQ(run(straight, out).status, app::RunStatus::Completed);
  const auto rows = read_history(out);
  EXPECT_EQ(rows.front().at("stage"), "compress");
  EXPECT_EQ(rows.back().at("stage"), "done");
  EXPECT_NEAR(std::stod(rows.back().at("shear_angle")), 2.0, 1e-6);
  EXPECT_NEAR(std::stod(rows.back().at("normal_stress")), 500, 10);
  const std::uint64_t shear_begins = first_step_of_stage(rows, "shear");
  ASSERT_GT(shear_begins, 0u);
  const std::string out2 = out_dir("grainlab_shear_cell_restart");
  const auto again = interrupted_and_restarted(text, sets, shear_begins + 2500, out2);
  EXPECT_EQ(again.world.step, straight.world.step);
  EXPECT_EQ(state_hash(again.world), state_hash(straight.world));
  std::filesystem::remove_all(out);
  std::filesystem::remove_all(out2);
}

TEST(ShearCell, AnalyzeMeasuresTheFramesFromTheShearOn) {
  // 300 beads compressed to 500 Pa and sheared to 3 degrees, a frame at each degree: `grainlab
  // analyze` of the run finds the shear frames (angles 0-3 from history.csv, the duplicate last
  // step left out), R and the vanes from run.json, and writes its tables.
  const std::string beads = R"([[generate]]
count = 300
material = "bead"
radius_range = [12e-6, 18e-6]
region = "cylinder"
base_center = [0, 0, 0.11e-3]
cylinder_radius = 0.77e-3
height = 0.37e-3
)";
  auto sc = scenario(cell(beads, "settle_steps = 200\nmax_piston_speed = 0.05"),
                     {"simulation.steps=400000", "output.frame_every=0", "shear_cell.target_angle=3",
                      "shear_cell.frame_every_angle=1", "shear_cell.angular_velocity=20"});
  const std::string out = out_dir("grainlab_shear_cell_analyze");
  ASSERT_EQ(run(sc, out).status, app::RunStatus::Completed);
  analysis::AnalyzeOptions opt;
  opt.out = out;
  opt.figures = "none";
  opt.quiet = true;
  std::ostringstream log;
  const auto sum = analysis::analyze(opt, log);
  EXPECT_EQ(sum.increments, 3u);
  std::ifstream sf(out + "/analysis/solid_fraction.csv");
  std::string line;
  std::vector<double> angles;
  std::getline(sf, line);
  while (std::getline(sf, line)) angles.push_back(std::stod(line.substr(line.find(',') + 1)));
  ASSERT_EQ(angles.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(angles[k], k, 0.01);
  for (const char* f : {"profiles_axial.csv", "profiles_radial.csv", "band.csv"})
    EXPECT_TRUE(std::filesystem::exists(out + "/analysis/" + f)) << f;
  std::filesystem::remove_all(out);
}

TEST(ShearCell, TableErrors) {
  expect_error(replace(cell(kOneBead), "gap = 0.1e-3", "gap = 1e-3"), {"shear_cell.gap", "smaller than radius"});
  expect_error(replace(cell(kOneBead), "angular_velocity = 10", "quasi_static_number = 1e-4\nangular_velocity = 10"),
                        {"shear_cell.angular_velocity", "one of them"});
  expect_error(replace(cell(kOneBead), "upper_face = 0.6e-3", "upper_face = 0.15e-3"),
                        {"shear_cell.upper_face", "two vane heights"});
  expect_error(replace(cell(kOneBead), "vane_thickness = 0.05e-3", "vane_thickness = 0.7e-3"),
                        {"shear_cell.vane_thickness", "thinner or fewer"});
  expect_error(cell(kOneBead) + "[[wall]]\nname = \"cylinder\"\ntype = \"plane\"\nnormal = [0, 0, 1]\nmaterial = \"wall\"\n",
                        {"builds a wall \"cylinder\""});
}

}  // namespace
}  // namespace grainlab::test
