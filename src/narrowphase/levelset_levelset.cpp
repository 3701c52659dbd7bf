#include "narrowphase/levelset_levelset.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::narrowphase {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Sums {
  double volume = 0, weight = 0;
  Vec3 normal, point;
  std::size_t checked = 0, inside = 0;
  double clearance = 1e300;  // lower bound of the motion before a node of m penetrates s [m]
};

// Row-major rotation matrix of a unit quaternion: one per pass instead of a quaternion
// rotation per node.
struct Rotation {
  double m[9];
  explicit Rotation(const Quat& q) {
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y - w * z);     m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z);     m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y);     m[7] = 2 * (y * z + w * x);     m[8] = 1 - 2 * (x * x + y * y);
  }
  Vec3 operator()(const Vec3& v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
  }
};

// Calls f(index, node, position) for every node of `m` strictly inside the ball (centre c in m's
// body frame, radius r), skipping the bins whose bounding sphere misses the ball.
template <class F>
void for_each_node_in_ball(const shapes::LevelSetShape& m, const Vec3& c, double r, F&& f) {
  const double r2 = r * r;
  auto misses = [&](const shapes::NodeBin& b) {
    const double reach = r + b.radius;
    return norm2(b.centre - c) >= reach * reach;
  };
  for (const shapes::NodeBin& g : m.groups) {
    if (misses(g)) continue;
    for (std::uint32_t bi = g.begin; bi < g.end; ++bi) {
      const shapes::NodeBin& b = m.bins[bi];
      if (misses(b)) continue;
      for (std::uint32_t k = b.begin; k < b.end; ++k) {
        const shapes::SurfaceNode& n = m.nodes[k];
        const Vec3 p = n.position();
        if (norm2(p - c) < r2) f(k, n, p);
      }
    }
  }
}

// Squared distance from y to the box [lo, hi] (0 inside).
inline double box_distance2(const Vec3& y, const Vec3& lo, const Vec3& hi) {
  const double dx = std::max(std::max(lo.x - y.x, y.x - hi.x), 0.0);
  const double dy = std::max(std::max(lo.y - y.y, y.y - hi.y), 0.0);
  const double dz = std::max(std::max(lo.z - y.z, y.z - hi.z), 0.0);
  return dx * dx + dy * dy + dz * dz;
}

// A lower bound of the distance between the solid boxes of a and b (oriented, in their body
// frames), <= 0 if they overlap: the separating axis test over the 15 axes (Gottschalk, Lin &
// Manocha 1996), the largest gap along an axis (axes of unit length or shorter, so the gap is
// a lower bound). Most pairs whose bounding spheres overlap stop here.
double box_separation(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b, const Pose& pb) {
  const Vec3 ca = 0.5 * (a.box_lo + a.box_hi), ea = 0.5 * (a.box_hi - a.box_lo);
  const Vec3 cb = 0.5 * (b.box_lo + b.box_hi), eb = 0.5 * (b.box_hi - b.box_lo);
  const Rotation R(conj(pa.q) * pb.q);  // b body -> a body; column j is b's axis j in a's frame
  const Vec3 t = rotate(conj(pa.q), pb.x + rotate(pb.q, cb) - pa.x) - ca;  // b's box centre in a's box frame
  double A[3][3];
  constexpr double kEps = 1e-12;  // parallel edges: keep the cross-product axes conservative
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A[i][j] = std::fabs(R.m[3 * i + j]) + kEps;
  double gap = -1e300;
  for (int i = 0; i < 3; ++i)
    gap = std::max(gap, std::fabs(t[i]) - (ea[i] + eb.x * A[i][0] + eb.y * A[i][1] + eb.z * A[i][2]));
  for (int j = 0; j < 3; ++j) {
    const double tj = t.x * R.m[j] + t.y * R.m[3 + j] + t.z * R.m[6 + j];
    gap = std::max(gap, std::fabs(tj) - (ea.x * A[0][j] + ea.y * A[1][j] + ea.z * A[2][j] + eb[j]));
  }
  if (gap > 0) return gap;  // the face axes suffice (the common case)
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double lhs = std::fabs(t[i2] * R.m[3 * i1 + j] - t[i1] * R.m[3 * i2 + j]);
      const double ra = ea[i1] * A[i2][j] + ea[i2] * A[i1][j];
      const double rb = eb[j1] * A[i][j2] + eb[j2] * A[i][j1];
      gap = std::max(gap, lhs - (ra + rb));
    }
  }
  return gap;
}

// The pass of m's nodes (the master of this pass) through the grid of s. A node is looked up
// in s's grid only if it lies in s's solid box. Each node's `bound` is a lower bound of how far
// it must move relative to s before it penetrates: 0 if it does, else the largest per-axis
// excess over the box for a node outside it, or phi / (sqrt(3) slope) for a node looked up.
// The full pass (all_nodes) and the listed pass (listed_nodes) sum the same nodes in the same
// order, so they give the same bits.
struct GridPass {
  const shapes::LevelSetShape& m;
  const shapes::LevelSetGrid& grid;
  Rotation to_s;  // m body -> s body
  Vec3 offset;    // m origin in s body
  Vec3 lo, hi, mid, half;
  double per_phi;
  Sums out;
  Vec3 nsum, psum;
  std::vector<TouchingNode>* touched;  // (in s's body frame until finish)
  std::size_t touched_from;
  std::uint32_t side;                  // 0, or kNodeOfB when m is b

  GridPass(const shapes::LevelSetShape& m_, const Pose& pm, const shapes::LevelSetShape& s, const Pose& ps,
           std::vector<TouchingNode>* touched_ = nullptr, std::uint32_t side_ = 0)
      : m(m_), grid(s.grid), to_s(conj(ps.q) * pm.q), offset(rotate(conj(ps.q), pm.x - ps.x)), lo(s.box_lo),
        hi(s.box_hi), mid(0.5 * (s.box_lo + s.box_hi)), half(0.5 * (s.box_hi - s.box_lo)),
        per_phi(1.0 / (std::sqrt(3.0) * s.grid.slope)), touched(touched_),
        touched_from(touched_ ? touched_->size() : 0), side(side_) {}

  double node(std::uint32_t k) {
    const shapes::SurfaceNode& n = m.nodes[k];
    const Vec3 y = offset + to_s(n.position());
    const double excess = std::max(std::max(std::fabs(y.x - mid.x) - half.x, std::fabs(y.y - mid.y) - half.y),
                                   std::fabs(y.z - mid.z) - half.z);
    if (excess > 0) return excess;
    ++out.checked;
    Vec3 g;
    const double phi = grid.value_gradient_if_inside(y, g);
    if (phi >= 0) return phi * per_phi;
    ++out.inside;
    const double w = double(n.area) * -phi;
    out.volume += w;
    nsum += (w / norm(g)) * g;  // outward normal of s, s body frame
    psum += w * y;
    if (touched) touched->push_back({k | side, -phi, y, g / norm(g), double(n.area)});
    return 0;
  }

  // Every node, culling by bins: a group or bin (patch of m's surface) is skipped when its
  // bounding sphere stays `skin` or more from s's solid box. out.clearance is the least bound
  // of all nodes (culled patches: distance to the box - radius). With a list, the nodes whose
  // bound is below skin (and those inside) are appended to it, and `unlisted` is the least
  // bound of the others.
  void all_nodes(double skin, std::vector<std::uint32_t>* list, double& unlisted) {
    double clear = out.clearance;
    auto culled = [&](const shapes::NodeBin& b) {
      const double d2 = box_distance2(offset + to_s(b.centre), lo, hi);
      const double keep = b.radius + skin;
      if (d2 < keep * keep) return false;
      if (d2 < (clear + b.radius) * (clear + b.radius)) clear = std::sqrt(d2) - b.radius;  // clear <= unlisted
      if (d2 < (unlisted + b.radius) * (unlisted + b.radius)) unlisted = std::sqrt(d2) - b.radius;
      return true;
    };
    for (const shapes::NodeBin& grp : m.groups) {
      if (culled(grp)) continue;
      for (std::uint32_t bi = grp.begin; bi < grp.end; ++bi) {
        const shapes::NodeBin& b = m.bins[bi];
        if (culled(b)) continue;
        for (std::uint32_t k = b.begin; k < b.end; ++k) {
          const double bound = node(k);
          clear = std::min(clear, bound);
          if (!list) continue;
          if (bound <= skin) list->push_back(k);
          else unlisted = std::min(unlisted, bound);
        }
      }
    }
    out.clearance = clear;
  }

  void listed_nodes(std::span<const std::uint32_t> nodes) {
    for (const std::uint32_t k : nodes) node(k);
  }

  Sums finish(const Pose& ps) {
    out.weight = out.volume;
    out.normal = rotate(ps.q, nsum);  // world frame
    out.point = out.volume * ps.x + rotate(ps.q, psum);
    if (touched) {
      const Rotation to_world(ps.q);
      for (std::size_t t = touched_from; t < touched->size(); ++t) {
        TouchingNode& tn = (*touched)[t];
        tn.x = ps.x + to_world(tn.x);
        tn.n = to_world(tn.n);
      }
    }
    return out;
  }
};

LevelSetContact reduce(double volume, const Vec3& normal_sum, const Vec3& point_sum, double weight, double r_eff) {
  LevelSetContact c;
  if (!(volume > 0) || !(weight > 0)) return c;
  c.touching = true;
  c.volume = volume;
  c.r_eff = r_eff;
  c.overlap = std::sqrt(volume / (kPi * r_eff));
  c.normal = normalized(normal_sum);
  c.point = point_sum / weight;
  return c;
}

}  // namespace

namespace {

// A margin of 1e-7 of the smaller grain covers rounding in the bounds (nodes are floats: 6e-8
// relative).
double rounding_margin(const shapes::LevelSetShape& a, const shapes::LevelSetShape& b) {
  return 1e-7 * std::min(a.bounding_radius, b.bounding_radius);
}

LevelSetContact reduce_pair(const shapes::LevelSetShape& a, const shapes::LevelSetShape& b, const Sums& ab,
                            const Sums& ba, Passes passes = Passes::Both) {
  const double r_eff = a.equivalent_radius * b.equivalent_radius / (a.equivalent_radius + b.equivalent_radius);
  LevelSetContact c = passes == Passes::Both ? reduce(0.5 * (ab.volume + ba.volume), ab.normal - ba.normal,
                                                      ab.point + ba.point, ab.weight + ba.weight, r_eff)
                                             : reduce(ab.volume, ab.normal, ab.point, ab.weight, r_eff);
  c.nodes_checked = ab.checked + ba.checked;
  c.nodes_inside = ab.inside + ba.inside;
  return c;
}

}  // namespace

LevelSetContact levelset_levelset(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b,
                                  const Pose& pb, NodeListing* listing, std::vector<TouchingNode>* touched,
                                  Passes passes) {
  const double reach = a.bounding_radius + b.bounding_radius;
  const double dist2 = norm2(pa.x - pb.x);
  if (dist2 >= reach * reach) {  // bounding spheres apart
    if (listing) listing->unlisted = std::max(0.0, std::sqrt(dist2) - reach - rounding_margin(a, b));
    return {};
  }
  if (const double gap = box_separation(a, pa, b, pb); gap > 0) {
    LevelSetContact apart;
    apart.clearance = gap;
    if (listing) listing->unlisted = gap;
    return apart;
  }
  const double skin = listing ? listing->skin : 0.0;
  std::vector<std::uint32_t>* list = listing ? listing->list : nullptr;
  const std::size_t start = list ? list->size() : 0;
  double unlisted_ab = 1e300, unlisted_ba = 1e300;
  GridPass ab(a, pa, b, pb, touched);  // normals point out of b: from b to a
  ab.all_nodes(skin, list, unlisted_ab);
  const Sums sab = ab.finish(pb);
  if (listing) listing->n_a = std::uint32_t(list->size() - start);
  GridPass ba(b, pb, a, pa, touched, kNodeOfB);  // normals point out of a: from a to b
  if (passes == Passes::Both) ba.all_nodes(skin, list, unlisted_ba);
  const Sums sba = ba.finish(pa);
  LevelSetContact c = reduce_pair(a, b, sab, sba, passes);
  const double margin = rounding_margin(a, b);
  if (!c.touching) c.clearance = std::max(0.0, std::min(sab.clearance, sba.clearance) - margin);
  if (listing) listing->unlisted = std::max(0.0, std::min(unlisted_ab, unlisted_ba) - margin);
  return c;
}

LevelSetContact levelset_levelset_listed(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b,
                                         const Pose& pb, std::span<const std::uint32_t> a_nodes,
                                         std::span<const std::uint32_t> b_nodes,
                                         std::vector<TouchingNode>* touched) {
  GridPass ab(a, pa, b, pb, touched);
  ab.listed_nodes(a_nodes);
  const Sums sab = ab.finish(pb);
  GridPass ba(b, pb, a, pa, touched, kNodeOfB);
  ba.listed_nodes(b_nodes);
  return reduce_pair(a, b, sab, ba.finish(pa));
}

LevelSetContact levelset_plane(const shapes::LevelSetShape& a, const Pose& pa, const Vec3& point, const Vec3& normal) {
  if (dot(pa.x - point, normal) >= a.bounding_radius) return {};
  double volume = 0, weight = 0;
  Vec3 psum;
  std::size_t inside = 0;
  const Rotation to_world(pa.q);
  for (const shapes::SurfaceNode& n : a.nodes) {
    const Vec3 x = pa.x + to_world(n.position());
    const double gap = dot(x - point, normal);
    if (gap >= 0) continue;
    ++inside;
    const double w = double(n.area) * -gap;
    volume += w;
    weight += w;
    psum += w * x;
  }
  LevelSetContact c = reduce(volume, normal, psum, weight, a.equivalent_radius);
  c.nodes_checked = a.nodes.size();
  c.nodes_inside = inside;
  return c;
}

LevelSetContact levelset_wall(const shapes::LevelSetShape& a, const Pose& pa, const Wall& wall,
                              std::vector<TouchingNode>* touched) {
  if (wall_gap(wall, pa.x, a.bounding_radius).gap >= 0) return {};
  double volume = 0;
  Vec3 nsum, psum;
  std::size_t inside = 0;
  // Whole groups and bins clear of the wall are skipped. For a plane the gap is linear in the
  // node's body position: bins above the plane are found, and the nodes culled, before
  // rotating. For a cylinder a bin whose sphere is clear of it (a positive gap beyond rounding)
  // holds no node that touches.
  const bool plane = wall.kind == WallKind::Plane;
  const Vec3 nb = rotate(conj(pa.q), wall.normal);
  const double h0 = dot(pa.x - wall.point, wall.normal);
  const Rotation to_world(pa.q);
  auto node = [&](std::uint32_t k) {
    const shapes::SurfaceNode& n = a.nodes[k];
    const Vec3 p = n.position();
    if (plane && h0 + dot(p, nb) >= 0) return;
    const Vec3 x = pa.x + to_world(p);
    const WallGap g = wall_gap(wall, x, 0.0);
    if (g.gap >= 0 || !g.in_range) return;
    ++inside;
    const double w = double(n.area) * -g.gap;
    volume += w;
    nsum += w * g.normal;
    psum += w * x;
    if (touched) touched->push_back({k, -g.gap, x, g.normal, double(n.area)});
  };
  const double margin = 1e-7 * a.bounding_radius;
  auto clear = [&](const shapes::NodeBin& b) {
    if (plane) return h0 + dot(b.centre, nb) >= b.radius;
    return wall_gap(wall, pa.x + to_world(b.centre), b.radius).gap > margin;
  };
  for (const shapes::NodeBin& grp : a.groups) {
    if (clear(grp)) continue;
    for (std::uint32_t bi = grp.begin; bi < grp.end; ++bi) {
      const shapes::NodeBin& b = a.bins[bi];
      if (clear(b)) continue;
      for (std::uint32_t k = b.begin; k < b.end; ++k) node(k);
    }
  }
  LevelSetContact c = reduce(volume, nsum, psum, volume, a.equivalent_radius);
  c.nodes_checked = a.nodes.size();
  c.nodes_inside = inside;
  return c;
}

LevelSetContact levelset_sphere(const shapes::LevelSetShape& a, const Pose& pa, const Vec3& centre, double r,
                                std::vector<TouchingNode>* touched) {
  if (norm(centre - pa.x) >= a.bounding_radius + r) return {};
  // The grain's nodes inside the (exact) sphere: depth r - |x - c| along (x - c)/|x - c|,
  // the direction from the sphere to the grain. Unlike phi at the sphere centre this holds
  // for any sphere size, also where the centre lies outside the grain's grid.
  const Vec3 cb = rotate(conj(pa.q), centre - pa.x);  // sphere centre in the grain's frame
  double volume = 0;
  Vec3 nsum, psum;
  std::size_t inside = 0, checked = 0;
  for_each_node_in_ball(a, cb, r, [&](std::uint32_t k, const shapes::SurfaceNode& n, const Vec3& p) {
    ++inside;
    const Vec3 d = p - cb;
    const double dist = norm(d);
    const double w = double(n.area) * (r - dist);
    volume += w;
    if (dist > 0) nsum += (w / dist) * d;
    psum += w * p;
    if (touched) touched->push_back({k, r - dist, pa.x + rotate(pa.q, p), dist > 0 ? rotate(pa.q, d / dist) : Vec3{}, double(n.area)});
  });
  checked = inside;
  nsum = rotate(pa.q, nsum);
  psum = volume * pa.x + rotate(pa.q, psum);
  LevelSetContact c = reduce(volume, nsum, psum, volume, r * a.equivalent_radius / (r + a.equivalent_radius));
  c.nodes_checked = checked;
  c.nodes_inside = inside;
  return c;
}

}  // namespace grainlab::narrowphase
