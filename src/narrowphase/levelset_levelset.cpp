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

// Calls f(node) for every node of `m` strictly inside the ball (centre c in m's body frame,
// radius r). Whole direction bins are skipped first: from m's centroid the ball is seen under
// the half-angle beta = asin(r / |c|), so a bin (axis a, half-angle alpha, radii r_min..r_max)
// can hold such nodes only if angle(a, c) < alpha + beta and its radii overlap |c| -+ r.
template <class F>
void for_each_node_in_ball(const shapes::LevelSetShape& m, const Vec3& c, double r, F&& f) {
  const double dc2 = norm2(c), dc = std::sqrt(dc2);
  const double cut = r * r - dc2;  // node n is inside iff |n|^2 - 2 n.c < cut
  const bool around = dc <= r;     // the ball holds m's centroid: every direction may reach it
  const double sin_b = around ? 1.0 : r / dc, cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
  const Vec3 uc = dc > 0 ? c / dc : Vec3{0, 0, 1};
  for (const shapes::NodeBin& b : m.bins) {
    if (!around) {
      if (b.r_max <= dc - r || b.r_min >= dc + r) continue;
      // alpha + beta < pi (else every direction counts): compare cosines.
      if (b.cos_half > -cos_b) {
        const double sin_a = std::sqrt(std::max(0.0, 1.0 - b.cos_half * b.cos_half));
        if (dot(b.axis, uc) <= b.cos_half * cos_b - sin_a * sin_b) continue;
      }
    }
    for (std::uint32_t k = b.begin; k < b.end; ++k) {
      const shapes::SurfaceNode& n = m.nodes[k];
      const Vec3 p = n.position();
      if (norm2(p) - 2.0 * dot(p, c) < cut) f(n, p);
    }
  }
}

// Nodes of `m` (the master of this pass) against the grid of `s`: only nodes inside s's
// bounding sphere and its solid box are looked up in the grid.
Sums nodes_in_grid(const shapes::LevelSetShape& m, const Pose& pm, const shapes::LevelSetShape& s, const Pose& ps) {
  Sums out;
  const Rotation to_s(conj(ps.q) * pm.q);                // m body -> s body
  const Vec3 offset = rotate(conj(ps.q), pm.x - ps.x);  // m origin in s body
  const Vec3 c = rotate(conj(pm.q), ps.x - pm.x);       // s centroid in m body
  const Vec3 lo = s.box_lo, hi = s.box_hi;
  Vec3 nsum, psum;
  for_each_node_in_ball(m, c, s.bounding_radius, [&](const shapes::SurfaceNode& n, const Vec3& p) {
    const Vec3 y = offset + to_s(p);
    if (y.x <= lo.x || y.y <= lo.y || y.z <= lo.z || y.x >= hi.x || y.y >= hi.y || y.z >= hi.z) return;
    ++out.checked;
    Vec3 g;
    const double phi = s.grid.value_gradient(y, g);
    if (phi >= 0) return;
    ++out.inside;
    const double w = double(n.area) * -phi;
    out.volume += w;
    nsum += (w / norm(g)) * g;  // outward normal of s, s body frame
    psum += w * y;
  });
  out.weight = out.volume;
  out.normal = rotate(ps.q, nsum);  // world frame
  out.point = out.volume * ps.x + rotate(ps.q, psum);
  return out;
}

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

LevelSetContact levelset_levelset(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b,
                                  const Pose& pb) {
  const double reach = a.bounding_radius + b.bounding_radius;
  if (norm2(pa.x - pb.x) >= reach * reach) return {};  // bounding spheres apart
  const Sums ab = nodes_in_grid(a, pa, b, pb);  // normals point out of b: from b to a
  const Sums ba = nodes_in_grid(b, pb, a, pa);  // normals point out of a: from a to b
  const double r_eff = a.equivalent_radius * b.equivalent_radius / (a.equivalent_radius + b.equivalent_radius);
  LevelSetContact c = reduce(0.5 * (ab.volume + ba.volume), ab.normal - ba.normal, ab.point + ba.point,
                             ab.weight + ba.weight, r_eff);
  c.nodes_checked = ab.checked + ba.checked;
  c.nodes_inside = ab.inside + ba.inside;
  return c;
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

LevelSetContact levelset_wall(const shapes::LevelSetShape& a, const Pose& pa, const Wall& wall) {
  if (wall_gap(wall, pa.x, a.bounding_radius).gap >= 0) return {};
  double volume = 0;
  Vec3 nsum, psum;
  std::size_t inside = 0;
  // For a plane the gap is linear in the node's body position: cull before rotating.
  const bool plane = wall.kind == WallKind::Plane;
  const Vec3 nb = rotate(conj(pa.q), wall.normal);
  const double h0 = dot(pa.x - wall.point, wall.normal);
  const Rotation to_world(pa.q);
  for (const shapes::SurfaceNode& n : a.nodes) {
    const Vec3 p = n.position();
    if (plane && h0 + dot(p, nb) >= 0) continue;
    const Vec3 x = pa.x + to_world(p);
    const WallGap g = wall_gap(wall, x, 0.0);
    if (g.gap >= 0 || !g.in_range) continue;
    ++inside;
    const double w = double(n.area) * -g.gap;
    volume += w;
    nsum += w * g.normal;
    psum += w * x;
  }
  LevelSetContact c = reduce(volume, nsum, psum, volume, a.equivalent_radius);
  c.nodes_checked = a.nodes.size();
  c.nodes_inside = inside;
  return c;
}

LevelSetContact levelset_sphere(const shapes::LevelSetShape& a, const Pose& pa, const Vec3& centre, double r) {
  if (norm(centre - pa.x) >= a.bounding_radius + r) return {};
  // The grain's nodes inside the (exact) sphere: depth r - |x - c| along (x - c)/|x - c|,
  // the direction from the sphere to the grain. Unlike phi at the sphere centre this holds
  // for any sphere size, also where the centre lies outside the grain's grid.
  const Vec3 cb = rotate(conj(pa.q), centre - pa.x);  // sphere centre in the grain's frame
  double volume = 0;
  Vec3 nsum, psum;
  std::size_t inside = 0, checked = 0;
  for_each_node_in_ball(a, cb, r, [&](const shapes::SurfaceNode& n, const Vec3& p) {
    ++inside;
    const Vec3 d = p - cb;
    const double dist = norm(d);
    const double w = double(n.area) * (r - dist);
    volume += w;
    if (dist > 0) nsum += (w / dist) * d;
    psum += w * p;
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
