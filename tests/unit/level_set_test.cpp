// Level-set templates: distance, normal, nodes, mass properties against analytic shapes
// (the YADE checkLSdem set-ups, ../shared/reference/verification.md section 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "shapes/level_set.hpp"
#include "shapes/sources.hpp"

namespace grainlab::shapes {
namespace {

double beta(double a, double b) { return std::tgamma(a) * std::tgamma(b) / std::tgamma(a + b); }
// Barr (1995): V = 2/3 a b c e_e e_n B(e_e/2, e_e/2) B(e_n, e_n/2).
double superellipsoid_volume(const Vec3& r, double ee, double en) {
  return 2.0 / 3.0 * r.x * r.y * r.z * ee * en * beta(ee / 2, ee / 2) * beta(en, en / 2);
}

TEST(LevelSet, SphereDistanceNormalVolumeNodes) {
  const LevelSetShape s =
      make_level_set_shape("sphere", sphere_implicit(1.0), {-1, -1, -1}, {1, 1, 1}, 0.05, 2000);
  EXPECT_NEAR(s.volume, 4.0 / 3.0 * M_PI, 0.005 * 4.0 / 3.0 * M_PI);
  EXPECT_NEAR(s.equivalent_radius, 1.0, 0.002);
  for (const Vec3& p : {Vec3{0.11, 0.02, 0.08}, Vec3{0.5, -0.3, 0.2}, Vec3{0.7, 0.7, 0.1}, Vec3{0.0, 0.99, 0.1}}) {
    Vec3 g;
    const double v = s.grid.value_gradient(p, g);
    EXPECT_NEAR(v, norm(p) - 1.0, 0.005) << p.x;
    EXPECT_LT(norm(normalized(g) - normalized(p)), 0.06) << p.x;
  }
  // Outside the grid the value is an upper bound of the distance, close to it.
  for (const Vec3& p : {Vec3{2, 2, 2}, Vec3{100, 100, 100}, Vec3{0, 0, 1.5}}) {
    const double v = s.grid.value(p), exact = norm(p) - 1.0;
    EXPECT_GE(v, exact - 1e-3) << p.x;
    EXPECT_LE(v, exact * 1.05 + 1e-3) << p.x;
  }
  double area = 0;
  for (const SurfaceNode& n : s.nodes) {
    EXPECT_NEAR(norm(n.position()), 1.0, 1e-3);
    EXPECT_NEAR(s.grid.value(n.position()), 0.0, 2e-3);  // and on the grid's zero set within h^2/R
    area += n.area;
  }
  EXPECT_NEAR(area, 4 * M_PI, 0.01 * 4 * M_PI);
  EXPECT_EQ(s.nodes.size(), 2000u);
  // Isotropic inertia 2/5 V R^2 per unit density.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s.inertia_per_density[a], 0.4 * 4.0 / 3.0 * M_PI, 0.01 * 0.4 * 4.0 / 3.0 * M_PI);
}

TEST(LevelSet, SuperellipsoidVolumeConverges) {
  const Vec3 r{0.5, 1.2, 1.0};
  const double exact = superellipsoid_volume(r, 0.1, 0.5);
  double last_err = 1e9;
  for (double h : {0.1, 0.05, 0.025}) {
    const MassProperties mp = mass_properties(build_level_set(superellipsoid_implicit(r, 0.1, 0.5), -1.0 * r, r, h));
    const double err = std::fabs(mp.volume / exact - 1.0);
    EXPECT_LT(err, last_err) << "h = " << h;
    last_err = err;
  }
  EXPECT_LT(last_err, 0.01);
}

TEST(LevelSet, ShapeEOfDuriezGalusinski) {
  // r = (0.4, 1, 0.8), (eps_e, eps_n) = (0.4, 1.6): V = 1.0864026569757073,
  // I = (0.3184099792, 0.1283513094, 0.2624619725) per unit density.
  const Vec3 r{0.4, 1.0, 0.8};
  // 8 cells per minimum diameter; target |V/V_th - 1| < 0.2 % (verification.md section 3).
  const LevelSetShape s =
      make_level_set_shape("E", superellipsoid_implicit(r, 0.4, 1.6), -1.0 * r, r, 0.8 / 8, 1000);
  EXPECT_NEAR(s.volume / 1.0864026569757073, 1.0, 0.002);
  // Principal moments, ascending: about y, z, x.
  EXPECT_NEAR(s.inertia_per_density.x / 0.1283513094, 1.0, 0.015);
  EXPECT_NEAR(s.inertia_per_density.y / 0.2624619725, 1.0, 0.015);
  EXPECT_NEAR(s.inertia_per_density.z / 0.3184099792, 1.0, 0.015);
}

TEST(LevelSet, EllipsoidPrincipalFrameAndCentroid) {
  // An ellipsoid given off-centre and rotated comes back centred, on its principal axes, with
  // I = V/5 (b^2 + c^2), ...
  const Vec3 a{0.6, 1.0, 0.4};
  const Quat q = normalized(Quat{0.9, 0.2, -0.3, 0.25});
  const Vec3 shift{0.3, -0.2, 0.5};
  const Implicit base = ellipsoid_implicit(a);
  const Implicit moved = [&](const Vec3& x) { return base(rotate(conj(q), x - shift)); };
  const double R = 1.0;
  const LevelSetShape s = make_level_set_shape("ell", moved, shift - Vec3{R, R, R}, shift + Vec3{R, R, R}, 0.03, 500);
  const double V = 4.0 / 3.0 * M_PI * a.x * a.y * a.z;
  EXPECT_NEAR(s.volume / V, 1.0, 0.005);
  const MassProperties mp = mass_properties(s.grid);
  EXPECT_LT(norm(mp.centroid), 0.01 * a.z);
  EXPECT_NEAR(mp.inertia[3], 0.0, 1e-3 * mp.inertia[0]);
  EXPECT_NEAR(mp.inertia[4], 0.0, 1e-3 * mp.inertia[0]);
  EXPECT_NEAR(mp.inertia[5], 0.0, 1e-3 * mp.inertia[0]);
  // Ascending principal moments: about the long axis (b = 1.0) first.
  const double Ib = V / 5 * (a.x * a.x + a.z * a.z), Ia = V / 5 * (a.y * a.y + a.z * a.z), Ic = V / 5 * (a.x * a.x + a.y * a.y);
  EXPECT_NEAR(s.inertia_per_density.x / Ib, 1.0, 0.01);
  EXPECT_NEAR(s.inertia_per_density.y / Ia, 1.0, 0.01);
  EXPECT_NEAR(s.inertia_per_density.z / Ic, 1.0, 0.01);
  EXPECT_NEAR(s.bounding_radius, 1.0, 0.01);
}

TEST(LevelSet, MemoryOfA30CubedGrid) {
  // 54,000 unique avatars with ~30^3 grids and 1,000 nodes fit in a few GB: 16-bit grid
  // values and float nodes, ~55 kB a grain (3 GB for 54,000).
  const LevelSetShape s = make_level_set_shape("g", ellipsoid_implicit({1e-3, 7e-4, 5e-4}), {-1e-3, -7e-4, -5e-4},
                                               {1e-3, 7e-4, 5e-4}, 2e-3 / 26, 1000);
  std::printf("bytes per template: %zu (grid %zu, %d x %d x %d)\n", s.bytes(), s.grid.bytes(), s.grid.n[0], s.grid.n[1],
              s.grid.n[2]);
  EXPECT_LT(s.bytes() * 54000, std::size_t(4) << 30);
  // Quantisation costs far less than the interpolation error: spacing / 1000 or better.
  EXPECT_LT(s.grid.quantum, s.grid.spacing / 1000);
}

TEST(LevelSet, ScaledTemplateIsExact) {
  const LevelSetShape s = make_level_set_shape("g", superellipsoid_implicit({1e-3, 7e-4, 5e-4}, 0.6, 0.8),
                                               {-1e-3, -7e-4, -5e-4}, {1e-3, 7e-4, 5e-4}, 1e-4, 800);
  const LevelSetShape t = scaled(s, 2.5, "big");
  EXPECT_EQ(t.name, "big");
  EXPECT_NEAR(t.volume / s.volume, 2.5 * 2.5 * 2.5, 1e-12);
  EXPECT_NEAR(t.equivalent_radius / s.equivalent_radius, 2.5, 1e-12);
  EXPECT_NEAR(t.bounding_radius / s.bounding_radius, 2.5, 1e-6);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.inertia_per_density[a] / s.inertia_per_density[a], std::pow(2.5, 5), 1e-9);
  // (Points off the cell faces, where the interpolant's gradient jumps.)
  for (const Vec3& p : {Vec3{2.13e-4, 1.07e-4, 0.31e-4}, Vec3{-8.93e-4, 3.11e-4, 1.97e-4}, Vec3{0.17e-4, 0.23e-4, 4.93e-4}}) {
    Vec3 gs, gt;
    const double vs = s.grid.value_gradient(p, gs), vt = t.grid.value_gradient(2.5 * p, gt);
    EXPECT_NEAR(vt, 2.5 * vs, 1e-12);
    EXPECT_NEAR(norm(gt - gs), 0.0, 1e-9);
  }
  double area_s = 0, area_t = 0;
  for (const SurfaceNode& n : s.nodes) area_s += n.area;
  for (const SurfaceNode& n : t.nodes) area_t += n.area;
  EXPECT_NEAR(area_t / area_s, 6.25, 1e-5);
  // Mass properties of the scaled grid agree with the scaled values.
  EXPECT_NEAR(mass_properties(t.grid).volume / t.volume, 1.0, 1e-9);
}

TEST(LevelSet, DirectionBinsCoverEveryNode) {
  const LevelSetShape s = make_level_set_shape("g", ellipsoid_implicit({1e-3, 4e-4, 3e-4}), {-1e-3, -4e-4, -3e-4},
                                               {1e-3, 4e-4, 3e-4}, 5e-5, 1500);
  std::size_t covered = 0;
  for (const NodeBin& b : s.bins) {
    EXPECT_EQ(b.begin, covered);
    covered = b.end;
    for (std::uint32_t k = b.begin; k < b.end; ++k) EXPECT_LE(norm(s.nodes[k].position() - b.centre), b.radius);
    EXPECT_LT(b.radius, 0.5 * s.bounding_radius) << "a bin is a small patch";
  }
  EXPECT_EQ(covered, s.nodes.size());
  EXPECT_GT(s.bins.size(), 50u);
  EXPECT_LT(s.bins.size(), 300u);
}

}  // namespace
}  // namespace grainlab::shapes

namespace grainlab::shapes {
namespace {

TEST(LevelSet, TemplateLibraryRoundTrip) {
  std::vector<LevelSetShape> lib;
  lib.push_back(make_level_set_shape("ball", sphere_implicit(1e-3), {-1e-3, -1e-3, -1e-3}, {1e-3, 1e-3, 1e-3}, 1e-4, 300));
  lib.push_back(make_level_set_shape("egg", ellipsoid_implicit({1e-3, 7e-4, 5e-4}), {-1e-3, -7e-4, -5e-4},
                                     {1e-3, 7e-4, 5e-4}, 1e-4, 500));
  const std::string path = ::testing::TempDir() + "grainlab_templates.gllib";
  write_template_library(path, lib);
  const auto back = read_template_library(path);
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].name, lib[i].name);
    EXPECT_EQ(back[i].grid.phi, lib[i].grid.phi);
    EXPECT_EQ(back[i].grid.n, lib[i].grid.n);
    EXPECT_EQ(back[i].nodes.size(), lib[i].nodes.size());
    EXPECT_EQ(back[i].nodes.back(), lib[i].nodes.back());
    EXPECT_EQ(back[i].volume, lib[i].volume);
    EXPECT_EQ(back[i].grid.value({2e-4, 1e-4, 0}), lib[i].grid.value({2e-4, 1e-4, 0}));
  }
  // A damaged library is refused with the file named.
  {
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    std::fseek(f, 100, SEEK_SET);
    std::fputc(0x5a, f);
    std::fclose(f);
  }
  try {
    read_template_library(path);
    ADD_FAILURE() << "corrupt library accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grainlab_templates.gllib"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace grainlab::shapes

namespace grainlab::shapes {
namespace {

TEST(LevelSet, NodeSpacingSetsTheCount) {
  // A sphere of radius 1 mm with nodes 0.1 mm apart: 4 pi R^2 / s^2 = 1257 nodes.
  const double r = 1e-3;
  const LevelSetShape s = make_level_set_shape("ball", ShapeSource{sphere_implicit(r), {-r, -r, -r}, {r, r, r}, 0.0},
                                               1e-4, 0, 1e-4);
  EXPECT_NEAR(double(s.nodes.size()), 4 * M_PI * r * r / 1e-8, 15.0);
  EXPECT_THROW(make_level_set_shape("ball", ShapeSource{sphere_implicit(r), {-r, -r, -r}, {r, r, r}, 0.0}, 1e-4, 0, 1e-7),
               InputError);
}

}  // namespace
}  // namespace grainlab::shapes
