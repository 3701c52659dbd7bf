// Shear-band detection on synthetic fields of known geometry: simple shear in a slab inside a
// rigid block (through the best-fit strain, so the whole chain is tested), two crossing
// bands, an axisymmetric double cone, and a field without localisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/band.hpp"
#include "analysis/delaunay.hpp"
#include "analysis/strain.hpp"

namespace grainlab::test {
namespace {

// Jittered cubic lattice, spacing 1 (= D50), n^3 grains with corner at the origin.
std::vector<Vec3> block(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::vector<Vec3> x;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) x.push_back({i + u(rng), j + u(rng), k + u(rng)});
  return x;
}

Vec3 unit_normal(double inclination_deg, double orientation_deg) {
  const double t = inclination_deg * M_PI / 180, p = orientation_deg * M_PI / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

double angle_deg(const Vec3& a, const Vec3& b) { return std::acos(std::min(1.0, std::fabs(dot(a, b)))) * 180 / M_PI; }

std::vector<std::uint8_t> usable_of(const analysis::Neighbourhood& nb) {
  std::vector<std::uint8_t> u(nb.size());
  for (std::size_t i = 0; i < nb.size(); ++i) u[i] = !nb.boundary[i];
  return u;
}

TEST(AnalysisBand, SimpleShearSlabInARigidBlockIsFoundWithItsPlaneAndThickness) {
  // 36^3 grains; a slab of thickness 4 D50 through the centre, inclined 55 degrees, azimuth
  // 30: the grains above it move rigidly by gamma t along the slab's dip, those inside in
  // proportion (simple shear gamma = 0.05), those below not at all.
  const int n = 36;
  const auto x0 = block(n, 11);
  const double t = 4, gamma = 0.05;
  const Vec3 nrm = unit_normal(55, 30), c{17.5, 17.5, 17.5};
  const Vec3 dip = normalized(cross(nrm, cross(Vec3{0, 0, 1}, nrm)));  // in the plane, steepest
  std::vector<Vec3> x1(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const double d = dot(nrm, x0[i] - c);
    x1[i] = x0[i] + gamma * std::clamp(d + t / 2, 0.0, t) * dip;
  }
  const auto nb = analysis::delaunay_neighbours(x0);
  const auto s = analysis::best_fit_strain(nb, x0, x1);
  analysis::BandOptions opt;
  opt.d50 = 1;
  const auto r = analysis::find_bands(x0, s.eps_s, usable_of(nb), opt);
  ASSERT_EQ(r.kind, analysis::BandKind::Single) << analysis::band_kind_name(r.kind);
  const auto& b = r.surfaces[0];
  std::printf("slab: inclination %.3f orientation %.3f thickness %.3f D50, %zu band grains, point (%.2f %.2f %.2f)\n",
              b.inclination_deg, b.orientation_deg, b.thickness, r.n_band_grains, b.point.x, b.point.y, b.point.z);
  EXPECT_LT(angle_deg(b.normal, nrm), 1.0);
  EXPECT_NEAR(b.inclination_deg, 55, 1.0);
  EXPECT_NEAR(b.orientation_deg, 30, 2.0);
  EXPECT_NEAR(b.thickness / t, 1.0, 0.1);
  EXPECT_NEAR(dot(nrm, b.point - c), 0.0, 0.5) << "the plane runs through the slab's middle";
  // in_band: the grains inside the slab, by its measured thickness.
  std::size_t wrong = 0, inside = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    if (nb.boundary[i]) continue;
    const double d = std::fabs(dot(nrm, x0[i] - c));
    if (d < t / 2 - 0.5) { ++inside; wrong += r.in_band[i] != 1; }
    if (d > t / 2 + 0.5) wrong += r.in_band[i] != 0;
  }
  EXPECT_GT(inside, 3000u);
  EXPECT_LT(double(wrong), 0.01 * double(x0.size()));
}

// A field of background noise (uniform in [0, 0.2]) with values from 1 at the edges to 1.5 at
// the centre within t/2 of any surface (a band's strain peaks inside it: with a flat top over
// a fifth of the grains, mean + 2 sd would lie above every value).
template <class Dist>
std::vector<double> banded_field(const std::vector<Vec3>& x, double t, Dist&& distance, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 0.2);
  std::vector<double> f(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = distance(x[i]);
    f[i] = d < t / 2 ? 1.5 - d / t : u(rng);
  }
  return f;
}

// The band volume of a given thickness (the LS-DEM study's 10 D50): every usable grain within
// 5 D50 of the found plane, and no other.
TEST(AnalysisBand, BandVolumeOfAGivenThickness) {
  const auto x = block(36, 16);
  const auto nb = analysis::delaunay_neighbours(x);
  const Vec3 c{17.5, 17.5, 17.5}, nrm = unit_normal(50, 60);
  const auto f = banded_field(x, 3, [&](const Vec3& p) { return std::fabs(dot(nrm, p - c)); }, 5);
  analysis::BandOptions opt;
  opt.d50 = 1;
  opt.thickness_d50 = 10;
  const auto usable = usable_of(nb);
  const auto r = analysis::find_bands(x, f, usable, opt);
  ASSERT_EQ(r.kind, analysis::BandKind::Single);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!usable[i]) continue;
    const double d = std::fabs(analysis::surface_distance(r.surfaces[0], x[i]));
    EXPECT_EQ(r.in_band[i] != 0, d < 5.0) << i << " at " << d;
    inside += r.in_band[i] != 0;
  }
  EXPECT_GT(inside, 5000u);
  EXPECT_GT(r.contrast, 1.0);
  EXPECT_GT(r.core_share, 0.15);
  // The same surfaces as a band found elsewhere (the peak's, reused): the same volume, and on
  // moved grains the volume follows the distance rule.
  EXPECT_EQ(analysis::band_volume(r.surfaces, x, usable, opt), r.in_band);
  std::vector<Vec3> moved(x);
  for (Vec3& p : moved) p += 0.7 * r.surfaces[0].normal;
  const auto v = analysis::band_volume(r.surfaces, moved, usable, opt);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (usable[i]) { EXPECT_EQ(v[i] != 0, std::fabs(analysis::surface_distance(r.surfaces[0], moved[i])) < 5.0) << i; }
}

TEST(AnalysisBand, HistogramsInsideAndOutsideTheBand) {
  // 1000 grains: values 0 .. 0.999 in steps of 0.001; the upper half is the band.
  std::vector<double> f(1000);
  std::vector<std::uint8_t> usable(1000, 1), in_band(1000, 0);
  for (std::size_t i = 0; i < 1000; ++i) { f[i] = 0.001 * double(i); in_band[i] = i >= 500; }
  usable[3] = 0;
  f[7] = std::nan("");
  const auto h = analysis::band_histogram(f, usable, in_band, 10);
  ASSERT_EQ(h.edges.size(), 11u);
  EXPECT_NEAR(h.edges.back(), 0.990, 1e-9);  // value 988 (0-based) of the 998 sorted: the 99th percentile
  std::size_t ni = 0, no = 0;
  for (std::size_t b = 0; b < 10; ++b) { ni += h.inside[b]; no += h.outside[b]; }
  EXPECT_EQ(ni, 500u);
  EXPECT_EQ(no, 498u);
  EXPECT_EQ(h.outside[9], 0u);
  EXPECT_EQ(h.inside[0], 0u);
  EXPECT_GT(h.inside[9], 50u);  // (the values beyond the 99th percentile are in the last bin)
}

TEST(AnalysisBand, TwoCrossingBandsAreReportedAsTwo) {
  const auto x = block(36, 12);
  const auto nb = analysis::delaunay_neighbours(x);
  const Vec3 c{17.5, 17.5, 17.5}, n1 = unit_normal(60, 0), n2 = unit_normal(60, 180);
  const auto f = banded_field(x, 3, [&](const Vec3& p) {
    return std::min(std::fabs(dot(n1, p - c)), std::fabs(dot(n2, p - c)));
  }, 5);
  analysis::BandOptions opt;
  opt.d50 = 1;
  const auto r = analysis::find_bands(x, f, usable_of(nb), opt);
  ASSERT_EQ(r.kind, analysis::BandKind::X) << analysis::band_kind_name(r.kind);
  ASSERT_EQ(r.surfaces.size(), 2u);
  for (const auto& s : r.surfaces)
    std::printf("x band: inclination %.2f orientation %.2f thickness %.2f\n", s.inclination_deg, s.orientation_deg, s.thickness);
  const double a1 = std::min(angle_deg(r.surfaces[0].normal, n1), angle_deg(r.surfaces[1].normal, n1));
  const double a2 = std::min(angle_deg(r.surfaces[0].normal, n2), angle_deg(r.surfaces[1].normal, n2));
  EXPECT_LT(a1, 1.0);
  EXPECT_LT(a2, 1.0);
  for (const auto& s : r.surfaces) EXPECT_NEAR(s.thickness / 3, 1.0, 0.15);
}

TEST(AnalysisBand, ConicalBandIsReportedAsAxisymmetric) {
  // A cylinder of grains (radius 16, height 36) with a double cone |z - 18| = 0.8 r + 2.
  auto all = block(36, 13);
  std::vector<Vec3> x;
  for (const Vec3& p : all)
    if (std::hypot(p.x - 17.5, p.y - 17.5) < 16) x.push_back(p);
  const auto nb = analysis::delaunay_neighbours(x);
  analysis::BandSurface cone;
  cone.cone = true;
  cone.point = {17.5, 17.5, 18};
  cone.cone_offset = 2;
  cone.cone_slope = 0.8;
  const auto f = banded_field(x, 3, [&](const Vec3& p) { return std::fabs(analysis::surface_distance(cone, p)); }, 6);
  analysis::BandOptions opt;
  opt.d50 = 1;
  const auto r = analysis::find_bands(x, f, usable_of(nb), opt);
  ASSERT_EQ(r.kind, analysis::BandKind::Cone) << analysis::band_kind_name(r.kind);
  const auto& s = r.surfaces[0];
  std::printf("cone: apex z %.3f, offset %.3f, slope %.4f, inclination %.2f, thickness %.2f\n", s.point.z, s.cone_offset,
              s.cone_slope, s.inclination_deg, s.thickness);
  EXPECT_NEAR(s.inclination_deg, std::atan(0.8) * 180 / M_PI, 1.5);
  EXPECT_NEAR(s.point.z, 18, 1.0);
  EXPECT_NEAR(s.thickness / 3, 1.0, 0.15);
}

TEST(AnalysisBand, NoLocalisationIsReportedAsNone) {
  const auto x = block(30, 14);
  const auto nb = analysis::delaunay_neighbours(x);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(1, 0.1);
  std::vector<double> f(x.size());
  for (double& v : f) v = g(rng);
  analysis::BandOptions opt;
  opt.d50 = 1;
  const auto r = analysis::find_bands(x, f, usable_of(nb), opt);
  EXPECT_EQ(r.kind, analysis::BandKind::None) << analysis::band_kind_name(r.kind);
  EXPECT_GT(r.n_band_grains, 200u) << "mean + 2 sd of a normal field still selects 2 %";
}

// The false band of small membrane specimens: random strain inside, and a strained layer of
// grains along the membrane (all around, or on one side only). No band crosses the specimen,
// so none must be reported.
TEST(AnalysisBand, StrainedBoundaryLayerWithoutABandIsNone) {
  auto all = block(36, 15);
  std::vector<Vec3> x;
  for (const Vec3& p : all)
    if (std::hypot(p.x - 17.5, p.y - 17.5) < 16) x.push_back(p);
  const auto nb = analysis::delaunay_neighbours(x);
  for (const bool one_side : {false, true}) {
    std::mt19937_64 rng(21);
    std::normal_distribution<double> g(1, 0.1);
    std::vector<double> f(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double r = std::hypot(x[i].x - 17.5, x[i].y - 17.5);
      const bool layer = r > 13.5 && (!one_side || x[i].x > 17.5);
      f[i] = g(rng) + (layer ? 2.0 : 0.0);
    }
    analysis::BandOptions opt;
    opt.d50 = 1;
    const auto r = analysis::find_bands(x, f, usable_of(nb), opt);
    EXPECT_EQ(r.kind, analysis::BandKind::None) << (one_side ? "one side: " : "all around: ") << analysis::band_kind_name(r.kind)
                                                << " inclination " << (r.surfaces.empty() ? 0.0 : r.surfaces[0].inclination_deg)
                                                << ", contrast " << r.contrast;
  }
}

// 2D (planar): a jittered square lattice of 40 x 80 grains (the biaxial specimen's shape),
// a band of thickness 3 rising to the right at 55 degrees, then an X of two (55 and 125).
std::vector<Vec3> sheet(int nx, int ny, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::vector<Vec3> x;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) x.push_back({i + u(rng), j + u(rng), 0});
  return x;
}

TEST(AnalysisBand, PlanarBandsAreLinesWithTheirInclinationFromTheHorizontal) {
  const auto x = sheet(40, 80, 17);
  std::vector<std::uint8_t> usable(x.size(), 1);
  const Vec3 c{19.5, 39.5, 0};
  auto normal_of = [](double deg) {  // the normal of a line at `deg` from +x
    const double a = deg * M_PI / 180;
    return Vec3{-std::sin(a), std::cos(a), 0};
  };
  analysis::BandOptions opt;
  opt.d50 = 1;
  opt.planar = true;
  {
    const Vec3 n = normal_of(55);
    const auto f = banded_field(x, 3, [&](const Vec3& p) { return std::fabs(dot(n, p - c)); }, 7);
    const auto r = analysis::find_bands(x, f, usable, opt);
    ASSERT_EQ(r.kind, analysis::BandKind::Single) << analysis::band_kind_name(r.kind);
    EXPECT_NEAR(r.surfaces[0].inclination_deg, 55, 1.0);
    EXPECT_NEAR(r.surfaces[0].orientation_deg, 55, 1.0);
    EXPECT_NEAR(r.surfaces[0].normal.z, 0, 1e-12);
    EXPECT_NEAR(r.surfaces[0].thickness / 3, 1.0, 0.15);
  }
  {
    const Vec3 n1 = normal_of(55), n2 = normal_of(125);
    const auto f = banded_field(x, 3, [&](const Vec3& p) { return std::min(std::fabs(dot(n1, p - c)), std::fabs(dot(n2, p - c))); }, 8);
    const auto r = analysis::find_bands(x, f, usable, opt);
    ASSERT_EQ(r.kind, analysis::BandKind::X) << analysis::band_kind_name(r.kind);
    std::vector<double> o = {r.surfaces[0].orientation_deg, r.surfaces[1].orientation_deg};
    std::sort(o.begin(), o.end());
    EXPECT_NEAR(o[0], 55, 1.0);
    EXPECT_NEAR(o[1], 125, 1.0);
    for (const auto& s : r.surfaces) EXPECT_NEAR(s.inclination_deg, 55, 1.0);
  }
}

TEST(AnalysisBand, ProfileWidthOfATopHat) {
  analysis::Profile p;
  for (int b = -20; b <= 20; ++b) {
    p.distance.push_back(0.5 * b);
    p.mean.push_back(std::fabs(0.5 * b) <= 2.0 ? 3.0 : 1.0);  // 9 bins up (-2 .. 2) of width 0.5
    p.count.push_back(10);
  }
  // Half level 2: crossings midway between 2 and 2.5 on each side: 4.5.
  EXPECT_NEAR(analysis::profile_fwhm(p, 3), 4.5, 1e-12);
  for (double& m : p.mean) m = 1;
  EXPECT_TRUE(std::isnan(analysis::profile_fwhm(p, 3)));
}

}  // namespace
}  // namespace grainlab::test
