// Running until settled ([settle], protocols/settle): the unbalanced-force ratio against a
// sphere resting on a plane (0 at the static overlap, 1 at half of it), a poured packing that
// stops itself once the ratio (or the kinetic energy) is below the threshold, the same end
// across an interruption, the table's errors; and the progress line's ETA from the recent rate.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "app/runner.hpp"
#include "core/error.hpp"
#include "helpers.hpp"
#include "run_helpers.hpp"
#include "sim/step.hpp"
#include "sim/topology.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

TEST(Settle, UnbalancedForceOfASphereOnAPlane) {
  // Linear law k = 1e4 N/m, m g = 2500 x 4/3 pi (1 mm)^3 x 9.81: at the static overlap m g / k
  // the contact balances gravity (ratio 0); at half that overlap the net force is m g / 2 and
  // the contact force m g / 2 (ratio 1); apart, no contact: infinite.
  auto sc = scenario(R"([simulation]
steps = 1
dt = 1e-6
gravity = [0, 0, -9.81]
[contact]
normal = "linear"
damping = "none"
tangential = "none"
[[material]]
name = "m"
density = 2500
normal_stiffness = 1e4
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[particle]]
material = "m"
radius = 1e-3
position = [0, 0, 0.0009]
)");
  World& w = sc.world;
  const double mg = w.particles.mass[0] * 9.81, k = 1e4;
  w.particles.pos[0].z = 1e-3 - mg / k;
  prepare(w);
  EXPECT_LT(unbalanced_force(w), 1e-9);
  w.particles.pos[0].z = 1e-3 - 0.5 * mg / k;
  prepare(w);
  EXPECT_NEAR(unbalanced_force(w), 1.0, 1e-9);
  w.particles.pos[0].z = 2e-3;
  prepare(w);
  EXPECT_TRUE(std::isinf(unbalanced_force(w)));
}

const char* kPour = R"([simulation]
duration = 0.5
gravity = [0, 0, -9.81]
seed = 3
[output]
history_every = 1000
frame_every = 0
checkpoint_every = 20000
[[material]]
name = "glass"
density = 2500
youngs_modulus = 5e7
restitution = 0.3
friction = 0.5
[[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "glass"
[[wall]]
name = "tube"
type = "cylinder"
radius = 0.006
length = 0.03
material = "glass"
[[generate]]
count = 150
material = "glass"
radius_range = [0.0008, 0.0012]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.0058
height = 0.02
[settle]
unbalanced_force = 0.01
check_every = 200
)";


TEST(Settle, PouredPackingStopsWhenTheUnbalancedForceIsBelowTheThreshold) {
  auto sc = scenario(kPour);
  const std::string out = out_dir("grainlab_settle_pour");
  const app::RunResult r = run(sc, out);
  const World& w = sc.world;
  ASSERT_EQ(r.status, app::RunStatus::Completed) << r.message;
  EXPECT_LT(w.step, sc.total_steps);  // ended by the criterion, not the step limit
  EXPECT_EQ(w.step % 200, 0u);
  EXPECT_EQ(r.message.rfind("settled at step " + std::to_string(w.step), 0), 0u) << r.message;
  EXPECT_LT(unbalanced_force(w), 0.01);
  // The grains are down: the highest centre below the height a loose column of 150 needs.
  double top = 0;
  for (const Vec3& x : w.particles.pos) top = std::max(top, x.z);
  EXPECT_LT(top, 0.012);
  // history.csv: the unbalanced_force column, its last row the settled state.
  std::ifstream h(fs::path(out) / "history.csv");
  std::string header, line, last;
  std::getline(h, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "unbalanced_force");
  while (std::getline(h, line)) last = line;
  EXPECT_EQ(last.substr(0, last.find(',')), std::to_string(w.step));
  EXPECT_LT(std::stod(last.substr(last.rfind(',') + 1)), 0.01);

  // Interrupted halfway and restarted: the same end step and state.
  auto sc2 = scenario(kPour);
  const std::string out2 = out_dir("grainlab_settle_restart");
  ASSERT_EQ(run(sc2, out2, w.step / 2).status, app::RunStatus::Interrupted);
  std::string ckpt;
  for (const auto& e : fs::directory_iterator(fs::path(out2) / "checkpoints"))
    if (e.path().extension() == ".ckpt" && e.path().string() > ckpt) ckpt = e.path().string();
  Checkpoint c = read_checkpoint(ckpt);
  auto sc3 = app::load_scenario(c.scenario_text, ckpt, {}, &c);
  const app::RunResult r3 = run(sc3, out2, 0, std::move(c));
  ASSERT_EQ(r3.status, app::RunStatus::Completed) << r3.message;
  EXPECT_EQ(sc3.world.step, w.step);
  EXPECT_EQ(state_hash(sc3.world), state_hash(w));
  fs::remove_all(out);
  fs::remove_all(out2);
}

TEST(Settle, KineticEnergyCriterionAndTheTablesErrors) {
  auto sc = scenario(kPour, {"settle.unbalanced_force=0", "settle.kinetic_energy=1e-9"});
  const std::string out = out_dir("grainlab_settle_energy");
  ASSERT_EQ(run(sc, out).status, app::RunStatus::Completed);
  EXPECT_LT(sc.world.step, sc.total_steps);
  const Diagnostics d = diagnose(sc.world);
  EXPECT_LT(d.kinetic_energy + d.rotational_energy, 1e-9);
  fs::remove_all(out);

  try {
    scenario(kPour, {"settle.unbalanced_force=0"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'settle.unbalanced_force': give unbalanced_force [-] or kinetic_energy [J] (or "
                                         "both), > 0"),
              std::string::npos)
        << e.what();
  }
  // The step limit before any check: the warning says so, and how to go on.
  auto early = scenario(kPour, {"simulation.duration=0.001", "settle.min_steps=100000000"});
  const std::string out_early = out_dir("grainlab_settle_early");
  testing::internal::CaptureStderr();
  ASSERT_EQ(run(early, out_early).status, app::RunStatus::Completed);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning: not settled within the step limit: no check was made (settle.min_steps = 100000000, "
                     "check_every = 200) (targets: unbalanced_force < 0.01); raise simulation.duration or steps, or "
                     "continue with --restart CKPT --set simulation.duration=<longer>"),
            std::string::npos)
      << err;
  fs::remove_all(out_early);
  EXPECT_THROW(scenario(kPour, {"settle.check_every=0"}), InputError);
  EXPECT_THROW(scenario(kPour, {"settle.unbalanced=0.1"}), InputError);  // unknown key
}

TEST(Settle, UnbalancedForceIndependentOfTheStorageOrder) {
  // The ratio sums in id and key order: storage shuffled, the same bits.
  auto sc = scenario(kPour);
  World& w = sc.world;
  prepare(w);
  for (int s = 0; s < 12000; ++s) step(w);
  evaluate_forces_at_rest(w);  // forces of the current state, as after the re-sort below
  const double u = unbalanced_force(w);
  std::size_t touching = 0;
  for (double o : w.contacts.overlap) touching += o > 0;
  ASSERT_GT(touching, 100u);  // a sum long enough for its order to show in the bits
  std::vector<std::uint32_t> order(w.particles.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937 rng(7);
  std::shuffle(order.begin(), order.end(), rng);
  reorder_storage(w, order);
  evaluate_forces_at_rest(w);  // (the rebuilt lists hold no forces yet)
  EXPECT_EQ(unbalanced_force(w), u);
}

TEST(Settle, EtaFollowsTheRecentRate) {
  // Half done in 10 s, then a tenth as fast: at 40 s the last quarter of the elapsed time
  // (10 s) gained 0.05, so 0.35 is 70 s away (the average since the start would say 21.5 s).
  app::EtaClock c;
  EXPECT_LT(c.eta(), 0);
  c.add(0, 0);
  c.add(10, 0.5);
  EXPECT_NEAR(c.eta(), 10, 1e-12);
  for (double t : {20.0, 30.0, 40.0}) c.add(t, 0.5 + 0.005 * (t - 10));
  EXPECT_NEAR(c.eta(), 70, 1e-9);
  // No progress in the window: unknown.
  c.add(400, 0.65);
  c.add(500, 0.65);
  EXPECT_LT(c.eta(), 0);
  c.add(501, 1.0);
  EXPECT_EQ(c.eta(), 0);
}

}  // namespace
}  // namespace grainlab::test
