// Contact-law kernels in isolation: analytic forces, restitution calibration, Coulomb limit,
// frame invariance and objectivity of the history, DMT pull-off.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "contact/law.hpp"
#include "contact/restitution.hpp"
#include "core/quat.hpp"
#include "core/rng.hpp"

namespace grainlab::contact {
namespace {

using HertzMindlin = std::tuple<normal::Hertz, tangential::Mindlin, rolling::Epsd, twisting::Sds, cohesion::None>;

ContactResult eval_hm(const PairParams& p, const ContactKinematics& k, ContactHistory& h) {
  return evaluate_law<normal::Hertz, tangential::Mindlin, rolling::Epsd, twisting::Sds, cohesion::None>(p, k, h);
}

PairParams glass() {
  PairParams p;
  p.e_star = 2.5e10;
  p.g_star = 1e10;
  p.friction = 0.5;
  p.rolling_friction = 0.1;
  p.twisting_friction = 0.1;
  return p;
}

ContactKinematics at_rest(double r_eff, double overlap, double m_eff) {
  ContactKinematics k{};
  k.n = {0, 0, 1};
  k.overlap = overlap;
  k.r_eff = r_eff;
  k.m_eff = m_eff;
  k.dt = 1e-7;
  return k;
}

TEST(NormalLaw, HertzForceAndStiffness) {
  const PairParams p = glass();
  const auto r = normal::Hertz::eval(p, 1e-6, 1e-3);
  EXPECT_NEAR(r.force, 4.0 / 3.0 * 2.5e10 * std::sqrt(1e-3) * std::pow(1e-6, 1.5), 1e-12 * r.force);
  EXPECT_NEAR(r.stiffness, 2.0 * 2.5e10 * std::sqrt(1e-9), 1e-6);
  // Tangent stiffness is dF/d(overlap).
  const double h = 1e-12;
  const double fd = (normal::Hertz::eval(p, 1e-6 + h, 1e-3).force - normal::Hertz::eval(p, 1e-6 - h, 1e-3).force) / (2 * h);
  EXPECT_NEAR(fd, r.stiffness, 1e-5 * r.stiffness);
}

TEST(NormalLaw, LinearForce) {
  PairParams p;
  p.kn = 3e4;
  EXPECT_DOUBLE_EQ(normal::Linear::eval(p, 2e-6, 1e-3).force, 3e4 * 2e-6);
}

TEST(Restitution, CalibrationRoundTrip) {
  for (NormalShape s : {NormalShape::Linear, NormalShape::Hertz})
    for (double e : {0.05, 0.2, 0.5, 0.8, 0.95, 1.0}) {
      const double beta = beta_for_restitution(s, e);
      EXPECT_NEAR(restitution_for_beta(s, beta), e, 1e-6) << "e = " << e;
    }
  EXPECT_EQ(beta_for_restitution(NormalShape::Hertz, 1.0), 0.0);
}

TEST(Restitution, ClampMakesLinearClosedFormWrong) {
  // Without the no-tension clamp, e = exp(-zeta pi / sqrt(1 - zeta^2)) with beta = 2 zeta. With
  // the clamp the rebound is faster, so the closed form would over-damp: e_clamped > e_formula.
  for (double e : {0.2, 0.5, 0.8}) {
    const double zeta = -std::log(e) / std::sqrt(M_PI * M_PI + std::log(e) * std::log(e));
    EXPECT_GT(restitution_for_beta(NormalShape::Linear, 2 * zeta), e + 1e-3);
  }
}

TEST(Restitution, RejectsOutOfRange) {
  EXPECT_THROW(beta_for_restitution(NormalShape::Hertz, 0.0), std::invalid_argument);
  EXPECT_THROW(beta_for_restitution(NormalShape::Hertz, 1.5), std::invalid_argument);
}

TEST(TangentialLaw, CoulombLimitAndSpringCarriesSlidingForce) {
  PairParams p = glass();
  ContactKinematics k = at_rest(1e-3, 1e-6, 1e-3);
  k.v_rel = {1.0, 0, 0};  // fast slip: the trial spring force exceeds the limit in one step
  k.dt = 1e-3;
  ContactHistory h;
  const ContactResult r = eval_hm(p, k, h);
  const double fn = normal::Hertz::eval(p, 1e-6, 1e-3).force;
  EXPECT_NEAR(norm(Vec3{r.force.x, r.force.y, 0}), 0.5 * fn, 1e-9 * fn);
  EXPECT_LT(r.force.x, 0.0);  // opposes the slip of a relative to b
  const double kt = 8 * p.g_star * std::sqrt(1e-9);
  EXPECT_NEAR(norm(h.shear) * kt, 0.5 * fn, 1e-9 * fn);
}

TEST(TangentialLaw, ElasticBelowLimit) {
  PairParams p = glass();
  ContactKinematics k = at_rest(1e-3, 1e-6, 1e-3);
  k.v_rel = {1e-4, 0, 0};
  ContactHistory h;
  const ContactResult r = eval_hm(p, k, h);
  const double kt = 8 * p.g_star * std::sqrt(1e-9);
  EXPECT_NEAR(h.shear.x, 1e-4 * k.dt, 1e-20);
  EXPECT_NEAR(r.force.x, -kt * 1e-4 * k.dt, 1e-12);
}

TEST(ContactLaw, FrameInvariance) {
  // Rotating the whole contact (normal, velocities, spins, history) rotates the result.
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    PairParams p = glass();
    ContactKinematics k = at_rest(1e-3, 2e-6, 1e-3);
    k.n = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    k.v_rel = {rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
    k.omega_rel = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    k.omega_mean = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    ContactHistory h;
    h.shear = cross(k.n, Vec3{1e-9, 2e-9, -1e-9});
    h.roll = cross(k.n, Vec3{1e-6, 0, 1e-6});
    h.twist = 1e-7;
    const Quat q = quat_from_rotation_vector({rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)});
    ContactKinematics kq = k;
    kq.n = rotate(q, k.n); kq.v_rel = rotate(q, k.v_rel); kq.omega_rel = rotate(q, k.omega_rel);
    kq.omega_mean = rotate(q, k.omega_mean);
    ContactHistory hq = h;
    hq.shear = rotate(q, h.shear); hq.roll = rotate(q, h.roll);
    const ContactResult r = eval_hm(p, k, h), rq = eval_hm(p, kq, hq);
    const Vec3 f = rotate(q, r.force), c = rotate(q, r.couple);
    EXPECT_NEAR(norm(f - rq.force), 0.0, 1e-12 * norm(r.force));
    EXPECT_NEAR(norm(c - rq.couple), 0.0, 1e-12 * (norm(r.couple) + 1e-30));
    EXPECT_NEAR(norm(rotate(q, h.shear) - hq.shear), 0.0, 1e-12 * norm(h.shear));
  }
}

TEST(ContactLaw, RigidSpinOfThePairCarriesTheSpring) {
  // A pair spinning rigidly about its normal: the spring turns with it and keeps its length.
  PairParams p = glass();
  ContactKinematics k = at_rest(1e-3, 1e-6, 1e-3);
  k.omega_mean = {0, 0, 100.0};  // rad/s about n
  k.dt = 1e-5;
  ContactHistory h;
  h.shear = {1e-9, 0, 0};
  double angle = 0;
  for (int i = 0; i < 1000; ++i) { eval_hm(p, k, h); angle += 100.0 * k.dt; }
  EXPECT_NEAR(norm(h.shear), 1e-9, 1e-15);
  EXPECT_NEAR(std::atan2(h.shear.y, h.shear.x), std::remainder(angle, 2 * M_PI), 1e-3);
}

TEST(ContactLaw, NormalCycleLeavesNoShear) {
  // Load and unload along the normal only: no tangential force appears (no ratcheting).
  PairParams p = glass();
  ContactHistory h;
  for (int i = 0; i < 200; ++i) {
    ContactKinematics k = at_rest(1e-3, 1e-6 * (1 + std::sin(0.05 * i)), 1e-3);
    k.v_rel = {0, 0, 1e-3 * std::cos(0.05 * i)};
    const ContactResult r = eval_hm(p, k, h);
    EXPECT_EQ(r.force.x, 0.0);
    EXPECT_EQ(r.force.y, 0.0);
  }
}

TEST(Cohesion, DmtPullOff) {
  PairParams p = glass();
  p.surface_energy = 0.05;
  ContactHistory h;
  const double r_eff = 1.5e-5;
  ContactKinematics k = at_rest(r_eff, 1e-15, 1e-12);
  const auto r = evaluate_law<normal::Hertz, tangential::Mindlin, rolling::None, twisting::None, cohesion::Dmt>(p, k, h);
  EXPECT_NEAR(r.force.z, -4 * M_PI * 0.05 * r_eff, 1e-6 * 4 * M_PI * 0.05 * r_eff);
  p.pull_off_force = 82e-9;  // measured value of the micro-shear study
  const auto r2 = evaluate_law<normal::Hertz, tangential::Mindlin, rolling::None, twisting::None, cohesion::Dmt>(p, k, h);
  EXPECT_NEAR(r2.force.z, -82e-9, 1e-12);
}

TEST(Cohesion, FrictionLimitUsesRepulsivePart) {
  // |Ft| <= mu |Fn + Fc|: the pull-off force does not reduce the friction limit.
  PairParams p = glass();
  p.pull_off_force = 1e-3;
  ContactKinematics k = at_rest(1e-3, 1e-6, 1e-3);
  k.v_rel = {1.0, 0, 0};
  k.dt = 1e-3;
  ContactHistory h;
  const auto r = evaluate_law<normal::Hertz, tangential::Mindlin, rolling::None, twisting::None, cohesion::Dmt>(p, k, h);
  const double f_el = normal::Hertz::eval(p, 1e-6, 1e-3).force;
  EXPECT_NEAR(r.force.z, f_el - 1e-3, 1e-9);
  EXPECT_NEAR(std::fabs(r.force.x), 0.5 * f_el, 1e-9);
}

TEST(Rolling, TorqueLimit) {
  PairParams p = glass();
  ContactKinematics k = at_rest(1e-3, 1e-6, 1e-3);
  k.omega_rel = {0, 1e3, 0};
  k.dt = 1e-3;
  ContactHistory h;
  const auto r = eval_hm(p, k, h);
  const double f_el = normal::Hertz::eval(p, 1e-6, 1e-3).force;
  EXPECT_NEAR(norm(h.roll), 0.1 * 1e-3 * f_el, 1e-12 * f_el);
  EXPECT_LT(r.couple.y, 0.0);
}


// The study's eq. 5 slots: viscoelastic Hertz dashpot, "sds" rolling and twisting with a dashpot.
using Eq5 = std::tuple<normal::Hertz, tangential::Linear, rolling::Sds, twisting::Sds, cohesion::Dmt>;
ContactResult eval_eq5(const PairParams& p, const ContactKinematics& k, ContactHistory& h) {
  return evaluate_law<normal::Hertz, tangential::Linear, rolling::Sds, twisting::Sds, cohesion::Dmt>(p, k, h);
}

TEST(ViscoelasticDamping, DashpotGrowsWithTheSquareRootOfTheOverlap) {
  PairParams p = glass();
  p.gamma_hv = std::sqrt(4.0 / 3.0) * std::sqrt(p.e_star);
  const double m = 1e-9, v = -0.01;  // approaching
  for (double d : {1e-8, 4e-8}) {
    ContactKinematics k = at_rest(1e-5, d, m);
    k.v_rel = {0, 0, v};
    ContactHistory h;
    const ContactResult r = eval_eq5(p, k, h);
    const double gamma_n = std::sqrt(4.0 / 3.0 * p.e_star * m);
    const double expected = normal::Hertz::eval(p, d, 1e-5).force - gamma_n * std::sqrt(d) * v;
    EXPECT_NEAR(r.force.z, expected, 1e-12 * expected) << d;
  }
  // Separating fast, the dashpot would pull: the force is clamped at zero.
  ContactKinematics k = at_rest(1e-5, 1e-9, m);
  k.v_rel = {0, 0, 10.0};
  ContactHistory h;
  EXPECT_EQ(eval_eq5(p, k, h).force.z, 0.0);
}

// Turn one contact (R* 1 mm, fixed overlap) at a rate w about `axis` for `steps` steps of dt,
// returning the couple on a after each step.
std::vector<Vec3> turn(const PairParams& p, Vec3 axis, double w, int steps, double dt, ContactHistory& h,
                       double overlap = 1e-6) {
  std::vector<Vec3> out;
  for (int s = 0; s < steps; ++s) {
    ContactKinematics k = at_rest(1e-3, overlap, 1e-3);
    k.omega_rel = w * axis;
    k.dt = dt;
    out.push_back(eval_eq5(p, k, h).couple);
  }
  return out;
}

PairParams eq5_params() {
  PairParams p = glass();
  p.kt = 2e5;  // N/m
  p.rolling_friction = 0.05;
  p.twisting_friction = 0.3;
  return p;
}

TEST(RollingSds, TorqueAngleResponseUpToEitherLimit) {
  const double r_eff = 1e-3, d = 1e-6, w = 1e-2, dt = 1e-3;
  const double f = normal::Hertz::eval(glass(), d, r_eff).force;
  const double K = 2e5 * r_eff * r_eff;  // kt R*^2 [N m / rad]
  for (double lever_flag : {0.0, 1.0}) {
    PairParams p = eq5_params();
    p.rolling_contact_lever = lever_flag;
    const double lever = lever_flag > 0 ? std::sqrt(2 * r_eff * d) : 0.05 * r_eff;
    const double limit = lever * f;
    const int steps = int(2.0 * limit / K / (w * dt));  // twice the turn to the limit
    ContactHistory h;
    const std::vector<Vec3> m = turn(p, {0, 1, 0}, w, steps, dt, h);
    for (int s = 0; s < steps; ++s) {
      const double theta = (s + 1) * w * dt;
      EXPECT_NEAR(m[s].y, -std::min(K * theta, limit), 1e-9 * limit) << "lever " << lever_flag << " step " << s;
      EXPECT_NEAR(m[s].x, 0.0, 1e-12 * limit);
    }
    // Turned back, the spring unloads elastically: from -L to +L over a turn of 2 L / K.
    const int back = int(2.0 * limit / K / (w * dt)) + 10;
    const std::vector<Vec3> b = turn(p, {0, 1, 0}, -w, back, dt, h);
    EXPECT_NEAR(b[back / 4].y, -limit + K * (back / 4 + 1) * w * dt, 1e-9 * limit);
    EXPECT_NEAR(b.back().y, limit, 1e-9 * limit);
  }
}

TEST(RollingSds, DashpotAddsToTheSpringWhileItSticks) {
  PairParams p = eq5_params();
  p.beta_t = 0.7;
  const double w = 1e-3, dt = 1e-4, m_eff = 1e-3, r_eff = 1e-3;
  ContactHistory h;
  const std::vector<Vec3> m = turn(p, {1, 0, 0}, w, 1, dt, h);
  const double K = 2e5 * r_eff * r_eff, G = 0.7 * std::sqrt(m_eff * 2e5) * r_eff * r_eff;
  EXPECT_NEAR(m[0].x, -(K * w * dt + G * w), 1e-12 * G * w);
  EXPECT_NEAR(h.roll.x, -K * w * dt, 1e-15);  // (the history holds the spring alone)
}

TEST(TwistingSds, TorqueAngleResponseAndDashpot) {
  const double r_eff = 1e-3, d = 1e-6, w = 1e-2, dt = 1e-3;
  PairParams p = eq5_params();
  const double f = normal::Hertz::eval(p, d, r_eff).force;
  const double a2 = r_eff * d, K = 0.5 * 2e5 * a2, limit = 0.3 * r_eff * f;
  const int steps = int(2.0 * limit / K / (w * dt));
  ContactHistory h;
  const std::vector<Vec3> m = turn(p, {0, 0, 1}, w, steps, dt, h);
  for (int s = 0; s < steps; ++s)
    EXPECT_NEAR(m[s].z, -std::min(K * (s + 1) * w * dt, limit), 1e-9 * limit) << s;
  // With a dashpot: one sticking step adds beta_t sqrt(m* kt) a^2 / 2 w.
  p.beta_t = 1.3;
  ContactHistory h2;
  const std::vector<Vec3> m2 = turn(p, {0, 0, 1}, w, 1, dt, h2);
  const double G = 1.3 * std::sqrt(1e-3 * 2e5) * 0.5 * a2;
  EXPECT_NEAR(m2[0].z, -(K * w * dt + G * w), 1e-9 * G * w);
}

}  // namespace
}  // namespace grainlab::contact
