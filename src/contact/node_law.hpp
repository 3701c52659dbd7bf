// Node-based contact laws of level-set grains (contact.levelset, docs/models/levelset_nodes.md).
// Instead of one equivalent-sphere contact per pair, every surface node inside the other body
// carries its own spring (LS-DEM: Kawamoto, Andò, Viggiani & Andrade 2016, 2018):
//   normal   f_n = k w d - beta sqrt(m* k w) v_n, not pulling, along the other body's outward
//            normal at the node (d = -phi, the node's depth)
//   shear    an incremental spring xi per node (kept in the current tangent plane, turned with
//            the pair's spin), f_t = -k_t w xi - beta sqrt(m* k_t w) v_t, |f_t| <= mu f_n
// acting at the node; the nodes' forces and moments about each centroid are summed.
//   node_springs  w = 1: k, k_t are per node [N/m], as the study; the master's nodes only (the
//                 smaller stable id, a), as LS-DEM's codes do
//   node_volume   w = A / A_ref over the nodes of both grains, halved (each grain's nodes
//                 measure the overlap volume V once), or of the grain against a sphere or a
//                 wall: the force approximates k V / A_ref, so it converges as nodes are refined
// A node's spring starts when the node enters the other body and is dropped when it leaves.
#pragma once
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "contact/law.hpp"
#include "contact/pair_params.hpp"
#include "narrowphase/levelset_levelset.hpp"
#include "state/contacts.hpp"

namespace grainlab::contact {

inline narrowphase::Passes passes_of(const LevelSetOptions& o) {
  return o.law == LevelSetLaw::NodeSprings ? narrowphase::Passes::AInB : narrowphase::Passes::Both;
}

// The motion of a body: centroid (or a wall's reference point), velocity, angular velocity.
struct NodeBody {
  Vec3 x, v, w;
  Vec3 velocity_at(const Vec3& p) const { return v + cross(w, p - x); }
};

// The pair's totals: force on a (b gets the opposite), torques about each centroid, and for
// reports the force-weighted mean point and normal (from b to a) and the deepest node.
struct NodeForces {
  Vec3 force_a, torque_a, torque_b;
  Vec3 point, normal;
  double depth = 0;  // [m], 0: no node inside
};

// The law over the nodes inside (in ascending node key, as the narrow phase gives them), with
// the springs of the last evaluation (`old`, ascending node key); the springs of the nodes
// inside are appended to `out`. a's nodes (no kNodeOfB) push a away from b, b's push b away
// from a. passes_share: 1/2 if both bodies' nodes are summed, else 1 (LevelSetOptions::weight).
// dt = 0: forces of the current springs, which are not advanced.
template <bool kShear>
GL_KERNEL NodeForces node_forces(const PairParams& p, const LevelSetOptions& o, double passes_share, double m_eff,
                                 std::span<const narrowphase::TouchingNode> nodes, const NodeBody& a, const NodeBody& b,
                                 double dt, std::span<const NodeSpring> old, std::vector<NodeSpring>& out) {
  NodeForces r;
  if (nodes.empty()) return r;
  const Vec3 spin = 0.5 * (a.w + b.w);
  double weight_sum = 0;
  std::size_t s = 0;  // merge position in old
  for (const narrowphase::TouchingNode& t : nodes) {
    const bool of_b = (t.node & narrowphase::kNodeOfB) != 0;
    const NodeBody& m = of_b ? b : a;  // the node's body
    const NodeBody& o_body = of_b ? a : b;
    const Vec3 v_rel = m.velocity_at(t.x) - o_body.velocity_at(t.x);
    const double w = o.weight(t.area, passes_share);
    const double k = w * p.kn;
    const double v_n = dot(v_rel, t.n);  // > 0 separating
    const double f_n = std::max(0.0, k * t.depth - p.beta * std::sqrt(m_eff * k) * v_n);
    Vec3 f = f_n * t.n;
    if constexpr (kShear) {
      while (s < old.size() && old[s].node < t.node) ++s;
      Vec3 xi = s < old.size() && old[s].node == t.node ? old[s].xi : Vec3{};
      // Into the current tangent plane (length kept), turned with the spin about n.
      const double len2 = norm2(xi);
      if (len2 > 0) {
        Vec3 tx = xi - dot(xi, t.n) * t.n;
        tx += cross((dot(spin, t.n) * dt) * t.n, tx);
        const double t2 = norm2(tx);
        xi = t2 > 0 ? std::sqrt(len2 / t2) * tx : Vec3{};
      }
      const double kt = w * p.kt;
      const Vec3 v_t = v_rel - v_n * t.n;
      f += tangential::spring_slider(kt, p.beta_t * std::sqrt(m_eff * kt), v_t, dt, p.friction * f_n, xi);
      out.push_back({t.node, xi});
    }
    const Vec3 f_a = of_b ? -1.0 * f : f;  // on a
    r.force_a += f_a;
    r.torque_a += cross(t.x - a.x, f_a);
    r.torque_b -= cross(t.x - b.x, f_a);
    r.point += f_n * t.x;
    r.normal += f_n * (of_b ? -1.0 * t.n : t.n);
    weight_sum += f_n;
    r.depth = std::max(r.depth, t.depth);
  }
  if (weight_sum > 0) {
    r.point = r.point / weight_sum;
    r.normal = normalized(r.normal);
  } else {  // every node separating faster than its spring pushes: no force; the mean node
    r.point = {};
    for (const narrowphase::TouchingNode& t : nodes) {
      r.point += t.x;
      r.normal += (t.node & narrowphase::kNodeOfB) ? -1.0 * t.n : t.n;
    }
    r.point = r.point / double(nodes.size());
    r.normal = normalized(r.normal);
  }
  return r;
}

}  // namespace grainlab::contact
