// Clump mass properties against closed forms: spheres and their caps (parallel-axis sums of
// slabs of a ball), circular segments, polygons; a column integration (exact along z, midpoint
// in x, y) where no closed form exists; invariance under rigid motions; the PFC2D study's
// polygon -> disc clump construction (../shared/papers/pfc2d-crushable-polygons.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "shapes/clump.hpp"

namespace grainlab::shapes {
namespace {

constexpr double kPi = std::numbers::pi;

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// Moments of an axisymmetric body along an axis s: Int dV, Int s dV, Int s^2 dV and the
// transverse Int x^2 dV (one direction, equal to Int y^2 dV).
struct Axi {
  double v = 0, m1 = 0, m2 = 0, t = 0;
  Axi& operator+=(const Axi& o) { v += o.v; m1 += o.m1; m2 += o.m2; t += o.t; return *this; }
  Axi& operator-=(const Axi& o) { v -= o.v; m1 -= o.m1; m2 -= o.m2; t -= o.t; return *this; }
  double centroid() const { return m1 / v; }
  double axial() const { return 2 * t; }                                  // inertia about the axis
  double across() const { return m2 - v * centroid() * centroid() + t; }  // about a normal through the centroid
};

// The slab s0 <= s <= s1 of a ball of radius r centred at s = c (a cap when one end is a pole):
// slice area pi (r^2 - u^2), u = s - c; the slice's own transverse moment pi rho^4 / 4.
Axi ball_slab(double r, double c, double s0, double s1) {
  const double u0 = std::clamp(s0 - c, -r, r), u1 = std::clamp(s1 - c, -r, r);
  auto prim = [r](double u) {
    return std::array<double, 4>{kPi * (r * r * u - u * u * u / 3), kPi * (r * r * u * u / 2 - u * u * u * u / 4),
                                 kPi * (r * r * u * u * u / 3 - std::pow(u, 5) / 5),
                                 kPi / 4 * (std::pow(r, 4) * u - 2 * r * r * u * u * u / 3 + std::pow(u, 5) / 5)};
  };
  const auto a = prim(u0), b = prim(u1);
  Axi out;
  out.v = b[0] - a[0];
  const double m1 = b[1] - a[1], m2 = b[2] - a[2];
  out.m1 = c * out.v + m1;  // parallel shift of the local moments to s
  out.m2 = c * c * out.v + 2 * c * m1 + m2;
  out.t = b[3] - a[3];
  return out;
}
Axi ball(double r, double c) { return ball_slab(r, c, c - r, c + r); }
// Distance from the first centre to the radical plane of two overlapping spheres.
double radical(double r1, double r2, double d) { return (d * d + r1 * r1 - r2 * r2) / (2 * d); }
// The lens two overlapping balls share: the caps beyond the radical plane.
Axi lens(double r1, double c1, double r2, double c2) {
  const double p = c1 + radical(r1, r2, c2 - c1);
  Axi l = ball_slab(r1, c1, p, c1 + r1);
  l += ball_slab(r2, c2, c2 - r2, p);
  return l;
}

// Same for discs: the strip u0 <= u <= u1 (local, u = s - c, within [-r, r]) of a disc (a
// circular segment), chord 2 sqrt(r^2 - u^2). Local bounds: a pole passed as c + r - c would
// not be exactly r, and the square root would turn its rounding into 1e-8.
Axi disc_strip(double r, double c, double u0, double u1) {
  auto prim = [r](double u) {
    // (r - u)(r + u), not r^2 - u^2: with FMA contraction the latter is not 0 at u = r.
    const double w = std::sqrt(std::max((r - u) * (r + u), 0.0)), as = std::asin(std::clamp(u / r, -1.0, 1.0));
    const double r4 = r * r * r * r;
    return std::array<double, 4>{u * w + r * r * as, -2.0 / 3.0 * w * w * w,
                                 2 * (u * (2 * u * u - r * r) * w / 8 + r4 * as / 8),
                                 2.0 / 3.0 * (u * (5 * r * r - 2 * u * u) * w / 8 + 3 * r4 * as / 8)};
  };
  const auto a = prim(u0), b = prim(u1);
  Axi out;
  out.v = b[0] - a[0];
  const double m1 = b[1] - a[1], m2 = b[2] - a[2];
  out.m1 = c * out.v + m1;
  out.m2 = c * c * out.v + 2 * c * m1 + m2;
  out.t = b[3] - a[3];
  return out;
}

// The inertia tensor (xx yy zz xy yz zx) of an axisymmetric body along unit n.
std::array<double, 6> axi_tensor(const Axi& a, const Vec3& n) {
  const double ia = a.axial(), ic = a.across();
  auto e = [&](int i, int j) { return (ia - ic) * n[i] * n[j] + (i == j ? ic : 0.0); };
  return {e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(2, 0)};
}

double max_tensor_error(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  double m = 0, s = 0;
  for (int k = 0; k < 6; ++k) {
    m = std::max(m, std::fabs(a[k] - b[k]));
    s = std::max(s, std::fabs(b[k]));
  }
  return m / s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const Vec3 kAxis = normalized(Vec3{0.3, -0.5, 0.81});  // tilted: no slice plane is special
const Vec3 kOrigin{0.12, -0.07, 0.31};

std::vector<Vec3> along_axis(const std::vector<double>& s) {
  std::vector<Vec3> c;
  for (const double v : s) c.push_back(kOrigin + v * kAxis);
  return c;
}

// Checks a clump along kAxis against its axisymmetric closed form; returns the worst relative
// error of volume, centroid (per size) and tensor.
double expect_axi(const MassProperties& mp, const Axi& ref, double size, double tol) {
  const double ev = rel(mp.volume, ref.v);
  const double ec = norm(mp.centroid - (kOrigin + ref.centroid() * kAxis)) / size;
  const double et = max_tensor_error(mp.inertia, axi_tensor(ref, kAxis));
  EXPECT_LT(ev, tol);
  EXPECT_LT(ec, tol);
  EXPECT_LT(et, tol);
  return std::max({ev, ec, et});
}

TEST(ClumpMass, SingleSphereExact) {
  const std::vector<Vec3> c{{0.3, -1.2, 2.5}};
  const std::vector<double> r{0.7};
  const MassProperties mp = sphere_union_mass(c, r);
  const double v = 4.0 / 3.0 * kPi * 0.343, i = 0.4 * v * 0.49;
  EXPECT_LT(rel(mp.volume, v), 1e-14);
  EXPECT_LT(norm(mp.centroid - c[0]), 1e-15);
  for (int k = 0; k < 3; ++k) EXPECT_LT(rel(mp.inertia[k], i), 1e-14);
  for (int k = 3; k < 6; ++k) EXPECT_LT(std::fabs(mp.inertia[k]), 1e-15 * i);
  for (int k = 0; k < 3; ++k) EXPECT_LT(rel(mp.principal[k], i), 1e-14);
  EXPECT_EQ(mp.principal_frame, (Quat{1, 0, 0, 0}));  // three equal moments: the identity
  std::printf("single sphere: volume error %.1e, inertia error %.1e\n", rel(mp.volume, v), rel(mp.principal[0], i));
}

TEST(ClumpMass, EqualPairAgainstCaps) {
  const double r = 0.5;
  double worst = 0, worst_lens = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const double d : {1e-6, 0.05, 0.3, 0.5, 0.8, 0.99, 1 - 1e-7}) {  // up to nearly apart
    SCOPED_TRACE(d);
    const std::vector<double> rr{r, r};
    const MassProperties mp = sphere_union_mass(along_axis({0, d}), rr);
    // The union from caps, and the lens formula V = pi (4r + d)(2r - d)^2 / 12.
    Axi ref = ball_slab(r, 0, -r, d / 2);
    ref += ball_slab(r, d, d / 2, d + r);
    const double v_lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
    EXPECT_LT(rel(ref.v, 2 * 4.0 / 3.0 * kPi * r * r * r - v_lens), 1e-13) << d;  // the reference itself
    worst_lens = std::max(worst_lens, rel(mp.volume, 2 * 4.0 / 3.0 * kPi * r * r * r - v_lens));
    worst = std::max(worst, expect_axi(mp, ref, r, 1e-12));
    // Symmetric dimer: the transverse moments are repeated, the frame is still a rotation
    // whose first column is the axis.
    const Vec3 a0 = rotate(mp.principal_frame, Vec3{1, 0, 0});
    EXPECT_GT(std::fabs(dot(a0, kAxis)), 1 - 1e-12) << d;
  }
  std::printf("equal pairs: worst error %.1e (volume vs lens formula %.1e), %.2f ms\n", worst, worst_lens,
              1e3 * seconds_since(t0));
}

TEST(ClumpMass, UnequalPairAgainstGeneralLens) {
  double worst = 0;
  // The last two: the small one nearly inside, and nearly apart.
  for (const auto& [r1, r2, d] : {std::array<double, 3>{1.0, 0.4, 0.9}, {1.0, 0.4, 0.7}, {0.3, 1.1, 1.2},
                                  {1.0, 0.25, 1.2}, {1.0, 0.4, 0.6 + 1e-7}, {1.0, 0.4, 1.4 - 1e-7}}) {
    SCOPED_TRACE(d);
    const std::vector<double> rr{r1, r2};
    const MassProperties mp = sphere_union_mass(along_axis({-0.2, -0.2 + d}), rr);
    const double v_lens = kPi * std::pow(r1 + r2 - d, 2) *
                          (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r2 * r1 - 3 * r1 * r1) / (12 * d);
    Axi ref = ball(r1, -0.2);
    ref += ball(r2, -0.2 + d);
    ref -= lens(r1, -0.2, r2, -0.2 + d);
    EXPECT_LT(rel(ref.v, 4.0 / 3.0 * kPi * (r1 * r1 * r1 + r2 * r2 * r2) - v_lens), 1e-13);
    worst = std::max(worst, expect_axi(mp, ref, std::max(r1, r2), 1e-12));
  }
  std::printf("unequal pairs: worst error %.1e\n", worst);
}

TEST(ClumpMass, ChainOfThreeInclusionExclusion) {
  // Only neighbours overlap: union = three balls - two lenses, exactly.
  const std::vector<double> s{0.0, 0.8, 1.5}, r{0.5, 0.45, 0.4};
  const MassProperties mp = sphere_union_mass(along_axis(s), r);
  Axi ref;
  for (int k = 0; k < 3; ++k) ref += ball(r[k], s[k]);
  ref -= lens(r[0], s[0], r[1], s[1]);
  ref -= lens(r[1], s[1], r[2], s[2]);
  const double e = expect_axi(mp, ref, 0.5, 1e-12);
  EXPECT_LT(rel(mp.principal[0], ref.axial()), 1e-12);
  EXPECT_LT(rel(mp.principal[2], ref.across()), 1e-12);
  std::printf("chain of three: error %.1e\n", e);
}

// Reference by columns: along z the union of the balls' chords is exact, in x and y a
// midpoint rule on n x n columns. Returns volume, centroid and inertia tensor.
MassProperties columns(const std::vector<Vec3>& c, const std::vector<double>& r, int n) {
  Vec3 lo{1e300, 1e300, 0}, hi{-1e300, -1e300, 0};
  for (std::size_t i = 0; i < c.size(); ++i) {
    lo.x = std::min(lo.x, c[i].x - r[i]); lo.y = std::min(lo.y, c[i].y - r[i]);
    hi.x = std::max(hi.x, c[i].x + r[i]); hi.y = std::max(hi.y, c[i].y + r[i]);
  }
  const double hx = (hi.x - lo.x) / n, hy = (hi.y - lo.y) / n;
  double v = 0, m[3] = {0, 0, 0}, s[6] = {0, 0, 0, 0, 0, 0};
  std::vector<std::array<double, 2>> iv;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = lo.x + (i + 0.5) * hx, y = lo.y + (j + 0.5) * hy;
      iv.clear();
      for (std::size_t k = 0; k < c.size(); ++k) {
        const double q = r[k] * r[k] - (x - c[k].x) * (x - c[k].x) - (y - c[k].y) * (y - c[k].y);
        if (q > 0) iv.push_back({c[k].z - std::sqrt(q), c[k].z + std::sqrt(q)});
      }
      std::sort(iv.begin(), iv.end());
      double l = 0, z1 = 0, z2 = 0, top = -1e300;
      for (const auto& [a0, b] : iv) {
        const double a = std::max(a0, top);
        if (b > a) { l += b - a; z1 += (b * b - a * a) / 2; z2 += (b * b * b - a * a * a) / 3; }
        top = std::max(top, b);
      }
      const double w = hx * hy;
      v += w * l; m[0] += w * x * l; m[1] += w * y * l; m[2] += w * z1;
      s[0] += w * x * x * l; s[1] += w * y * y * l; s[2] += w * z2;
      s[3] += w * x * y * l; s[4] += w * y * z1; s[5] += w * x * z1;
    }
  MassProperties mp;
  mp.volume = v;
  const Vec3 g{m[0] / v, m[1] / v, m[2] / v};
  mp.centroid = g;
  const double cxx = s[0] - v * g.x * g.x, cyy = s[1] - v * g.y * g.y, czz = s[2] - v * g.z * g.z;
  mp.inertia = {cyy + czz, cxx + czz, cxx + cyy, -(s[3] - v * g.x * g.y), -(s[4] - v * g.y * g.z),
                -(s[5] - v * g.z * g.x)};
  return mp;
}

TEST(ClumpMass, ColumnReferenceCalibratedOnAPair) {
  // The column reference's own error, on a case with a closed form: it bounds the tolerance
  // used where there is none.
  const std::vector<double> r{0.5, 0.4};
  const std::vector<Vec3> c = along_axis({0, 0.6});
  Axi ref = ball(0.5, 0);
  ref += ball(0.4, 0.6);
  ref -= lens(0.5, 0, 0.4, 0.6);
  const MassProperties col = columns(c, r, 800);
  const double ev = rel(col.volume, ref.v), et = max_tensor_error(col.inertia, axi_tensor(ref, kAxis));
  EXPECT_LT(ev, 2e-5);
  EXPECT_LT(et, 2e-5);
  std::printf("column reference (800^2) on a pair: volume %.1e, tensor %.1e\n", ev, et);
}

void expect_against_columns(const std::vector<Vec3>& c, const std::vector<double>& r, const char* what) {
  const auto t0 = std::chrono::steady_clock::now();
  const MassProperties mp = sphere_union_mass(c, r);
  const double ms = 1e3 * seconds_since(t0);
  const MassProperties col = columns(c, r, 800);
  double size = 0;
  for (const double v : r) size = std::max(size, v);
  const double ev = rel(mp.volume, col.volume), ec = norm(mp.centroid - col.centroid) / size;
  const double et = max_tensor_error(mp.inertia, col.inertia);
  EXPECT_LT(ev, 2e-5) << what;
  EXPECT_LT(ec, 2e-5) << what;
  EXPECT_LT(et, 2e-5) << what;
  double sum = 0;
  for (const double v : r) sum += 4.0 / 3.0 * kPi * v * v * v;
  EXPECT_LT(mp.volume, sum) << what;
  // Near-exactness where the columns cannot tell: sliced along another direction (other
  // events, other intervals) the result is the same to rounding.
  const Quat q = normalized(Quat{0.4, 0.3, -0.8, 0.1});
  std::vector<Vec3> turned;
  for (const Vec3& x : c) turned.push_back(rotate(q, x));
  const MassProperties b = sphere_union_mass(turned, r);
  double es = rel(b.volume, mp.volume);
  for (int k = 0; k < 3; ++k) es = std::max(es, rel(b.principal[k], mp.principal[k]));
  EXPECT_LT(es, 1e-13) << what;
  std::printf("%s: vs columns volume %.1e, centroid %.1e, tensor %.1e (overlap %.1f %% of the members); "
              "turned %.1e; %.2f ms\n", what, ev, ec, et, 100 * (1 - mp.volume / sum), es, ms);
}

TEST(ClumpMass, TriangleWithTripleOverlapAgainstColumns) {
  // Every pair overlaps and all three share a region (the centroid is inside each ball).
  const std::vector<Vec3> c{{0, 0, 0}, {0.7, 0.1, 0.2}, {0.3, 0.6, -0.15}};
  const std::vector<double> r{0.55, 0.5, 0.45};
  for (int k = 0; k < 3; ++k) EXPECT_LT(norm(c[k] - Vec3{1.0 / 3, 7.0 / 30, 1.0 / 60}), r[k]);
  expect_against_columns(c, r, "triangle of three");
}

TEST(ClumpMass, RingWithHolesAgainstColumns) {
  // Eight balls around a loop: slices through it are circles around a hole.
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * kPi * k / 8;
    c.push_back({std::cos(a), std::sin(a), 0.15 * std::sin(2 * a)});
    r.push_back(0.42 + 0.04 * (k % 3));  // neighbours 0.77 apart overlap
  }
  expect_against_columns(c, r, "ring of eight");
}

// A deterministic overlapping cluster (the same every run).
void cluster(int n, std::vector<Vec3>& c, std::vector<double>& r) {
  std::uint64_t s = 12345;
  auto next = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(s >> 11) / 9007199254740992.0;
  };
  c.clear();
  r.clear();
  for (int k = 0; k < n; ++k) {
    r.push_back(0.2 + 0.2 * next());
    // A random walk: each member near an earlier one, so all are connected.
    const Vec3 base = k == 0 ? Vec3{} : c[std::size_t(next() * k)];
    c.push_back(base + 0.35 * normalized(Vec3{next() - 0.5, next() - 0.5, next() - 0.5}));
  }
}

TEST(ClumpMass, RigidMotionInvariance) {
  std::vector<Vec3> c;
  std::vector<double> r;
  cluster(20, c, r);
  const auto t0 = std::chrono::steady_clock::now();
  const MassProperties a = sphere_union_mass(c, r);
  const double ms = 1e3 * seconds_since(t0);
  const Quat q = normalized(Quat{0.3, -0.5, 0.7, 0.2});
  const Vec3 t{1.5, -2.0, 0.7};
  std::vector<Vec3> moved;
  for (const Vec3& x : c) moved.push_back(rotate(q, x) + t);
  const MassProperties b = sphere_union_mass(moved, r);
  EXPECT_LT(rel(b.volume, a.volume), 1e-13);
  EXPECT_LT(norm(b.centroid - (rotate(q, a.centroid) + t)), 1e-13);
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    worst = std::max(worst, rel(b.principal[k], a.principal[k]));
    EXPECT_LT(rel(b.principal[k], a.principal[k]), 1e-13) << k;
    // The same principal axes, moved (distinct moments: unique up to sign).
    Vec3 e{};
    e[k] = 1;
    const Vec3 ua = rotate(q, rotate(a.principal_frame, e)), ub = rotate(b.principal_frame, e);
    EXPECT_GT(std::fabs(dot(ua, ub)), 1 - 1e-9) << k;
  }
  std::printf("rigid motion of 20 balls: volume %.1e, principal moments %.1e; %.1f ms\n", rel(b.volume, a.volume),
              worst, ms);
}

TEST(ClumpMass, ContainedIdenticalAndDisjointMembers) {
  // A member inside another (tangent inside, too) and a repeated member change nothing.
  const std::vector<Vec3> c{{0.2, 0.1, -0.3}, {0.3, 0.2, -0.2}, {0.2, 0.1, -0.3}, {0.2, 0.1, 0.1}};
  const std::vector<double> r{0.6, 0.2, 0.6, 0.2};
  const MassProperties mp = sphere_union_mass(c, r);
  const double v = 4.0 / 3.0 * kPi * 0.216, i = 0.4 * v * 0.36;
  EXPECT_LT(rel(mp.volume, v), 1e-14);
  EXPECT_LT(norm(mp.centroid - c[0]), 1e-14);
  for (int k = 0; k < 3; ++k) EXPECT_LT(rel(mp.principal[k], i), 1e-13);
  // Disjoint members: the sum, with the parallel-axis terms.
  const std::vector<Vec3> far{{0, 0, 0}, {3, 0, 0}};
  const std::vector<double> rf{0.5, 1.0};
  const MassProperties d = sphere_union_mass(far, rf);
  const double v1 = 4.0 / 3.0 * kPi * 0.125, v2 = 4.0 / 3.0 * kPi;
  const double x = 3 * v2 / (v1 + v2);
  EXPECT_LT(rel(d.volume, v1 + v2), 1e-14);
  EXPECT_LT(std::fabs(d.centroid.x - x), 1e-14);
  const double ia = 0.4 * (v1 * 0.25 + v2), ic = ia + v1 * x * x + v2 * (3 - x) * (3 - x);
  EXPECT_LT(rel(d.inertia[0], ia), 1e-13);
  EXPECT_LT(rel(d.inertia[1], ic), 1e-13);
  EXPECT_LT(rel(d.inertia[2], ic), 1e-13);
}

TEST(ClumpMass, BodyFrameOfATiltedDimer) {
  // The body frame puts the axis of a symmetric dimer on body x, members at -+ d/2.
  const std::vector<double> r{0.5, 0.5};
  const std::vector<Vec3> c = along_axis({0, 0.6});
  const ClumpBody b = clump_body(sphere_union_mass(c, r), c);
  ASSERT_EQ(b.members.size(), 2u);
  EXPECT_LT(norm(b.members[0] - Vec3{-0.3, 0, 0}), 1e-12);
  EXPECT_LT(norm(b.members[1] - Vec3{0.3, 0, 0}), 1e-12);
  EXPECT_LT(norm(b.centroid - (kOrigin + 0.3 * kAxis)), 1e-12);
  EXPECT_LT(b.inertia_per_density.x, b.inertia_per_density.y);
  EXPECT_LT(rel(b.inertia_per_density.y, b.inertia_per_density.z), 1e-12);
  // Back to the source: x = R x_body + centroid.
  for (int k = 0; k < 2; ++k) EXPECT_LT(norm(rotate(b.orientation, b.members[k]) + b.centroid - c[k]), 1e-12);
}

TEST(ClumpMass, PrincipalAxesAreDeterministic) {
  // Distinct moments: the same frame for the tensor and for axes given with flipped signs.
  const Quat q = normalized(Quat{0.9, 0.1, -0.3, 0.2});
  auto tensor = [](const Quat& r, const Vec3& m) {
    std::array<double, 6> t{};
    const int idx[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {2, 0}};
    for (int k = 0; k < 6; ++k)
      for (int a = 0; a < 3; ++a) {
        Vec3 e{};
        e[a] = 1;
        const Vec3 u = rotate(r, e);
        t[k] += m[a] * u[idx[k][0]] * u[idx[k][1]];
      }
    return t;
  };
  const PrincipalFrame f = principal_axes(tensor(q, {1, 2, 3}));
  EXPECT_NEAR(f.moments.x, 1, 1e-14);
  EXPECT_NEAR(f.moments.z, 3, 1e-14);
  const Quat flipped = q * Quat{0, 0, 0, 1};  // the same axes, x and y reversed
  const PrincipalFrame g = principal_axes(tensor(flipped, {1, 2, 3}));
  EXPECT_NEAR(f.orientation.w, g.orientation.w, 1e-12);
  EXPECT_NEAR(f.orientation.x, g.orientation.x, 1e-12);
  EXPECT_NEAR(f.orientation.y, g.orientation.y, 1e-12);
  EXPECT_NEAR(f.orientation.z, g.orientation.z, 1e-12);
  EXPECT_GE(f.orientation.w, 0);
  // A planar tensor keeps body z = +z: a 2D body only turns about z (at any angle).
  for (const auto& pt : {std::array<double, 6>{1.0, 3.0, 4.0, 0.7, 0, 0}, {3.0, 1.0, 4.0, 0.7, 0, 0},
                         {3.0, 1.0, 4.0, -0.7, 0, 0}, {2.0, 2.0, 4.0, 0.5, 0, 0}}) {
    const PrincipalFrame p = principal_axes(pt);
    EXPECT_EQ(p.orientation.x, 0);
    EXPECT_EQ(p.orientation.y, 0);
    EXPECT_GE(p.orientation.w, 0);
    const Vec3 a0 = rotate(p.orientation, Vec3{1, 0, 0});  // the axis of the smallest moment
    EXPECT_NEAR(pt[0] * a0.x * a0.x + pt[1] * a0.y * a0.y + 2 * pt[3] * a0.x * a0.y, p.moments.x, 1e-14);
  }
  // Repeated moments: an axisymmetric tensor about z, and about a tilted axis.
  const PrincipalFrame o = principal_axes({2.0, 2.0, 3.0, 0, 0, 0});
  EXPECT_EQ(o.orientation, (Quat{1, 0, 0, 0}));
  const PrincipalFrame t = principal_axes(tensor(q, {1, 2, 2}));
  EXPECT_GT(std::fabs(dot(rotate(t.orientation, Vec3{1, 0, 0}), rotate(q, Vec3{1, 0, 0}))), 1 - 1e-12);
}

TEST(ClumpMass, InvalidInput) {
  const std::vector<Vec3> c{{0, 0, 0}, {1, 0, 0}};
  const std::vector<double> ok{0.5, 0.5}, zero{0.5, 0.0}, neg{-1, 0.5}, nan{0.5, std::nan("")}, one{0.5};
  EXPECT_THROW(sphere_union_mass({}, {}), InputError);
  EXPECT_THROW(sphere_union_mass(c, zero), InputError);
  EXPECT_THROW(sphere_union_mass(c, neg), InputError);
  EXPECT_THROW(sphere_union_mass(c, nan), InputError);
  EXPECT_THROW(sphere_union_mass(c, one), InputError);
  const std::vector<Vec3> bad{{0, 0, 0}, {std::nan(""), 0, 0}};
  EXPECT_THROW(sphere_union_mass(bad, ok), InputError);
  EXPECT_THROW(disc_union_mass(c, ok, 0.0), InputError);
  EXPECT_THROW(disc_union_mass(c, ok, std::nan("")), InputError);
  EXPECT_THROW(disc_union_mass(c, neg, 1.0), InputError);
  EXPECT_THROW(disc_union_mass({}, {}, 1.0), InputError);
  const std::vector<Vec3> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::vector<Vec3> bowtie{{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Vec3> repeated{{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Vec3> spike{{0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(polygon_mass(line, 1.0), InputError);
  EXPECT_THROW(polygon_mass(bowtie, 1.0), InputError);
  EXPECT_THROW(polygon_mass(repeated, 1.0), InputError);
  EXPECT_THROW(polygon_mass(spike, 1.0), InputError);
  EXPECT_THROW(polygon_mass(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}}, 1.0), InputError);
  const std::vector<Vec3> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_THROW(polygon_mass(square, -1.0), InputError);
}

// ---- 2D ------------------------------------------------------------------------------------

TEST(ClumpMass, TwoDiscsAgainstCircularLens) {
  double worst = 0;
  for (const auto& [r1, r2, d] : {std::array<double, 3>{1.0, 1.0, 0.5}, {1.0, 0.6, 1.2}, {0.4, 1.0, 0.9},
                                  {1.0, 0.3, 0.75}}) {
    const Vec3 n = normalized(Vec3{0.6, -0.8, 0});
    const Vec3 o{0.2, 0.1, 0};
    const std::vector<Vec3> c{o, o + d * n};
    const std::vector<double> r{r1, r2};
    const double t = 0.1;  // thickness [m]
    const MassProperties mp = disc_union_mass(c, r, t);
    // Closed form: the lens area, and the union as the two discs cut at the radical line.
    const double lens = r1 * r1 * std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)) +
                        r2 * r2 * std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)) -
                        0.5 * std::sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2));
    const double p = radical(r1, r2, d);
    Axi u = disc_strip(r1, 0, -r1, p);
    u += disc_strip(r2, d, p - d, r2);
    EXPECT_LT(rel(u.v, kPi * (r1 * r1 + r2 * r2) - lens), 1e-13);  // the reference itself
    const double area = kPi * (r1 * r1 + r2 * r2) - lens;
    const double polar = u.m2 - u.v * u.centroid() * u.centroid() + u.t;
    const double e = std::max({rel(mp.volume, t * area), norm(mp.centroid - (o + u.centroid() * n)),
                               rel(mp.inertia[2], t * polar), std::fabs(mp.centroid.z)});
    EXPECT_LT(e, 1e-13) << r1 << " " << r2 << " " << d;
    EXPECT_LT(rel(mp.inertia[0] + mp.inertia[1], mp.inertia[2]), 1e-14);  // thin plate
    EXPECT_EQ(mp.inertia[4], 0);
    EXPECT_EQ(mp.inertia[5], 0);
    worst = std::max(worst, e);
  }
  std::printf("two discs: worst error %.1e\n", worst);
}

TEST(ClumpMass, DiscInsideDiscAndRingWithHole) {
  // A disc inside another and a repeated one change nothing (z is ignored).
  const std::vector<Vec3> c{{1, 2, 0}, {1.2, 2.1, 5}, {1, 2, 0}};
  const std::vector<double> r{1.0, 0.5, 1.0};
  const MassProperties mp = disc_union_mass(c, r, 1.0);
  EXPECT_LT(rel(mp.volume, kPi), 1e-15);
  EXPECT_LT(norm(mp.centroid - Vec3{1, 2, 0}), 1e-15);
  EXPECT_LT(rel(mp.inertia[2], kPi / 2), 1e-15);
  // Twelve discs around a hole: Green's theorem takes the hole's arcs clockwise. Against
  // a midpoint grid of 1000^2 cells.
  std::vector<Vec3> ring;
  std::vector<double> rr;
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * kPi * k / 12;
    ring.push_back({std::cos(a), std::sin(a), 0});
    rr.push_back(0.3);
  }
  const MassProperties m = disc_union_mass(ring, rr, 1.0);
  const int n = 1000;
  const double h = 2.6 / n;
  double area = 0, polar = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -1.3 + (i + 0.5) * h, y = -1.3 + (j + 0.5) * h;
      for (const Vec3& p : ring)
        if ((x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) < 0.09) {
          area += h * h;
          polar += h * h * (x * x + y * y);
          break;
        }
    }
  EXPECT_LT(rel(m.volume, area), 1e-3);
  EXPECT_LT(rel(m.inertia[2], polar), 1e-3);
  EXPECT_LT(m.volume, 12 * kPi * 0.09);
  EXPECT_LT(norm(m.centroid), 1e-14);
}

TEST(ClumpMass, PolygonClosedForms) {
  // Unit square: area 1, polar moment 1/6 about the centroid.
  const std::vector<Vec3> sq{{2, 3, 0}, {3, 3, 0}, {3, 4, 0}, {2, 4, 0}};
  const MassProperties s = polygon_mass(sq, 1.0);
  EXPECT_LT(rel(s.volume, 1.0), 1e-15);
  EXPECT_LT(norm(s.centroid - Vec3{2.5, 3.5, 0}), 1e-15);
  EXPECT_LT(rel(s.inertia[2], 1.0 / 6), 1e-15);
  EXPECT_LT(rel(s.inertia[0], 1.0 / 12), 1e-15);
  // Right triangle, legs a along x and b along y: A = ab/2, centroid (a/3, b/3),
  // Int (x - cx)^2 = b a^3 / 36, Int (y - cy)^2 = a b^3 / 36, Int (x - cx)(y - cy) = -a^2 b^2 / 72.
  const double a = 2, b = 0.5, t = 0.25;
  const std::vector<Vec3> tri{{0, 0, 0}, {a, 0, 0}, {0, b, 0}};
  const MassProperties m = polygon_mass(tri, t);
  EXPECT_LT(rel(m.volume, t * a * b / 2), 1e-15);
  EXPECT_LT(norm(m.centroid - Vec3{a / 3, b / 3, 0}), 1e-15);
  EXPECT_LT(rel(m.inertia[0], t * a * b * b * b / 36), 1e-14);
  EXPECT_LT(rel(m.inertia[1], t * b * a * a * a / 36), 1e-14);
  EXPECT_LT(rel(m.inertia[3], t * a * a * b * b / 72), 1e-14);  // -(products of inertia)
  // Concave L: a 2 x 1 bar plus a 1 x 1 square on its left end, by parallel axes.
  const std::vector<Vec3> ell{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const MassProperties l = polygon_mass(ell, 1.0);
  const double cx = (2 * 1.0 + 1 * 0.5) / 3, cy = (2 * 0.5 + 1 * 1.5) / 3;
  const double jz = (2.0 * 5 / 12 + 2 * (std::pow(1 - cx, 2) + std::pow(0.5 - cy, 2))) +
                    (1.0 / 6 + (std::pow(0.5 - cx, 2) + std::pow(1.5 - cy, 2)));
  EXPECT_LT(rel(l.volume, 3.0), 1e-15);
  EXPECT_LT(norm(l.centroid - Vec3{cx, cy, 0}), 1e-15);
  EXPECT_LT(rel(l.inertia[2], jz), 1e-14);
  // Clockwise: the same.
  std::vector<Vec3> cw(ell.rbegin(), ell.rend());
  const MassProperties w = polygon_mass(cw, 1.0);
  EXPECT_LT(rel(w.volume, l.volume), 1e-15);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(w.inertia[k], l.inertia[k], 1e-15);
  EXPECT_EQ(w.principal_frame.x, 0);
  EXPECT_EQ(w.principal_frame.y, 0);
}

TEST(ClumpMass, DiscClumpAgainstItsPolygon) {
  // The study's construction: mesh the polygon, one disc per cell at the cell's centroid with
  // the cell's area. The clump's given mass properties are the polygon's; the union of its
  // discs is not.
  const double side = 0.02, t = 1.0;  // a 20 mm grain, per unit thickness
  const std::vector<Vec3> sq{{0, 0, 0}, {side, 0, 0}, {side, side, 0}, {0, side, 0}};
  const MassProperties given = polygon_mass(sq, t);
  EXPECT_LT(rel(given.volume, side * side), 1e-15);
  EXPECT_LT(norm(given.centroid - Vec3{side / 2, side / 2, 0}), 1e-15 * side);
  EXPECT_LT(rel(given.inertia[2], std::pow(side, 4) / 6), 1e-14);
  for (const int n : {2, 4, 8}) {
    const double h = side / n, cell = h * h;
    std::vector<Vec3> c;
    std::vector<double> r;
    double area = 0;
    Vec3 first;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        c.push_back({(i + 0.5) * h, (j + 0.5) * h, 0});
        r.push_back(std::sqrt(cell / kPi));
        area += cell;
        first += cell * c.back();
      }
    // Cell areas and centroids add up to the polygon's: the members carry its area and centroid.
    EXPECT_LT(rel(area, given.volume), 1e-14);
    EXPECT_LT(norm(first / area - given.centroid), 1e-15);
    const ClumpBody body = clump_body(given, c);
    EXPECT_EQ(body.volume, given.volume);
    EXPECT_LT(rel(body.inertia_per_density.z, std::pow(side, 4) / 6), 1e-14);
    EXPECT_LT(norm(body.members[0] - (c[0] - given.centroid)), 1e-16);  // square: identity frame
    const MassProperties u = disc_union_mass(c, r, t);
    const double dv = u.volume / given.volume - 1, dj = u.inertia[2] / given.inertia[2] - 1;
    EXPECT_LT(norm(u.centroid - given.centroid), 1e-15);
    // Only side neighbours overlap (2r = 1.13 h < sqrt 2 h), so the union is the polygon less
    // 2 n (n - 1) lenses of two circles r apart by h: -9.05 % (1 - 1/n).
    const double rr = r[0], q = std::acos(h / (2 * rr));
    const double lens = 2 * rr * rr * q - 0.5 * h * std::sqrt(4 * rr * rr - h * h);
    EXPECT_LT(rel(u.volume, t * (area - 2 * n * (n - 1) * lens)), 1e-13);
    EXPECT_LT(dj, -0.02);  // the polar moment loses less: most lenses are near the centre
    EXPECT_GT(dj, dv);
    std::printf("disc clump of %dx%d discs vs its square: union area %+.2f %%, polar moment %+.2f %%\n", n, n,
                100 * dv, 100 * dj);
  }
}

}  // namespace
}  // namespace grainlab::shapes
