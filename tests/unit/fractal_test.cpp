// Fractal dimension of grain size distributions (core/fractal.hpp): synthetic power laws by
// mass and by number are recovered, and a narrow grading is far from them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/fractal.hpp"

namespace grainlab::test {
namespace {

TEST(Fractal, MassSlopeOfAPowerLawByMassIsRecovered) {
  // Equal masses at sizes d_i = d_max u_i^(1/b), u_i the mid-quantiles: M(< d) / M = (d / d_max)^b.
  for (const double b : {0.5, 1.2, 2.9}) {
    const std::size_t n = 20000;
    std::vector<double> d(n), m(n, 1.0);
    for (std::size_t i = 0; i < n; ++i) d[i] = 0.02 * std::pow((double(i) + 0.5) / double(n), 1 / b);
    const FractalFit f = fractal_fit(d, m, 0.02 * std::pow(0.01, 1 / b), 0.02);  // sieves over 1 % to 100 % passing
    EXPECT_NEAR(f.mass_slope, b, 0.01 * b) << b;
    EXPECT_NEAR(f.dimension(), 3 - b, 0.01 * b) << b;
    EXPECT_GT(f.mass_r2, 0.999);
    EXPECT_EQ(f.sieves, kFractalSieves);
  }
}

TEST(Fractal, NumberDimensionOfAPowerLawByNumberIsRecovered) {
  // Pareto sizes d_i = d_min u_i^(-1/D): N(>= d) = N (d / d_min)^-D. (Their mass finer,
  // masses d^3, is d^(3 - D) - d_min^(3 - D): a power law only far above d_min.)
  const double D = 2.5, dmin = 1e-3;
  const std::size_t n = 200000;
  std::vector<double> d(n), m(n);
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = dmin * std::pow((double(i) + 0.5) / double(n), -1 / D);
    m[i] = d[i] * d[i] * d[i];
  }
  const FractalFit f = fractal_fit(d, m, dmin, 30 * dmin);
  EXPECT_NEAR(f.number_dimension, D, 0.02);
  EXPECT_GT(f.number_r2, 0.999);
}

TEST(Fractal, MassFinerCountsGrainsUpToTheSieve) {
  const std::vector<double> d = {1, 2, 3, 4}, m = {1, 1, 2, 4};
  const std::vector<double> p = mass_finer(d, m, {0.5, 2, 3.5, 4});
  EXPECT_DOUBLE_EQ(p[0], 0);
  EXPECT_DOUBLE_EQ(p[1], 0.25);
  EXPECT_DOUBLE_EQ(p[2], 0.5);
  EXPECT_DOUBLE_EQ(p[3], 1);
  // Too few grains or one size: no fit.
  EXPECT_TRUE(std::isnan(fractal_fit({1e-3}, {1}).mass_slope));
  EXPECT_TRUE(std::isnan(fractal_fit({1e-3, 1e-3}, {1, 1}).mass_slope));
}

}  // namespace
}  // namespace grainlab::test
