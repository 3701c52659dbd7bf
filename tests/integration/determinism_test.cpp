// Bitwise reproducibility: across thread counts, across neighbour-list rebuild schedules,
// and across a checkpoint / restore.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "core/parallel.hpp"
#include "helpers.hpp"
#include "sim/checkpoint.hpp"

namespace grainlab::test {
namespace {

// A dense, frictional, rolling-resistant pile settling in a box: many persistent contacts.
std::string pile(const char* extra_sim = "") {
  return fmt::format(R"([simulation]
steps = 1
seed = 9
dt = 4e-6
{}
[contact]
normal = "hertz"
rolling = "epsd"
twisting = "sds"
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e7
poisson_ratio = 0.25
restitution = 0.4
friction = 0.5
rolling_friction = 0.1
twisting_friction = 0.1
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[wall]]
type = "cylinder"
radius = 0.0095
length = 0.05
material = "m"
[[generate]]
count = 2500
material = "m"
radius_range = [0.0004, 0.0008]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.0094
height = 0.03
velocity = [0, 0, -1.0]
)", extra_sim);
}

std::uint64_t run_hash(int threads, int steps, const char* extra = "") {
  set_threads(threads);
  auto sc = scenario(pile(extra));
  prepare(sc.world);
  for (int s = 0; s < steps; ++s) step(sc.world);
  std::size_t touching = 0;
  for (double o : sc.world.contacts.overlap) touching += o > 0;
  EXPECT_GT(touching, kMinParallel) << "the test needs a dense packing, dt = " << sc.world.dt;
  EXPECT_GE(sc.world.particles.size(), kMinParallel) << "below this the loops do not run threaded";
  return state_hash(sc.world);
}

TEST(Determinism, IdenticalForAnyThreadCount) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  const int steps = 6000;
  const std::uint64_t h1 = run_hash(1, steps);
  EXPECT_EQ(run_hash(2, steps), h1);
  EXPECT_EQ(run_hash(4, steps), h1);
  set_threads(max_threads());
}

TEST(Determinism, SimdAndScalarPairKernelsGiveTheSameBitsOnAnyThreadCount) {
  // The batched kernel (simd::kWidth contacts a batch) and the one-at-a-time kernel run the
  // same operations (ADR 0004); a rolling- and twisting-resistant pile has every history
  // column, sticking and sliding contacts, new and broken ones.
  const int steps = 3000;  // (dense from about 2500: the pile has landed)
  const std::uint64_t h = run_hash(1, steps, "pair_kernel = \"scalar\"");
  EXPECT_EQ(run_hash(1, steps, "pair_kernel = \"simd\""), h);
  EXPECT_EQ(run_hash(2, steps, "pair_kernel = \"simd\""), h);
  EXPECT_EQ(run_hash(2, steps, "pair_kernel = \"scalar\""), h);
  set_threads(max_threads());
}

TEST(Determinism, DiagnosticsIdenticalForAnyThreadCount) {
  // The history columns (energies, contact counts) are the same bits for any thread count.
  auto sc = scenario(pile());
  prepare(sc.world);
  for (int s = 0; s < 500; ++s) step(sc.world);
  std::vector<double> seen;
  for (int threads : {1, 2, 4}) {
    set_threads(threads);
    const Diagnostics d = diagnose(sc.world);
    seen.insert(seen.end(), {d.kinetic_energy, d.rotational_energy, d.potential_energy, d.max_overlap});
  }
  set_threads(max_threads());
  for (std::size_t k = 4; k < seen.size(); ++k) EXPECT_EQ(seen[k], seen[k % 4]) << k;
}

TEST(Determinism, IndependentOfNeighbourRebuildSchedule) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  // A tiny skin rebuilds almost every step, a large one rarely; the result is the same bits.
  const int steps = 6000;
  EXPECT_EQ(run_hash(2, steps, "skin = 1e-6"), run_hash(2, steps, "skin = 4e-4"));
}

// Under the sanitizer only the round trip of the landed pile (the checkpoint code, contacts
// and springs included), not the straight run to compare the continued one with (the
// Release run does that): half the steps.
TEST(Restart, CheckpointRoundTripIsBitwise) {
  const int n = 3000;  // the pile has landed after 2 n steps
  auto straight = scenario(pile());
  prepare(straight.world);
  if (!kSanitized)
    for (int s = 0; s < 2 * n; ++s) step(straight.world);

  auto first = scenario(pile());
  prepare(first.world);
  for (int s = 0; s < (kSanitized ? 2 * n : n); ++s) step(first.world);
  const std::string path = (std::filesystem::temp_directory_path() / "grainlab_restart_test.ckpt").string();
  write_checkpoint(capture(first.world, first.text, first.name), path);
  const Checkpoint c = read_checkpoint(path);
  auto second = app::load_scenario(c.scenario_text, "restart", {}, &c);
  restore(second.world, c);
  EXPECT_EQ(state_hash(second.world), state_hash(first.world));
  if (!kSanitized) {
    for (int s = 0; s < n; ++s) step(second.world);
    EXPECT_EQ(second.world.step, straight.world.step);
    EXPECT_EQ(state_hash(second.world), state_hash(straight.world));
  }
  // (A restored world has its springs; overlaps come back with its next step.)
  std::size_t touching = 0;
  for (double o : (kSanitized ? first : second).world.contacts.overlap) touching += o > 0;
  EXPECT_GT(touching, 500u);
  std::remove(path.c_str());
}

// Clumps poured into a box: threads and a restart give the same bits, bodies included.
std::string clump_pour() {
  return R"([simulation]
steps = 1
seed = 4
dt = 3e-6
[contact]
normal = "hertz"
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e7
restitution = 0.4
friction = 0.5
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[wall]]
name = "lid"
type = "plane"
point = [0, 0, 0.031]
normal = [0, 0, -1]
velocity = [0, 0, -2.5]
material = "m"
[[wall]]
type = "cylinder"
point = [0.007, 0.007, -0.001]
radius = 0.01
length = 0.033
material = "m"
[[clump]]
name = "dimer"
members = [[-2.5e-4, 0, 0, 5e-4], [2.5e-4, 0, 0, 5e-4]]
[[clump]]
name = "tri"
members = [[0, 0, 0, 4e-4], [4e-4, 0, 0, 3.5e-4], [0, 4e-4, 0, 3.5e-4]]
[[generate]]
count = 1000
material = "m"
clump = ["dimer", "tri"]
region = "box"
min = [0, 0, 0]
max = [0.014, 0.014, 0.03]
)";
}

TEST(Determinism, ClumpsIdenticalForAnyThreadCountAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::size_t most = 0;
  expect_same_bits_on_threads_and_restart(clump_pour(), 1500, "clumps", [&](const World& w, int) {
    EXPECT_GE(w.particles.size(), kMinParallel);
    most = std::max(most, touching(w));
  });
  EXPECT_GT(most, 300u) << "the test needs many contacts";
}

// Spheres thrown against a rotating triangulated drum (and each other): threads and a restart
// give the same bits, mesh slots and their history included.
std::string drum() {
  return R"([simulation]
steps = 1
seed = 5
dt = 2e-6
gravity = [0, -9.81, 0]
[contact]
normal = "hertz"
tangential = "mindlin"
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e7
restitution = 0.4
friction = 0.5
[[wall]]
name = "drum"
type = "mesh"
shape = "cylinder"
radius = 0.012
length = 0.01
segments = [120, 6]
angular_velocity = [0, 0, 6]
material = "m"
[[generate]]
count = 2500
material = "m"
radius_range = [3e-4, 4.5e-4]
region = "cylinder"
base_center = [0, 0, 0.0005]
cylinder_radius = 0.0114
height = 0.009
velocity = [0.3, -1.2, 0]
)";
}

std::uint64_t drum_hash(int steps, const std::string& skin) {
  set_threads(2);
  auto sc = scenario(drum(), {skin});
  prepare(sc.world);
  for (int s = 0; s < steps; ++s) step(sc.world);
  EXPECT_GT(touching(sc.world), 100u);
  return state_hash(sc.world);
}

TEST(Determinism, MeshWallIndependentOfNeighbourRebuildSchedule) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  // A rebuild every step or every ~50: the same slots, histories and bits.
  EXPECT_EQ(drum_hash(3000, "simulation.skin=1e-6"), drum_hash(3000, "simulation.skin=3e-4"));
}

TEST(Determinism, MeshWallIdenticalForAnyThreadCountAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::size_t most = 0;
  expect_same_bits_on_threads_and_restart(drum(), 2000, "drum", [&](const World& w, int) { most = std::max(most, touching(w)); });
  EXPECT_GT(most, 100u) << "the spheres should pile against the drum";
}

}  // namespace
}  // namespace grainlab::test
