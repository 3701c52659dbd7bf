// The batched (SIMD) path of the contact laws against the one-contact path: every lane of a
// batch gives the scalar path's bits, for every composition of the slots, with each lane its
// own material pair, its own regime (sticking, sliding, rolling limit, twisting limit, a fresh
// or a loaded spring) and the other lanes different contacts. With this, every analytic test
// of the scalar laws (contact_law_test.cpp) holds on the batched path too; the analytic tests
// are also run on a lane (ContactLawOnALane below).
#include <gtest/gtest.h>

#include <cstring>

#include "contact/law.hpp"
#include "core/rng.hpp"

namespace grainlab::contact {
namespace {

using simd::kWidth;
using simd::Pack;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

struct Case {
  PairParams p;
  ContactKinematics k;
  ContactHistory h;
};

Vec3 random_vec(Rng& rng, double scale) {
  return {rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale)};
}

Case random_case(Rng& rng) {
  Case c;
  c.p.e_star = rng.uniform(1e7, 1e10);
  c.p.g_star = c.p.e_star * rng.uniform(0.3, 0.5);
  c.p.kn = rng.uniform(1e3, 1e6);
  c.p.kt = c.p.kn * rng.uniform(0.2, 1.0);
  if (rng.uniform(0, 1) < 0.3) { c.p.kn_r = c.p.kn * 1e3; c.p.kn = 0; c.p.kt_r = c.p.kt * 1e3; c.p.kt = 0; }
  c.p.beta = rng.uniform(0, 1.5);
  c.p.beta_t = rng.uniform(0, 1) < 0.5 ? c.p.beta : rng.uniform(0, 2);
  c.p.gamma_hv = rng.uniform(0, 1) < 0.5 ? 0.0 : rng.uniform(0, 2) * std::sqrt(c.p.e_star);
  c.p.rolling_contact_lever = rng.uniform(0, 1) < 0.5 ? 0.0 : 1.0;
  c.p.friction = rng.uniform(0, 1);
  c.p.rolling_friction = rng.uniform(0, 0.3);
  c.p.twisting_friction = rng.uniform(0, 0.3);
  c.p.surface_energy = rng.uniform(0, 0.1);
  c.p.pull_off_force = rng.uniform(0, 1) < 0.5 ? 0.0 : rng.uniform(0, 1e-3);
  c.p.sqrt_kt_kn_mindlin = std::sqrt(4 * c.p.g_star / c.p.e_star);
  c.p.sqrt_kt_kn_linear = std::sqrt(c.p.kt / std::max(c.p.kn, 1e-300));
  c.k.n = normalized(random_vec(rng, 1));
  c.k.overlap = std::pow(10.0, rng.uniform(-9, -5));
  c.k.r_eff = rng.uniform(1e-5, 1e-2);
  c.k.m_eff = rng.uniform(1e-9, 1e-2);
  // Slow and fast slips, so that some lanes stick and some slide.
  c.k.v_rel = random_vec(rng, std::pow(10.0, rng.uniform(-5, 1)));
  c.k.omega_rel = random_vec(rng, std::pow(10.0, rng.uniform(-2, 3)));
  c.k.omega_mean = random_vec(rng, 100);
  c.k.dt = std::pow(10.0, rng.uniform(-8, -5));
  if (rng.uniform(0, 1) < 0.7) {  // a loaded spring; else a fresh contact
    c.h.shear = cross(c.k.n, random_vec(rng, 1e-7));
    c.h.roll = cross(c.k.n, random_vec(rng, 1e-6));
    c.h.twist = rng.uniform(-1e-7, 1e-7);
  }
  return c;
}

// A Vec3 of each case, lane by lane.
simd::PackVec3 lanes3(const Case* cases, Vec3 (*get)(const Case&)) {
  return {Pack([&](auto l) { return get(cases[l]).x; }), Pack([&](auto l) { return get(cases[l]).y; }),
          Pack([&](auto l) { return get(cases[l]).z; })};
}

// The batch's result lane by lane, after checking each lane against the scalar path.
struct Lanes {
  ContactResult r[kWidth];
  ContactHistory h[kWidth];
};

template <class N, class T, class R, class W, class C>
Lanes batch_against_scalar(const Case* cases, const char* law) {
  Lanes out;
  PairParamsT<Pack> p = PairParamsT<Pack>::from(
      [&](auto m) { return Pack([&](auto l) { return cases[l].p.*m; }); });
  KinematicsT<Pack> k;
  k.n = lanes3(cases, [](const Case& c) { return c.k.n; });
  k.v_rel = lanes3(cases, [](const Case& c) { return c.k.v_rel; });
  k.omega_rel = lanes3(cases, [](const Case& c) { return c.k.omega_rel; });
  k.omega_mean = lanes3(cases, [](const Case& c) { return c.k.omega_mean; });
  k.overlap = Pack([&](auto l) { return cases[l].k.overlap; });
  k.r_eff = Pack([&](auto l) { return cases[l].k.r_eff; });
  k.m_eff = Pack([&](auto l) { return cases[l].k.m_eff; });
  k.dt = Pack([&](auto l) { return cases[l].k.dt; });
  PackHistory h;
  h.shear = lanes3(cases, [](const Case& c) { return c.h.shear; });
  h.roll = lanes3(cases, [](const Case& c) { return c.h.roll; });
  h.twist = Pack([&](auto l) { return cases[l].h.twist; });
  const ResultT<Pack> r = evaluate_law<N, T, R, W, C>(p, k, h);
  for (int l = 0; l < kWidth; ++l) {
    ContactHistory hs = cases[l].h;
    const ContactResult rs = evaluate_law<N, T, R, W, C>(cases[l].p, cases[l].k, hs);
    auto at = [l](const simd::PackVec3& v) { return Vec3{v.x[l], v.y[l], v.z[l]}; };
    out.r[l] = {at(r.force), at(r.couple)};
    out.h[l] = {at(h.shear), at(h.roll), h.twist[l]};
    EXPECT_TRUE(same_bits(out.r[l].force, rs.force)) << law << " lane " << l;
    EXPECT_TRUE(same_bits(out.r[l].couple, rs.couple)) << law << " lane " << l;
    if (T::kHasHistory) { EXPECT_TRUE(same_bits(out.h[l].shear, hs.shear)) << law << " lane " << l; }
    if (R::kHasHistory) { EXPECT_TRUE(same_bits(out.h[l].roll, hs.roll)) << law << " lane " << l; }
    if (W::kHasHistory) { EXPECT_TRUE(same_bits(out.h[l].twist, hs.twist)) << law << " lane " << l; }
  }
  return out;
}

TEST(ContactLanes, EveryLaneGivesTheScalarBitsForEveryLaw) {
  Rng rng(2026);
  int laws = 0;
  for (NormalModel nm : {NormalModel{normal::Linear{}}, NormalModel{normal::Hertz{}}})
    for (TangentialModel tm : {TangentialModel{tangential::None{}}, TangentialModel{tangential::Linear{}},
                               TangentialModel{tangential::Mindlin{}}})
      for (RollingModel rm : {RollingModel{rolling::None{}}, RollingModel{rolling::Epsd{}}, RollingModel{rolling::Sds{}}})
        for (TwistingModel wm : {TwistingModel{twisting::None{}}, TwistingModel{twisting::Sds{}}})
          for (CohesionModel cm : {CohesionModel{cohesion::None{}}, CohesionModel{cohesion::Dmt{}}}) {
            ContactLaw law;
            law.normal = nm; law.tangential = tm; law.rolling = rm; law.twisting = wm; law.cohesion = cm;
            ++laws;
            with_law(law, [&](auto n, auto t, auto r, auto w, auto c) {
              const std::string name = std::string(n.kName) + "+" + t.kName + "+" + r.kName + "+" + w.kName + "+" + c.kName;
              for (int batch = 0; batch < 200 && !::testing::Test::HasFailure(); ++batch) {
                Case cases[kWidth];
                for (Case& cs : cases) cs = random_case(rng);
                batch_against_scalar<decltype(n), decltype(t), decltype(r), decltype(w), decltype(c)>(cases, name.c_str());
              }
            });
          }
  EXPECT_EQ(laws, 72);
}

TEST(ContactLanes, SlidingAndStickingLanesInOneBatch) {
  // Half the lanes slide (the limit is reached in one step), half stick: each lane takes its
  // own branch of the Coulomb limit.
  Rng rng(5);
  Case cases[kWidth];
  for (int l = 0; l < kWidth; ++l) {
    cases[l] = random_case(rng);
    cases[l].k.v_rel = (l % 2 ? 1.0 : 1e-9) * cross(cases[l].k.n, Vec3{1, 0, 0});
    cases[l].k.dt = 1e-3;
  }
  batch_against_scalar<normal::Hertz, tangential::Mindlin, rolling::Epsd, twisting::Sds, cohesion::Dmt>(cases, "mixed");
}

TEST(ContactLawOnALane, HertzCoulombRollingAndPullOffLimits) {
  // The analytic values of contact_law_test.cpp, read from the last lane of a batch whose
  // other lanes hold random contacts.
  Rng rng(11);
  Case cases[kWidth];
  for (Case& cs : cases) cs = random_case(rng);
  Case& c = cases[kWidth - 1];
  c = Case{};
  c.p.e_star = 2.5e10; c.p.g_star = 1e10; c.p.friction = 0.5; c.p.rolling_friction = 0.1;
  c.p.pull_off_force = 1e-3;
  c.k.n = {0, 0, 1}; c.k.overlap = 1e-6; c.k.r_eff = 1e-3; c.k.m_eff = 1e-3;
  c.k.v_rel = {1.0, 0, 0};      // slides in one step
  c.k.omega_rel = {0, 1e3, 0};  // rolls past the limit in one step
  c.k.dt = 1e-3;
  const Lanes out = batch_against_scalar<normal::Hertz, tangential::Mindlin, rolling::Epsd, twisting::None, cohesion::Dmt>(
      cases, "analytic");
  const ContactResult& r = out.r[kWidth - 1];
  const double f_el = 4.0 / 3.0 * 2.5e10 * std::sqrt(1e-3) * std::pow(1e-6, 1.5);  // Hertz
  EXPECT_NEAR(r.force.z, f_el - 1e-3, 1e-9 * f_el);                                // DMT pull-off
  EXPECT_NEAR(r.force.x, -0.5 * f_el, 1e-9 * f_el);                                // Coulomb, |Fn + Fc|
  EXPECT_NEAR(norm(out.h[kWidth - 1].roll), 0.1 * 1e-3 * f_el, 1e-12 * f_el);      // mu_r R* |Fn + Fc|
  EXPECT_LT(r.couple.y, 0.0);
}

}  // namespace
}  // namespace grainlab::contact
