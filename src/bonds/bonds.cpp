#include "bonds/bonds.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace grainlab::bonds {

void BondStore::add(const ParticleStore& ps, std::uint32_t i, std::uint32_t j, double length, double k_normal,
                    double k_shear, double tensile, double shear_limit) {
  std::uint32_t x = ps.id[i], y = ps.id[j];
  if (x > y) std::swap(x, y);
  a_id.push_back(x); b_id.push_back(y);
  rest_length.push_back(length);
  kn.push_back(k_normal); ks.push_back(k_shear);
  tensile_strength.push_back(tensile); shear_strength.push_back(shear_limit);
  shear.push_back({}); normal.push_back({}); broken.push_back(0); force.push_back({});
}

namespace {

// Keeps the bonds listed in `order`, in that order.
void keep(BondStore& bs, const std::vector<std::size_t>& order) {
  auto permute = [&](auto& v) {
    std::remove_reference_t<decltype(v)> w(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) w[k] = v[order[k]];
    v.swap(w);
  };
  permute(bs.a_id); permute(bs.b_id); permute(bs.rest_length); permute(bs.kn); permute(bs.ks);
  permute(bs.tensile_strength); permute(bs.shear_strength); permute(bs.shear); permute(bs.normal);
  permute(bs.broken); permute(bs.force);
}

// CSR over n slots of the items whose slot is at(q), in ascending q.
void ranges(std::size_t n, std::size_t items, auto at, std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& adj) {
  start.assign(n + 1, 0);
  for (std::size_t q = 0; q < items; ++q) ++start[at(q) + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  adj.assign(start.back(), 0);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t q = 0; q < items; ++q) adj[fill[at(q)]++] = std::uint32_t(q);
}

std::uint32_t slot_or_throw(const ParticleStore& ps, std::uint32_t id, const char* what) {
  const std::uint32_t s = ps.find(id);
  if (s == ParticleStore::kNoSlot)
    throw InputError(std::string(what) + " refers to particle " + std::to_string(id) + ", which does not exist (corrupt state)");
  return s;
}

}  // namespace

void BondStore::finalize(const ParticleStore& ps) {
  std::vector<std::size_t> order(size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return a_id[x] != a_id[y] ? a_id[x] < a_id[y] : b_id[x] < b_id[y];
  });
  order.erase(std::unique(order.begin(), order.end(),
                          [&](std::size_t x, std::size_t y) { return a_id[x] == a_id[y] && b_id[x] == b_id[y]; }),
              order.end());
  keep(*this, order);
  resolve(ps);
}

void BondStore::resolve(const ParticleStore& ps) {
  const std::size_t nb = size();
  if (nb == 0) {  // no per-particle ranges: add_forces skips the bonds
    a.clear(); b.clear(); a_start.clear(); a_adj.clear(); b_start.clear(); b_adj.clear();
    return;
  }
  a.resize(nb); b.resize(nb);
  for (std::size_t q = 0; q < nb; ++q) {
    a[q] = slot_or_throw(ps, a_id[q], "a bond");
    b[q] = slot_or_throw(ps, b_id[q], "a bond");
  }
  ranges(ps.size(), nb, [&](std::size_t q) { return a[q]; }, a_start, a_adj);
  ranges(ps.size(), nb, [&](std::size_t q) { return b[q]; }, b_start, b_adj);
}

void BondStore::drop_missing(const ParticleStore& ps) {
  std::vector<std::size_t> order;
  for (std::size_t q = 0; q < size(); ++q)
    if (ps.find(a_id[q]) != ParticleStore::kNoSlot && ps.find(b_id[q]) != ParticleStore::kNoSlot) order.push_back(q);
  if (order.size() != size()) keep(*this, order);
  resolve(ps);
}

void MembraneFaces::resolve(const ParticleStore& ps) {
  if (vertex_id.empty()) {  // no per-particle ranges: add_forces skips the faces
    vertex.clear(); start.clear(); faces_of.clear(); force.clear();
  }
  vertex.resize(vertex_id.size());
  for (std::size_t f = 0; f < vertex_id.size(); ++f)
    for (int k = 0; k < 3; ++k) vertex[f][k] = slot_or_throw(ps, vertex_id[f][k], "a membrane face");
  auto rings = [&](const std::vector<std::uint32_t>& ids, std::vector<std::uint32_t>& slots) {
    slots.resize(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) slots[k] = slot_or_throw(ps, ids[k], "a membrane ring");
  };
  rings(bottom_ring_id, bottom_ring);
  rings(top_ring_id, top_ring);
  // Faces per vertex: face f has items 3f .. 3f+2.
  if (vertex.empty()) return;
  ranges(ps.size(), 3 * vertex.size(), [&](std::size_t e) { return vertex[e / 3][e % 3]; }, start, faces_of);
  for (std::uint32_t& e : faces_of) e /= 3;
  force.resize(vertex.size());
}

void MembraneFaces::drop_missing(const ParticleStore& ps) {
  auto present = [&](std::uint32_t id) { return ps.find(id) != ParticleStore::kNoSlot; };
  std::vector<std::array<std::uint32_t, 3>> kept_id;
  std::vector<Vec3> kept_force;
  for (std::size_t f = 0; f < vertex_id.size(); ++f)
    if (present(vertex_id[f][0]) && present(vertex_id[f][1]) && present(vertex_id[f][2])) {
      kept_id.push_back(vertex_id[f]);
      kept_force.push_back(f < force.size() ? force[f] : Vec3{});
    }
  vertex_id.swap(kept_id);
  force.swap(kept_force);
  for (auto* ring : {&bottom_ring_id, &top_ring_id}) std::erase_if(*ring, [&](std::uint32_t id) { return !present(id); });
  resolve(ps);
}

void evaluate_bonds(BondStore& bs, const ParticleStore& ps, double dt, const PeriodicCell& cell) {
  const std::size_t nb = bs.size();
#pragma omp parallel for schedule(static) if (nb >= kMinParallel)
  for (std::size_t q = 0; q < nb; ++q) {
    if (bs.broken[q]) { bs.force[q] = {}; continue; }
    const std::uint32_t i = bs.a[q], j = bs.b[q];
    const Vec3 d = cell.any() ? cell.minimum_image(ps.pos[i] - ps.pos[j]) : ps.pos[i] - ps.pos[j];
    const double len = norm(d);
    const Vec3 n = len > 0 ? d / len : bs.normal[q];
    // The shear spring stays in the plane across the bond: project, keep its length.
    Vec3 s = bs.shear[q];
    const double s0 = norm(s);
    s -= dot(s, n) * n;
    if (const double s1 = norm(s); s1 > 0) s *= s0 / s1;
    const Vec3 v = ps.vel[i] - ps.vel[j];
    s += dt * (v - dot(v, n) * n);
    const double stretch = len - bs.rest_length[q];
    const Vec3 fn = (-bs.kn[q] * stretch) * n, fs = -bs.ks[q] * s;
    const bool snaps = (bs.tensile_strength[q] > 0 && bs.kn[q] * stretch > bs.tensile_strength[q]) ||
                       (bs.shear_strength[q] > 0 && norm(fs) > bs.shear_strength[q]);
    if (snaps) {
      bs.broken[q] = 1;
      bs.force[q] = {};
      bs.shear[q] = {};
      continue;
    }
    bs.shear[q] = s;
    bs.normal[q] = n;
    bs.force[q] = fn + fs;
  }
}

void evaluate_pressure(MembraneFaces& mf, const ParticleStore& ps) {
  const std::size_t nf = mf.size();
  const double share = -mf.pressure / 3.0;
#pragma omp parallel for schedule(static) if (nf >= kMinParallel)
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = mf.vertex[f];
    // Area vector 1/2 (x1 - x0) x (x2 - x0): outward, |A| = area. Force p A along -A.
    const Vec3 area = 0.5 * cross(ps.pos[t[1]] - ps.pos[t[0]], ps.pos[t[2]] - ps.pos[t[0]]);
    mf.force[f] = share * area;
  }
}

void PressureChains::add_chain(const std::vector<std::uint32_t>& ids) {
  if (ids.size() < 2) throw InputError("a pressure chain needs at least 2 discs");
  id.insert(id.end(), ids.begin(), ids.end());
  start.push_back(std::uint32_t(id.size()));
}

void PressureChains::resolve(const ParticleStore& ps) {
  slot.resize(id.size());
  std::vector<std::uint8_t> seen(ps.size(), 0);
  for (std::size_t k = 0; k < id.size(); ++k) {
    slot[k] = slot_or_throw(ps, id[k], "a pressure chain");
    if (seen[slot[k]]++) throw InputError("particle " + std::to_string(id[k]) + " is listed twice in the pressure chains");
  }
  force.resize(id.size());
}

void PressureChains::drop_missing(const ParticleStore& ps) {
  std::vector<std::uint32_t> kept, kept_start{0};
  for (std::size_t c = 0; c < chains(); ++c) {
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k)
      if (ps.find(id[k]) != ParticleStore::kNoSlot) kept.push_back(id[k]);
    kept_start.push_back(std::uint32_t(kept.size()));
  }
  id.swap(kept);
  start.swap(kept_start);
  resolve(ps);
}

void evaluate_chain_pressure(PressureChains& pc, const ParticleStore& ps, double thickness) {
  // (x_next - x_prev) x z = (dy, -dx): the outward normal times the length for a chain with the
  // specimen on its left.
  const double share = -0.5 * pc.pressure * thickness;
  for (std::size_t c = 0; c < pc.chains(); ++c) {
    const std::uint32_t b = pc.start[c], e = pc.start[c + 1];
    for (std::uint32_t k = b; k < e; ++k) {
      const Vec3 d = ps.pos[pc.slot[k + 1 < e ? k + 1 : k]] - ps.pos[pc.slot[k > b ? k - 1 : k]];
      pc.force[k] = share * Vec3{d.y, -d.x, 0};
    }
    if (pc.end_reach > 0 && e >= b + 2)  // (a chain left with one disc, after losses, has no segment)
      for (const std::uint32_t k : {b, e - 1}) {
        const Vec3 d = normalized(ps.pos[pc.slot[k == b ? b + 1 : k]] - ps.pos[pc.slot[k == b ? b : k - 1]]);
        pc.force[k] += (2 * share * pc.end_reach) * Vec3{d.y, -d.x, 0};
      }
  }
}

double enclosed_area(const PressureChains& pc, const ParticleStore& ps) {
  double twice = 0;
  const std::size_t n = pc.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 &a = ps.pos[pc.slot[k]], &b = ps.pos[pc.slot[(k + 1) % n]];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * twice;
}

void add_forces(const BondStore& bs, const MembraneFaces& mf, const PressureChains& pc, ParticleStore& ps) {
  const std::size_t n = ps.size();
  const bool bonds = !bs.a_start.empty(), faces = !mf.start.empty();
#pragma omp parallel for schedule(static) if ((bonds || faces) && n >= kMinParallel)
  for (std::size_t i = 0; i < (bonds || faces ? n : 0); ++i) {
    Vec3 f{};
    if (bonds) {
      for (std::uint32_t e = bs.a_start[i]; e < bs.a_start[i + 1]; ++e) f += bs.force[bs.a_adj[e]];
      for (std::uint32_t e = bs.b_start[i]; e < bs.b_start[i + 1]; ++e) f -= bs.force[bs.b_adj[e]];
    }
    if (faces)
      for (std::uint32_t e = mf.start[i]; e < mf.start[i + 1]; ++e) f += mf.force[mf.faces_of[e]];
    ps.force[i] += f;
  }
  for (std::size_t k = 0; k < pc.size(); ++k) ps.force[pc.slot[k]] += pc.force[k];
}

namespace {

// Calls f(x0, x1, x2) for every outward triangle of the closed surface: the faces and the
// caps, fans about the rings' centroids (the platens).
template <class F>
void for_each_closed_triangle(const MembraneFaces& mf, const ParticleStore& ps, F&& f) {
  for (const auto& t : mf.vertex) f(ps.pos[t[0]], ps.pos[t[1]], ps.pos[t[2]]);
  auto cap = [&](const std::vector<std::uint32_t>& ring, bool top) {
    if (ring.size() < 3) return;
    Vec3 c;
    for (std::uint32_t v : ring) c += ps.pos[v];
    c = c / double(ring.size());
    // Orientation: the ring runs counter-clockwise about +z seen from above; the top cap's
    // outward normal is +z (c, x_k, x_k+1), the bottom's -z (c, x_k+1, x_k).
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Vec3 p = ps.pos[ring[k]], q = ps.pos[ring[(k + 1) % ring.size()]];
      top ? f(c, p, q) : f(c, q, p);
    }
  };
  cap(mf.bottom_ring, false);
  cap(mf.top_ring, true);
}

}  // namespace

double enclosed_volume(const MembraneFaces& mf, const ParticleStore& ps) {
  // Divergence theorem: V = 1/6 sum x0 . (x1 x x2) over a closed, outward-oriented surface.
  double six_v = 0;
  for_each_closed_triangle(mf, ps, [&](const Vec3& a, const Vec3& b, const Vec3& c) { six_v += dot(a, cross(b, c)); });
  return six_v / 6.0;
}

bool inside_membrane(const MembraneFaces& mf, const ParticleStore& ps, const Vec3& x) {
  // Winding number: the solid angle the closed surface subtends at x over 4 pi (Van Oosterom
  // & Strackee's formula per triangle); 1 inside, 0 outside.
  double omega = 0;
  for_each_closed_triangle(mf, ps, [&](const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3 a = p0 - x, b = p1 - x, c = p2 - x;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    omega += 2.0 * std::atan2(dot(a, cross(b, c)), la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb);
  });
  return omega > 2.0 * M_PI;  // (winding number > 1/2)
}

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

double angle_about(const Vec3& axis, const Vec3& x) { return std::atan2(x.y - axis.y, x.x - axis.x); }

// Whether the top view of triangle (a, b, c) holds the point (p.x, p.y) (edges included).
bool top_view_holds(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  auto side = [&](const Vec3& u, const Vec3& v) { return (v.x - u.x) * (p.y - u.y) - (v.y - u.y) * (p.x - u.x); };
  const double s0 = side(a, b), s1 = side(b, c), s2 = side(c, a);
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// Moller-Trumbore: whether the ray x + t d, t > 0, crosses triangle (a, b, c).
bool ray_crosses(const Vec3& x, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = cross(d, e2);
  const double det = dot(e1, p);
  if (det == 0) return false;  // the ray runs in the triangle's plane
  const double inv = 1.0 / det;
  const Vec3 s = x - a;
  const double u = dot(s, p) * inv;
  if (u < 0 || u > 1) return false;
  const Vec3 q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < 0 || u + v > 1) return false;
  return dot(e2, q) * inv > 0;
}

}  // namespace

void MembraneContainment::build(const MembraneFaces& mf, const ParticleStore& ps, const Vec3& axis) {
  axis_ = axis;
  tris_.clear();
  around_axis_.clear();
  ring_bottom_ = -1e300;
  ring_top_ = 1e300;
  for (const std::uint32_t v : mf.bottom_ring) ring_bottom_ = std::max(ring_bottom_, ps.pos[v].z);
  for (const std::uint32_t v : mf.top_ring) ring_top_ = std::min(ring_top_, ps.pos[v].z);
  double z_lo = 1e300, z_hi = -1e300;
  for_each_closed_triangle(mf, ps, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double lo = std::min({a.z, b.z, c.z}), hi = std::max({a.z, b.z, c.z});
    tris_.push_back({a, b, c, lo, hi, false});
    z_lo = std::min(z_lo, lo);
    z_hi = std::max(z_hi, hi);
  });
  // About four triangles per bin, bins about as wide (around the axis) as they are high.
  const std::size_t n = tris_.size();
  double r_mean = 0;
  for (const Triangle& t : tris_) r_mean += std::hypot(t.a.x - axis.x, t.a.y - axis.y);
  r_mean = n > 0 ? r_mean / double(n) : 0;
  const double height = std::max(z_hi - z_lo, 1e-300), bins = std::max(1.0, double(n) / 4.0);
  const double aspect = std::max(kTwoPi * r_mean / height, 1e-3);  // angle bins per height bin
  n_angle_ = std::clamp(int(std::ceil(std::sqrt(bins * aspect))), 1, 4096);
  n_height_ = std::clamp(int(std::ceil(bins / n_angle_)), 1, 4096);
  z0_ = z_lo;
  dz_ = height / n_height_;
  const std::size_t n_bins = std::size_t(n_angle_) * std::size_t(n_height_);
  bin_start_.assign(n_bins + 1, 0);
  // Each triangle covers the bins of its angle interval (that of its vertices, the top view
  // not holding the axis: an arc under half a turn) and its height interval.
  auto for_bins = [&](std::uint32_t k, auto&& f) {
    const Triangle& t = tris_[k];
    const double t0 = angle_about(axis, t.a);
    const double t1 = t0 + std::remainder(angle_about(axis, t.b) - t0, kTwoPi);
    const double t2 = t0 + std::remainder(angle_about(axis, t.c) - t0, kTwoPi);
    const double lo = std::min({t0, t1, t2}), hi = std::max({t0, t1, t2});
    const int a0 = int(std::floor((lo + M_PI) / kTwoPi * n_angle_)), a1 = int(std::floor((hi + M_PI) / kTwoPi * n_angle_));
    const int h0 = std::clamp(int(std::floor((t.z_lo - z0_) / dz_)), 0, n_height_ - 1);
    const int h1 = std::clamp(int(std::floor((t.z_hi - z0_) / dz_)), 0, n_height_ - 1);
    for (int h = h0; h <= h1; ++h)
      for (int a = a0; a <= std::min(a1, a0 + n_angle_ - 1); ++a)
        f(std::size_t(h) * n_angle_ + std::size_t(((a % n_angle_) + n_angle_) % n_angle_));
  };
  for (std::uint32_t k = 0; k < n; ++k) {
    Triangle& t = tris_[k];
    t.around_axis = top_view_holds(t.a, t.b, t.c, axis);
    if (t.around_axis) around_axis_.push_back(k);
    else for_bins(k, [&](std::size_t b) { ++bin_start_[b + 1]; });
  }
  for (std::size_t b = 0; b < n_bins; ++b) bin_start_[b + 1] += bin_start_[b];
  bin_items_.resize(bin_start_[n_bins]);
  fill_.assign(bin_start_.begin(), bin_start_.end() - 1);
  for (std::uint32_t k = 0; k < n; ++k)
    if (!tris_[k].around_axis) for_bins(k, [&](std::size_t b) { bin_items_[fill_[b]++] = k; });
}

bool MembraneContainment::inside_laterally(const Vec3& x) const {
  // Between the rings no cap reaches (their triangles lie within the rings' heights), so a
  // point is moved just inside that range; rings that do not leave one keep the closed test.
  if (!(ring_top_ > ring_bottom_) || (x.z > ring_bottom_ && x.z < ring_top_)) return inside(x);
  const double margin = 1e-3 * (ring_top_ - ring_bottom_);
  return inside({x.x, x.y, std::clamp(x.z, ring_bottom_ + margin, ring_top_ - margin)});
}

bool MembraneContainment::inside(const Vec3& x) const {
  if (tris_.empty()) return false;
  const double rx = x.x - axis_.x, ry = x.y - axis_.y, rho = std::hypot(rx, ry);
  const Vec3 d = rho > 0 ? Vec3{rx / rho, ry / rho, 0} : Vec3{1, 0, 0};
  // The ray is cast a hair above the point: a point at exactly the height of a row of vertices
  // (a lattice membrane and a lattice specimen can share one) would otherwise pass through
  // the edge two triangles share and count it twice.
  const Vec3 o{x.x, x.y, x.z + 1e-9 * dz_};
  bool in = false;
  auto test = [&](std::uint32_t k) {
    const Triangle& t = tris_[k];
    if (o.z >= t.z_lo && o.z <= t.z_hi && ray_crosses(o, d, t.a, t.b, t.c)) in = !in;
  };
  for (const std::uint32_t k : around_axis_) test(k);
  if (o.z < z0_ || o.z > z0_ + n_height_ * dz_) return in;
  const int h = std::clamp(int(std::floor((o.z - z0_) / dz_)), 0, n_height_ - 1);
  const double theta = std::atan2(d.y, d.x);
  // Wrapped as the triangles' bins are (theta = pi is bin 0, as -pi).
  const int a0 = int(std::floor((theta + M_PI) / kTwoPi * n_angle_));
  const int a = ((a0 % n_angle_) + n_angle_) % n_angle_;
  const std::size_t b = std::size_t(h) * n_angle_ + std::size_t(a);
  for (std::uint32_t e = bin_start_[b]; e < bin_start_[b + 1]; ++e) test(bin_items_[e]);
  return in;
}

MembraneStability membrane_stability(const BondStore& bonds, const MembraneFaces& mf, const ParticleStore& ps) {
  MembraneStability s;
  s.pressure = mf.pressure;
  std::vector<std::uint8_t> vertex(ps.size(), 0);
  for (const auto& t : mf.vertex)
    for (std::uint32_t v : t) vertex[v] = 1;
  double length = 0;
  std::size_t n = 0;
  s.bond_stiffness = 0;
  for (std::size_t q = 0; q < bonds.size(); ++q) {
    if (bonds.broken[q] || !vertex[bonds.a[q]] || !vertex[bonds.b[q]]) continue;
    length += bonds.rest_length[q];
    s.bond_stiffness = n == 0 ? bonds.kn[q] : std::min(s.bond_stiffness, bonds.kn[q]);
    ++n;
  }
  if (n == 0) return s;
  s.spacing = length / double(n);
  s.needed = membrane_bond_stiffness_needed(s.pressure, s.spacing);
  return s;
}

double total_face_area(const MembraneFaces& mf, const ParticleStore& ps) {
  double a = 0;
  for (const auto& t : mf.vertex) a += 0.5 * norm(cross(ps.pos[t[1]] - ps.pos[t[0]], ps.pos[t[2]] - ps.pos[t[0]]));
  return a;
}

}  // namespace grainlab::bonds
