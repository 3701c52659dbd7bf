// Local strain and rotation measures against exact fields: a homogeneous affine displacement
// gives its strain at every interior grain, a rigid rotation none; the pair effective strain
// and the incremental rotation of known pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/delaunay.hpp"
#include "analysis/rotation.hpp"
#include "analysis/strain.hpp"

namespace grainlab::test {
namespace {

using analysis::Neighbourhood;

// A jittered cubic lattice of n^3 grains, spacing 1.
std::vector<Vec3> jittered_block(int n, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<Vec3> x;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) x.push_back({i + u(rng), j + u(rng), k + u(rng)});
  return x;
}

struct Mat {
  double a[3][3];
  Vec3 operator*(const Vec3& v) const {
    return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z, a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
            a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
  }
};

TEST(AnalysisStrain, DelaunayNeighboursAreSymmetricAndTheHullIsTheOuterLayer) {
  const auto x = jittered_block(10, 0.2, 1);
  const Neighbourhood nb = analysis::delaunay_neighbours(x);
  std::size_t hull = 0, interior_outer = 0, outer_missed = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t k = nb.offset[i]; k < nb.offset[i + 1]; ++k) {
      const std::uint32_t j = nb.adj[k];
      EXPECT_TRUE(std::binary_search(nb.adj.begin() + nb.offset[j], nb.adj.begin() + nb.offset[j + 1], std::uint32_t(i)));
    }
    hull += nb.boundary[i];
    const Vec3 p = x[i];
    const bool deep = p.x > 1.5 && p.x < 7.5 && p.y > 1.5 && p.y < 7.5 && p.z > 1.5 && p.z < 7.5;
    if (deep && nb.boundary[i]) ++interior_outer;
    const bool outer = std::min({p.x, p.y, p.z}) < 0.5 || std::max({p.x, p.y, p.z}) > 8.5;
    if (outer && !nb.boundary[i]) ++outer_missed;
  }
  std::printf("boundary grains %zu (outer layer 488), outer-layer grains missed %zu\n", hull, outer_missed);
  EXPECT_EQ(interior_outer, 0u) << "no grain two layers in is at the boundary";
  EXPECT_LT(outer_missed, 10u) << "the outer layer is the boundary (the hull alone holds ~70 of its 488)";
  EXPECT_LT(hull, 500u) << "and not the layer below it";
  // Mean degree of a random 3D Delaunay triangulation: ~15.5 (interior).
  double deg = 0;
  std::size_t inner = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!nb.boundary[i]) { deg += double(nb.degree(i)); ++inner; }
  EXPECT_GT(deg / double(inner), 12.0);
  EXPECT_LT(deg / double(inner), 18.0);
  EXPECT_THROW(analysis::delaunay_neighbours({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 2, 0}}), std::exception);
}

TEST(AnalysisStrain, AffineFieldGivesItsStrainAtEveryGrainAndRotationNone) {
  const auto x0 = jittered_block(12, 0.25, 2);
  const Neighbourhood nb = analysis::delaunay_neighbours(x0);
  // A pure stretch (symmetric F): U - I = F - I exactly; eps_v = 1 - det F.
  const Mat F{{{1.02, 0.01, -0.005}, {0.01, 0.97, 0.004}, {-0.005, 0.004, 1.01}}};
  std::vector<Vec3> x1(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) x1[i] = F * x0[i] + Vec3{0.3, -0.2, 0.1};
  const auto s = analysis::best_fit_strain(nb, x0, x1);
  const double det = F.a[0][0] * (F.a[1][1] * F.a[2][2] - F.a[1][2] * F.a[2][1]) -
                     F.a[0][1] * (F.a[1][0] * F.a[2][2] - F.a[1][2] * F.a[2][0]) +
                     F.a[0][2] * (F.a[1][0] * F.a[2][1] - F.a[1][1] * F.a[2][0]);
  const double tr = F.a[0][0] + F.a[1][1] + F.a[2][2] - 3;
  double dev2 = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double e = F.a[a][b] - (a == b) - (a == b) * tr / 3;
      dev2 += e * e;
    }
  const double eps_s = std::sqrt(2.0 / 3.0 * dev2);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    ASSERT_TRUE(s.valid[i]) << i;  // hull grains too: their neighbours still span 3D
    EXPECT_NEAR(s.strain[i][0], 0.02, 1e-12);
    EXPECT_NEAR(s.strain[i][1], -0.03, 1e-12);
    EXPECT_NEAR(s.strain[i][3], 0.01, 1e-12);
    EXPECT_NEAR(s.strain[i][4], -0.005, 1e-12);
    EXPECT_NEAR(s.strain[i][5], 0.004, 1e-12);
    EXPECT_NEAR(s.eps_v[i], 1 - det, 1e-12);
    EXPECT_NEAR(s.eps_s[i], eps_s, 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, x0.size());
  // A rigid rotation by 30 degrees about a tilted axis, plus a translation: no strain at all
  // (the small-strain sym(L) would show 1 - cos 30 = 13 %).
  const Vec3 axis = normalized(Vec3{1, 2, 3});
  const Quat q = quat_from_rotation_vector((M_PI / 6) * axis);
  for (std::size_t i = 0; i < x0.size(); ++i) x1[i] = rotate(q, x0[i]) + Vec3{1, 2, 3};
  const auto r = analysis::best_fit_strain(nb, x0, x1);
  for (std::size_t i = 0; i < x0.size(); ++i) {
    for (double e : r.strain[i]) EXPECT_NEAR(e, 0.0, 1e-12);
    EXPECT_NEAR(r.eps_v[i], 0.0, 1e-12);
    EXPECT_NEAR(r.eps_s[i], 0.0, 1e-12);
  }
  // Simple shear gamma = 0.01: eps_s = gamma / sqrt(3) to first order.
  for (std::size_t i = 0; i < x0.size(); ++i) x1[i] = x0[i] + Vec3{0.01 * x0[i].z, 0, 0};
  const auto ss = analysis::best_fit_strain(nb, x0, x1);
  EXPECT_NEAR(ss.eps_s[500] / (0.01 / std::sqrt(3.0)), 1.0, 1e-4);
  EXPECT_NEAR(ss.eps_v[500], 0.0, 1e-12);
}

// A band volume as one body (the LS-DEM study's band-volume strain): the grains of a slab
// sheared by gamma along t and opened by delta along n give U - I = sym(gamma t n + delta n n)
// (small increments) and the dilatancy angle atan(delta / gamma); grains outside the mask and
// a rigid motion added change nothing.
TEST(AnalysisStrain, RegionStrainOfAShearedDilatingBandGivesItsDilatancyAngle) {
  const auto x0 = jittered_block(12, 0.2, 4);
  const Vec3 n = normalized(Vec3{0.3, -0.2, 1}), t = normalized(cross(n, Vec3{1, 0, 0}));
  const double gamma = 2e-4, delta = 5e-5, w = 1e-4;  // w: a small rigid rotation about z
  std::vector<Vec3> x1(x0.size());
  std::vector<std::uint8_t> mask(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const double h = dot(n, x0[i] - Vec3{5.5, 5.5, 5.5});
    mask[i] = std::fabs(h) < 2;
    const Vec3 u = mask[i] ? h * (gamma * t + delta * n) : Vec3{1e-3, 0, 0} * double(i % 7);  // (outside: anything)
    const Vec3 y = x0[i] + u;
    x1[i] = Vec3{y.x - w * y.y, y.y + w * y.x, y.z} + Vec3{0.01, 0.02, -0.03};
  }
  const auto r = analysis::region_strain(x0, x1, mask);
  ASSERT_TRUE(r.valid);
  const double e[6] = {gamma * t.x * n.x + delta * n.x * n.x, gamma * t.y * n.y + delta * n.y * n.y,
                       gamma * t.z * n.z + delta * n.z * n.z, 0.5 * gamma * (t.x * n.y + t.y * n.x) + delta * n.x * n.y,
                       0.5 * gamma * (t.x * n.z + t.z * n.x) + delta * n.x * n.z,
                       0.5 * gamma * (t.y * n.z + t.z * n.y) + delta * n.y * n.z};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(r.strain[std::size_t(k)], e[k], 2e-7) << k;
  EXPECT_NEAR(analysis::dilatancy_angle_deg(r), std::atan(delta / gamma) * 180 / M_PI, 0.05);
  // Compaction (delta < 0): psi < 0.
  std::vector<Vec3> x2(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) x2[i] = x0[i] + dot(n, x0[i]) * (gamma * t - delta * n);
  EXPECT_NEAR(analysis::dilatancy_angle_deg(analysis::region_strain(x0, x2, mask)), -std::atan(delta / gamma) * 180 / M_PI, 0.05);
}

TEST(AnalysisStrain, PairEffectiveStrainOfKnownPairs) {
  // Unchanged: 0. Stretched by lambda along the branch: D = diag(lambda - 1, 0, 0).
  EXPECT_DOUBLE_EQ(analysis::pair_effective_strain({1, 0, 0}, {1, 0, 0}), 0.0);
  EXPECT_NEAR(analysis::pair_effective_strain({1, 0, 0}, {1.1, 0, 0}), std::sqrt(2.0 / 3.0) * 0.1, 1e-15);
  // Turned by theta at constant length: D = R - I, |D|^2 = 4 (1 - cos theta).
  const double th = 0.2;
  EXPECT_NEAR(analysis::pair_effective_strain({2, 0, 0}, {2 * std::cos(th), 2 * std::sin(th), 0}),
              std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(th))), 1e-14);
  // A grain's effective strain is the mean over its neighbours: uniform stretch of 1 % along
  // x gives every pair sqrt(2/3) (lambda - 1) with lambda from its own direction.
  const auto x0 = jittered_block(6, 0.2, 3);
  const auto nb = analysis::delaunay_neighbours(x0);
  std::vector<Vec3> x1 = x0;
  const auto zero = analysis::effective_strain(nb, x0, x1);
  for (double g : zero) EXPECT_EQ(g, 0.0);
  for (auto& p : x1) p *= 1.01;  // isotropic: every pair lambda = 1.01, theta = 0
  const auto iso = analysis::effective_strain(nb, x0, x1);
  for (double g : iso) EXPECT_NEAR(g, std::sqrt(2.0 / 3.0) * 0.01, 1e-12);
}

// The paper's rotation from the branch's spherical angles (eqs 5-8) against the smallest one.
TEST(AnalysisStrain, PairEffectiveStrainWithTheSphericalAngleRotation) {
  using analysis::PairRotation;
  auto gamma = [](const Vec3& a, const Vec3& b, PairRotation r) { return analysis::pair_effective_strain(a, b, r); };
  auto dir = [](double elevation, double azimuth) {
    return Vec3{std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
  };
  // A stretch along the branch, in any direction: the same, sqrt(2/3) |lambda - 1|.
  const Vec3 e = dir(0.4, 1.1);
  EXPECT_NEAR(gamma(e, 1.05 * e, PairRotation::Spherical), std::sqrt(2.0 / 3.0) * 0.05, 1e-14);
  EXPECT_NEAR(gamma(e, e, PairRotation::Spherical), 0.0, 1e-15);
  // A change of elevation only (in the branch's vertical plane): the same as the smallest.
  const double th = 0.3;
  EXPECT_NEAR(gamma(dir(0.2, 0.7), dir(0.2 + th, 0.7), PairRotation::Spherical), std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(th))), 1e-14);
  EXPECT_NEAR(gamma(dir(0.2, 0.7), dir(0.2 + th, 0.7), PairRotation::Smallest), std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(th))), 1e-14);
  // An azimuth change dg at elevation b: the frame turns about z by dg, |D|^2 = 4 (1 - cos dg);
  // the smallest rotation turns the branch by theta, cos theta = cos^2 b cos dg + sin^2 b.
  for (double b : {0.0, 0.5, 1.2}) {
    const double dg = 0.25;
    const double ct = std::cos(b) * std::cos(b) * std::cos(dg) + std::sin(b) * std::sin(b);
    EXPECT_NEAR(gamma(dir(b, 0.3), dir(b, 0.3 + dg), PairRotation::Spherical), std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(dg))), 1e-14) << b;
    EXPECT_NEAR(gamma(dir(b, 0.3), dir(b, 0.3 + dg), PairRotation::Smallest), std::sqrt(2.0 / 3.0 * 4 * (1 - ct)), 1e-14) << b;
    // With a stretch lambda too, F = Rz(dg) (I + (lambda - 1) e e^T):
    // |D|^2 = lambda^2 + 5 - 2 (1 + 2 cos dg) - 2 (lambda - 1) cos theta.
    const double l = 1.02;
    EXPECT_NEAR(gamma(dir(b, 0.3), l * dir(b, 0.3 + dg), PairRotation::Spherical),
                std::sqrt(2.0 / 3.0 * (l * l + 5 - 2 * (1 + 2 * std::cos(dg)) - 2 * (l - 1) * ct)), 1e-13) << b;
  }
  // A near-vertical branch tipping over the pole by 0.02 rad: its azimuth turns by pi, so the
  // spherical frame turns a half turn about z (|D|^2 close to 8); the smallest rotation is 0.02.
  const Vec3 a0 = dir(M_PI / 2 - 0.01, 0.0), a1 = dir(M_PI / 2 - 0.01, M_PI);
  EXPECT_NEAR(gamma(a0, a1, PairRotation::Smallest), std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(0.02))), 1e-12);
  EXPECT_GT(gamma(a0, a1, PairRotation::Spherical), std::sqrt(2.0 / 3.0 * 7.9));
  // A vertical branch has azimuth 0: its frame is (z, y, z x y = -x); stretching it is a stretch.
  EXPECT_NEAR(gamma({0, 0, 1}, {0, 0, 1.1}, PairRotation::Spherical), std::sqrt(2.0 / 3.0) * 0.1, 1e-14);
  // The grain means use the chosen rotation: a rigid turn about z by 0.1 rad gives every pair
  // 4 (1 - cos 0.1) with the spherical frame.
  const auto x0 = jittered_block(5, 0.2, 4);
  const auto nb = analysis::delaunay_neighbours(x0);
  std::vector<Vec3> x1(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i)
    x1[i] = {std::cos(0.1) * x0[i].x - std::sin(0.1) * x0[i].y, std::sin(0.1) * x0[i].x + std::cos(0.1) * x0[i].y, x0[i].z};
  for (double g : analysis::effective_strain(nb, x0, x1, PairRotation::Spherical))
    EXPECT_NEAR(g, std::sqrt(2.0 / 3.0 * 4 * (1 - std::cos(0.1))), 1e-12);
}

TEST(AnalysisStrain, IncrementalRotationOfKnownQuaternionPairs) {
  const Vec3 axis = normalized(Vec3{0, 1, 1});
  const Quat q0 = quat_from_rotation_vector(Vec3{0.3, -0.1, 0.2});
  for (double angle : {0.0, 1e-6, 0.5, 2.0, 3.1}) {
    const Quat dq = quat_from_rotation_vector(angle * axis);
    const auto r = analysis::incremental_rotation(q0, dq * q0);
    EXPECT_NEAR(r.angle, angle, 1e-12) << angle;
    if (angle > 0) {
      EXPECT_NEAR(dot(r.axis, axis), 1.0, 1e-9) << angle;
    }
    // The same rotation with the other sign of the quaternion.
    const Quat neg{-(dq * q0).w, -(dq * q0).x, -(dq * q0).y, -(dq * q0).z};
    EXPECT_NEAR(analysis::incremental_rotation(q0, neg).angle, angle, 1e-12);
  }
  // Half a turn the long way round is still pi - not 2 pi - and 350 degrees is 10.
  const Quat big = quat_from_rotation_vector((350.0 * M_PI / 180) * axis);
  EXPECT_NEAR(analysis::incremental_rotation(Quat{}, big).angle * 180 / M_PI, 10.0, 1e-9);
}

}  // namespace
}  // namespace grainlab::test
