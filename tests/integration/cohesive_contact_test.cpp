// The micro-shear-tester study's contact law (eq. 5: viscoelastic Hertz + DMT cohesion) on one
// bead against a wall: the pull-off force under a slowly growing pull, and the sticking
// velocity against an independent integration of the same one-dimensional equation.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <functional>

#include "helpers.hpp"

namespace grainlab::test {
namespace {

// Borosilicate beads of the study: x50 = 30 um, E = 15 GPa; gamma_s such that two median
// beads (R* = 7.5 um) pull off at F_c = 82 nN (F_c = 4 pi gamma_s R*): a bead on a wall of
// the same material (R* = 15 um) pulls off at 164 nN.
constexpr double kR = 15e-6, kRho = 2230, kE = 15e9, kNu = 0.25;
const double kGammaS = 82e-9 / (4 * M_PI * 7.5e-6);

std::string bead_on_wall(double z, double vz, const std::string& sim, const std::string& contact = "cohesion = \"dmt\"") {
  return fmt::format(R"([simulation]
{}
[contact]
normal = "hertz"
damping = "viscoelastic"
tangential = "linear"
{}
[[material]]
name = "bead"
density = {}
youngs_modulus = {}
poisson_ratio = {}
tangential_stiffness = 300
friction = 0.58
surface_energy = {}
[[particle]]
material = "bead"
radius = {}
position = [0, 0, {}]
velocity = [0, 0, {}]
[[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "bead"
)",
                     sim, contact, kRho, kE, kNu, kGammaS, kR, z, vz);
}

double bead_mass() { return kRho * 4.0 / 3.0 * M_PI * kR * kR * kR; }
double e_star() { return kE / (2 * (1 - kNu * kNu)); }
double pull_off() { return 4 * M_PI * kGammaS * kR; }

TEST(CohesiveContact, PullOffForceUnderASlowlyGrowingPull) {
  // The pull m g grows linearly from 0 over 6e-4 s (~500 periods of the bead on its contact);
  // the bead leaves the wall when m g exceeds F_c (DMT: no tensile range outside contact).
  auto sc = scenario(bead_on_wall(kR - 2e-10, 0, "dt = 1e-9\nsteps = 1\ngravity = [0, 0, 0]"));
  World& w = sc.world;
  prepare(w);
  const double m = bead_mass(), ramp = 6e-4, g_end = 2 * pull_off() / m;
  for (int s = 0; s < 20000; ++s) step(w);  // settle at the unloaded overlap
  ASSERT_GT(kR - w.particles.pos[0].z, 0.0);
  double f_detach = -1;
  const double t0 = w.time;
  while (w.time - t0 < ramp && f_detach < 0) {
    w.integration.gravity = {0, 0, g_end * (w.time - t0) / ramp};
    step(w);
    if (w.particles.pos[0].z > kR + 1e-9) f_detach = m * w.integration.gravity.z;
  }
  // Never before F_c; a little after it (+0.3 % at this rate), as the contact's stiffness
  // vanishes with its overlap and the end of the ramp is not quasi-static.
  EXPECT_GE(f_detach, 0.999 * pull_off());
  EXPECT_LT(f_detach, 1.01 * pull_off());
}

// The largest speed at which `sticks`, bisected between lo (sticks) and hi (rebounds).
double bisect(const std::function<bool(double)>& sticks, double lo, double hi) {
  for (int i = 0; i < 18; ++i) {
    const double mid = 0.5 * (lo + hi);
    (sticks(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(CohesiveContact, StickingVelocityMatchesTheOneDimensionalEquation) {
  const double m = bead_mass(), es = e_star(), fc = pull_off();
  const double gamma_n = std::sqrt(4.0 / 3.0 * es * m);  // the default viscous_damping sqrt(4/3)
  // m z'' = F(d, z'), d = R - z: the clamped Hertz force and its dashpot, less F_c while touching.
  auto force = [&](double z, double vz) {
    const double d = kR - z;
    if (d <= 0) return 0.0;
    const double f = 4.0 / 3.0 * es * std::sqrt(kR) * std::pow(d, 1.5) - gamma_n * std::sqrt(d) * vz;
    return std::max(f, 0.0) - fc;
  };
  const double period = 1e-6, t_end = 10 * period;  // (a bead that does not leave at its first return stays)
  auto sticks_rk4 = [&](double v) {
    double z = kR, vz = -v, t = 0;
    const double h = 2e-11;
    while (t < t_end) {
      const double k1x = vz, k1v = force(z, vz) / m;
      const double k2x = vz + 0.5 * h * k1v, k2v = force(z + 0.5 * h * k1x, k2x) / m;
      const double k3x = vz + 0.5 * h * k2v, k3v = force(z + 0.5 * h * k2x, k3x) / m;
      const double k4x = vz + h * k3v, k4v = force(z + h * k3x, k4x) / m;
      z += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      vz += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      t += h;
      if (z > kR && vz > 0) return false;
    }
    return true;
  };
  auto sticks_dem = [&](double v) {
    auto sc = scenario(bead_on_wall(kR, -v, "dt = 2e-10\nsteps = 1\ngravity = [0, 0, 0]"));
    World& w = sc.world;
    prepare(w);
    while (w.time < t_end) {
      step(w);
      if (w.particles.pos[0].z > kR && w.particles.vel[0].z > 0) return false;
    }
    return true;
  };
  const double v_ref = bisect(sticks_rk4, 0.0, 0.05);
  const double v_dem = bisect(sticks_dem, 0.0, 0.05);
  EXPECT_GT(v_ref, 1e-4);  // (0.75 mm/s; a bracket that the bisection did not leave)
  EXPECT_LT(v_ref, 0.049);
  EXPECT_NEAR(v_dem, v_ref, 0.01 * v_ref);
  // Without cohesion nothing sticks (the same bead at a tenth of that speed rebounds).
  auto sc = scenario(bead_on_wall(kR, -0.1 * v_ref, "dt = 2e-10\nsteps = 1\ngravity = [0, 0, 0]"));
  sc.world.law.cohesion = contact::cohesion::None{};
  prepare(sc.world);
  bool left = false;
  while (sc.world.time < t_end && !left) {
    step(sc.world);
    left = sc.world.particles.pos[0].z > kR && sc.world.particles.vel[0].z > 0;
  }
  EXPECT_TRUE(left);
}

TEST(ViscoelasticDamping, WeakDampingLosesTheHertzPathEnergy) {
  // To first order in gamma_n, 1 - e = 2 I gamma_n d_max^1.5 / (m v) with I = 0.4 B(0.6, 1.5)
  // (docs/models/damping_viscoelastic.md): restitution falls as v^(1/5). No cohesion here.
  const double c_v = 0.02, m = bead_mass(), es = e_star();
  const double gamma_n = c_v * std::sqrt(es * m), I = 0.4 * std::tgamma(0.6) * std::tgamma(1.5) / std::tgamma(2.1);
  for (double v : {0.1, 1.0}) {
    auto sc = scenario(bead_on_wall(kR, -v, "dt = 1e-10\nsteps = 1\ngravity = [0, 0, 0]", fmt::format("viscous_damping = {}", c_v)));
    World& w = sc.world;
    prepare(w);
    while (!(w.particles.pos[0].z > kR && w.particles.vel[0].z > 0)) step(w);
    const double d_max = std::pow(15.0 * m * v * v / (16.0 * es * std::sqrt(kR)), 0.4);
    const double expected = 2 * I * gamma_n * std::pow(d_max, 1.5) / (m * v);
    const double loss = 1.0 - w.particles.vel[0].z / v;
    EXPECT_NEAR(loss, expected, 0.01 * expected) << "v = " << v;
  }
}

}  // namespace
}  // namespace grainlab::test
