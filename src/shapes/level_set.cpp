#include "shapes/level_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "core/error.hpp"

namespace grainlab::shapes {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Trilinear weights and the cell of u (grid units), clamped inside the grid.
struct Cell {
  int i, j, k;
  double fx, fy, fz;
  bool clamped;
};
Cell locate(const LevelSetGrid& g, const Vec3& u) {
  Cell c{};
  auto one = [&](double v, int n, int& cell, double& f) {
    const double vc = std::clamp(v, 0.0, double(n - 1));
    c.clamped |= vc != v;
    cell = std::min(int(vc), n - 2);
    f = vc - cell;
  };
  one(u.x, g.n[0], c.i, c.fx);
  one(u.y, g.n[1], c.j, c.fy);
  one(u.z, g.n[2], c.k, c.fz);
  return c;
}

}  // namespace

template <bool kAlwaysGradient>
double LevelSetGrid::interpolate(const Vec3& x, Vec3& grad) const {
  const Vec3 u = (1.0 / spacing) * (x - origin);
  const Cell c = locate(*this, u);
  const std::size_t sx = 1, sy = std::size_t(n[0]), sz = std::size_t(n[0]) * n[1];
  const std::size_t b = index(c.i, c.j, c.k);
  // Interpolated in quanta, scaled once at the end.
  const double c000 = phi[b], c100 = phi[b + sx], c010 = phi[b + sy], c110 = phi[b + sx + sy];
  const double c001 = phi[b + sz], c101 = phi[b + sx + sz], c011 = phi[b + sy + sz], c111 = phi[b + sx + sy + sz];
  const double gx = 1 - c.fx, gy = 1 - c.fy, gz = 1 - c.fz;
  const double c00 = c000 * gx + c100 * c.fx, c10 = c010 * gx + c110 * c.fx;
  const double c01 = c001 * gx + c101 * c.fx, c11 = c011 * gx + c111 * c.fx;
  const double c0 = c00 * gy + c10 * c.fy, c1 = c01 * gy + c11 * c.fy;
  double v = quantum * (c0 * gz + c1 * c.fz);
  // Outside the grid: add the distance to the grid box (phi is 1-Lipschitz, so this bounds it).
  if (c.clamped) v += norm(x - (origin + spacing * Vec3{c.i + c.fx, c.j + c.fy, c.k + c.fz}));
  if (kAlwaysGradient || v < 0) {
    const double gs = quantum / spacing;
    grad.x = ((c100 - c000) * gy * gz + (c110 - c010) * c.fy * gz + (c101 - c001) * gy * c.fz + (c111 - c011) * c.fy * c.fz) * gs;
    grad.y = ((c10 - c00) * gz + (c11 - c01) * c.fz) * gs;
    grad.z = (c1 - c0) * gs;
  }
  return v;
}

double LevelSetGrid::value_gradient(const Vec3& x, Vec3& grad) const { return interpolate<true>(x, grad); }
template double LevelSetGrid::interpolate<false>(const Vec3&, Vec3&) const;

void LevelSetGrid::set_phi(const std::vector<double>& values) {
  double top = 0;
  for (double v : values) top = std::max(top, std::fabs(v));
  quantum = top > 0 ? top / 32000.0 : spacing / 32000.0;
  phi.resize(values.size());
  for (std::size_t q = 0; q < values.size(); ++q) phi[q] = std::int16_t(std::lround(values[q] / quantum));
  update_slope();
}

void LevelSetGrid::update_slope() {
  int top = 0;
  const std::size_t step[3] = {1, std::size_t(n[0]), std::size_t(n[0]) * n[1]};
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t q = index(i, j, k);
        const int ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          if (ijk[a] + 1 < n[a]) top = std::max(top, std::abs(int(phi[q + step[a]]) - int(phi[q])));
      }
  slope = std::max(1.0, quantum * top / spacing);
}

double LevelSetGrid::value(const Vec3& x) const {
  Vec3 g;
  return value_gradient(x, g);
}

LevelSetGrid build_level_set(const Implicit& f, const Vec3& lo_in, const Vec3& hi_in, double h) {
  LevelSetGrid g;
  g.spacing = h;
  const Vec3 lo = lo_in - Vec3{2 * h, 2 * h, 2 * h}, hi = hi_in + Vec3{2 * h, 2 * h, 2 * h};
  for (int a = 0; a < 3; ++a) g.n[a] = std::max(2, int(std::ceil((hi[a] - lo[a]) / h)) + 1);
  g.origin = lo;
  const std::size_t total = std::size_t(g.n[0]) * g.n[1] * g.n[2];
  std::vector<double> fv(total);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) fv[g.index(i, j, k)] = f(g.node(i, j, k));

  // Every node gets a point of f = 0 by gradient projection, p <- p - f grad f / |grad f|^2,
  // started at the node: for the convex, distance-like implicit functions of grains this is
  // the foot of the perpendicular (exact for a sphere). Then sweeps in the 8 grid orderings
  // offer each node its neighbours' surface points (a closest-point transform), which fixes
  // nodes whose projection went astray. Both give distances to true surface points, so the
  // minimum is never below the true distance.
  constexpr double kFar = std::numeric_limits<double>::max();
  std::vector<double> d(total, kFar);
  std::vector<Vec3> foot(total);
  const int step[3] = {1, g.n[0], g.n[0] * g.n[1]};
  auto grad_f = [&](const Vec3& x) {
    const double e = 1e-4 * h;
    return Vec3{f(x + Vec3{e, 0, 0}) - f(x - Vec3{e, 0, 0}), f(x + Vec3{0, e, 0}) - f(x - Vec3{0, e, 0}),
                f(x + Vec3{0, 0, e}) - f(x - Vec3{0, 0, e})} /
           (2 * e);
  };
  // Gradient projection onto f = 0 from p (value fp there); returns f at the end point.
  auto project = [&](Vec3& p, double fp, int iterations, double tolerance) {
    for (int it = 0; it < iterations && std::fabs(fp) > tolerance; ++it) {
      const Vec3 gr = grad_f(p);
      const double g2 = norm2(gr);
      if (!(g2 > 0)) break;
      p -= (fp / g2) * gr;
      fp = f(p);
    }
    return fp;
  };
  const double diag = norm(hi - lo);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const std::size_t a = g.index(i, j, k);
        const Vec3 x = g.node(i, j, k);
        Vec3 p = x;
        const double fp = project(p, fv[a], 12, 1e-9 * h);
        if (!(std::fabs(fp) < 1e-6 * h && norm(p - x) < diag)) continue;
        // Near the surface (where the mass integration looks) refine p to the foot point:
        // slide it by the tangential part of x - p, project back, until x - p is normal.
        if (std::fabs(fv[a]) < 3 * h * (1 + norm(grad_f(x)))) {
          for (int it = 0; it < 20; ++it) {
            const Vec3 nrm = normalized(grad_f(p));
            const Vec3 t = (x - p) - dot(x - p, nrm) * nrm;
            if (norm(t) < 1e-7 * h) break;
            Vec3 q = p + t;
            const double fq = project(q, f(q), 6, 1e-10 * h);
            if (!(std::fabs(fq) < 1e-6 * h) || norm(x - q) > norm(x - p)) break;
            p = q;
          }
        }
        d[a] = norm(p - x);
        foot[a] = p;
      }
  for (int pass = 0; pass < 2; ++pass)
    for (int dir = 0; dir < 8; ++dir) {
      const int si = dir & 1 ? -1 : 1, sj = dir & 2 ? -1 : 1, sk = dir & 4 ? -1 : 1;
      for (int kk = 0; kk < g.n[2]; ++kk)
        for (int jj = 0; jj < g.n[1]; ++jj)
          for (int ii = 0; ii < g.n[0]; ++ii) {
            const int i = si > 0 ? ii : g.n[0] - 1 - ii, j = sj > 0 ? jj : g.n[1] - 1 - jj,
                      k = sk > 0 ? kk : g.n[2] - 1 - kk;
            const int ijk[3] = {i, j, k};
            const std::size_t q = g.index(i, j, k);
            const Vec3 x = g.node(i, j, k);
            for (int ax = 0; ax < 3; ++ax)
              for (int o : {-1, 1}) {
                const int c = ijk[ax] + o;
                if (c < 0 || c >= g.n[ax]) continue;
                const std::size_t nb = q + std::ptrdiff_t(o) * step[ax];
                if (d[nb] == kFar) continue;
                const double dd = norm(x - foot[nb]);
                if (dd < d[q]) { d[q] = dd; foot[q] = foot[nb]; }
              }
          }
    }
  for (std::size_t q = 0; q < total; ++q)
    if (d[q] == kFar) d[q] = std::fabs(fv[q]);  // no interface in the grid at all
  for (std::size_t q = 0; q < total; ++q) d[q] = fv[q] < 0 ? -d[q] : d[q];
  g.set_phi(d);
  return g;
}

MassProperties mass_properties(const LevelSetGrid& g) {
  const double h = g.spacing, eps = 0.5 * h, dv = h * h * h;
  double v = 0;
  Vec3 m1;
  double s[6] = {0, 0, 0, 0, 0, 0};  // second moments about the origin: xx yy zz xy yz zx
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double p = -g.at(g.index(i, j, k));  // > 0 inside
        double w;
        if (p <= -eps) continue;
        if (p >= eps) w = 1;
        else w = 0.5 * (1 + p / eps + std::sin(kPi * p / eps) / kPi);
        const Vec3 x = g.node(i, j, k);
        w *= dv;
        v += w;
        m1 += w * x;
        s[0] += w * x.x * x.x; s[1] += w * x.y * x.y; s[2] += w * x.z * x.z;
        s[3] += w * x.x * x.y; s[4] += w * x.y * x.z; s[5] += w * x.z * x.x;
      }
  MassProperties mp;
  mp.volume = v;
  if (!(v > 0)) return mp;
  const Vec3 c = m1 / v;
  mp.centroid = c;
  // Central second moments, then the inertia tensor I = tr(S) 1 - S.
  const double cxx = s[0] - v * c.x * c.x, cyy = s[1] - v * c.y * c.y, czz = s[2] - v * c.z * c.z;
  const double cxy = s[3] - v * c.x * c.y, cyz = s[4] - v * c.y * c.z, czx = s[5] - v * c.z * c.x;
  mp.inertia = {cyy + czz, cxx + czz, cxx + cyy, -cxy, -cyz, -czx};
  Eigen::Matrix3d I;
  I << mp.inertia[0], mp.inertia[3], mp.inertia[5], mp.inertia[3], mp.inertia[1], mp.inertia[4], mp.inertia[5],
      mp.inertia[4], mp.inertia[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  const Eigen::Quaterniond q(R);
  mp.principal = {es.eigenvalues()(0), es.eigenvalues()(1), es.eigenvalues()(2)};
  mp.principal_frame = normalized(Quat{q.w(), q.x(), q.y(), q.z()});
  return mp;
}

std::size_t LevelSetShape::bytes() const {
  return grid.bytes() + nodes.size() * sizeof(SurfaceNode) + (bins.size() + groups.size()) * sizeof(NodeBin) +
         sizeof(*this);
}

void index_nodes(LevelSetShape& s) {
  // Cube map: the face of the largest direction component, then an m x m cell on it (m even);
  // 2 x 2 cells form a group. Keys sort the bins of a group together. ~6 nodes a bin (1,000
  // nodes: 6 x 6 cells a face) measured fastest on the YADE benchmark packing (5: -2 %, 10: +2 %, 20: +9 %).
  const std::size_t nn = s.nodes.size();
  const int m2 = std::max(1, int(std::lround(std::sqrt(double(nn) / (6.0 * 4.0 * 6.0)))));
  const int m = 2 * m2;
  auto bin_of = [m, m2](const Vec3& p) {
    const Vec3 a{std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)};
    const int face_axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    const double big = std::max(a[face_axis], 1e-300);
    const int u_axis = (face_axis + 1) % 3, v_axis = (face_axis + 2) % 3;
    auto cell = [m](double t) { return std::clamp(int((t + 1.0) * 0.5 * m), 0, m - 1); };
    const int face = 2 * face_axis + (p[face_axis] < 0);
    const int i = cell(p[u_axis] / big), j = cell(p[v_axis] / big);
    return ((face * m2 + i / 2) * m2 + j / 2) * 4 + (i % 2) * 2 + j % 2;
  };
  std::vector<std::pair<int, std::size_t>> order(nn);
  for (std::size_t k = 0; k < nn; ++k) order[k] = {bin_of(s.nodes[k].position()), k};
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<SurfaceNode> sorted(nn);
  for (std::size_t k = 0; k < nn; ++k) sorted[k] = s.nodes[order[k].second];
  s.nodes.swap(sorted);
  s.bins.clear();
  s.groups.clear();
  std::vector<int> bin_key;
  s.bounding_radius = 0;
  for (std::size_t k = 0; k < nn;) {
    std::size_t e = k;
    while (e < nn && order[e].first == order[k].first) ++e;
    NodeBin b;
    b.begin = std::uint32_t(k);
    b.end = std::uint32_t(e);
    for (std::size_t q = k; q < e; ++q) b.centre += s.nodes[q].position() / double(e - k);
    for (std::size_t q = k; q < e; ++q) {
      b.radius = std::max(b.radius, norm(s.nodes[q].position() - b.centre));
      s.bounding_radius = std::max(s.bounding_radius, norm(s.nodes[q].position()));
    }
    b.radius = b.radius * (1 + 1e-6) + 1e-7 * s.bounding_radius;  // float rounding of the stored nodes
    s.bins.push_back(b);
    bin_key.push_back(order[k].first);
    k = e;
  }
  // Groups: bounding spheres of their bins' spheres.
  for (std::size_t k = 0; k < s.bins.size();) {
    std::size_t e = k;
    while (e < s.bins.size() && bin_key[e] / 4 == bin_key[k] / 4) ++e;
    NodeBin g;
    g.begin = std::uint32_t(k);
    g.end = std::uint32_t(e);
    double weight = 0;
    for (std::size_t q = k; q < e; ++q) {
      const double nq = s.bins[q].end - s.bins[q].begin;
      g.centre += nq * s.bins[q].centre;
      weight += nq;
    }
    g.centre = g.centre / weight;
    for (std::size_t q = k; q < e; ++q) g.radius = std::max(g.radius, norm(s.bins[q].centre - g.centre) + s.bins[q].radius);
    s.groups.push_back(g);
    k = e;
  }
  // Solid box: grid points inside, grown by one spacing (the surface lies within a spacing of
  // them), and never smaller than the nodes' box.
  const LevelSetGrid& g = s.grid;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  auto grow = [&](const Vec3& p) {
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], p[a]); hi[a] = std::max(hi[a], p[a]); }
  };
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i)
        if (g.phi[g.index(i, j, k)] < 0) grow(g.node(i, j, k));
  const double h = g.spacing;
  if (hi.x >= lo.x) { lo -= Vec3{h, h, h}; hi += Vec3{h, h, h}; }
  for (const SurfaceNode& n : s.nodes) grow(n.position());
  s.box_lo = lo;
  s.box_hi = hi;
  s.reach = 0;
  for (int corner = 0; corner < 8; ++corner)
    s.reach = std::max(s.reach, norm(Vec3{corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z}));
}

LevelSetShape scaled(const LevelSetShape& s, double f, const std::string& name) {
  LevelSetShape t = s;
  t.name = name;
  t.grid.origin = f * s.grid.origin;
  t.grid.spacing = f * s.grid.spacing;
  t.grid.quantum = f * s.grid.quantum;
  for (SurfaceNode& n : t.nodes) {
    n.x = float(f * n.x); n.y = float(f * n.y); n.z = float(f * n.z);
    n.area = float(f * f * n.area);
  }
  t.volume = f * f * f * s.volume;
  t.inertia_per_density = std::pow(f, 5) * s.inertia_per_density;
  t.equivalent_radius = f * s.equivalent_radius;
  t.source_centroid = f * s.source_centroid;
  index_nodes(t);
  return t;
}

LevelSetShape make_level_set_shape(const std::string& name, const Implicit& f, const Vec3& lo, const Vec3& hi,
                                   double spacing, std::size_t surface_nodes) {
  return make_level_set_shape(name, ShapeSource{f, lo, hi, 0.0}, spacing, surface_nodes);
}

LevelSetShape make_level_set_shape(const std::string& name, const ShapeSource& source, double spacing,
                                   std::size_t surface_nodes, double node_spacing) {
  const Implicit& f = source.f;
  const Vec3 lo = source.lo, hi = source.hi;
  // 1. Mass properties in the input frame, 2. the shape again in its principal frame:
  //    f'(y) = f(c + R y), with the box the rotated input box around the centroid.
  const MassProperties mp0 = mass_properties(build_level_set(f, lo, hi, spacing));
  const Quat R = mp0.principal_frame;
  const Quat Rt = conj(R);
  const Vec3 c = mp0.centroid;
  Vec3 blo{1e300, 1e300, 1e300}, bhi{-1e300, -1e300, -1e300};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 x{corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z};
    const Vec3 y = rotate(Rt, x - c);
    for (int a = 0; a < 3; ++a) { blo[a] = std::min(blo[a], y[a]); bhi[a] = std::max(bhi[a], y[a]); }
  }
  const Implicit fb = [&f, R, c](const Vec3& y) { return f(c + rotate(R, y)); };
  LevelSetShape s;
  s.name = name;
  s.grid = build_level_set(fb, blo, bhi, spacing);
  if (source.volume > 0) {
    // Offset the surface by a uniform shift of phi until it encloses the known volume.
    std::vector<double> phi(s.grid.phi.size());
    for (std::size_t q = 0; q < phi.size(); ++q) phi[q] = s.grid.at(q);
    LevelSetGrid trial = s.grid;
    auto volume_at = [&](double shift) {
      std::vector<double> shifted(phi);
      for (double& v : shifted) v -= shift;
      trial.set_phi(shifted);
      return mass_properties(trial).volume;
    };
    const double target = source.volume;
    double s0 = 0, v0 = volume_at(0), s1 = 0.1 * spacing, v1 = volume_at(s1);
    for (int it = 0; it < 10 && std::fabs(v1 - target) > 1e-7 * target && v1 != v0; ++it) {
      const double s2 = std::clamp(s1 + (target - v1) * (s1 - s0) / (v1 - v0), -spacing, spacing);
      s0 = s1; v0 = v1;
      s1 = s2;
      v1 = volume_at(s1);
    }
    for (double& v : phi) v -= s1;
    s.grid.set_phi(phi);
  }
  const MassProperties mp = mass_properties(s.grid);
  s.volume = mp.volume;
  // In the principal frame the tensor is diagonal up to discretisation: keep its diagonal.
  s.inertia_per_density = {mp.inertia[0], mp.inertia[1], mp.inertia[2]};
  s.equivalent_radius = std::cbrt(3.0 * s.volume / (4.0 * kPi));

  // Surface nodes along Fibonacci-sphere directions: march out from the centroid to the sign
  // change of the source function and bisect, so that nodes lie on the true surface (the
  // zero set of the trilinear interpolant is ~h^2/(8R) inside it on convex parts). With an
  // offset surface (a known volume) the grid's own zero level is the surface.
  const LevelSetGrid& grid = s.grid;
  const Implicit surface = source.volume > 0 ? Implicit([&grid](const Vec3& y) { return grid.value(y); }) : fb;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  const double r_far = norm(bhi - blo);
  auto place = [&](std::size_t nn) {
    std::vector<SurfaceNode> nodes;
    nodes.reserve(nn);
    for (std::size_t q = 0; q < nn; ++q) {
      const double z = 1.0 - (2.0 * q + 1.0) / double(nn);
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const Vec3 u{rho * std::cos(golden * q), rho * std::sin(golden * q), z};
      double r0 = 0, r1 = 0;
      while (r1 < r_far && surface(r1 * u) < 0) { r0 = r1; r1 += 0.25 * spacing; }
      for (int it = 0; it < 60; ++it) {
        const double rm = 0.5 * (r0 + r1);
        (surface(rm * u) < 0 ? r0 : r1) = rm;
      }
      const Vec3 x = 0.5 * (r0 + r1) * u;
      Vec3 grad;
      s.grid.value_gradient(x, grad);
      const double cosang = std::max(0.2, std::fabs(dot(normalized(grad), u)));
      nodes.push_back({float(x.x), float(x.y), float(x.z), float(norm2(x) * (4.0 * kPi / double(nn)) / cosang)});
    }
    return nodes;
  };
  std::size_t count = std::max<std::size_t>(surface_nodes, 1);
  if (node_spacing > 0) {  // the count that gives this spacing: area / spacing^2, area from 1,000 nodes
    double area = 0;
    for (const SurfaceNode& n : place(1000)) area += n.area;
    const double wanted = area / (node_spacing * node_spacing);
    if (!(wanted <= 1e6))
      throw InputError("template \"" + name + "\": node_spacing " + std::to_string(node_spacing) + " m asks for " +
                       std::to_string(wanted) + " surface nodes (more than 1,000,000); use a larger spacing");
    count = std::max<std::size_t>(4, std::size_t(std::lround(wanted)));
  }
  s.nodes = place(count);
  s.source_centroid = c;
  s.source_frame = R;
  index_nodes(s);
  return s;
}

}  // namespace grainlab::shapes
