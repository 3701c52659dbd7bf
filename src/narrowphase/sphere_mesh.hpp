// Contact geometry of a sphere (or a level-set node) with a triangle mesh, in the mesh's own
// frame, such that the mesh behaves like the surface it represents (docs/models/mesh_walls.md):
//
//  a) closest point q_t of every nearby triangle t to the centre c, with its feature (face
//     interior, edge k, vertex k); d = c - q_t, distance |d|, normal d / |d| (from the surface
//     to the centre; on a face the face normal, signed to c's side, and |d . n|).
//  b) only local minima of the distance over the whole surface are kept: a face point always;
//     an edge point if d . m <= tol for every other triangle across the edge (m its in-plane unit
//     vector perpendicular to the edge, pointing into it); a vertex point if d . u <= tol for
//     every edge direction u leaving the vertex. tol = 1e-10 (|d| + mesh diagonal) absorbs
//     rounding, so a foot point exactly on an edge or a vertex of a flat mesh is kept (and
//     merged below) instead of being rejected by both sides. Open edges have nothing across.
//  c) clustering by normal: walking the kept points by increasing distance (ties by triangle
//     index), a point whose normal n_i has n_i . n_j >= cos_merge with an already accepted n_j is
//     absorbed by it; the accepted contact keeps its own point and normal (the deepest of its
//     cluster). This merges duplicates of one geometric point found from several triangles and
//     the two face points a sphere gets in a gently concave valley (inside a finely triangulated
//     drum). Consequence: in such a valley the contact is the deeper facet's, so when the depths
//     cross (sphere over the valley's bisector) the normal switches from one facet normal to
//     the other: the distance is continuous, the direction jumps by at most the dihedral angle.
//     Normals within ~1.4e-5 rad (cos >= 1 - 1e-10) are always merged, whatever cos_merge.
//     At a convex edge or corner (seen from outside) only the edge or vertex point is a local
//     minimum, so the sphere gets one contact that moves continuously from face to edge to face.
//  d) at most max_out contacts, the deepest.
// On a flat triangulated plane this gives exactly one contact equal to the plane's, wherever
// the foot point falls (face, edge or vertex).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab::narrowphase {

// Feature codes: face interior; edge k (v[k] -> v[(k+1) % 3]) = kFeatureEdge + k; vertex k =
// kFeatureVertex + k.
constexpr std::uint8_t kFeatureFace = 0;
constexpr std::uint8_t kFeatureEdge = 1;
constexpr std::uint8_t kFeatureVertex = 4;

struct TrianglePoint {
  Vec3 point;            // closest point of the triangle [m]
  double dist2;          // |p - point|^2 [m^2]
  std::uint8_t feature;  // where it lies
};

// Closest point of triangle abc to p by its Voronoi regions (Ericson, Real-Time Collision
// Detection, 2005, section 5.1.5): vertex regions, then edge regions by the sign of the
// barycentric-like volumes, else the interior. Exact at vertices (returns the vertex itself).
inline TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, norm2(ap), kFeatureVertex + 0};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, norm2(bp), kFeatureVertex + 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const Vec3 q = a + (d1 / (d1 - d3)) * ab;
    return {q, norm2(p - q), kFeatureEdge + 0};
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, norm2(cp), kFeatureVertex + 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const Vec3 q = a + (d2 / (d2 - d6)) * ac;
    return {q, norm2(p - q), kFeatureEdge + 2};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const Vec3 q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    return {q, norm2(p - q), kFeatureEdge + 1};
  }
  const double den = 1.0 / (va + vb + vc);
  const Vec3 q = a + (vb * den) * ab + (vc * den) * ac;
  return {q, norm2(p - q), kFeatureFace};
}

struct MeshContact {
  Vec3 point;             // on the surface [m]
  Vec3 normal;            // unit, from the surface to the sphere centre
  double distance;        // |centre - point| [m]; overlap = radius - distance
  std::uint32_t triangle;
  std::uint8_t feature;
};

// Reusable buffers of one caller (one per thread): once grown, queries do not allocate.
struct SphereMeshScratch {
  shapes::MeshQueryScratch query;
  std::vector<MeshContact> found;
};

// Every contact of the sphere centre with distance < reach, reduced as in the header comment;
// writes at most max_out of them to out, by increasing distance (ties by triangle index), and
// returns how many. reach: the radius, or radius + skin for a contact list (overlap = radius -
// distance, negative while apart); since clusters are formed nearest first, the contacts closer
// than the radius are the same for any reach >= radius. cos_merge: the cosine of the largest
// angle between two normals that still counts as one contact. The angle must exceed the
// tessellation's dihedral angles that stand for a smooth surface (2 pi / n_around for a drum)
// and stay below the angles of real corners (90 deg between a box's faces), e.g. cos(20 deg).
// Thread-safe for distinct scratches: mesh and index are only read.
int sphere_mesh_contacts(const shapes::TriangleMesh& mesh, const shapes::MeshIndex& index, const Vec3& centre,
                         double reach, double cos_merge, SphereMeshScratch& scratch, MeshContact* out, int max_out);
// The same over a given set of candidate triangles (e.g. those found near the sphere at the
// last neighbour-list build): the result is the same as with the index whenever the set holds
// every triangle within `reach` (the local-minimum rule reads the mesh's adjacency, not the set).
int sphere_mesh_contacts(const shapes::TriangleMesh& mesh, std::span<const std::uint32_t> triangles, const Vec3& centre,
                         double reach, double cos_merge, SphereMeshScratch& scratch, MeshContact* out, int max_out);

struct MeshClosest {
  bool found = false;     // false if no surface point lies closer than max_distance
  Vec3 point;             // [m]
  Vec3 normal;            // unit, from the surface to the query point (feature as above)
  double distance = 0;    // [m]
  std::uint32_t triangle = shapes::TriangleMesh::kNone;
  std::uint8_t feature = kFeatureFace;
  Vec3 face_normal;       // of `triangle`, from its vertex order
};

// The closest surface point to `point` within max_distance (strictly closer), ties by triangle
// index; for level-set nodes against a mesh. The distance is unsigned: the caller decides
// penetration (e.g. from the side of the grain's centre, or face_normal on a closed mesh).
MeshClosest point_mesh_closest(const shapes::TriangleMesh& mesh, const shapes::MeshIndex& index, const Vec3& point,
                               double max_distance, SphereMeshScratch& scratch);

}  // namespace grainlab::narrowphase
