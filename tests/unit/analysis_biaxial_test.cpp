// The 2D biaxial measures (analysis/biaxial.hpp) on configurations of known answer: rotations
// about z whatever the body frame, the outline of a flexible boundary, the porosity of a square
// packing of discs (1 - pi/4), the strong-chain threshold, the friction mobilisation of a force
// at a known angle, and strain bins.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "analysis/biaxial.hpp"

namespace grainlab::test {
namespace {

constexpr double kPi = std::numbers::pi;

Quat about_z(double a) { return {std::cos(a / 2), 0, 0, std::sin(a / 2)}; }

TEST(AnalysisBiaxial, PlanarRotationIsTheTurnAboutZ) {
  const Quat flip{0, 1, 0, 0};  // a body frame upside down (its z along -z)
  for (const double a0 : {0.0, 1.0, -2.5, 3.0})
    for (const double d : {0.0, 0.3, -0.7, 3.1, -3.1}) {
      EXPECT_NEAR(analysis::planar_rotation(about_z(a0), about_z(a0 + d)), d, 1e-12) << a0 << " " << d;
      EXPECT_NEAR(analysis::planar_rotation(about_z(a0) * flip, about_z(a0 + d) * flip), d, 1e-12) << a0 << " " << d;
    }
  // Beyond a half turn it folds into (-pi, pi].
  EXPECT_NEAR(analysis::planar_rotation(about_z(0), about_z(kPi + 0.5)), -kPi + 0.5, 1e-12);
}

// Chains of discs of radius r just outside a W x H box (as the biaxial test builds them): the
// outline is the box.
TEST(AnalysisBiaxial, OutlineOfAFlexibleBoundaryIsTheBoxItHolds) {
  const double W = 0.1, H = 0.2, r = 0.002;
  std::vector<Vec3> b;
  std::vector<double> rb;
  const int n = 50;
  for (int k = 0; k < n; ++k) {
    const double y = r + (H - 2 * r) * k / (n - 1);
    b.push_back({W + r, y, 0});
    b.push_back({-r, y, 0});
    rb.push_back(r);
    rb.push_back(r);
  }
  const analysis::Outline o = analysis::specimen_outline(b, rb, {}, {});
  double twice = 0;
  for (std::size_t i = 0; i < o.vertex.size(); ++i) {
    const Vec3 &p = o.vertex[i], &q = o.vertex[(i + 1) % o.vertex.size()];
    twice += p.x * q.y - q.x * p.y;
  }
  EXPECT_NEAR(0.5 * twice, W * H, 1e-12);  // counter-clockwise, the box's area
  EXPECT_TRUE(o.inside({0.05, 0.1, 0}));
  EXPECT_TRUE(o.inside({0.001, 0.199, 0}));
  EXPECT_FALSE(o.inside({-0.001, 0.1, 0}));
  EXPECT_FALSE(o.inside({0.05, 0.201, 0}));
  EXPECT_NEAR(o.distance({0.05, 0.1, 0}), 0.05, 1e-12);
  EXPECT_NEAR(o.distance({0.01, 0.15, 0}), 0.01, 1e-12);
  // Without boundary discs: the discs' bounding box.
  const analysis::Outline box = analysis::specimen_outline({}, {}, {{0, 0, 0}, {1, 2, 0}}, {0.5, 0.5});
  EXPECT_TRUE(box.inside({1.4, 2.4, 0}));
  EXPECT_FALSE(box.inside({1.6, 0, 0}));
}

TEST(AnalysisBiaxial, PorosityOfASquarePackingIsOneMinusPiOverFour) {
  // Discs of radius r on a square lattice of spacing 2 r filling a 40 r x 80 r box; squares of
  // 4 r, windows of 3 x 3 squares: every window inside holds 36 discs on (12 r)^2.
  const double r = 0.001;
  std::vector<Vec3> x;
  std::vector<double> area;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 40; ++j) {
      x.push_back({(2 * i + 1) * r, (2 * j + 1) * r, 0});
      area.push_back(kPi * r * r);
    }
  analysis::Outline o;
  o.vertex = {{0, 0, 0}, {40 * r, 0, 0}, {40 * r, 80 * r, 0}, {0, 80 * r, 0}};
  const analysis::SquareMap m = analysis::square_map(o, 4 * r);
  ASSERT_EQ(m.nx, 10);
  ASSERT_EQ(m.ny, 20);
  const std::vector<double> phi = analysis::porosity_map(m, x, area);
  std::size_t defined = 0;
  for (std::size_t k = 0; k < m.size(); ++k) {
    const int ix = int(k % 10), iy = int(k / 10);
    const bool interior = ix > 0 && ix < 9 && iy > 0 && iy < 19;
    EXPECT_EQ(std::isfinite(phi[k]), interior) << ix << " " << iy;  // (a window leaving the box: none)
    if (interior) {
      EXPECT_NEAR(phi[k], 1 - kPi / 4, 1e-12);
      ++defined;
    }
  }
  EXPECT_EQ(defined, 8u * 18u);
  // Counts and means per square.
  const std::vector<double> c = analysis::count_map(m, x);
  for (const double v : c) EXPECT_EQ(v, 4.0);
  std::vector<double> value(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) value[i] = x[i].x;
  const std::vector<double> mean = analysis::mean_map(m, x, value);
  EXPECT_NEAR(mean[0], 2 * r, 1e-15);
}

TEST(AnalysisBiaxial, StrongChainsFrictionMobilisationAndStrainBins) {
  // f_mean = 3, f_max = 13: f_0 = 1, threshold 5.
  EXPECT_DOUBLE_EQ(analysis::strong_force_threshold({1, 1, 1, 1, 13, 1}), 5.0);
  EXPECT_TRUE(std::isnan(analysis::strong_force_threshold({})));
  // A force at 20 degrees from the normal, mu = 0.5: I_m = tan 20 / 0.5.
  const Vec3 n{0, 1, 0};
  const double a = 20 * kPi / 180;
  EXPECT_NEAR(analysis::friction_mobilisation({std::sin(a), std::cos(a), 0}, n, 0.5), std::tan(a) / 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(analysis::friction_mobilisation({0.1, -1, 0}, n, 0.5)));  // tension: none
  const std::vector<std::size_t> bins = analysis::per_strain_bin({0.001, 0.004, 0.0051, 0.012, 0.5, -1}, 0.005, 0.015);
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_EQ(bins[0], 2u);
  EXPECT_EQ(bins[1], 1u);
  EXPECT_EQ(bins[2], 2u);  // (beyond the last bin: into it)
}

}  // namespace
}  // namespace grainlab::test
