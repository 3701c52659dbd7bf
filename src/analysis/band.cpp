#include "analysis/band.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <numeric>
#include <random>

#include <Eigen/Dense>

#include "core/error.hpp"

namespace grainlab::analysis {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kPlaneTrials = 600, kConeTrials = 200, kConeApexes = 49;

double deg(double rad) { return rad * 180 / kPi; }

// The normal's sign: towards the axial direction (z; planar: y).
Vec3 upwards(const Vec3& n, bool planar) { return (planar ? n.y : n.z) < 0 ? -n : n; }

// Plane through the points' centroid with the normal of least spread (planar: the line in the
// x-y plane, the normal in it).
BandSurface plane_fit(const std::vector<Vec3>& p, bool planar) {
  Vec3 c;
  for (const Vec3& q : p) c += q;
  c = c / double(p.size());
  BandSurface s;
  s.point = c;
  if (planar) {
    double xx = 0, xy = 0, yy = 0;
    for (const Vec3& q : p) {
      xx += (q.x - c.x) * (q.x - c.x);
      xy += (q.x - c.x) * (q.y - c.y);
      yy += (q.y - c.y) * (q.y - c.y);
    }
    const double along = 0.5 * std::atan2(2 * xy, xx - yy);  // direction of largest spread
    s.normal = upwards({-std::sin(along), std::cos(along), 0}, true);
    return s;
  }
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec3& q : p) {
    const Eigen::Vector3d d(q.x - c.x, q.y - c.y, q.z - c.z);
    C.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  s.normal = upwards(normalized(Vec3{n(0), n(1), n(2)}), false);
  return s;
}

// 3D: inclination from the horizontal (x-y) plane, orientation the azimuth of the normal.
// Planar: inclination of the line from the horizontal (x) axis, orientation the line's
// direction from +x, [0, 180) (a band rising to the right: the inclination; falling: 180 - it).
void set_plane_angles(BandSurface& s, bool planar) {
  if (planar) {
    s.inclination_deg = deg(std::acos(std::clamp(std::fabs(s.normal.y), 0.0, 1.0)));
    s.orientation_deg = std::fmod(deg(std::atan2(-s.normal.x, s.normal.y)) + 360.0, 180.0);
    return;
  }
  s.inclination_deg = deg(std::acos(std::clamp(std::fabs(s.normal.z), 0.0, 1.0)));
  const double h = std::hypot(s.normal.x, s.normal.y);
  s.orientation_deg = h < 1e-12 ? 0.0 : std::fmod(deg(std::atan2(s.normal.y, s.normal.x)) + 360.0, 180.0);
}

std::size_t count_within(const BandSurface& s, const std::vector<Vec3>& p, double w) {
  std::size_t n = 0;
  for (const Vec3& q : p) n += std::fabs(surface_distance(s, q)) < w;
  return n;
}

std::vector<Vec3> within(const BandSurface& s, const std::vector<Vec3>& p, double w) {
  std::vector<Vec3> out;
  for (const Vec3& q : p)
    if (std::fabs(surface_distance(s, q)) < w) out.push_back(q);
  return out;
}

// RANSAC over planes through three points (planar: lines through two), keeping the one with
// most points within w, then least squares on its inliers (three rounds). Planes within
// `avoid_deg` of `avoid` are skipped.
bool ransac_plane(const std::vector<Vec3>& p, double w, bool planar, std::mt19937_64& rng, BandSurface& out,
                  const BandSurface* avoid = nullptr, double avoid_deg = 0) {
  if (p.size() < 3) return false;
  std::size_t best = 0;
  const double cos_avoid = std::cos(avoid_deg * kPi / 180);
  for (int t = 0; t < kPlaneTrials; ++t) {
    const Vec3 a = p[rng() % p.size()], b = p[rng() % p.size()], c = p[rng() % p.size()];
    const Vec3 n = planar ? cross(b - a, Vec3{0, 0, w}) : cross(b - a, c - a);
    if (norm2(n) < 1e-6 * w * w * w * w) continue;
    BandSurface s;
    s.normal = normalized(n);
    s.point = a;
    if (avoid && std::fabs(dot(s.normal, avoid->normal)) > cos_avoid) continue;
    const std::size_t k = count_within(s, p, w);
    if (k > best) {
      best = k;
      out = s;
    }
  }
  if (best < 3) return false;
  for (int round = 0; round < 3; ++round) {
    const auto in = within(out, p, w);
    if (in.size() < 3) break;
    out = plane_fit(in, planar);
  }
  set_plane_angles(out, planar);
  return true;
}

// Cone |z - z0| = c + s r about the vertical axis through `axis`: apexes z0 on a grid over
// the points' heights, for each a RANSAC line in (r, |z - z0|), then an orthogonal
// least-squares line on the inliers of the best.
bool fit_cone(const std::vector<Vec3>& p, const Vec3& axis, double w, std::mt19937_64& rng, BandSurface& out) {
  if (p.size() < 4) return false;
  double zmin = p[0].z, zmax = p[0].z;
  for (const Vec3& q : p) { zmin = std::min(zmin, q.z); zmax = std::max(zmax, q.z); }
  std::vector<double> r(p.size()), h(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r[i] = std::hypot(p[i].x - axis.x, p[i].y - axis.y);
  std::size_t best = 0;
  for (int k = 0; k < kConeApexes; ++k) {
    const double z0 = zmin + (zmax - zmin) * double(k) / double(kConeApexes - 1);
    for (std::size_t i = 0; i < p.size(); ++i) h[i] = std::fabs(p[i].z - z0);
    for (int t = 0; t < kConeTrials; ++t) {
      const std::size_t i = rng() % p.size(), j = rng() % p.size();
      if (std::fabs(r[i] - r[j]) < w) continue;
      const double s = (h[j] - h[i]) / (r[j] - r[i]), c = h[i] - s * r[i];
      const double inv = 1 / std::sqrt(1 + s * s);
      std::size_t n = 0;
      for (std::size_t q = 0; q < p.size(); ++q) n += std::fabs(h[q] - c - s * r[q]) * inv < w;
      if (n > best) {
        best = n;
        out.cone = true;
        out.point = {axis.x, axis.y, z0};
        out.cone_offset = c;
        out.cone_slope = s;
      }
    }
  }
  if (best < 4) return false;
  for (int round = 0; round < 3; ++round) {  // orthogonal line fit in (r, h) on the inliers
    double sr = 0, sh = 0, srr = 0, shh = 0, srh = 0;
    std::size_t n = 0;
    for (std::size_t q = 0; q < p.size(); ++q) {
      if (std::fabs(surface_distance(out, p[q])) >= w) continue;
      const double hq = std::fabs(p[q].z - out.point.z);
      sr += r[q]; sh += hq; srr += r[q] * r[q]; shh += hq * hq; srh += r[q] * hq;
      ++n;
    }
    if (n < 4) break;
    const double mr = sr / double(n), mh = sh / double(n);
    const double vrr = srr / double(n) - mr * mr, vhh = shh / double(n) - mh * mh, vrh = srh / double(n) - mr * mh;
    const double theta = 0.5 * std::atan2(2 * vrh, vrr - vhh);  // direction of largest spread
    if (std::fabs(std::cos(theta)) < 1e-9) break;                // vertical line: keep the RANSAC one
    out.cone_slope = std::tan(theta);
    out.cone_offset = mh - out.cone_slope * mr;
  }
  out.normal = {0, 0, 1};
  out.inclination_deg = deg(std::atan(std::fabs(out.cone_slope)));
  out.orientation_deg = kNaN;
  return true;
}

// Thickness of a surface from the field's profile; half-width for counting its grains.
double measure_thickness(BandSurface& s, const std::vector<Vec3>& x, const std::vector<double>& field,
                         const std::vector<std::uint8_t>& mask, double d50) {
  const Profile prof = band_profile(s, x, field, mask, d50 / 2, 20 * d50);
  s.thickness = profile_fwhm(prof, 3 * d50);
  return s.thickness;
}

double half_width(const BandSurface& s, double w) { return std::isfinite(s.thickness) ? std::max(w, s.thickness / 2) : w; }

// A band narrower than a grain (or without a peak in its profile) is not resolved: the band
// grains lie on the surface by chance, not in a zone of localised deformation.
bool resolved(const BandSurface& s, double d50) { return std::isfinite(s.thickness) && s.thickness >= d50; }

}  // namespace

const char* band_kind_name(BandKind k) {
  switch (k) {
    case BandKind::None: return "none";
    case BandKind::Single: return "single";
    case BandKind::X: return "x";
    case BandKind::Cone: return "cone";
  }
  return "?";
}

double surface_distance(const BandSurface& s, const Vec3& x) {
  if (!s.cone) return dot(s.normal, x - s.point);
  const double r = std::hypot(x.x - s.point.x, x.y - s.point.y), h = std::fabs(x.z - s.point.z);
  return (h - s.cone_offset - s.cone_slope * r) / std::sqrt(1 + s.cone_slope * s.cone_slope);
}

Profile band_profile(const BandSurface& s, const std::vector<Vec3>& x, const std::vector<double>& field,
                     const std::vector<std::uint8_t>& usable, double bin, double range) {
  const int half = std::max(1, int(std::ceil(range / bin - 0.5)));
  const std::size_t nb = std::size_t(2 * half + 1);
  Profile p;
  p.distance.resize(nb);
  p.mean.assign(nb, 0);
  p.count.assign(nb, 0);
  for (std::size_t b = 0; b < nb; ++b) p.distance[b] = (double(b) - half) * bin;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!usable[i] || !std::isfinite(field[i])) continue;
    const long b = std::lround(surface_distance(s, x[i]) / bin) + half;
    if (b < 0 || b >= long(nb)) continue;
    p.mean[std::size_t(b)] += field[i];
    ++p.count[std::size_t(b)];
  }
  for (std::size_t b = 0; b < nb; ++b) p.mean[b] = p.count[b] ? p.mean[b] / double(p.count[b]) : kNaN;
  return p;
}

BandHistogram band_histogram(const std::vector<double>& field, const std::vector<std::uint8_t>& usable,
                             const std::vector<std::uint8_t>& in_band, std::size_t bins) {
  BandHistogram h;
  std::vector<double> v;
  for (std::size_t i = 0; i < field.size(); ++i)
    if (usable[i] && std::isfinite(field[i])) v.push_back(field[i]);
  if (v.empty() || bins == 0) return h;
  const std::size_t k = std::min(v.size() - 1, std::size_t(0.99 * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  const double upper = v[k] > 0 ? v[k] : 1.0;
  for (std::size_t b = 0; b <= bins; ++b) h.edges.push_back(upper * double(b) / double(bins));
  h.inside.assign(bins, 0);
  h.outside.assign(bins, 0);
  for (std::size_t i = 0; i < field.size(); ++i) {
    if (!usable[i] || !std::isfinite(field[i])) continue;
    const std::size_t b = field[i] <= 0 ? 0 : std::min(bins - 1, std::size_t(field[i] / upper * double(bins)));
    ++(in_band[i] ? h.inside : h.outside)[b];
  }
  return h;
}

double profile_fwhm(const Profile& p, double peak_window) {
  constexpr std::size_t kMinCount = 3;
  std::vector<double> filled;
  for (std::size_t b = 0; b < p.mean.size(); ++b)
    if (p.count[b] >= kMinCount) filled.push_back(p.mean[b]);
  if (filled.size() < 5) return kNaN;
  std::nth_element(filled.begin(), filled.begin() + long(filled.size() / 2), filled.end());
  const double background = filled[filled.size() / 2];
  long peak = -1;
  for (std::size_t b = 0; b < p.mean.size(); ++b)
    if (p.count[b] >= kMinCount && std::fabs(p.distance[b]) <= peak_window && (peak < 0 || p.mean[b] > p.mean[std::size_t(peak)]))
      peak = long(b);
  if (peak < 0 || !(p.mean[std::size_t(peak)] > background)) return kNaN;
  const double level = 0.5 * (background + p.mean[std::size_t(peak)]);
  auto edge = [&](int dir) {
    long last = peak;  // last bin at or above the level
    for (long b = peak + dir; b >= 0 && b < long(p.mean.size()); b += dir) {
      if (p.count[std::size_t(b)] < kMinCount) continue;
      const double v = p.mean[std::size_t(b)];
      if (v < level) {  // crossing between last and b
        const double f = (p.mean[std::size_t(last)] - level) / (p.mean[std::size_t(last)] - v);
        return p.distance[std::size_t(last)] + f * (p.distance[std::size_t(b)] - p.distance[std::size_t(last)]);
      }
      last = b;
    }
    return p.distance[std::size_t(last)];
  };
  return edge(+1) - edge(-1);
}

std::vector<std::uint8_t> nearest_to(const BandResult& r, std::size_t s, const std::vector<Vec3>& x,
                                     const std::vector<std::uint8_t>& usable) {
  std::vector<std::uint8_t> m(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!usable[i]) continue;
    const double own = std::fabs(surface_distance(r.surfaces[s], x[i]));
    bool nearest = true;
    for (std::size_t o = 0; o < r.surfaces.size(); ++o)
      if (o != s && std::fabs(surface_distance(r.surfaces[o], x[i])) < own) nearest = false;
    m[i] = nearest;
  }
  return m;
}

BandResult find_bands(const std::vector<Vec3>& x, const std::vector<double>& field, const std::vector<std::uint8_t>& usable,
                      const BandOptions& opt) {
  if (!(opt.d50 > 0)) throw InputError("band detection needs D50 > 0 (give --d50, or grain volumes)");
  const std::size_t n = x.size();
  BandResult res;
  res.in_band.assign(n, 0);
  // Threshold over the usable grains.
  double sum = 0, sum2 = 0;
  std::size_t m = 0;
  Vec3 centre;
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i] && std::isfinite(field[i])) {
      sum += field[i];
      sum2 += field[i] * field[i];
      centre += x[i];
      ++m;
    }
  if (m < 10) return res;
  centre = centre / double(m);
  const double mean = sum / double(m), sd = std::sqrt(std::max(0.0, sum2 / double(m) - mean * mean));
  res.threshold = mean + opt.k * sd;
  std::vector<Vec3> sel;
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i] && std::isfinite(field[i]) && field[i] > res.threshold) sel.push_back(x[i]);
  res.n_band_grains = sel.size();
  if (sel.size() < 20) return res;

  std::mt19937_64 rng(opt.seed);
  const double w = 1.5 * opt.d50;
  std::vector<std::uint8_t> mask(usable.begin(), usable.end());
  // single
  BandSurface p1;
  if (!ransac_plane(sel, w, opt.planar, rng, p1)) return res;
  measure_thickness(p1, x, field, mask, opt.d50);
  for (int round = 0; round < 2; ++round) {  // refit on the whole band's width
    const auto in = within(p1, sel, half_width(p1, w));
    if (in.size() < 3) break;
    p1 = plane_fit(in, opt.planar);
    set_plane_angles(p1, opt.planar);
    measure_thickness(p1, x, field, mask, opt.d50);
  }
  const double hw1 = half_width(p1, w);
  p1.n_grains = count_within(p1, sel, hw1);
  const std::size_t n_single = resolved(p1, opt.d50) ? p1.n_grains : 0;
  // x: a second plane among the band grains the first leaves, not parallel to it
  BandResult two;
  std::size_t n_x = 0;
  {
    std::vector<Vec3> rest;
    for (const Vec3& q : sel)
      if (std::fabs(surface_distance(p1, q)) >= hw1) rest.push_back(q);
    BandSurface p2;
    if (rest.size() >= 20 && ransac_plane(rest, w, opt.planar, rng, p2, &p1, 20.0)) {
      two.surfaces = {p1, p2};
      for (std::size_t s = 0; s < 2; ++s) {
        const auto near = nearest_to(two, s, x, usable);
        measure_thickness(two.surfaces[s], x, field, near, opt.d50);
      }
      const BandSurface& q2 = two.surfaces[1];
      two.surfaces[0].n_grains = count_within(two.surfaces[0], sel, half_width(two.surfaces[0], w));
      two.surfaces[1].n_grains = count_within(q2, rest, half_width(q2, w));
      const bool apart = std::fabs(dot(two.surfaces[0].normal, q2.normal)) < std::cos(20.0 * kPi / 180);  // after the refits too
      if (apart && two.surfaces[1].n_grains >= std::max<std::size_t>(10, std::size_t(0.3 * double(p1.n_grains))) &&
          resolved(two.surfaces[0], opt.d50) && resolved(two.surfaces[1], opt.d50)) {
        for (const Vec3& q : sel) {
          bool hit = false;
          for (const auto& s : two.surfaces) hit |= std::fabs(surface_distance(s, q)) < half_width(s, w);
          n_x += hit;
        }
      }
    }
  }
  // cone
  BandSurface cone;
  std::size_t n_cone = 0;
  if (!opt.planar && fit_cone(sel, centre, w, rng, cone)) {
    measure_thickness(cone, x, field, mask, opt.d50);
    cone.n_grains = count_within(cone, sel, half_width(cone, w));
    n_cone = resolved(cone, opt.d50) ? cone.n_grains : 0;
  }
  // The simplest model unless another holds 20 % more band grains.
  const double n1 = double(n_single);
  if (std::max(double(n_x), double(n_cone)) <= 1.2 * n1) {
    res.kind = BandKind::Single;
    res.surfaces = {p1};
  } else if (n_cone >= n_x) {
    res.kind = BandKind::Cone;
    res.surfaces = {cone};
  } else {
    res.kind = BandKind::X;
    res.surfaces = two.surfaces;
  }
  const double held = res.kind == BandKind::Single ? n1 : double(std::max(n_x, n_cone));
  res.explained = held / double(sel.size());
  {  // the contrast of the band's grains against the rest
    double s_in = 0, s_out = 0, s2_out = 0;
    std::size_t n_in = 0, n_out = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!usable[i] || !std::isfinite(field[i])) continue;
      bool inside = false;
      for (const BandSurface& s : res.surfaces) inside |= std::fabs(surface_distance(s, x[i])) < half_width(s, w);
      if (inside) { s_in += field[i]; ++n_in; }
      else { s_out += field[i]; s2_out += field[i] * field[i]; ++n_out; }
    }
    if (n_in > 0 && n_out > 1) {
      const double mean_out = s_out / double(n_out);
      const double sd_out = std::sqrt(std::max(0.0, s2_out / double(n_out) - mean_out * mean_out));
      const double excess = s_in / double(n_in) - mean_out;
      res.contrast = sd_out > 0 ? excess / sd_out : excess > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    }
  }
  {  // the share of the model's band grains in the specimen's core
    // (the distance from the vertical axis; planar: from the axial line x = centre.x)
    auto radial = [&](const Vec3& q) { return opt.planar ? std::fabs(q.x - centre.x) : std::hypot(q.x - centre.x, q.y - centre.y); };
    double r_max = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (usable[i]) r_max = std::max(r_max, radial(x[i]));
    std::size_t held_n = 0, core = 0;
    for (const Vec3& q : sel) {
      bool on = false;
      for (const BandSurface& s : res.surfaces) on |= std::fabs(surface_distance(s, q)) < half_width(s, w);
      if (!on) continue;
      ++held_n;
      core += radial(q) < kCoreRadius * r_max;
    }
    res.core_share = held_n ? double(core) / double(held_n) : 0.0;
  }
  if (res.explained < 0.4 || !(res.contrast >= kMinBandContrast) || !(res.core_share >= kMinCoreShare)) {
    res.kind = BandKind::None;
    res.surfaces.clear();
    return res;
  }
  res.in_band = band_volume(res.surfaces, x, usable, opt);
  return res;
}

std::vector<std::uint8_t> band_volume(const std::vector<BandSurface>& surfaces, const std::vector<Vec3>& x,
                                      const std::vector<std::uint8_t>& usable, const BandOptions& opt) {
  std::vector<std::uint8_t> in_band(x.size(), 0);
  const double w = 1.5 * opt.d50;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!usable[i]) continue;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < surfaces.size(); ++s) {
      const double d = std::fabs(surface_distance(surfaces[s], x[i]));
      const double hw = opt.thickness_d50 > 0 ? 0.5 * opt.thickness_d50 * opt.d50 : half_width(surfaces[s], w);
      if (d < hw && d < best) {
        best = d;
        in_band[i] = std::uint8_t(1 + s);
      }
    }
  }
  return in_band;
}

}  // namespace grainlab::analysis
