// Test helpers: worlds from inline TOML, stepping, state hashes.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "imaging/label_volume.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "app/scenario.hpp"
#include "sim/checkpoint.hpp"
#include "sim/step.hpp"

namespace grainlab::test {

inline app::Scenario scenario(const std::string& toml, const std::vector<std::string>& sets = {}) {
  return app::load_scenario(toml, "test.toml", sets);
}

// Expects load_scenario (as file `name`: relative paths start at its folder) to throw an
// InputError whose message contains every fragment.
inline void expect_error(const std::string& toml, std::initializer_list<const char*> fragments,
                         const std::vector<std::string>& sets = {}, const std::string& name = "case.toml") {
  try {
    app::load_scenario(toml, name, sets);
    ADD_FAILURE() << "no error for:\n" << toml;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

// s with the first `from` replaced by `to` (which must be there).
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

// FNV-1a over the ids and the bytes of positions, velocities, orientations and spins, in id
// order: equal hashes mean bitwise-identical states, whatever the storage order.
inline std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) { h ^= c[i]; h *= 1099511628211ULL; }
  };
  auto store = [&](const ParticleStore& ps) {
    std::vector<std::uint32_t> order = ps.by_id;
    if (order.size() != ps.size()) {  // not indexed (a store filled by hand): its own order
      order.resize(ps.size());
      for (std::uint32_t i = 0; i < ps.size(); ++i) order[i] = i;
    }
    for (const std::uint32_t i : order) {
      mix(&ps.id[i], sizeof(std::uint32_t));
      mix(&ps.pos[i], sizeof(Vec3));
      mix(&ps.vel[i], sizeof(Vec3));
      mix(&ps.ori[i], sizeof(Quat));
      mix(&ps.omega[i], sizeof(Vec3));
    }
  };
  store(w.particles);
  store(w.clumps.body);
  return h;
}

// Bitwise-equality tests run for minutes under the address sanitizer and reach no code that the
// physics tests do not; the Release run covers them.
#if defined(__SANITIZE_ADDRESS__)
#define GRAINLAB_SKIP_UNDER_SANITIZER() GTEST_SKIP() << "bitwise equality: the Release run covers it"
constexpr bool kSanitized = true;
#else
#define GRAINLAB_SKIP_UNDER_SANITIZER() (void)0
constexpr bool kSanitized = false;
#endif

// The scenario run for 2 n steps on 1 thread, on 2 threads, and for n steps, a checkpoint
// written and read back, a restart and n more steps on 2 threads: all three end in the same
// bits. `check` runs on the first run's world after every 100 steps (e.g. that it is dense).
inline void expect_same_bits_on_threads_and_restart(const std::string& text, int n, const std::string& name,
                                                    const std::function<void(const World&, int)>& check = {}) {
  auto run = [&](int threads, bool checked) {
    set_threads(threads);
    auto sc = scenario(text);
    prepare(sc.world);
    for (int s = 0; s < 2 * n; ++s) {
      step(sc.world);
      if (checked && check && s % 100 == 99) check(sc.world, s + 1);
    }
    return state_hash(sc.world);
  };
  const std::uint64_t h1 = run(1, true);
  EXPECT_EQ(run(2, false), h1) << name << ": 2 threads";
  set_threads(2);
  auto first = scenario(text);
  prepare(first.world);
  for (int s = 0; s < n; ++s) step(first.world);
  sync_member_velocities(first.world);  // (as the runner before a checkpoint)
  const std::string path = (std::filesystem::temp_directory_path() / ("grainlab_" + name + "_restart.ckpt")).string();
  write_checkpoint(capture(first.world, first.text, first.name), path);
  const Checkpoint c = read_checkpoint(path);
  auto second = app::load_scenario(c.scenario_text, "restart", {}, &c);
  restore(second.world, c);
  EXPECT_EQ(state_hash(second.world), state_hash(first.world)) << name << ": restored";
  for (int s = 0; s < n; ++s) step(second.world);
  EXPECT_EQ(state_hash(second.world), h1) << name << ": across a restart";
  std::remove(path.c_str());
  set_threads(max_threads());
}

// The number of touching pair and wall contacts.
inline std::size_t touching(const World& w) {
  std::size_t n = 0;
  for (double o : w.contacts.overlap) n += o > 0;
  for (double o : w.wall_contacts.overlap) n += o > 0;
  return n;
}

// Materials used by the Chung & Ooi benchmarks. "rigid" is a wall with E -> infinity.
// Mixing takes the minimum of restitution and friction coefficients, so the rigid
// material's 1 and 1e3 leave the sphere's values in force.
inline const char* kRigidMaterial = R"(
[[material]]
name = "rigid"
density = 1e30
youngs_modulus = 1e30
normal_stiffness = 1e30
poisson_ratio = 0.3
restitution = 1.0
friction = 1e3
rolling_friction = 1e3
twisting_friction = 1e3
)";

// A 40 x 20 x 20 label volume with two grains: a ball of radius 7 voxels about voxel
// (9.5, 9.5, 9.5) and a blob stretched by `stretch` along x about (29.5, 9.5, 9.5).
inline imaging::LabelVolume two_voxel_grains(std::uint32_t ball, std::uint32_t blob, double stretch) {
  imaging::LabelVolume vol;
  vol.n = {40, 20, 20};
  vol.label.assign(40 * 20 * 20, 0);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 40; ++i) {
        if (norm(Vec3{i - 9.5, j - 9.5, k - 9.5}) < 7) vol.label[vol.index(i, j, k)] = ball;
        if (norm(Vec3{(i - 29.5) / stretch, j - 9.5, k - 9.5}) < 6) vol.label[vol.index(i, j, k)] = blob;
      }
  return vol;
}

}  // namespace grainlab::test
