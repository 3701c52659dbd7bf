// Test helpers: worlds from inline TOML, stepping, state hashes.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>

#include "imaging/label_volume.hpp"
#include "io/scenario.hpp"
#include "sim/step.hpp"

namespace grainlab::test {

inline io::Scenario scenario(const std::string& toml, const std::vector<std::string>& sets = {}) {
  return io::load_scenario(toml, "test.toml", sets);
}

// FNV-1a over the bytes of positions, velocities, orientations and spins: equal hashes mean
// bitwise-identical states.
inline std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) { h ^= c[i]; h *= 1099511628211ULL; }
  };
  const ParticleStore& ps = w.particles;
  mix(ps.pos.data(), ps.pos.size() * sizeof(Vec3));
  mix(ps.vel.data(), ps.vel.size() * sizeof(Vec3));
  mix(ps.ori.data(), ps.ori.size() * sizeof(Quat));
  mix(ps.omega.data(), ps.omega.size() * sizeof(Vec3));
  const ParticleStore& cb = w.clumps.body;
  mix(cb.pos.data(), cb.pos.size() * sizeof(Vec3));
  mix(cb.vel.data(), cb.vel.size() * sizeof(Vec3));
  mix(cb.ori.data(), cb.ori.size() * sizeof(Quat));
  mix(cb.omega.data(), cb.omega.size() * sizeof(Vec3));
  return h;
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
