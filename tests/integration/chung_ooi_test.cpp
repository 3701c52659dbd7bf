// Chung & Ooi (2011) particle-impact benchmarks, tests 1-8, against the closed forms in
// ../shared/reference/verification.md section 1 (and the digitised stick branch of test 4).
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>

#include "helpers.hpp"

namespace grainlab::test {
namespace {

// The pair tests run on both sphere kernels (batched and one at a time: the same bits, ADR 0004).
constexpr contact::PairKernel kPairKernels[] = {contact::PairKernel::Simd, contact::PairKernel::Scalar};
const char* kernel_name(contact::PairKernel k) { return k == contact::PairKernel::Simd ? " (simd)" : " (scalar)"; }

struct Impact {
  double max_overlap = 0, max_force = 0, duration = 0;
};

// Steps until the first contact has come and gone; records the extremes of that contact.
Impact run_impact(World& w, std::uint64_t max_steps = 2'000'000) {
  prepare(w);
  Impact r;
  bool started = false;
  double t_start = 0;
  for (std::uint64_t s = 0; s < max_steps; ++s) {
    step(w);
    double ov = 0, f = 0;
    for (std::size_t q = 0; q < w.contacts.size(); ++q)
      if (w.contacts.overlap[q] > 0) { ov = std::max(ov, w.contacts.overlap[q]); f = std::max(f, norm(w.contacts.force[q])); }
    for (std::size_t q = 0; q < w.wall_contacts.size(); ++q)
      if (w.wall_contacts.overlap[q] > 0) {
        ov = std::max(ov, w.wall_contacts.overlap[q]);
        f = std::max(f, std::fabs(dot(w.wall_contacts.force[q], Vec3{0, 0, 1})));
      }
    if (ov > 0 && !started) { started = true; t_start = w.time - w.dt; }
    if (started) {
      r.max_overlap = std::max(r.max_overlap, ov);
      r.max_force = std::max(r.max_force, f);
      if (ov == 0) { r.duration = w.time - t_start; return r; }
    }
  }
  ADD_FAILURE() << "impact did not end";
  return r;
}

std::string material(const char* name, double E, double nu, double rho, double e, double mu) {
  return fmt::format("[[material]]\nname = \"{}\"\nyoungs_modulus = {}\npoisson_ratio = {}\ndensity = {}\nrestitution = {}\n"
                     "friction = {}\n",
                     name, E, nu, rho, e, mu);
}

// Sphere of radius R at height R + gap above a rigid floor z = 0, given velocity and spin.
std::string sphere_on_floor(const std::string& mat, double R, Vec3 v, Vec3 w, double dt, const char* damping = "restitution") {
  return fmt::format(R"([simulation]
dt = {}
steps = 1
gravity = [0, 0, 0]
[contact]
normal = "hertz"
damping = "{}"
{}{}
[[particle]]
material = "m"
radius = {}
position = [0, 0, {}]
velocity = [{}, {}, {}]
angular_velocity = [{}, {}, {}]
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "rigid"
)",
                     dt, damping, mat, kRigidMaterial, R, R * 1.0001, v.x, v.y, v.z, w.x, w.y, w.z);
}

// Test 1: elastic normal impact of two identical spheres, R = 0.01 m, +-10 m/s.
TEST(ChungOoi, Test1_TwoSpheresElasticHertz) {
  struct Case { const char* name; double E, nu, rho, d_um, f_n, tc_us; };
  for (const Case& c : {Case{"glass", 4.8e10, 0.20, 2800, 274.1, 10697, 40.3},
                        Case{"limestone", 2.0e10, 0.25, 2500, 368.3, 7108, 54.2}})
  for (contact::PairKernel kernel : kPairKernels) {
    auto sc = scenario(fmt::format(R"([simulation]
dt = 2e-8
steps = 1
gravity = [0, 0, 0]
[contact]
normal = "hertz"
damping = "none"
{}
[[particle]]
material = "m"
radius = 0.01
position = [-0.0101, 0, 0]
velocity = [10, 0, 0]
[[particle]]
material = "m"
radius = 0.01
position = [0.0101, 0, 0]
velocity = [-10, 0, 0]
)", material("m", c.E, c.nu, c.rho, 1.0, 0.35)));
    sc.world.pair_options.kernel = kernel;
    const Impact r = run_impact(sc.world);
    EXPECT_NEAR(r.max_overlap * 1e6, c.d_um, 0.005 * c.d_um) << c.name << kernel_name(kernel);
    EXPECT_NEAR(r.max_force, c.f_n, 0.005 * c.f_n) << c.name << kernel_name(kernel);
    EXPECT_NEAR(r.duration * 1e6, c.tc_us, 0.01 * c.tc_us) << c.name << kernel_name(kernel);
    const auto& ps = sc.world.particles;
    EXPECT_NEAR(ps.vel[0].x, -10.0, 1e-4) << c.name << kernel_name(kernel);  // e = 1: velocities swap
    EXPECT_NEAR(ps.vel[1].x, 10.0, 1e-4) << c.name << kernel_name(kernel);
    EXPECT_NEAR(ps.vel[0].x + ps.vel[1].x, 0.0, 1e-12) << "momentum" << kernel_name(kernel);
  }
}

// Test 2: elastic normal impact of a sphere (R = 0.1 m, 0.2 m/s) on a rigid plane.
TEST(ChungOoi, Test2_SphereOnRigidPlane) {
  struct Case { const char* name; double E, nu, rho, d_um, f_n, tc_us; };
  for (const Case& c : {Case{"Al alloy", 7.0e10, 0.30, 2699, 49.72, 11370, 731.6},
                        Case{"Mg alloy", 4.0e10, 0.35, 1800, 52.12, 7233, 767.0}}) {
    auto sc = scenario(sphere_on_floor(material("m", c.E, c.nu, c.rho, 1.0, 0.0), 0.1, {0, 0, -0.2}, {}, 3e-7, "none"));
    const Impact r = run_impact(sc.world);
    EXPECT_NEAR(r.max_overlap * 1e6, c.d_um, 0.005 * c.d_um) << c.name;
    EXPECT_NEAR(r.max_force, c.f_n, 0.005 * c.f_n) << c.name;
    EXPECT_NEAR(r.duration * 1e6, c.tc_us, 0.01 * c.tc_us) << c.name;
    EXPECT_NEAR(sc.world.particles.vel[0].z, 0.2, 1e-5) << c.name;
  }
}

// Test 3: restitution sweep on a rigid plane, R = 2.5 mm, 3.9 m/s; e_out = e_in.
TEST(ChungOoi, Test3_HertzRestitutionSweep) {
  for (auto [name, E, nu, rho] : {std::tuple{"Al2O3", 3.8e11, 0.23, 4000.0}, std::tuple{"cast iron", 1.0e11, 0.25, 7000.0}})
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      auto sc = scenario(sphere_on_floor(material("m", E, nu, rho, e, 0.0), 0.0025, {0, 0, -3.9}, {}, 1e-8));
      run_impact(sc.world);
      const double e_out = sc.world.particles.vel[0].z / 3.9;
      EXPECT_NEAR(e_out, e, 0.002) << name << " e = " << e;
    }
}

// Test 4: oblique impact, |v| = 3.9 m/s at angle theta from the normal, mu = 0.092, e = 0.98.
TEST(ChungOoi, Test4_ObliqueImpactAl2O3) {
  const double R = 0.0025, v = 3.9, mu = 0.092, e = 0.98;
  struct Row { double theta, et, w; bool analytic; };
  // Gross sliding [A] rows (theta > 32.5 deg), then digitised stick/micro-slip rows [D].
  const Row rows[] = {{40, 0.783, -544, true}, {50, 0.847, -457, true}, {60, 0.895, -355, true}, {70, 0.934, -243, true},
                      {80, 0.968, -123, true}, {85, 0.984, -62, true},   {10, 0.687, -213, false}, {20, 0.616, -511, false},
                      {30, 0.684, -617, false}};
  for (const Row& row : rows) {
    const double th = row.theta * M_PI / 180;
    const Vec3 v0{v * std::sin(th), 0, -v * std::cos(th)};
    auto sc = scenario(sphere_on_floor(material("m", 3.8e11, 0.23, 4000, e, mu), R, v0, {}, 1e-8));
    run_impact(sc.world);
    const auto& ps = sc.world.particles;
    const double et = ps.vel[0].x / v0.x;
    const double w = -ps.omega[0].y;  // the paper's sign: spin opposing the contact-point slip is negative
    const double tol_e = row.analytic ? 0.01 : 0.08, tol_w = row.analytic ? 0.01 : 0.10;
    EXPECT_NEAR(et, row.et, tol_e * row.et) << "theta " << row.theta;
    EXPECT_NEAR(w, row.w, tol_w * std::fabs(row.w)) << "theta " << row.theta;
    EXPECT_NEAR(ps.vel[0].z / -v0.z, e, 0.003) << "theta " << row.theta;
  }
}

// Test 5: constant v_n = 5 m/s, varying v_t; R = 10 um, mu = 0.3, e = 1, steel on steel.
// Gross sliding (Psi1 >= 7): Psi2 = Psi1 - 7 and R w' / (mu v_n) = -5.
TEST(ChungOoi, Test5_NormalisedRecoilSteel) {
  const double R = 1e-5, vn = 5, mu = 0.3;
  for (double psi1 : {8.0, 10.0, 12.96, 20.0}) {
    const double vt = psi1 * mu * vn;
    std::string toml = sphere_on_floor(material("m", 2.08e11, 0.30, 7850, 1.0, mu), R, {vt, 0, -vn}, {}, 5e-11, "none");
    // The wall is of the sphere's material in this test (only the sliding branch is asserted).
    toml.replace(toml.find("material = \"rigid\""), 18, "material = \"m\"");
    auto sc = scenario(toml);
    run_impact(sc.world);
    const auto& ps = sc.world.particles;
    const double vn_out = ps.vel[0].z;
    const double v_cp = ps.vel[0].x + cross(ps.omega[0], Vec3{0, 0, -R}).x;  // contact point, tangential
    EXPECT_NEAR(v_cp / (mu * vn_out), psi1 - 7.0, 0.02 * psi1) << "Psi1 " << psi1;
    EXPECT_NEAR(R * ps.omega[0].y / (mu * vn), 5.0, 0.05) << "Psi1 " << psi1;  // |R w'/(mu vn)| = 5
  }
}

// Test 6: sphere with spin only hits a plane at v_n = 0.2 m/s; R = 0.1, mu = 0.4, e = 0.5.
// Gross sliding (tan theta > 2.1): tan theta' = 2 tan theta - 4.2, beta = chi - 1.
TEST(ChungOoi, Test6_SpinningSphereOnPlane) {
  const double R = 0.1, vn = 0.2, mu = 0.4, e = 0.5;
  for (double tan_th : {2.747, 4.0, 6.106}) {
    const double vs = tan_th * vn, w0 = vs / R;
    auto sc = scenario(sphere_on_floor(material("m", 7.0e10, 0.33, 2700, e, mu), R, {0, 0, -vn}, {0, w0, 0}, 2e-7));
    run_impact(sc.world);
    const auto& ps = sc.world.particles;
    const Vec3 vcp = ps.vel[0] + cross(ps.omega[0], Vec3{0, 0, -R});
    const double tan_out = vcp.x / ps.vel[0].z;  // contact-point rebound angle
    const double vcp0 = cross(Vec3{0, w0, 0}, Vec3{0, 0, -R}).x;
    EXPECT_NEAR(tan_out, (2 * tan_th - 4.2) * (vcp0 > 0 ? 1 : -1), 0.02 * tan_th) << tan_th;
    const double chi = 3.5 * mu * (1 + e) * vn / vs;
    EXPECT_NEAR(-vcp.x / vcp0, chi - 1.0, 0.02) << tan_th;
  }
}

// Test 7: two identical spheres, +-0.2 m/s, equal and opposite spins: no slip, spins kept.
TEST(ChungOoi, Test7_OppositeSpinsNoSlip) {
  for (double w0 : {0.175, 3.0, 22.86})
  for (contact::PairKernel kernel : kPairKernels) {
    auto sc = scenario(fmt::format(R"([simulation]
dt = 2e-7
steps = 1
gravity = [0, 0, 0]
{}
[[particle]]
material = "m"
radius = 0.1
position = [-0.10001, 0, 0]
velocity = [0.2, 0, 0]
angular_velocity = [0, {}, 0]
[[particle]]
material = "m"
radius = 0.1
position = [0.10001, 0, 0]
velocity = [-0.2, 0, 0]
angular_velocity = [0, {}, 0]
)", material("m", 7e10, 0.33, 2700, 0.5, 0.4), w0, -w0));
    sc.world.pair_options.kernel = kernel;
    run_impact(sc.world);
    const auto& ps = sc.world.particles;
    EXPECT_NEAR(ps.vel[0].x, -0.1, 1e-3) << w0 << kernel_name(kernel);
    EXPECT_NEAR(ps.vel[0].z, 0.0, 1e-9) << w0 << kernel_name(kernel);
    EXPECT_NEAR(ps.omega[0].y, w0, 1e-6 * w0 + 1e-9) << w0 << kernel_name(kernel);
    EXPECT_NEAR(ps.omega[1].y, -w0, 1e-6 * w0 + 1e-9) << w0 << kernel_name(kernel);
  }
}

// Test 8: sphere (R = 0.1, spin w0, 0.2 m/s) hits a stationary quasi-rigid sphere of R = 0.5
// (E and density x 1000). Gross sliding: beta = chi - 1.
TEST(ChungOoi, Test8_UnequalSpheresGrossSliding) {
  const double vn = 0.2, mu = 0.4, e = 0.5, R = 0.1;
  for (double w0 : {15.0, 21.0})
  for (contact::PairKernel kernel : kPairKernels) {
    auto sc = scenario(fmt::format(R"([simulation]
dt = 2e-7
steps = 1
gravity = [0, 0, 0]
{}{}
[[particle]]
material = "m"
radius = 0.1
position = [0, 0, 0.60001]
velocity = [0, 0, -0.2]
angular_velocity = [0, {}, 0]
[[particle]]
material = "big"
radius = 0.5
position = [0, 0, 0]
)", material("m", 7e10, 0.33, 2700, e, mu), material("big", 7e13, 0.33, 2.7e6, 1.0, 1e3), w0));
    sc.world.pair_options.kernel = kernel;
    run_impact(sc.world);
    const auto& ps = sc.world.particles;
    const Vec3 vcp = ps.vel[0] + cross(ps.omega[0], Vec3{0, 0, -R}) - ps.vel[1];
    const double vcp0 = cross(Vec3{0, w0, 0}, Vec3{0, 0, -R}).x;  // initial contact-point speed
    const double chi = 3.5 * mu * (1 + e) * vn / std::fabs(vcp0);
    EXPECT_NEAR(-vcp.x / vcp0, chi - 1.0, 0.02) << w0 << kernel_name(kernel);
  }
}

}  // namespace
}  // namespace grainlab::test
