// Contact geometry of two level-set grains, by the node-vs-grid check (Kawamoto et al. 2016):
// the surface nodes of one grain are evaluated in the other grain's signed-distance grid;
// a node with phi < 0 penetrates by d = -phi along the other grain's outward normal.
//
// Area weighting (so that the result converges as nodes are refined, unlike per-node springs;
// Feldfogel, Karapiperis, Andrade & Kammer 2023): each node stands for its surface area A_k,
// so sum A_k d_k -> the overlap volume V. Both directions are evaluated (nodes of a in b and
// of b in a) and averaged: the result does not depend on which grain is called a (a
// symmetric choice of master). The contact is then reduced to one equivalent sphere contact:
//   overlap  delta = sqrt(V / (pi R*)),   R* = R_a R_b / (R_a + R_b) from equivalent radii
//   normal   n = normalise(sum A d n_ab - sum A d n_ba)   (from b to a)
//   point    the A d - weighted mean of the penetrating nodes
// For two spheres V = pi R* delta^2 (+ O(delta^3)), so a level-set sphere pair gives the
// sphere-sphere overlap, and every contact law of the sphere engine applies unchanged, with
// one history per pair.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "core/quat.hpp"
#include "boundaries/walls.hpp"
#include "core/vec3.hpp"
#include "shapes/level_set.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab::narrowphase {

struct Pose {
  Vec3 x;    // position of the body origin (the centroid) [m]
  Quat q;    // body -> world
};

struct LevelSetContact {
  bool touching = false;
  double volume = 0;          // overlap volume estimate V [m^3]
  double overlap = 0;         // equivalent overlap delta [m]
  double r_eff = 0;           // R* used [m]
  Vec3 normal;                // unit, from b to a
  Vec3 point;                 // [m]
  // Apart (levelset_levelset only): a lower bound of how far any node of either grain must
  // move relative to the other grain before it penetrates (0 if unknown) [m]. Built from
  // every culling stage: box separation, bin spheres' and nodes' distances to the solid box,
  // phi / (sqrt(3) slope) of the nodes looked up.
  double clearance = 0;
  std::size_t nodes_checked = 0;   // nodes evaluated in the other grid (after culling)
  std::size_t nodes_inside = 0;
};

// The near-node list of a pair (a Verlet list of surface nodes, for pairs in contact or close
// to it). Given a listing, levelset_levelset appends to *list the nodes of a (looked up in b's
// grid), n_a of them, then those of b (indices into each template's nodes) whose lower bound
// of the motion before they penetrate is at most `skin` [m] (so every node inside), and sets
// `unlisted` to a lower bound of the motion before any other node penetrates [m]. While the
// pair's motion_bound from these poses stays below `unlisted`, levelset_levelset_listed over
// the listed nodes gives the full result bit for bit (the same nodes summed in the same
// order) at the cost of the listed nodes only. A pair found apart may list nothing; its
// `unlisted` is then its clearance.
struct NodeListing {
  double skin = 0;
  std::vector<std::uint32_t>* list = nullptr;
  std::uint32_t n_a = 0;
  double unlisted = 0;
};

// A surface node inside the other body, for the node-based laws (contact/node_law.hpp): which
// node (an index into its template's nodes, | kNodeOfB for a node of b), how deep, where, the
// outward unit normal there of the body it is inside (the direction of the force on the node's
// own body), all in the world frame, and the node's area.
struct TouchingNode {
  std::uint32_t node;
  double depth;  // [m] > 0
  Vec3 x;        // [m]
  Vec3 n;        // [-]
  double area;   // [m^2]
};
constexpr std::uint32_t kNodeOfB = 1u << 31;

// Which node passes a pair evaluation runs: a's nodes in b's grid, and b's in a's.
enum class Passes { Both, AInB };

// `touched` (optional): the nodes inside, appended in the order they are summed (a's in
// ascending index, then b's). With Passes::AInB only a's nodes are looked up; the equivalent
// sphere is then that of one pass and b lists no nodes.
LevelSetContact levelset_levelset(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b,
                                  const Pose& pb, NodeListing* listing = nullptr,
                                  std::vector<TouchingNode>* touched = nullptr, Passes passes = Passes::Both);
LevelSetContact levelset_levelset_listed(const shapes::LevelSetShape& a, const Pose& pa, const shapes::LevelSetShape& b,
                                         const Pose& pb, std::span<const std::uint32_t> a_nodes,
                                         std::span<const std::uint32_t> b_nodes,
                                         std::vector<TouchingNode>* touched = nullptr);

// The same reduction against an infinite plane (point, unit normal towards the grain):
// V = sum A_k d_k over nodes below the plane, R* = the grain's equivalent radius.
LevelSetContact levelset_plane(const shapes::LevelSetShape& a, const Pose& pa, const Vec3& point, const Vec3& normal);

// Against any wall (plane or cylinder): each node's gap from wall_gap(); the normal is the
// A d - weighted mean of the wall normals at the penetrating nodes.
LevelSetContact levelset_wall(const shapes::LevelSetShape& a, const Pose& pa, const Wall& wall,
                              std::vector<TouchingNode>* touched = nullptr);

// Against a triangle mesh posed at pm, over the given candidate triangles (those near the
// grain): each node's closest point on them; a node on the other side of that triangle's
// plane than the grain's centre penetrates by its distance, along the face normal turned
// towards the centre; reduced like a wall (R* = the grain's equivalent radius).
LevelSetContact levelset_mesh(const shapes::LevelSetShape& a, const Pose& pa, const shapes::TriangleMesh& mesh,
                              const Pose& pm, std::span<const std::uint32_t> triangles);

// A sphere (centre c, radius r) against a level-set grain a: the grain's nodes inside the exact
// sphere, reduced like the other pairs; normal from the sphere to the grain, R* = r R_a / (r + R_a).
LevelSetContact levelset_sphere(const shapes::LevelSetShape& a, const Pose& pa, const Vec3& c, double r,
                                std::vector<TouchingNode>* touched = nullptr);

// Upper bound of how far any node of a that could penetrate b has moved relative to b's body
// frame (and b's relative to a's) between two poses of the pair (d = x_a - x_b):
//   |d - d0| + L_a theta_a + L_b theta_b,
// L = shapes::LevelSetShape::reach (every node, and every point that can be inside the grain,
// lies within L of its centroid). For a node p of a that is at y in b's frame now: y - y0 =
// R_b0^T (change of x - x_b) + (R_b^T - R_b0^T)(x - x_b), with |x - x_b| = |y| <= L_b and
// |change of R_a p| <= theta_a L_a. Rotation angles are bounded by theta <= 2.23 |q - q0|
// (q and -q being the same rotation). While the bound stays below the clearance of the first
// pose, the pair cannot touch.
inline double motion_bound(const Vec3& d0, const Quat& qa0, const Quat& qb0, const Vec3& d, const Quat& qa,
                           const Quat& qb, double reach_a, double reach_b) {
  auto angle = [](const Quat& q, const Quat& q0) {
    const double dp = (q.w - q0.w) * (q.w - q0.w) + (q.x - q0.x) * (q.x - q0.x) + (q.y - q0.y) * (q.y - q0.y) +
                      (q.z - q0.z) * (q.z - q0.z);
    const double dm = (q.w + q0.w) * (q.w + q0.w) + (q.x + q0.x) * (q.x + q0.x) + (q.y + q0.y) * (q.y + q0.y) +
                      (q.z + q0.z) * (q.z + q0.z);
    return 2.23 * std::sqrt(std::min(dp, dm));
  };
  return norm(d - d0) + reach_a * angle(qa, qa0) + reach_b * angle(qb, qb0);
}

}  // namespace grainlab::narrowphase
