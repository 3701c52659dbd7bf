#include "bonds/bonds.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/parallel.hpp"

namespace grainlab::bonds {

void BondStore::add(std::uint32_t i, std::uint32_t j, double length, double k_normal, double k_shear, double tensile,
                    double shear_limit) {
  if (i > j) std::swap(i, j);
  a.push_back(i); b.push_back(j);
  rest_length.push_back(length);
  kn.push_back(k_normal); ks.push_back(k_shear);
  tensile_strength.push_back(tensile); shear_strength.push_back(shear_limit);
  shear.push_back({}); normal.push_back({}); broken.push_back(0); force.push_back({});
}

void BondStore::finalize(std::size_t n) {
  std::vector<std::size_t> order(size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return a[x] != a[y] ? a[x] < a[y] : b[x] < b[y];
  });
  order.erase(std::unique(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return a[x] == a[y] && b[x] == b[y]; }),
              order.end());
  auto permute = [&](auto& v) {
    std::remove_reference_t<decltype(v)> w(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) w[k] = v[order[k]];
    v.swap(w);
  };
  permute(a); permute(b); permute(rest_length); permute(kn); permute(ks); permute(tensile_strength);
  permute(shear_strength); permute(shear); permute(normal); permute(broken); permute(force);
  a_start.assign(n + 1, 0);
  b_start.assign(n + 1, 0);
  for (std::size_t q = 0; q < size(); ++q) { ++a_start[a[q] + 1]; ++b_start[b[q] + 1]; }
  for (std::size_t i = 0; i < n; ++i) { a_start[i + 1] += a_start[i]; b_start[i + 1] += b_start[i]; }
  b_adj.assign(size(), 0);
  std::vector<std::uint32_t> fill(b_start.begin(), b_start.end() - 1);
  for (std::size_t q = 0; q < size(); ++q) b_adj[fill[b[q]]++] = std::uint32_t(q);
}

void MembraneFaces::finalize(std::size_t n) {
  start.assign(n + 1, 0);
  for (const auto& f : vertex)
    for (std::uint32_t v : f) ++start[v + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  faces_of.assign(start.back(), 0);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < vertex.size(); ++f)
    for (std::uint32_t v : vertex[f]) faces_of[fill[v]++] = std::uint32_t(f);
  force.assign(vertex.size(), Vec3{});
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

void add_forces(const BondStore& bs, const MembraneFaces& mf, ParticleStore& ps) {
  const std::size_t n = ps.size();
  const bool bonds = !bs.a_start.empty(), faces = !mf.start.empty();
  if (!bonds && !faces) return;
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f{};
    if (bonds) {
      for (std::uint32_t q = bs.a_start[i]; q < bs.a_start[i + 1]; ++q) f += bs.force[q];
      for (std::uint32_t e = bs.b_start[i]; e < bs.b_start[i + 1]; ++e) f -= bs.force[bs.b_adj[e]];
    }
    if (faces)
      for (std::uint32_t e = mf.start[i]; e < mf.start[i + 1]; ++e) f += mf.force[mf.faces_of[e]];
    ps.force[i] += f;
  }
}

double enclosed_volume(const MembraneFaces& mf, const ParticleStore& ps) {
  // Divergence theorem: V = 1/6 sum x0 . (x1 x x2) over a closed, outward-oriented surface;
  // the caps are fans about the rings' centroids (bottom seen from below, top from above).
  double six_v = 0;
  for (const auto& t : mf.vertex) six_v += dot(ps.pos[t[0]], cross(ps.pos[t[1]], ps.pos[t[2]]));
  auto cap = [&](const std::vector<std::uint32_t>& ring, bool top) {
    if (ring.size() < 3) return;
    Vec3 c;
    for (std::uint32_t v : ring) c += ps.pos[v];
    c = c / double(ring.size());
    // Orientation: the ring runs counter-clockwise about +z seen from above; the top cap's
    // outward normal is +z (c, x_k, x_k+1), the bottom's -z (c, x_k+1, x_k).
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Vec3 p = ps.pos[ring[k]], q = ps.pos[ring[(k + 1) % ring.size()]];
      six_v += top ? dot(c, cross(p, q)) : dot(c, cross(q, p));
    }
  };
  cap(mf.bottom_ring, false);
  cap(mf.top_ring, true);
  return six_v / 6.0;
}

double total_face_area(const MembraneFaces& mf, const ParticleStore& ps) {
  double a = 0;
  for (const auto& t : mf.vertex) a += 0.5 * norm(cross(ps.pos[t[1]] - ps.pos[t[0]], ps.pos[t[2]] - ps.pos[t[0]]));
  return a;
}

}  // namespace grainlab::bonds
