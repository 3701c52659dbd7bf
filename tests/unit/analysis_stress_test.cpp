// Stress, fabric, tessellation and porosity measures against hand-built cases: a force
// network in equilibrium has the applied boundary traction as its average stress; the
// direction histogram of isotropic contacts is flat; Laguerre cells tile a lattice exactly
// and their walls sit between sphere surfaces; measurement-sphere porosity of known packings.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/response.hpp"
#include "analysis/stress.hpp"
#include "analysis/tessellation.hpp"

namespace grainlab::test {
namespace {

// A simple cubic lattice (spacing 1, spheres of radius 0.5) of n^3 grains, with every
// contact along x compressed by fx, along y by fy, along z by fz, and the outer faces loaded
// by walls with the same forces: each grain is in equilibrium and the boundary traction is
// (fx, fy, fz) per unit area.
struct Lattice {
  std::vector<std::int64_t> ids;
  std::vector<Vec3> pos;
  analysis::ContactSet contacts;
};
Lattice lattice(int n, const Vec3& f) {
  Lattice L;
  auto id = [&](int i, int j, int k) { return std::int64_t((i * n + j) * n + k); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        L.ids.push_back(id(i, j, k));
        L.pos.push_back({double(i), double(j), double(k)});
      }
  auto& c = L.contacts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const int ijk[3] = {i, j, k};
        for (int ax = 0; ax < 3; ++ax) {
          Vec3 e;
          e[ax] = 1;
          const double fa = f[ax];
          int nb[3] = {i, j, k};
          if (ijk[ax] + 1 < n) {  // pair with the next grain: force on a (this grain) points away from b
            nb[ax] += 1;
            c.id_a.push_back(id(i, j, k));
            c.id_b.push_back(id(nb[0], nb[1], nb[2]));
            c.wall.push_back(0);
            c.force.push_back(-fa * e);
            c.point.push_back(Vec3{double(i), double(j), double(k)} + 0.5 * e);
            c.normal.push_back(-e);
          }
          for (int side : {-1, 1}) {  // walls on the outer faces
            if ((side < 0 && ijk[ax] != 0) || (side > 0 && ijk[ax] != n - 1)) continue;
            c.id_a.push_back(id(i, j, k));
            c.id_b.push_back(ax * 2 + (side > 0));
            c.wall.push_back(1);
            c.force.push_back(-double(side) * fa * e);
            c.point.push_back(Vec3{double(i), double(j), double(k)} + 0.5 * double(side) * e);
            c.normal.push_back(-double(side) * e);
          }
        }
      }
  return L;
}

TEST(AnalysisStress, ForceNetworkInEquilibriumHasTheBoundaryTractionAsItsStress) {
  const Vec3 f{3, 2, 5};
  const int n = 6;
  const Lattice L = lattice(n, f);
  const auto m = analysis::force_moments(L.ids, L.pos, L.contacts);
  // Every grain: -M = diag(f) (unit cell volume).
  for (const auto& s : m) {
    EXPECT_NEAR(-s[0], 3, 1e-12);
    EXPECT_NEAR(-s[1], 2, 1e-12);
    EXPECT_NEAR(-s[2], 5, 1e-12);
    EXPECT_NEAR(s[3], 0, 1e-12);
  }
  // Over the whole specimen (walls included) with its volume n^3: the traction.
  std::vector<double> unit(m.size(), 1.0);
  std::vector<std::uint8_t> all(m.size(), 1);
  double v = 0;
  const auto sig = analysis::average_stress(m, unit, all, &v);
  EXPECT_DOUBLE_EQ(v, n * n * n);
  EXPECT_NEAR(sig[0], 3, 1e-12);
  EXPECT_NEAR(sig[1], 2, 1e-12);
  EXPECT_NEAR(sig[2], 5, 1e-12);
  const auto p = analysis::principal(sig);
  EXPECT_NEAR(p.s1, 5, 1e-12);
  EXPECT_NEAR(p.s3, 2, 1e-12);
  EXPECT_NEAR(p.s1_inclination_deg, 0, 1e-6);
  EXPECT_NEAR(p.dir1.z, 1, 1e-12);
  EXPECT_NEAR(std::fabs(p.dir3.y), 1, 1e-12);
  // sigma1 = 5 turned by 30 degrees from z towards x: sxx = 5 s^2 + 3 c^2, szz = 5 c^2 + 3 s^2,
  // sxz = (5 - 3) s c (sigma3 = 3 along the turned x axis, sigma2 = 4 along y).
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  const auto tilted = analysis::principal({5 * s30 * s30 + 3 * c30 * c30, 4, 5 * c30 * c30 + 3 * s30 * s30, 0, 2 * s30 * c30, 0});
  EXPECT_NEAR(tilted.s1, 5, 1e-12);
  EXPECT_NEAR(tilted.s2, 4, 1e-12);
  EXPECT_NEAR(tilted.s3, 3, 1e-12);
  EXPECT_NEAR(tilted.s1_inclination_deg, 30, 1e-9);
  EXPECT_NEAR(tilted.dir1.x, s30, 1e-12);
  // sigma3 along the turned x axis (c, 0, -s), reported with z >= 0.
  EXPECT_NEAR(tilted.dir3.x, -c30, 1e-12);
  EXPECT_NEAR(tilted.dir3.z, s30, 1e-12);
  EXPECT_NEAR(p.p, 10.0 / 3, 1e-12);
  EXPECT_NEAR(p.q, std::sqrt(0.5 * (1 + 9 + 4)), 1e-12);
  // Interior grains with their Laguerre cells (unit cubes): the same stress.
  std::vector<double> r(L.pos.size(), 0.5);
  const auto vol = analysis::laguerre_volumes(L.pos, r);
  std::vector<std::uint8_t> inner(m.size(), 0);
  for (std::size_t i = 0; i < L.pos.size(); ++i) {
    const Vec3 x = L.pos[i];
    inner[i] = x.x > 0 && x.y > 0 && x.z > 0 && x.x < n - 1 && x.y < n - 1 && x.z < n - 1;
    if (inner[i]) {
      EXPECT_NEAR(vol[i], 1.0, 1e-9) << i;
    }
  }
  const auto si = analysis::average_stress(m, vol, inner);
  EXPECT_NEAR(si[2], 5, 1e-9);
  // A sheared network: contacts along x also carry a tangential force t along z, balanced by
  // z-contacts carrying t along x (the moment balance): sigma_xz = t.
  Lattice S = lattice(n, f);
  const double t = 0.7;
  for (std::size_t q = 0; q < S.contacts.size(); ++q) {
    const Vec3 arm = S.contacts.point[q] - S.pos[std::size_t(S.contacts.id_a[q])];
    if (std::fabs(arm.x) > 0.4) S.contacts.force[q] += Vec3{0, 0, arm.x > 0 ? t : -t};
    if (std::fabs(arm.z) > 0.4) S.contacts.force[q] += Vec3{arm.z > 0 ? t : -t, 0, 0};
  }
  const auto ms = analysis::force_moments(S.ids, S.pos, S.contacts);
  const auto ss = analysis::average_stress(ms, unit, all);
  EXPECT_NEAR(ss[4], -t, 1e-12);  // compression positive: a traction t in +z on the +x face is -t
  EXPECT_NEAR(ss[0], 3, 1e-12);
}

TEST(AnalysisStress, DirectionHistogramOfIsotropicContactsIsFlat) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  std::vector<Vec3> n(200000);
  for (Vec3& v : n) v = normalized(Vec3{g(rng), g(rng), g(rng)});
  const auto h = analysis::direction_histogram(n, {}, 9, 36);
  const double mean = double(n.size()) / double(h.count.size());
  double worst = 0;
  for (double c : h.count) worst = std::max(worst, std::fabs(c - mean) / std::sqrt(mean));
  EXPECT_LT(worst, 4.5) << "every bin within 4.5 sd of the Poisson mean (324 bins)";
  EXPECT_NEAR(h.solid_angle * double(h.count.size()), 2 * M_PI, 1e-12);
  // Isotropic fabric: F = I / 3.
  const auto F = analysis::fabric(n);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(F[std::size_t(k)], 1.0 / 3, 5e-3);
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(F[std::size_t(k)], 0.0, 5e-3);
  // A vertical bundle lands in the top cos bins only.
  const auto v = analysis::direction_histogram({{0, 0, 1}, {0, 0.01, -1}}, {2.0, 3.0});
  double top = 0;
  for (int p = 0; p < v.n_phi; ++p) top += v.force[std::size_t((v.n_cos - 1) * v.n_phi + p)];
  EXPECT_DOUBLE_EQ(top, 5.0);
}

TEST(AnalysisStress, LaguerreWallsSitBetweenSurfacesAndCellsTileSpace) {
  // A lattice of alternating radii 0.3 / 0.6 along x, spacing 1: the wall between neighbours
  // is the radical plane at h = (1 + 0.09 - 0.36) / 2 = 0.365 from the small centre, so the
  // interior cells are 0.73 and 1.27 (not 1 and 1 as in Voronoi).
  std::vector<Vec3> x;
  std::vector<double> r;
  const int n = 8;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        x.push_back({double(i), double(j), double(k)});
        r.push_back(i % 2 ? 0.6 : 0.3);
      }
  const auto v = analysis::laguerre_volumes(x, r);
  double total = 0;
  std::size_t inner = 0;
  for (std::size_t q = 0; q < x.size(); ++q) {
    const Vec3 p = x[q];
    const bool in = p.x > 0 && p.y > 0 && p.z > 0 && p.x < n - 1 && p.y < n - 1 && p.z < n - 1;
    if (!in) continue;
    ++inner;
    EXPECT_NEAR(v[q], r[q] < 0.5 ? 0.73 : 1.27, 1e-9) << q;
    total += v[q];
  }
  EXPECT_NEAR(total, double(inner), 1e-9) << "equal numbers of each: mean 1";
  // Hull grains have unbounded cells.
  EXPECT_TRUE(std::isnan(v[0]));
}

TEST(AnalysisStress, MeasurementSpherePorosity) {
  // Lens volumes: disjoint, contained, and half-overlapping equal spheres
  // (V = pi (4r + d)(2r - d)^2 / 12).
  EXPECT_EQ(analysis::lens_volume(1, 1, 2.5), 0.0);
  EXPECT_NEAR(analysis::lens_volume(2, 0.5, 1), 4.0 / 3 * M_PI * 0.125, 1e-12);
  EXPECT_NEAR(analysis::lens_volume(1, 1, 1), M_PI * 5 * 1 / 12, 1e-12);
  // Simple cubic packing of touching spheres: porosity 1 - pi/6 in a large sphere.
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = -30; i <= 30; ++i)
    for (int j = -30; j <= 30; ++j)
      for (int k = -30; k <= 30; ++k) {
        x.push_back({double(i), double(j), double(k)});
        r.push_back(0.5);
      }
  std::size_t k = 0;
  const double n = analysis::sphere_porosity({0.13, 0.27, 0.41}, 20, x, r, &k);
  EXPECT_NEAR(n, 1 - M_PI / 6, 2e-3);
  EXPECT_GT(k, 33000u);
}

}  // namespace
}  // namespace grainlab::test

namespace grainlab::test {
namespace {

TEST(AnalysisResponse, FrictionAndDilatancyAnglesOfAKnownResponse) {
  // Stress ratio rising to 3 at 3 %: phi = asin(2 / 4) = 30 deg. Volume contracting until 2 %,
  // then dilating at d eps_v / d eps_1 = -0.3: sin psi = 0.3 / (2 + 0.3), psi = 7.50 deg.
  analysis::TriaxialHistory h;
  for (int k = 0; k <= 200; ++k) {
    const double e = 0.0005 * k;
    h.step.push_back(1000 + k);
    h.axial.push_back(e);
    h.volumetric.push_back(e < 0.02 ? 0.1 * e : 0.002 - 0.3 * (e - 0.02));
    h.ratio.push_back(e < 0.03 ? 1 + 2 * e / 0.03 : 3 - 5 * (e - 0.03));
    h.shearing.push_back(1);
  }
  h.step.insert(h.step.begin(), 999);  // an isotropic row first: not counted
  h.axial.insert(h.axial.begin(), 0.5);
  h.volumetric.insert(h.volumetric.begin(), 0.5);
  h.ratio.insert(h.ratio.begin(), 99);
  h.shearing.insert(h.shearing.begin(), 0);
  const auto m = analysis::macroscopic_response(h);
  EXPECT_TRUE(m.triaxial);
  EXPECT_DOUBLE_EQ(m.peak_ratio, 3);
  EXPECT_NEAR(m.peak_strain, 0.03, 1e-12);
  EXPECT_NEAR(m.phi_deg, 30, 1e-9);
  EXPECT_NEAR(m.psi_deg, std::asin(0.3 / 2.3) * 180 / M_PI, 1e-9);
  EXPECT_GT(m.psi_strain, 0.02);
  EXPECT_NEAR(m.mohr_coulomb_deg(), 60, 1e-9);
  EXPECT_NEAR(m.roscoe_deg(), 45 + m.psi_deg / 2, 1e-12);
  EXPECT_FALSE(analysis::macroscopic_response({}).triaxial);
  // Sheared less than the 0.5 % window, or with a blown-up (nan) row: no dilatancy angle, and
  // the nan row is not the peak.
  analysis::TriaxialHistory s;
  for (int k = 0; k < 4; ++k) {
    s.step.push_back(k);
    s.axial.push_back(0.001 * k);
    s.volumetric.push_back(0);
    s.ratio.push_back(k == 3 ? std::nan("") : 1.5 + k);
    s.shearing.push_back(1);
  }
  const auto short_run = analysis::macroscopic_response(s);
  EXPECT_TRUE(std::isnan(short_run.psi_deg));
  EXPECT_DOUBLE_EQ(short_run.peak_ratio, 3.5);
}

}  // namespace
}  // namespace grainlab::test
