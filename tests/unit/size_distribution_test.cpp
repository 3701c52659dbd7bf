// Size distributions of [[generate]]: a grading curve by mass (grading = [[d, passing], ...])
// is recovered by the mass of the grains drawn from it, in 2D (mass ~ d^2) and 3D (~ d^3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "scenarios/generate.hpp"

namespace grainlab::test {
namespace {

TEST(SizeDistribution, GradingByMassIsRecovered) {
  // The crushable-polygon study's sizes: d* from 9 to 21 mm with d50 = 16 mm, linear between.
  for (const double k : {2.0, 3.0}) {
    scenarios::GenerateDef def;
    def.distribution = scenarios::SizeDistribution::Grading;
    def.grading = {{0.009, 0.0}, {0.016, 0.5}, {0.021, 1.0}};
    def.grading_exponent = k;
    Rng rng(7);
    const int n = 200000;
    std::vector<double> d(n);
    double mass = 0;
    for (double& x : d) {
      x = 2 * scenarios::draw_radius(def, rng);
      ASSERT_GE(x, 0.009 * (1 - 1e-12));
      ASSERT_LE(x, 0.021 * (1 + 1e-12));
      mass += std::pow(x, k);
    }
    // Mass fraction finer than d against the curve, at points inside each piece and at its knee.
    for (const auto& [at, expected] : {std::pair{0.012, 0.5 * 3 / 7}, std::pair{0.016, 0.5}, std::pair{0.019, 0.5 + 0.5 * 3 / 5}}) {
      double finer = 0;
      for (const double x : d) finer += x < at ? std::pow(x, k) : 0.0;
      EXPECT_NEAR(finer / mass, expected, 0.005) << "k " << k << ", d " << at;
    }
    // By number the grains are finer: more small ones than their mass share.
    const auto small = std::count_if(d.begin(), d.end(), [](double x) { return x < 0.016; });
    EXPECT_GT(double(small) / n, 0.55) << k;
  }
  // A flat piece (no mass between two sizes) draws nothing there.
  scenarios::GenerateDef gap;
  gap.distribution = scenarios::SizeDistribution::Grading;
  gap.grading = {{0.001, 0.0}, {0.002, 0.5}, {0.004, 0.5}, {0.005, 1.0}};
  gap.grading_exponent = 3;
  Rng rng(3);
  for (int i = 0; i < 20000; ++i) {
    const double x = 2 * scenarios::draw_radius(gap, rng);
    ASSERT_FALSE(x > 0.002 * (1 + 1e-12) && x < 0.004 * (1 - 1e-12)) << x;
  }
}

}  // namespace
}  // namespace grainlab::test
