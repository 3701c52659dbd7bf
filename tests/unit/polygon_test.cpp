// Random polygons of the crushable-polygon study (eqs 1-4) and the discs that stand for them:
// vertex counts, angles and radii as the equations draw them, convexity without radial noise,
// simple polygons with it; a mesh whose discs keep the polygon's area and centroid.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "shapes/clump.hpp"
#include "shapes/polygon.hpp"

namespace grainlab::test {
namespace {

constexpr double kPi = 3.141592653589793;

double cross_z(const Vec3& a, const Vec3& b, const Vec3& c) { return (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x); }

TEST(Polygon, VertexCountsAreUniformOverTheRange) {
  shapes::RandomPolygonDef d;  // 5 to 9 vertices, the study's
  Rng rng(3);
  std::array<int, 10> seen{};
  const int draws = 20000;
  for (int k = 0; k < draws; ++k) {
    const auto p = shapes::random_polygon(d, 1.0, rng);
    ASSERT_GE(p.size(), 5u);
    ASSERT_LE(p.size(), 9u);
    ++seen[p.size()];
  }
  for (int n = 5; n <= 9; ++n) EXPECT_NEAR(seen[n] / double(draws), 0.2, 0.012) << n;  // (4 sigma: 0.011)
  d.vertices_min = d.vertices_max = 7;
  EXPECT_EQ(shapes::random_polygon(d, 1.0, rng).size(), 7u);
}

TEST(Polygon, WithoutRadialNoiseConvexOnTheCircleWithTheAnglesOfEqs2And3) {
  shapes::RandomPolygonDef d;
  d.angle_noise = 0.4;
  Rng rng(11);
  for (int k = 0; k < 500; ++k) {
    const auto p = shapes::random_polygon(d, 0.008, rng);
    const std::size_t n = p.size();
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 &a = p[i], &b = p[(i + 1) % n], &c = p[(i + 2) % n];
      EXPECT_NEAR(std::hypot(a.x, a.y), 0.008, 1e-15);
      EXPECT_GT(cross_z(a, b, c), 0) << "convex, counter-clockwise";
      // Each step is 2 pi [1 + (2u - 1) delta] / n scaled to close: within (1 +- delta) / (1 -+ delta).
      double step = std::atan2(b.y, b.x) - std::atan2(a.y, a.x);
      if (step <= 0) step += 2 * kPi;
      total += step;
      EXPECT_GE(step, 2 * kPi / n * (1 - d.angle_noise) / (1 + d.angle_noise) - 1e-12);
      EXPECT_LE(step, 2 * kPi / n * (1 + d.angle_noise) / (1 - d.angle_noise) + 1e-12);
    }
    EXPECT_NEAR(total, 2 * kPi, 1e-12);
    EXPECT_NEAR(std::atan2(p.back().y, p.back().x), 0.0, 1e-12);  // the last vertex closes the turn
  }
  // No angle noise: the regular polygon.
  d.angle_noise = 0;
  d.vertices_min = d.vertices_max = 6;
  const auto hex = shapes::random_polygon(d, 1.0, rng);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(hex[i].x, std::cos((i + 1) * kPi / 3), 1e-12);
    EXPECT_NEAR(hex[i].y, std::sin((i + 1) * kPi / 3), 1e-12);
  }
}

TEST(Polygon, RadialNoiseMakesSimpleConcavePolygons) {
  shapes::RandomPolygonDef d;
  d.angle_noise = 0.3;
  d.radial_noise = 0.3;
  Rng rng(5);
  int concave = 0;
  for (int k = 0; k < 300; ++k) {
    const auto p = shapes::random_polygon(d, 1.0, rng);
    bool reflex = false;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rho = std::hypot(p[i].x, p[i].y);
      EXPECT_GE(rho, 0.2 - 1e-12);  // 1 + lambda g >= 0.2
      reflex |= cross_z(p[i], p[(i + 1) % p.size()], p[(i + 2) % p.size()]) < 0;
    }
    concave += reflex;
    EXPECT_NO_THROW(shapes::polygon_mass(p, 1.0)) << "simple (polygon_mass refuses crossing edges)";
  }
  EXPECT_GT(concave, 100);
  EXPECT_LT(concave, 300);
}

TEST(Polygon, LargeAngleNoiseOnFewVerticesStaysSimple) {
  // n = 4 with delta = 0.9: an edge could span more than half a turn, and with radial noise
  // the polygon would cross itself; such angles are drawn again.
  shapes::RandomPolygonDef d;
  d.vertices_min = d.vertices_max = 4;
  d.angle_noise = 0.9;
  d.radial_noise = 0.3;
  Rng rng(21);
  for (int k = 0; k < 3000; ++k) {
    const auto p = shapes::random_polygon(d, 1.0, rng);
    for (std::size_t i = 0; i < p.size(); ++i) {
      double step = std::atan2(p[(i + 1) % 4].y, p[(i + 1) % 4].x) - std::atan2(p[i].y, p[i].x);
      if (step <= 0) step += 2 * kPi;
      ASSERT_LT(step, kPi) << k;
    }
    ASSERT_NO_THROW(shapes::polygon_mass(p, 1.0)) << k;
  }
}

TEST(Polygon, SameSeedSamePolygon) {
  shapes::RandomPolygonDef d;
  d.angle_noise = 0.5;
  d.radial_noise = 0.2;
  Rng a(42), b(42), c(43);
  const auto pa = shapes::random_polygon(d, 1.0, a), pb = shapes::random_polygon(d, 1.0, b);
  const auto pc = shapes::random_polygon(d, 1.0, c);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i], pb[i]);
  EXPECT_FALSE(pa.size() == pc.size() && pa[0] == pc[0]);
}

TEST(Polygon, DiscsKeepTheAreaAndCentroidOfTheirPolygon) {
  // The study's grains: d* 9-21 mm, about 15 discs each (44,074 discs for 2,918 grains); 8 mm
  // cells give about 20 for d* = 16 mm (docs/models/polygon_grains.md).
  shapes::RandomPolygonDef d;
  d.angle_noise = 0.4;
  Rng rng(8);
  std::size_t convex_discs = 0;
  for (const double lambda : {0.0, 0.3}) {
    d.radial_noise = lambda;
    for (int k = 0; k < 40; ++k) {
      auto p = shapes::random_polygon(d, 1.0, rng);
      const double scale = 0.008 / shapes::equivalent_radius(p);  // d* = 16 mm
      for (Vec3& v : p) v = v * scale;
      EXPECT_NEAR(shapes::equivalent_radius(p), 0.008, 1e-15);
      const double h = 0.008;
      const shapes::PolygonDiscs discs = shapes::polygon_discs(p, h);
      const shapes::MassProperties mp = shapes::polygon_mass(p, 1.0);
      double area = 0;
      Vec3 moment;
      for (std::size_t i = 0; i < discs.centres.size(); ++i) {
        area += discs.areas[i];
        moment += discs.areas[i] * discs.centres[i];
        EXPECT_NEAR(kPi * discs.radii[i] * discs.radii[i], discs.areas[i], 1e-15);
      }
      EXPECT_NEAR(area / mp.volume, 1.0, 1e-12);
      EXPECT_LT(norm(moment / area - mp.centroid), 1e-12 * 0.008);
      EXPECT_LE(discs.longest_edge, h * (1 + 1e-12));
      EXPECT_GE(discs.centres.size(), 4u);
      EXPECT_LE(discs.centres.size(), 60u);
      if (lambda == 0) convex_discs += discs.centres.size();
    }
  }
  std::printf("convex grains of d* = 16 mm, mesh_size 8 mm: %.1f discs per grain\n", convex_discs / 40.0);
  EXPECT_GT(convex_discs / 40.0, 10.0);  // of the order of the study's 15
  EXPECT_LT(convex_discs / 40.0, 30.0);
  // Finer meshes make more discs, about area / (0.433 h^2) of them or more.
  auto sq = std::vector<Vec3>{{0, 0, 0}, {0.01, 0, 0}, {0.01, 0.01, 0}, {0, 0.01, 0}};
  const std::size_t coarse = shapes::polygon_discs(sq, 0.004).centres.size(), fine = shapes::polygon_discs(sq, 0.001).centres.size();
  EXPECT_GT(fine, 3 * coarse);
  EXPECT_GE(double(fine), 1e-4 / (0.433 * 1e-6));
}

TEST(Polygon, BadKeysAreRefused) {
  shapes::RandomPolygonDef d;
  EXPECT_NO_THROW(shapes::check_random_polygon(d, "here"));
  d.vertices_min = 2;
  EXPECT_THROW(shapes::check_random_polygon(d, "here"), InputError);
  d = {};
  d.vertices_max = 4;  // below n_min = 5
  EXPECT_THROW(shapes::check_random_polygon(d, "here"), InputError);
  d = {};
  d.angle_noise = 1.0;
  EXPECT_THROW(shapes::check_random_polygon(d, "here"), InputError);
  d = {};
  d.radial_noise = -0.1;
  try {
    shapes::check_random_polygon(d, "scenario.toml:12 [[generate]].polygon");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.toml:12 [[generate]].polygon: radial_noise = -0.1"), std::string::npos) << e.what();
  }
  const auto sq = std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_THROW(shapes::polygon_discs(sq, 0.0), InputError);
  EXPECT_THROW(shapes::polygon_discs(sq, 1e-3), InputError);  // a million cells
}

}  // namespace
}  // namespace grainlab::test
