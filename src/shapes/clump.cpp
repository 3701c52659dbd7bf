// Clump mass properties: union of circles by Green's theorem, union of balls by slicing,
// polygons by the shoelace closed forms. Equations: docs/models/clump.md.
#include "shapes/clump.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace grainlab::shapes {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// Raw moments of a region about the working origin: volume (or area), first and second.
struct Moments {
  double v = 0;
  Vec3 m1;
  double s[6] = {0, 0, 0, 0, 0, 0};  // Int xx, yy, zz, xy, yz, zx
};

void check_members(std::span<const Vec3> centres, std::span<const double> radii, const char* what) {
  const std::string w = what;
  if (centres.empty()) throw InputError(w + ": no members");
  if (centres.size() != radii.size())
    throw InputError(w + ": " + std::to_string(centres.size()) + " centres but " + std::to_string(radii.size()) +
                     " radii");
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (!isfinite(centres[i])) throw InputError(w + ": member " + std::to_string(i) + " has a non-finite centre");
    if (!(radii[i] > 0) || !std::isfinite(radii[i]))
      throw InputError(w + ": member " + std::to_string(i) + " radius " + std::to_string(radii[i]) +
                       " must be positive and finite");
  }
}

void check_thickness(double t, const char* what) {
  if (!(t > 0) || !std::isfinite(t))
    throw InputError(std::string(what) + ": thickness " + std::to_string(t) + " must be positive and finite");
}

// Central moments to the tensor, the centroid back in source coordinates, the principal frame.
MassProperties finish(const Moments& m, const Vec3& origin) {
  MassProperties mp;
  mp.volume = m.v;
  const Vec3 c = m.m1 / m.v;
  mp.centroid = origin + c;
  const double cxx = m.s[0] - m.v * c.x * c.x, cyy = m.s[1] - m.v * c.y * c.y, czz = m.s[2] - m.v * c.z * c.z;
  const double cxy = m.s[3] - m.v * c.x * c.y, cyz = m.s[4] - m.v * c.y * c.z, czx = m.s[5] - m.v * c.z * c.x;
  mp.inertia = {cyy + czz, cxx + czz, cxx + cyy, -cxy, -cyz, -czx};
  const PrincipalFrame f = principal_axes(mp.inertia);
  mp.principal = f.moments;
  mp.principal_frame = f.orientation;
  return mp;
}

// ---- Union of circles ----------------------------------------------------------------------

struct Circle {
  double x, y, r;
};

// Int dA, Int x, Int y, Int x^2, Int xy, Int y^2 over a region.
struct AreaMoments {
  double a = 0, mx = 0, my = 0, mxx = 0, mxy = 0, myy = 0;
};

// Green's theorem along one CCW arc [t0, t1] of circle (cx, cy, r): A = Int x dy,
// Int x = Int x^2/2 dy, Int y = -Int y^2/2 dx, Int x^2 = Int x^3/3 dy, Int y^2 = -Int y^3/3 dx,
// Int xy = Int x^2 y/2 dy, with x = cx + r cos t, y = cy + r sin t: trigonometric monomials
// cos^a sin^b (a + b <= 4) whose antiderivatives are below.
void add_arc(const Circle& c, double t0, double t1, AreaMoments& out) {
  const double s0 = std::sin(t0), c0 = std::cos(t0), s1 = std::sin(t1), c1 = std::cos(t1);
  const double dt = t1 - t0;
  const double ds = s1 - s0, dc = c1 - c0;
  const double dsc = s1 * c1 - s0 * c0;
  const double ds2 = s1 * s1 - s0 * s0;
  const double ds3 = s1 * s1 * s1 - s0 * s0 * s0, dc3 = c1 * c1 * c1 - c0 * c0 * c0;
  const double dc4 = c1 * c1 * c1 * c1 - c0 * c0 * c0 * c0;
  const double dsin2 = std::sin(2 * t1) - std::sin(2 * t0), dsin4 = std::sin(4 * t1) - std::sin(4 * t0);
  const double i10 = ds, i01 = -dc;
  const double i20 = 0.5 * dt + 0.5 * dsc, i02 = 0.5 * dt - 0.5 * dsc, i11 = 0.5 * ds2;
  const double i30 = ds - ds3 / 3, i03 = -dc + dc3 / 3, i21 = -dc3 / 3;
  const double i40 = 0.375 * dt + 0.25 * dsin2 + dsin4 / 32, i04 = 0.375 * dt - 0.25 * dsin2 + dsin4 / 32;
  const double i31 = -0.25 * dc4;
  const double x = c.x, y = c.y, r = c.r;
  out.a += r * (x * i10 + r * i20);
  out.mx += 0.5 * r * (x * x * i10 + 2 * x * r * i20 + r * r * i30);
  out.my += 0.5 * r * (y * y * i01 + 2 * y * r * i02 + r * r * i03);
  out.mxx += r / 3 * (x * x * x * i10 + 3 * x * x * r * i20 + 3 * x * r * r * i30 + r * r * r * i40);
  out.myy += r / 3 * (y * y * y * i01 + 3 * y * y * r * i02 + 3 * y * r * r * i03 + r * r * r * i04);
  out.mxy += 0.5 * r *
             (x * x * y * i10 + x * x * r * i11 + 2 * x * y * r * i20 + 2 * x * r * r * i21 + y * r * r * i30 +
              r * r * r * i31);
}

struct Interval {
  double lo, hi;
  bool operator<(const Interval& o) const { return lo < o.lo || (lo == o.lo && hi < o.hi); }
};

// Scratch for circle_union, reused from slice to slice.
struct CircleScratch {
  std::vector<std::vector<Interval>> covered;  // per circle: angles inside other circles
  std::vector<char> hidden;                    // inside another circle (or equal to an earlier one)
};

void add_covered(std::vector<Interval>& out, double centre, double half) {
  double lo = centre - half;
  lo -= kTwoPi * std::floor(lo / kTwoPi);
  const double hi = lo + 2 * half;
  if (hi > kTwoPi) {
    out.push_back({lo, kTwoPi});
    out.push_back({0, hi - kTwoPi});
  } else {
    out.push_back({lo, hi});
  }
}

// For each circle the angles inside other circles are merged; the rest of it is the union's
// boundary, traversed CCW on its own circle: around holes of the union that is clockwise, as
// Green's theorem wants. A circle inside another (or equal to one of lower index) contributes
// nothing.
AreaMoments circle_union(const std::vector<Circle>& circles, CircleScratch& w) {
  const std::size_t n = circles.size();
  if (w.covered.size() < n) w.covered.resize(n);
  for (std::size_t i = 0; i < n; ++i) w.covered[i].clear();
  w.hidden.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const Circle &ci = circles[i], &cj = circles[j];
      const double dx = cj.x - ci.x, dy = cj.y - ci.y;
      const double d = std::hypot(dx, dy);
      if (d >= ci.r + cj.r) continue;  // apart (or touching)
      if (d <= std::fabs(ci.r - cj.r)) {  // one inside the other; equal: the later one hidden
        w.hidden[ci.r < cj.r ? i : j] = 1;
        continue;
      }
      // The two arcs meet at the chord's ends, a from ci along the line of centres and h off
      // it; both half-angles come from the same a, d - a and h, so that the two arcs end at
      // the same points even where these are ill-conditioned (nearly equal circles: the
      // rounding of r_i^2 - r_j^2 would otherwise open a gap of order eps r / d). h^2 is the
      // product of the four triangle factors, accurate near tangency.
      const double a = (d * d + ci.r * ci.r - cj.r * cj.r) / (2 * d);
      const double h2 = (ci.r + cj.r - d) * (cj.r + d - ci.r) * (ci.r + d - cj.r) * (ci.r + d + cj.r) / (4 * d * d);
      const double h = std::sqrt(std::max(h2, 0.0));
      const double phi = std::atan2(dy, dx);
      add_covered(w.covered[i], phi, std::atan2(h, a));
      add_covered(w.covered[j], phi + std::numbers::pi, std::atan2(h, d - a));
    }
  AreaMoments out;
  for (std::size_t i = 0; i < n; ++i) {
    if (w.hidden[i]) continue;
    std::vector<Interval>& cov = w.covered[i];
    std::sort(cov.begin(), cov.end());
    double t = 0;  // end of the covered angles so far
    for (const Interval& iv : cov) {
      if (iv.lo > t) add_arc(circles[i], t, iv.lo, out);
      t = std::max(t, iv.hi);
    }
    if (t < kTwoPi) add_arc(circles[i], t, kTwoPi, out);
  }
  return out;
}

// ---- Union of balls ------------------------------------------------------------------------

// Gauss-Legendre nodes and weights on [-1, 1] by Newton on P_n (converges from the
// Chebyshev-like initial guesses for every n).
struct GaussRule {
  std::vector<double> x, w;
  explicit GaussRule(int n) : x(n), w(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        const double dz = p1 / dp;
        z -= dz;
        if (std::fabs(dz) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2 / ((1 - z * z) * dp * dp);
    }
  }
};

struct Ball {
  Vec3 c;
  double r;
};

class BallUnion {
 public:
  explicit BallUnion(std::vector<Ball> balls) : balls_(std::move(balls)) {
    double v = 0, l = 0;
    for (const Ball& b : balls_) {
      v += 4.0 / 3.0 * std::numbers::pi * b.r * b.r * b.r;
      l = std::max(l, norm(b.c) + b.r);
    }
    // Tolerances in units of the clump: volume, first and second moments.
    scale_[0] = v;
    for (int k = 1; k < 4; ++k) scale_[k] = v * l;
    for (int k = 4; k < 10; ++k) scale_[k] = v * l * l;
    length_ = l;
  }

  Moments integrate() {
    const std::vector<double> z = events();
    Moments m;
    std::array<double, 10> total{};
    for (std::size_t k = 0; k + 1 < z.size(); ++k) {
      const std::array<double, 10> q = adaptive(z[k], z[k + 1], 0);
      for (int c = 0; c < 10; ++c) total[c] += q[c];
    }
    m.v = total[0];
    m.m1 = {total[1], total[2], total[3]};
    for (int c = 0; c < 6; ++c) m.s[c] = total[4 + c];
    return m;
  }

 private:
  bool on_surface(const Vec3& p, std::size_t i, std::size_t j, std::size_t k) const {
    // Not strictly inside another ball (a relative margin keeps points that lie on one).
    for (std::size_t q = 0; q < balls_.size(); ++q) {
      if (q == i || q == j || q == k) continue;
      const double r = balls_[q].r;
      if (norm2(p - balls_[q].c) < r * r * (1 - 1e-9)) return false;
    }
    return true;
  }

  // Heights where the slice's arc structure changes: a ball's pole, a plane tangent to the
  // intersection circle of two spheres (two slice circles touch), a point common to three
  // spheres (an exposed arc shrinks to nothing). Events buried inside a further ball change
  // nothing and are dropped, which keeps dense clumps at O(N) events.
  std::vector<double> events() const {
    const std::size_t n = balls_.size();
    constexpr std::size_t kNone = std::size_t(-1);
    std::vector<double> z;
    for (std::size_t i = 0; i < n; ++i)
      for (const double s : {-1.0, 1.0}) {
        const Vec3 p = balls_[i].c + Vec3{0, 0, s * balls_[i].r};
        if (on_surface(p, i, kNone, kNone)) z.push_back(p.z);
      }
    std::vector<std::vector<std::size_t>> overlapping(n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const Ball &bi = balls_[i], &bj = balls_[j];
        const Vec3 e = bj.c - bi.c;
        const double d = norm(e);
        if (d >= bi.r + bj.r || d <= std::fabs(bi.r - bj.r)) continue;
        overlapping[i].push_back(j);
        const Vec3 u = e / d;
        const double a = (d * d + bi.r * bi.r - bj.r * bj.r) / (2 * d);
        const double h = std::sqrt(std::max((bi.r - a) * (bi.r + a), 0.0));
        const Vec3 p = bi.c + a * u;
        // Lowest and highest points of the circle: along -+ the z axis projected on its plane.
        const Vec3 zp = Vec3{0, 0, 1} - u.z * u;
        const double zn = norm(zp);
        if (zn < 1e-12) {  // a horizontal circle: one height
          z.push_back(p.z);
          continue;
        }
        for (const double s : {-1.0, 1.0}) {
          const Vec3 q = p + (s * h / zn) * zp;
          if (on_surface(q, i, j, kNone)) z.push_back(q.z);
        }
      }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t a = 0; a < overlapping[i].size(); ++a)
        for (std::size_t b = a + 1; b < overlapping[i].size(); ++b) {
          const std::size_t j = overlapping[i][a], k = overlapping[i][b];
          if (!std::binary_search(overlapping[j].begin(), overlapping[j].end(), k)) continue;
          triple_points(i, j, k, z);
        }
    std::sort(z.begin(), z.end());
    // Events closer than this are one: an interval that short holds nothing measurable.
    const double merge = 1e-13 * length_;
    std::vector<double> out;
    for (const double v : z)
      if (out.empty() || v - out.back() > merge) out.push_back(v);
    return out;
  }

  // The two points common to three spheres (trilateration in the frame of their centres).
  void triple_points(std::size_t i, std::size_t j, std::size_t k, std::vector<double>& z) const {
    const Ball &b1 = balls_[i], &b2 = balls_[j], &b3 = balls_[k];
    const Vec3 e12 = b2.c - b1.c, e13 = b3.c - b1.c;
    const double d = norm(e12);
    const Vec3 ex = e12 / d;
    const double ii = dot(ex, e13);
    const Vec3 t = e13 - ii * ex;
    const double jj = norm(t);
    if (jj < 1e-12 * d) return;  // collinear: the spheres share a circle, whose extremes are pair events
    const Vec3 ey = t / jj, ez = cross(ex, ey);
    const double x = (b1.r * b1.r - b2.r * b2.r + d * d) / (2 * d);
    const double y = (b1.r * b1.r - b3.r * b3.r + ii * ii + jj * jj) / (2 * jj) - ii / jj * x;
    const double h2 = b1.r * b1.r - x * x - y * y;
    if (h2 < 0) return;
    const double h = std::sqrt(h2);
    for (const double s : {-1.0, 1.0}) {
      const Vec3 p = b1.c + x * ex + y * ey + (s * h) * ez;
      if (on_surface(p, i, j, k)) z.push_back(p.z);
    }
  }

  // The slice's contribution to the 10 moments, per unit dz.
  void slice(double z, double w, std::array<double, 10>& acc) {
    circles_.clear();
    for (const Ball& b : balls_) {
      const double dz = z - b.c.z;
      const double r2 = (b.r - dz) * (b.r + dz);
      if (r2 > 0) circles_.push_back({b.c.x, b.c.y, std::sqrt(r2)});
    }
    if (circles_.empty()) return;
    const AreaMoments a = circle_union(circles_, scratch_);
    acc[0] += w * a.a;
    acc[1] += w * a.mx;
    acc[2] += w * a.my;
    acc[3] += w * z * a.a;
    acc[4] += w * a.mxx;
    acc[5] += w * a.myy;
    acc[6] += w * z * z * a.a;
    acc[7] += w * a.mxy;
    acc[8] += w * z * a.my;
    acc[9] += w * z * a.mx;
  }

  // Gauss-Legendre in t over z = a + (b - a)(1 - cos t)/2, t in [0, pi]: sqrt(z - a) and
  // sqrt(b - z) become sin(t/2) and cos(t/2), so the integrand is analytic in t.
  std::array<double, 10> rule(const GaussRule& g, double a, double b) {
    std::array<double, 10> acc{};
    const double half = 0.5 * (b - a);
    for (std::size_t q = 0; q < g.x.size(); ++q) {
      const double t = 0.5 * std::numbers::pi * (1 + g.x[q]);
      const double z = a + half * (1 - std::cos(t));
      slice(z, g.w[q] * 0.5 * std::numbers::pi * half * std::sin(t), acc);
    }
    return acc;
  }

  std::array<double, 10> adaptive(double a, double b, int depth) {
    static const GaussRule g16(16), g32(32);
    const std::array<double, 10> lo = rule(g16, a, b), hi = rule(g32, a, b);
    double err = 0;
    for (int c = 0; c < 10; ++c) err = std::max(err, std::fabs(hi[c] - lo[c]) / scale_[c]);
    if (err <= 1e-11 || depth >= 30) return hi;
    const double m = 0.5 * (a + b);
    std::array<double, 10> left = adaptive(a, m, depth + 1);
    const std::array<double, 10> right = adaptive(m, b, depth + 1);
    for (int c = 0; c < 10; ++c) left[c] += right[c];
    return left;
  }

  std::vector<Ball> balls_;
  std::array<double, 10> scale_{};
  double length_ = 0;
  std::vector<Circle> circles_;
  CircleScratch scratch_;
};

// Reference point for the working coordinates (volume-weighted mean of the centres): keeps
// the raw second moments close to the central ones, so that little cancels.
Vec3 reference_point(std::span<const Vec3> centres, std::span<const double> radii, int power) {
  Vec3 s;
  double w = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double wi = std::pow(radii[i], power);
    s += wi * centres[i];
    w += wi;
  }
  return s / w;
}

// Shoelace closed forms over the edges (x_i, y_i) -> (x_j, y_j) of a closed polygon, k = x_i
// y_j - x_j y_i: signed (negative for a clockwise polygon).
AreaMoments shoelace(std::span<const Vec3> p) {
  AreaMoments a;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &u = p[i], &w = p[(i + 1) % n];
    const double k = u.x * w.y - w.x * u.y;
    a.a += 0.5 * k;
    a.mx += k * (u.x + w.x) / 6;
    a.my += k * (u.y + w.y) / 6;
    a.mxx += k * (u.x * u.x + u.x * w.x + w.x * w.x) / 12;
    a.myy += k * (u.y * u.y + u.y * w.y + w.y * w.y) / 12;
    a.mxy += k * (u.x * w.y + 2 * u.x * u.y + 2 * w.x * w.y + w.x * u.y) / 24;
  }
  return a;
}

// The planar moments as a plate of thickness t (disc_union_mass, polygon_mass).
MassProperties plate(const AreaMoments& a, const Vec3& origin, double t) {
  Moments m;
  m.v = a.a * t;
  m.m1 = {a.mx * t, a.my * t, 0};
  m.s[0] = a.mxx * t;
  m.s[1] = a.myy * t;
  m.s[3] = a.mxy * t;
  return finish(m, {origin.x, origin.y, 0});
}

bool segments_touch(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
  auto orient = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return (v > 0) - (v < 0);
  };
  auto within = [](const Vec3& a, const Vec3& b, const Vec3& c) {  // c on line ab: inside its box?
    return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y &&
           c.y <= std::max(a.y, b.y);
  };
  const int o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && within(p, q, r)) || (o2 == 0 && within(p, q, s)) || (o3 == 0 && within(r, s, p)) ||
         (o4 == 0 && within(r, s, q));
}

}  // namespace

PrincipalFrame principal_axes(const std::array<double, 6>& t) {
  Eigen::Vector3d lam;  // ascending
  Eigen::Matrix3d v;    // eigenvectors, columns
  if (t[4] == 0 && t[5] == 0) {
    // Planar (every 2D clump): z is an eigenvector exactly, the in-plane pair in closed form,
    // so that the frame has exact zeros out of the plane and turns only about z.
    const double m = 0.5 * (t[0] + t[1]), q = std::hypot(0.5 * (t[0] - t[1]), t[3]);
    const double hi = m + q, lo = hi > 0 ? (t[0] * t[1] - t[3] * t[3]) / hi : m - q;  // lo: no cancellation
    const double a = 0.5 * std::atan2(2 * t[3], t[0] - t[1]);  // angle of the axis of hi
    const std::array<std::pair<double, Eigen::Vector3d>, 3> e{
        {{lo, Eigen::Vector3d(-std::sin(a), std::cos(a), 0)},
         {hi, Eigen::Vector3d(std::cos(a), std::sin(a), 0)},
         {t[2], Eigen::Vector3d(0, 0, 1)}}};
    std::array<int, 3> order{0, 1, 2};
    std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return e[i].first < e[j].first; });
    for (int k = 0; k < 3; ++k) {
      lam(k) = e[order[k]].first;
      v.col(k) = e[order[k]].second;
    }
  } else {
    Eigen::Matrix3d m;
    m << t[0], t[3], t[5], t[3], t[1], t[4], t[5], t[4], t[2];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    lam = es.eigenvalues();
    v = es.eigenvectors();
  }
  // The sign that makes the largest component positive (ties within 1e-9: the first one).
  auto oriented = [](Eigen::Vector3d a) {
    int k = 0;
    for (int c = 1; c < 3; ++c)
      if (std::fabs(a(c)) > std::fabs(a(k)) * (1 + 1e-9)) k = c;
    return a(k) < 0 ? Eigen::Vector3d(-a) : a;
  };
  // A unit vector normal to u: the coordinate axis least aligned with u, projected.
  auto normal_to = [](const Eigen::Vector3d& u) {
    int k = 0;
    for (int c = 1; c < 3; ++c)
      if (std::fabs(u(c)) < std::fabs(u(k)) * (1 - 1e-9)) k = c;
    Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    return Eigen::Vector3d((e - e.dot(u) * u).normalized());
  };
  const double tol = 1e-9 * std::max(std::fabs(lam(2)), std::fabs(lam(0)));
  Eigen::Matrix3d r;
  if (lam(2) - lam(0) <= tol) {
    r.setIdentity();
  } else if (lam(1) - lam(0) <= tol) {  // axis 2 distinct (oblate, or a planar body's z)
    const Eigen::Vector3d u = oriented(v.col(2)), a0 = normal_to(u);
    r.col(0) = a0;
    r.col(1) = u.cross(a0);
    r.col(2) = u;
  } else if (lam(2) - lam(1) <= tol) {  // axis 0 distinct (prolate, a symmetric dimer)
    const Eigen::Vector3d u = oriented(v.col(0)), a1 = normal_to(u);
    r.col(0) = u;
    r.col(1) = a1;
    r.col(2) = u.cross(a1);
  } else {
    const Eigen::Vector3d a0 = oriented(v.col(0)), a2 = oriented(v.col(2));
    r.col(0) = a0;
    r.col(1) = a2.cross(a0).normalized();
    r.col(2) = a2;
  }
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {{lam(0), lam(1), lam(2)}, Quat{q.w(), q.x(), q.y(), q.z()}};
}

MassProperties sphere_union_mass(std::span<const Vec3> centres, std::span<const double> radii) {
  check_members(centres, radii, "sphere clump");
  const Vec3 origin = reference_point(centres, radii, 3);
  // Members inside another (or equal to one listed earlier) are dropped first: they change
  // nothing and would only add events.
  std::vector<Ball> balls;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    bool inside = false;
    for (std::size_t j = 0; j < centres.size() && !inside; ++j) {
      if (j == i) continue;
      const double d = norm(centres[j] - centres[i]);
      inside = d + radii[i] <= radii[j] && (radii[i] < radii[j] || j < i);
    }
    if (!inside) balls.push_back({centres[i] - origin, radii[i]});
  }
  BallUnion u(std::move(balls));
  return finish(u.integrate(), origin);
}

MassProperties disc_union_mass(std::span<const Vec3> centres, std::span<const double> radii, double thickness) {
  check_members(centres, radii, "disc clump");
  check_thickness(thickness, "disc clump");
  const Vec3 origin = reference_point(centres, radii, 2);
  std::vector<Circle> circles;
  for (std::size_t i = 0; i < centres.size(); ++i)
    circles.push_back({centres[i].x - origin.x, centres[i].y - origin.y, radii[i]});
  CircleScratch scratch;
  return plate(circle_union(circles, scratch), origin, thickness);
}

MassProperties polygon_mass(std::span<const Vec3> vertices, double thickness) {
  check_thickness(thickness, "polygon");
  const std::size_t n = vertices.size();
  if (n < 3) throw InputError("polygon: " + std::to_string(n) + " vertices, at least 3 needed");
  Vec3 origin;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(vertices[i].x) || !std::isfinite(vertices[i].y))
      throw InputError("polygon: vertex " + std::to_string(i) + " is not finite");
    origin += Vec3{vertices[i].x, vertices[i].y, 0} / double(n);
  }
  std::vector<Vec3> p(n);
  double extent = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = {vertices[i].x - origin.x, vertices[i].y - origin.y, 0};
    extent = std::max({extent, std::fabs(p[i].x), std::fabs(p[i].y)});
  }
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] == p[(i + 1) % n])
      throw InputError("polygon: vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
                       " are the same point");
  // Edges that are not neighbours must not meet; neighbours only at their shared vertex.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 &a = p[i], &b = p[(i + 1) % n], &c = p[j], &d = p[(j + 1) % n];
      const bool next = j == i + 1, prev = i == 0 && j == n - 1;
      bool bad;
      if (next || prev) {
        // Shared vertex: b == c (next) or a == d (prev). They overlap only if collinear and
        // turning back, i.e. the far end of one lies on the other.
        const Vec3 &s = next ? b : a, &u = next ? a : b, &w = next ? d : c;
        const Vec3 e1 = u - s, e2 = w - s;
        bad = std::fabs(e1.x * e2.y - e1.y * e2.x) <= 0 && e1.x * e2.x + e1.y * e2.y > 0;
      } else {
        bad = segments_touch(a, b, c, d);
      }
      if (bad)
        throw InputError("polygon: edges " + std::to_string(i) + " and " + std::to_string(j) +
                         " cross or touch (the polygon must be simple)");
    }
  AreaMoments a = shoelace(p);
  if (!(std::fabs(a.a) > 1e-12 * extent * extent)) throw InputError("polygon: zero area");
  if (a.a < 0) a = {-a.a, -a.mx, -a.my, -a.mxx, -a.mxy, -a.myy};  // clockwise
  return plate(a, origin, thickness);
}

MassProperties cells_mass(std::span<const std::array<Vec3, 3>> cells, double thickness) {
  check_thickness(thickness, "cells");
  if (cells.empty()) throw InputError("cells: none given");
  Vec3 origin;
  for (const auto& t : cells)
    for (const Vec3& v : t) {
      if (!std::isfinite(v.x) || !std::isfinite(v.y)) throw InputError("cells: a corner is not finite");
      origin += Vec3{v.x, v.y, 0} / double(3 * cells.size());
    }
  AreaMoments sum;
  double extent = 0;
  for (const auto& t : cells) {
    std::array<Vec3, 3> p;
    for (int k = 0; k < 3; ++k) {
      p[k] = {t[k].x - origin.x, t[k].y - origin.y, 0};
      extent = std::max({extent, std::fabs(p[k].x), std::fabs(p[k].y)});
    }
    AreaMoments a = shoelace(p);
    if (a.a < 0) a = {-a.a, -a.mx, -a.my, -a.mxx, -a.mxy, -a.myy};  // clockwise
    sum = {sum.a + a.a, sum.mx + a.mx, sum.my + a.my, sum.mxx + a.mxx, sum.mxy + a.mxy, sum.myy + a.myy};
  }
  if (!(sum.a > 1e-12 * extent * extent)) throw InputError("cells: zero area");
  return plate(sum, origin, thickness);
}

ClumpBody clump_body(const MassProperties& mp, std::span<const Vec3> centres) {
  ClumpBody b;
  b.volume = mp.volume;
  b.centroid = mp.centroid;
  b.inertia_per_density = mp.principal;
  b.orientation = mp.principal_frame;
  const Quat to_body = conj(mp.principal_frame);
  b.members.reserve(centres.size());
  for (const Vec3& x : centres) b.members.push_back(rotate(to_body, x - mp.centroid));
  return b;
}

}  // namespace grainlab::shapes
