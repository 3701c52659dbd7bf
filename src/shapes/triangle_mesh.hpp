// Triangle meshes for mesh walls (drums, vane pistons, STL containers): welded vertices,
// unit face normals, edge neighbours and vertex -> triangle lists, so that narrowphase can tell
// a face from an edge or a vertex and find what lies across it (narrowphase/sphere_mesh.hpp).
// Geometry only, in the mesh's own frame: the caller moves query points into that frame.
// Equations and rules: docs/models/mesh_walls.md.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::shapes {

struct TriangleMesh {
  static constexpr std::uint32_t kNone = 0xffffffffu;

  std::string name;                                   // for messages (the STL path)
  std::vector<Vec3> vertices;                         // welded [m]
  std::vector<std::array<std::uint32_t, 3>> triangles;  // index = facet number - 1 (file order)

  // Derived by finalize().
  std::vector<Vec3> normals;  // unit, (v1 - v0) x (v2 - v0): right-hand rule on the vertex order
  // neighbours[t][k]: the triangle across edge k = v[k] -> v[(k+1) % 3], or kNone if the edge is
  // open or shared by more than two triangles (then bit k of nonmanifold[t] is set).
  std::vector<std::array<std::uint32_t, 3>> neighbours;
  std::vector<std::uint8_t> nonmanifold;
  std::size_t nonmanifold_edges = 0;  // undirected edges shared by more than two triangles
  // across[t][k]: unit vector in the plane of the neighbour across edge k, perpendicular to the
  // edge and pointing into that neighbour; zero if the edge has no single neighbour.
  std::vector<std::array<Vec3, 3>> across;
  // Triangles incident to vertex v, ascending: vertex_triangles[vertex_start[v] .. vertex_start[v+1]).
  std::vector<std::uint32_t> vertex_start, vertex_triangles;
  // Unit directions of the distinct edges leaving vertex v:
  // vertex_edges[vertex_edge_start[v] .. vertex_edge_start[v+1]).
  std::vector<std::uint32_t> vertex_edge_start;
  std::vector<Vec3> vertex_edges;
  Vec3 lo, hi;            // bounding box [m]
  double diagonal = 0;    // |hi - lo|: the length scale of relative tolerances [m]

  std::size_t size() const { return triangles.size(); }
  const Vec3& vertex(std::uint32_t t, int k) const { return vertices[triangles[t][k]]; }
};

// Calls f(s) for every triangle s other than t that shares edge k of t (one for a manifold
// edge, none for an open one, several for a non-manifold one).
template <class F>
void for_each_across_edge(const TriangleMesh& mesh, std::uint32_t t, int k, F&& f) {
  const std::uint32_t a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
  for (std::uint32_t q = mesh.vertex_start[a]; q < mesh.vertex_start[a + 1]; ++q) {
    const std::uint32_t s = mesh.vertex_triangles[q];
    if (s == t) continue;
    const auto& v = mesh.triangles[s];
    if (v[0] == b || v[1] == b || v[2] == b) f(s);
  }
}

// Computes every derived field from vertices + triangles. Throws InputError naming the facet
// (1-based) and its vertex coordinates for an index out of range or a degenerate triangle (its
// height below 1e-12 of its longest edge: no normal can be trusted), and for a non-finite
// vertex or an empty mesh.
void finalize(TriangleMesh& mesh);

// A mesh from a triangle soup (three corners per facet, file order, as in STL): corners closer
// than weld_rel times the soup's bounding-box diagonal are merged into one vertex (the first
// one met keeps its coordinates), then finalize().
TriangleMesh mesh_from_soup(std::string name, const std::vector<std::array<Vec3, 3>>& facets,
                            double weld_rel = 1e-9);

// STL, ASCII or binary (binary if the file size is 84 + 50 n for the count n at byte 80, which
// also catches binary files whose header starts with "solid"), coordinates times `scale` [m].
// The facet normals of the file are ignored: normals come from the vertex order. Throws
// InputError naming the file (and the line for ASCII) for a missing, truncated or malformed
// file, non-finite coordinates or a degenerate facet.
TriangleMesh read_stl(const std::string& path, double scale = 1.0);

// Binary STL (single precision: coordinates are rounded to float). Throws InputError if the
// file cannot be written.
void write_stl(const TriangleMesh& mesh, const std::string& path);

// Generators, outward normals unless normals_inward. Rigid walls that hold grains inside
// (drums, boxes) want normals_inward so that "outside" is where the grains are.
// Cylinder about z from z = 0 to z = length: n_along rings of n_around side quads (two
// triangles each) and, with caps, two fans about the axis centre (a drum).
TriangleMesh make_cylinder_mesh(double radius, double length, int n_around, int n_along, bool caps,
                                bool normals_inward);
TriangleMesh make_box_mesh(const Vec3& lo, const Vec3& hi, bool normals_inward);
// A vane piston (the torsional shear cell's): a solid rod of radius `radius` about z from
// z = -length to 0, and on its face `vanes` radial blades of thickness `thickness` and height
// `height` (z from 0 to height) in a regular star, the first along +x, each reaching the rod's
// rim. One closed, outward-oriented mesh: the face between two blades is a fan from their inner
// corner, the star's top a fan from the axis, the rim `around` segments (a multiple of `vanes`
// is not needed). Throws InputError naming the value for a radius, length, height or thickness
// <= 0, fewer than 2 vanes or 3 x vanes segments, or blades too thick to part at the rim.
TriangleMesh make_vane_piston_mesh(double radius, double length, int vanes, double height, double thickness,
                                   int around);
// The cross-section of that piston's star of blades [m^2]: n t x - n (t/2)^2 cot(pi/n), x =
// sqrt(radius^2 - (t/2)^2) the blade's length along its mid-line (n blades of thickness t, their
// overlaps about the axis counted once). The mesh's volume is the rod's plus this times height.
double vane_star_area(double radius, int vanes, double thickness);
// The rectangle origin + s u + t v, s, t in [0, 1], as nu x nv quads of two triangles each,
// normal along u x v. The diagonals run from (i, j) to (i+1, j+1), or alternate between the two
// diagonals in a checkerboard if alternate_diagonals.
TriangleMesh make_plane_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv,
                             bool alternate_diagonals = false);

// nullopt if the mesh is watertight and consistently oriented (every edge shared by exactly two
// triangles that run it in opposite directions); otherwise what is wrong at the first offending
// facet in file order (its edge, the problem, the fix).
std::optional<std::string> closed_mesh_problem(const TriangleMesh& mesh);

// Signed enclosed volume (1/6) sum (a - o) . ((b - a) x (c - a)) (divergence theorem; o the box
// centre, which a closed mesh's volume does not depend on). > 0 for a closed mesh with outward
// normals, < 0 for inward ones [m^3].
double enclosed_volume(const TriangleMesh& mesh);

// Static uniform grid over the mesh's bounding box; each cell lists (CSR, ascending) the
// triangles whose bounding box overlaps it (closed boxes: touching counts). Built once from a
// finalized mesh; rebuild it if the mesh's vertices change.
struct MeshIndex {
  Vec3 lo, hi;                          // mesh bounding box; lo is the low corner of cell (0, 0, 0) [m]
  double cell = 0;                      // cell edge [m]
  std::array<int, 3> n{};               // cells per axis
  std::vector<std::uint32_t> start;     // cell c = (k n1 + j) n0 + i holds items[start[c] .. start[c+1])
  std::vector<std::uint32_t> items;     // triangle indices
  std::vector<Vec3> tri_lo, tri_hi;     // triangle bounding boxes [m]
};

// cell_size <= 0: the median over triangles of their largest box extent, enlarged by 1.26 until
// the grid has at most 8 x triangles + 1024 cells (bounds memory for large, sparse meshes).
MeshIndex build_mesh_index(const TriangleMesh& mesh, double cell_size = 0);

// Per-caller (per-thread) scratch of for_each_near: a stamp per triangle marks those already
// visited by the current query, so a triangle listed in several cells is reported once without
// sorting. Grows to the largest mesh queried, then never allocates. Any number of meshes may
// share one scratch; one scratch must not be used by two threads at once.
struct MeshQueryScratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
};

// Calls f(triangle) exactly once for every triangle whose bounding box is within `radius` of
// `centre` (squared distance from centre to the box <= radius^2), in a deterministic order;
// nothing for a non-finite centre.
template <class F>
void for_each_near(const MeshIndex& index, const Vec3& centre, double radius, MeshQueryScratch& scratch, F&& f) {
  const std::size_t ntri = index.tri_lo.size();
  if (ntri == 0 || !(radius >= 0) || !isfinite(centre)) return;  // (a NaN would make the cell index UB)
  for (int a = 0; a < 3; ++a)
    if (centre[a] + radius < index.lo[a] || centre[a] - radius > index.hi[a]) return;
  if (scratch.stamp.size() < ntri) scratch.stamp.resize(ntri, 0);
  if (++scratch.epoch == 0) {  // wrapped: old stamps could collide with new epochs
    std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0u);
    scratch.epoch = 1;
  }
  const std::uint32_t epoch = scratch.epoch;
  int c0[3], c1[3];
  for (int a = 0; a < 3; ++a) {
    const double top = double(index.n[a] - 1);
    c0[a] = int(std::clamp(std::floor((centre[a] - radius - index.lo[a]) / index.cell), 0.0, top));
    c1[a] = int(std::clamp(std::floor((centre[a] + radius - index.lo[a]) / index.cell), 0.0, top));
  }
  const double r2 = radius * radius;
  for (int k = c0[2]; k <= c1[2]; ++k)
    for (int j = c0[1]; j <= c1[1]; ++j)
      for (int i = c0[0]; i <= c1[0]; ++i) {
        const std::size_t c = (std::size_t(k) * index.n[1] + j) * index.n[0] + i;
        for (std::uint32_t q = index.start[c]; q < index.start[c + 1]; ++q) {
          const std::uint32_t t = index.items[q];
          if (scratch.stamp[t] == epoch) continue;
          scratch.stamp[t] = epoch;
          double d2 = 0;
          for (int a = 0; a < 3; ++a) {
            const double lo = index.tri_lo[t][a], hi = index.tri_hi[t][a], x = centre[a];
            const double g = x < lo ? lo - x : (x > hi ? x - hi : 0.0);
            d2 += g * g;
          }
          if (d2 <= r2) f(t);
        }
      }
}

}  // namespace grainlab::shapes
