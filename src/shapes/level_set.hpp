// Level-set shape templates (LS-DEM, Kawamoto et al. 2016): a signed-distance grid in the
// body frame (phi < 0 inside, one flat buffer, x fastest), trilinear interpolation of phi and
// of its gradient, surface nodes on the zero level set, and mass properties integrated from
// the grid. A template is stored once and shared by every grain using it.
//
// Memory (54,000 unique CT avatars must fit in a few GB): phi is stored as 16-bit integers
// times a per-grid quantum (max |phi| / 32000, about spacing / 1500 for a 30^3 grid: far below
// the overlaps that matter), and each node as four floats (position and area).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace grainlab::shapes {

struct LevelSetGrid {
  Vec3 origin;                 // body-frame position of node (0, 0, 0) [m]
  double spacing = 0;          // [m]
  std::array<int, 3> n{0, 0, 0};
  std::vector<std::int16_t> phi;  // signed distance at the nodes, in units of quantum
  double quantum = 0;             // [m] per unit of phi
  // Largest |phi difference| between neighbours along an axis, per spacing (~1 for a distance
  // field): every component of the interpolant's gradient is bounded by it, so |grad phi| <=
  // sqrt(3) slope, and a point with phi = v > 0 must move v / (sqrt(3) slope) to reach phi < 0.
  double slope = 1;
  void update_slope();

  double at(std::size_t q) const { return quantum * phi[q]; }
  // Quantises signed distances [m] given at every node (size n[0] n[1] n[2]).
  void set_phi(const std::vector<double>& values);

  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n[1] + j) * n[0] + i; }
  Vec3 node(int i, int j, int k) const { return origin + spacing * Vec3{double(i), double(j), double(k)}; }
  Vec3 upper() const { return node(n[0] - 1, n[1] - 1, n[2] - 1); }
  // Trilinear phi at x and the exact gradient of that interpolant. Outside the grid the value
  // at the nearest boundary point plus the distance to it (an upper bound: never a false contact).
  double value(const Vec3& x) const;
  double value_gradient(const Vec3& x, Vec3& gradient) const;
  // The same, the gradient computed only where the value is negative (the contact test);
  // inlined, with a fast path for points inside the grid.
  inline double value_gradient_if_inside(const Vec3& x, Vec3& gradient) const;
  std::size_t bytes() const { return phi.size() * sizeof(std::int16_t); }

 private:
  template <bool kAlwaysGradient>
  double interpolate(const Vec3& x, Vec3& gradient) const;
  template <bool kAlwaysGradient>
  double interpolate_inside(double ux, double uy, double uz, Vec3& gradient) const;
};

// Inside-outside function of a shape: negative inside, positive outside, zero on the surface.
// Its magnitude need not be a distance (the grid is redistanced). Sources: shapes/sources.hpp.
using Implicit = std::function<double(const Vec3&)>;

// An implicit function with the box [lo, hi] that holds its interior, and the volume it is
// known to enclose when the function itself is only an approximation of the surface.
struct ShapeSource {
  Implicit f;
  Vec3 lo, hi;        // [m]
  double volume = 0;  // [m^3]; 0: take the volume enclosed by f
};

// Samples f on a grid covering [lo, hi] with `spacing` (plus two cells of margin) and turns
// it into a signed distance: every node is projected onto f = 0 along grad f (refined to the
// foot of the perpendicular near the surface), then sweeps offer each node its neighbours'
// surface points (a closest-point transform); the distance is to the nearest point found.
LevelSetGrid build_level_set(const Implicit& f, const Vec3& lo, const Vec3& hi, double spacing);

// Mass properties of phi < 0 per unit density, integrated over the grid with a smoothed
// Heaviside of half-width 0.5 spacing: volume, centroid, and the inertia tensor about the
// centroid (per unit density). Kawamoto et al. (2016) use 1.5 spacings; with the accurate
// distances built here the narrow width removes most of the curvature bias: shape E of
// Duriez & Galusinski at 8 cells per minimum diameter gives V within 0.06 % (1.5: 2.7 %).
struct MassProperties {
  double volume = 0;                       // [m^3]
  Vec3 centroid;                           // [m]
  std::array<double, 6> inertia{};         // xx, yy, zz, xy, yz, zx about the centroid [m^5]
  Vec3 principal;                          // principal moments [m^5], ascending
  Quat principal_frame;                    // rotation whose columns are the principal axes
};
MassProperties mass_properties(const LevelSetGrid& g);

// A surface node: body-frame position [m] and the surface area it represents [m^2].
struct SurfaceNode {
  float x, y, z, area;
  Vec3 position() const { return {x, y, z}; }
  friend bool operator==(const SurfaceNode&, const SurfaceNode&) = default;
};

// Nodes are stored grouped by direction from the centroid (a cube map, ~6 nodes a bin: a
// small patch of surface), each bin with the bounding sphere of its nodes, so that a contact
// looks only at the patches that reach the other body's box or ball. Neighbouring bins form
// groups (2 x 2 cells of the map) with spheres of their own: a two-level hierarchy.
struct NodeBin {
  Vec3 centre;          // body frame [m]
  double radius = 0;    // every node of the bin is within this distance of centre [m]
  std::uint32_t begin = 0, end = 0;
};

// A shape template: the grid re-centred on its centroid and rotated to its principal axes,
// surface nodes with the area each represents, and derived sizes.
struct LevelSetShape {
  std::string name;
  LevelSetGrid grid;
  std::vector<SurfaceNode> nodes;          // on phi = 0, body frame, grouped by bin
  std::vector<NodeBin> bins;               // derived from nodes (index_nodes)
  std::vector<NodeBin> groups;             // bins in groups of ~4 (begin, end index bins)
  double volume = 0;                       // [m^3]
  Vec3 inertia_per_density;                // principal moments / density [m^5]
  double bounding_radius = 0;              // max |node| [m]
  double equivalent_radius = 0;            // (3 V / 4 pi)^(1/3) [m]
  Vec3 box_lo, box_hi;                     // body-frame box holding the solid (derived) [m]
  double reach = 0;                        // farthest corner of that box from the centroid [m]
  // Where the template sat in its source (a CT volume, a mesh): body -> source coordinates.
  Vec3 source_centroid;                    // [m]
  Quat source_frame;
  std::size_t bytes() const;
};

// Sorts the nodes into direction bins and derives bins, bounding radius and solid box. Called
// by every constructor of a template (building, reading, scaling).
void index_nodes(LevelSetShape& s);

// The same shape scaled by `factor` about its centroid: exact (distances, areas, volume and
// inertia scale as L, L^2, L^3, L^5), for size distributions drawn from one template.
LevelSetShape scaled(const LevelSetShape& s, double factor, const std::string& name);

// Builds a template from an implicit function: grid, principal frame, nodes. `surface_nodes`
// nodes are placed along Fibonacci-sphere directions from the centroid and projected onto
// phi = 0 (the shape must be star-shaped about its centroid, as grains are); node areas from
// the directions' solid angles, r^2 / cos(angle to the normal).
LevelSetShape make_level_set_shape(const std::string& name, const Implicit& f, const Vec3& lo, const Vec3& hi,
                                   double spacing, std::size_t surface_nodes);
// With a known volume, the grid's surface is offset (phi shifted, found by secant steps) to
// enclose it, and the nodes are placed on the grid's zero level instead of f's. With
// node_spacing > 0 [m] the node count is area / node_spacing^2 instead of surface_nodes.
LevelSetShape make_level_set_shape(const std::string& name, const ShapeSource& source, double spacing,
                                   std::size_t surface_nodes, double node_spacing = 0);

// Trilinear interpolation at grid coordinates u known to lie in [0, n - 1) on every axis.
template <bool kAlwaysGradient>
inline double LevelSetGrid::interpolate_inside(double ux, double uy, double uz, Vec3& grad) const {
  const int i = int(ux), j = int(uy), k = int(uz);
  const double fx = ux - i, fy = uy - j, fz = uz - k;
  const std::size_t sy = std::size_t(n[0]), sz = std::size_t(n[0]) * n[1];
  const std::int16_t* p = phi.data() + index(i, j, k);
  const double c000 = p[0], c100 = p[1], c010 = p[sy], c110 = p[sy + 1];
  const double c001 = p[sz], c101 = p[sz + 1], c011 = p[sz + sy], c111 = p[sz + sy + 1];
  const double gx = 1 - fx, gy = 1 - fy, gz = 1 - fz;
  const double c00 = c000 * gx + c100 * fx, c10 = c010 * gx + c110 * fx;
  const double c01 = c001 * gx + c101 * fx, c11 = c011 * gx + c111 * fx;
  const double c0 = c00 * gy + c10 * fy, c1 = c01 * gy + c11 * fy;
  const double v = quantum * (c0 * gz + c1 * fz);
  if (kAlwaysGradient || v < 0) {
    const double gs = quantum / spacing;
    grad.x = ((c100 - c000) * gy * gz + (c110 - c010) * fy * gz + (c101 - c001) * gy * fz + (c111 - c011) * fy * fz) * gs;
    grad.y = ((c10 - c00) * gz + (c11 - c01) * fz) * gs;
    grad.z = (c1 - c0) * gs;
  }
  return v;
}

inline double LevelSetGrid::value_gradient_if_inside(const Vec3& x, Vec3& grad) const {
  const double inv = 1.0 / spacing;
  const double ux = (x.x - origin.x) * inv, uy = (x.y - origin.y) * inv, uz = (x.z - origin.z) * inv;
  if (ux >= 0 && uy >= 0 && uz >= 0 && ux < n[0] - 1 && uy < n[1] - 1 && uz < n[2] - 1)
    return interpolate_inside<false>(ux, uy, uz, grad);
  return interpolate<false>(x, grad);
}

}  // namespace grainlab::shapes

namespace grainlab::shapes {

// A library of templates on disk (binary, checksummed; core/binary_io.hpp): build once,
// load many times. Throws InputError naming the file for a missing or corrupt library.
void write_template_library(const std::string& path, const std::vector<LevelSetShape>& shapes);
std::vector<LevelSetShape> read_template_library(const std::string& path);
// Hash of the library contents (equal hashes: identical templates, bit for bit).
std::uint64_t template_library_hash(const std::vector<LevelSetShape>& shapes);

}  // namespace grainlab::shapes
