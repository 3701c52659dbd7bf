// Triangle meshes and sphere-mesh contacts: STL input and output with its errors, welding,
// closedness and volume; closest points against brute force; one exact contact on a flat
// triangulated plane wherever the foot point falls; convex and concave box edges and corners;
// the inside of a fine drum against the analytic cylinder; the grid index against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "narrowphase/sphere_mesh.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab {
namespace {

using narrowphase::kFeatureEdge;
using narrowphase::kFeatureFace;
using narrowphase::kFeatureVertex;
using narrowphase::MeshContact;
using narrowphase::SphereMeshScratch;
using shapes::TriangleMesh;

const std::string kTmp = ::testing::TempDir();
constexpr double kPi = std::numbers::pi;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

// The InputError message of f(), or "" if it did not throw one.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

std::string ascii_stl(const TriangleMesh& m) {
  std::string s = "solid test mesh\n";
  char buf[200];
  for (std::uint32_t t = 0; t < m.size(); ++t) {
    std::snprintf(buf, sizeof buf, "  facet normal %.17g %.17g %.17g\n    outer loop\n", m.normals[t].x,
                  m.normals[t].y, m.normals[t].z);
    s += buf;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.vertex(t, k);
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
      s += buf;
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid test mesh\n";
}

void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::uint32_t t = 0; t < a.size(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.vertex(t, k), b.vertex(t, k)) << "triangle " << t << " corner " << k;
}

TriangleMesh unit_box() { return shapes::make_box_mesh({0, 0, 0}, {1, 2, 0.5}, false); }

TEST(TriangleMesh, AsciiStlWeldsCubeAndScales) {
  const TriangleMesh box = unit_box();
  const std::string path = kTmp + "grainlab_box_ascii.stl";
  write_text(path, ascii_stl(box));
  const TriangleMesh m = shapes::read_stl(path);
  EXPECT_EQ(m.vertices.size(), 8u);  // 36 corners in the file
  EXPECT_EQ(m.size(), 12u);
  EXPECT_EQ(m.name, path);
  expect_same_geometry(m, box);
  EXPECT_FALSE(shapes::closed_mesh_problem(m).has_value());
  EXPECT_DOUBLE_EQ(shapes::enclosed_volume(m), 1.0);
  const TriangleMesh mm = shapes::read_stl(path, 1e-3);
  EXPECT_NEAR(shapes::enclosed_volume(mm), 1e-9, 1e-22);
  EXPECT_DOUBLE_EQ(mm.hi.y, 2e-3);
  // Upper-case keywords, several solids, '+' signs.
  write_text(path, "SOLID a\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX +1 0 0\nVERTEX 0 1e0 0\n"
                   "ENDLOOP\nENDFACET\nENDSOLID a\nsolid b\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\n"
                   "vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  const TriangleMesh two = shapes::read_stl(path);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_EQ(two.vertices.size(), 4u);
  EXPECT_EQ(two.neighbours[0][1], 1u);  // edge (1,0,0)-(0,1,0)
}

TEST(TriangleMesh, BinaryStlRoundTrip) {
  const TriangleMesh box = unit_box();
  const std::string path = kTmp + "grainlab_box_binary.stl";
  shapes::write_stl(box, path);
  EXPECT_EQ(read_bytes(path).size(), 84u + 50u * 12u);
  EXPECT_NE(read_bytes(path).substr(0, 5), "solid");
  const TriangleMesh m = shapes::read_stl(path);
  EXPECT_EQ(m.vertices.size(), 8u);
  expect_same_geometry(m, box);
  for (std::uint32_t t = 0; t < m.size(); ++t) EXPECT_EQ(m.normals[t], box.normals[t]);
  // A drum: float coordinates, so compare to float precision; the welded topology survives.
  const TriangleMesh drum = shapes::make_cylinder_mesh(0.25, 0.4, 48, 3, true, true);
  shapes::write_stl(drum, path);
  const TriangleMesh d = shapes::read_stl(path);
  EXPECT_EQ(d.vertices.size(), drum.vertices.size());
  EXPECT_EQ(d.size(), drum.size());
  for (std::uint32_t t = 0; t < d.size(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_LT(norm(d.vertex(t, k) - drum.vertex(t, k)), 1e-7);
  EXPECT_FALSE(shapes::closed_mesh_problem(d).has_value());
}

TEST(TriangleMesh, BinaryStlWhoseHeaderStartsWithSolid) {
  const TriangleMesh box = unit_box();
  const std::string path = kTmp + "grainlab_box_solid_header.stl";
  shapes::write_stl(box, path);
  std::string bytes = read_bytes(path);
  const char header[] = "solid exported by a CAD program that writes binary files";
  std::memcpy(bytes.data(), header, sizeof header - 1);
  write_bytes(path, bytes);
  const TriangleMesh m = shapes::read_stl(path);
  expect_same_geometry(m, box);
  // Truncated, such a file is still recognised as binary (it holds non-text bytes).
  write_bytes(path, bytes.substr(0, bytes.size() - 7));
  const std::string e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, "truncated or corrupt binary STL");
}

TEST(TriangleMesh, TruncatedBinaryNamesFileAndCounts) {
  const std::string path = kTmp + "grainlab_truncated.stl";
  shapes::write_stl(unit_box(), path);
  write_bytes(path, read_bytes(path).substr(0, 84 + 50 * 11 + 20));
  const std::string e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path);
  EXPECT_HAS(e, "announces 12 facets");
  EXPECT_HAS(e, "= 684 bytes");
  EXPECT_HAS(e, "has 654 bytes (11 whole facets)");
  write_bytes(path, std::string(40, '\x01'));
  EXPECT_HAS(error_of([&] { shapes::read_stl(path); }), "shorter than a binary STL header");
}

TEST(TriangleMesh, AsciiErrorsNameTheLine) {
  const std::string path = kTmp + "grainlab_bad_ascii.stl";
  const std::string head = "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n";
  write_text(path, head + "  vertx 1 0 0\n");
  std::string e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ":5:");
  EXPECT_HAS(e, "expected 'vertex' (vertex 2 of facet 1), found 'vertx'");
  write_text(path, head + "  vertex 1 abc 0\n");
  e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ":5:");
  EXPECT_HAS(e, "expected a number (y of vertex 2 of facet 1), found 'abc'");
  write_text(path, head + "  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n endloop\n");
  e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ":7:");
  EXPECT_HAS(e, "expected 'endloop' after three vertices");
  write_text(path, head + "  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n");
  EXPECT_HAS(error_of([&] { shapes::read_stl(path); }), "ends without 'endsolid' after 1 facets");
}

TEST(TriangleMesh, NonFiniteCoordinatesAreErrors) {
  const std::string path = kTmp + "grainlab_nan.stl";
  write_text(path, "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 nan 0\n"
                   "  vertex 0 1 0\n endloop\nendfacet\nendsolid\n");
  std::string e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ":5:");
  EXPECT_HAS(e, "vertex 2 of facet 1 has a non-finite coordinate");
  // Binary: a NaN in facet 3, corner 2.
  shapes::write_stl(unit_box(), path);
  std::string bytes = read_bytes(path);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 84 + 50 * 2 + 12 + 12 * 1 + 4, &nan, 4);
  write_bytes(path, bytes);
  e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ": facet 3: vertex 2");
  EXPECT_HAS(e, "not finite");
}

TEST(TriangleMesh, MissingFileAndBadScale) {
  const std::string path = kTmp + "grainlab_no_such_mesh.stl";
  std::remove(path.c_str());
  const std::string e = error_of([&] { shapes::read_stl(path); });
  EXPECT_HAS(e, path + ": cannot open the STL file");
  EXPECT_HAS(error_of([&] { shapes::read_stl(path, -1.0); }), "length scale");
}

TEST(TriangleMesh, DegenerateFacetNamesFacetAndCorners) {
  std::vector<std::array<Vec3, 3>> soup = {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}},
                                           {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{2, 0, 0}}};
  const std::string e = error_of([&] { shapes::mesh_from_soup("walls.stl", soup); });
  EXPECT_HAS(e, "walls.stl: facet 2 is degenerate");
  EXPECT_HAS(e, "(0, 0, 0), (1, 0, 0), (2, 0, 0)");
  // Two corners welded into one make a facet degenerate too.
  soup[1] = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1e-14, 0, 0}};
  EXPECT_HAS(error_of([&] { shapes::mesh_from_soup("w", soup); }), "facet 2 is degenerate");
}

TEST(TriangleMesh, WeldsWithinTinyRelativeTolerance) {
  auto two = [](double eps) {
    return std::vector<std::array<Vec3, 3>>{{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}},
                                            {Vec3{1 + eps, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1 - eps, 0}}};
  };
  const TriangleMesh welded = shapes::mesh_from_soup("a", two(1e-12));
  EXPECT_EQ(welded.vertices.size(), 4u);
  EXPECT_EQ(welded.vertices[1], (Vec3{1, 0, 0}));  // the first corner met keeps its coordinates
  EXPECT_EQ(welded.neighbours[0][1], 1u);
  EXPECT_EQ(shapes::mesh_from_soup("b", two(1e-6)).vertices.size(), 6u);
  EXPECT_EQ(shapes::mesh_from_soup("c", two(1e-12), 0.0).vertices.size(), 6u);  // exact only
}

TEST(TriangleMesh, AdjacencyAndNonManifoldEdges) {
  const TriangleMesh box = unit_box();
  EXPECT_EQ(box.vertex_start.back(), 36u);
  for (std::uint32_t t = 0; t < box.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t s = box.neighbours[t][k];
      ASSERT_NE(s, TriangleMesh::kNone);
      const auto& v = box.triangles[s];
      const std::uint32_t a = box.triangles[t][k], b = box.triangles[t][(k + 1) % 3];
      EXPECT_TRUE(std::count(v.begin(), v.end(), a) == 1 && std::count(v.begin(), v.end(), b) == 1);
    }
  // across: unit, perpendicular to the edge, in the neighbour's plane, towards its third vertex.
  for (std::uint32_t t = 0; t < box.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3 m = box.across[t][k], e = box.vertex(t, (k + 1) % 3) - box.vertex(t, k);
      const std::uint32_t s = box.neighbours[t][k];
      EXPECT_NEAR(norm(m), 1.0, 1e-15);
      EXPECT_NEAR(dot(m, e), 0.0, 1e-15);
      EXPECT_NEAR(dot(m, box.normals[s]), 0.0, 1e-15);
      double into = 0;
      for (int j = 0; j < 3; ++j) into = std::max(into, dot(m, box.vertex(s, j) - box.vertex(t, k)));
      EXPECT_GT(into, 0.1);
    }
  // Each box corner has 3 box edges and, from the split quads, 0 to 3 face diagonals.
  std::size_t edges = 0;
  for (std::uint32_t v = 0; v < 8; ++v) {
    const std::uint32_t deg = box.vertex_edge_start[v + 1] - box.vertex_edge_start[v];
    EXPECT_GE(deg, 3u);
    EXPECT_LE(deg, 6u);
    edges += deg;
  }
  EXPECT_EQ(edges, 2u * 18u);  // 12 box edges + 6 diagonals, each seen from both ends
  for (std::uint32_t v = 0; v < 8; ++v) {
    for (std::uint32_t q = box.vertex_start[v]; q < box.vertex_start[v + 1]; ++q) {
      const auto& tri = box.triangles[box.vertex_triangles[q]];
      EXPECT_TRUE(tri[0] == v || tri[1] == v || tri[2] == v);
      if (q > box.vertex_start[v]) {
        EXPECT_LT(box.vertex_triangles[q - 1], box.vertex_triangles[q]);
      }
    }
  }
  // Outward normals of the generator.
  for (std::uint32_t t = 0; t < box.size(); ++t) {
    const Vec3 c = (box.vertex(t, 0) + box.vertex(t, 1) + box.vertex(t, 2)) / 3.0;
    EXPECT_GT(dot(box.normals[t], c - Vec3{0.5, 1, 0.25}), 0);
  }
  // A fin on the box's edge (0,0,0)-(0,0,0.5) (vertices 0 and 4): three triangles share it.
  TriangleMesh fin = box;
  fin.vertices.push_back({-1, -1, 0.25});
  fin.triangles.push_back({0, 4, 8});
  shapes::finalize(fin);
  EXPECT_EQ(fin.nonmanifold_edges, 1u);
  EXPECT_EQ(fin.neighbours[12][0], TriangleMesh::kNone);
  EXPECT_TRUE(fin.nonmanifold[12] & 1u);
  EXPECT_EQ(fin.neighbours[12][1], TriangleMesh::kNone);  // open edges of the fin
  EXPECT_FALSE(fin.nonmanifold[12] & 2u);
  const std::string p = shapes::closed_mesh_problem(fin).value_or("");
  EXPECT_HAS(p, "shared by 3 facets (non-manifold");
}

TEST(TriangleMesh, ClosedMeshProblems) {
  const TriangleMesh box = unit_box();
  EXPECT_FALSE(shapes::closed_mesh_problem(box).has_value());
  EXPECT_FALSE(shapes::closed_mesh_problem(shapes::make_box_mesh({0, 0, 0}, {1, 1, 1}, true)).has_value());
  for (std::uint32_t removed = 0; removed < box.size(); ++removed) {
    TriangleMesh m = box;
    m.name = "holed.stl";
    m.triangles.erase(m.triangles.begin() + removed);
    shapes::finalize(m);
    // The first facet in file order next to the hole, renumbered after the removal.
    std::uint32_t first = TriangleMesh::kNone;
    for (std::uint32_t s : box.neighbours[removed]) first = std::min(first, s > removed ? s - 1 : s);
    const std::string p = shapes::closed_mesh_problem(m).value_or("");
    EXPECT_HAS(p, "holed.stl: the mesh is not closed: facet " + std::to_string(first + 1) + " has an open edge");
    EXPECT_HAS(p, "Close Holes");
  }
  for (std::uint32_t flipped = 0; flipped < box.size(); ++flipped) {
    TriangleMesh m = box;
    std::swap(m.triangles[flipped][1], m.triangles[flipped][2]);
    shapes::finalize(m);
    const std::string p = shapes::closed_mesh_problem(m).value_or("");
    EXPECT_HAS(p, "inconsistently oriented");
    const std::string f = "facet " + std::to_string(flipped + 1);
    EXPECT_TRUE(p.find(f + " and facet") != std::string::npos || p.find("and " + f + " run") != std::string::npos)
        << p;
    EXPECT_HAS(p, "reverse the vertex order");
  }
  EXPECT_FALSE(shapes::closed_mesh_problem(shapes::make_cylinder_mesh(0.1, 0.3, 240, 5, true, true)).has_value());
  EXPECT_FALSE(shapes::closed_mesh_problem(shapes::make_cylinder_mesh(0.1, 0.3, 7, 1, true, false)).has_value());
  EXPECT_HAS(shapes::closed_mesh_problem(shapes::make_cylinder_mesh(0.1, 0.3, 12, 2, false, true)).value_or(""),
             "open edge");
  EXPECT_HAS(shapes::closed_mesh_problem(shapes::make_plane_mesh({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2)).value_or(""),
             "open edge");
}

TEST(TriangleMesh, EnclosedVolume) {
  EXPECT_NEAR(shapes::enclosed_volume(unit_box()), 1.0, 1e-15);
  EXPECT_NEAR(shapes::enclosed_volume(shapes::make_box_mesh({-1, 2, 3}, {0.5, 2.5, 3.1}, true)), -1.5 * 0.5 * 0.1,
              1e-15);
  const double r = 0.3, l = 0.7;
  for (int n : {3, 7, 240, 1000}) {
    const double polygon = 0.5 * n * r * r * std::sin(2 * kPi / n) * l;  // n isosceles triangles
    const double v = shapes::enclosed_volume(shapes::make_cylinder_mesh(r, l, n, 3, true, false));
    EXPECT_NEAR(v / polygon, 1.0, 2e-15) << n;
    EXPECT_NEAR(shapes::enclosed_volume(shapes::make_cylinder_mesh(r, l, n, 1, true, true)) / polygon, -1.0, 2e-15);
  }
}

TEST(TriangleMesh, VanePistonIsAClosedRodWithAStarOfBlades) {
  // The micro-shear-tester's lower piston: rim 0.79 mm, six blades 50 um thick, 0.1 mm high.
  const double r = 0.79e-3, l = 0.5e-3, h = 0.1e-3, t = 50e-6;
  const shapes::TriangleMesh m = shapes::make_vane_piston_mesh(r, l, 6, h, t, 240);
  EXPECT_FALSE(shapes::closed_mesh_problem(m).has_value());
  // Volume: the rod (its rim polygon) plus the star of blades, n t x - n (t/2)^2 cot(pi/n)
  // (vane_star_area; the blades are ~2 % of the volume, so this tests it to ~1 %).
  const double star = shapes::vane_star_area(r, 6, t);
  EXPECT_NEAR(shapes::enclosed_volume(m) / (kPi * r * r * l + star * h), 1.0, 2e-4);  // (a 240-gon rim)
  for (const Vec3& v : m.vertices) {
    EXPECT_LE(std::hypot(v.x, v.y), r * (1 + 1e-12));
    EXPECT_TRUE(v.z >= -l && v.z <= h);
  }
  EXPECT_NEAR(m.hi.z, h, 1e-18);
  EXPECT_NEAR(m.lo.z, -l, 1e-18);
  // Bad shapes name the value.
  EXPECT_HAS(error_of([&] { shapes::make_vane_piston_mesh(r, l, 1, h, t, 240); }), "at least 2 vanes");
  EXPECT_HAS(error_of([&] { shapes::make_vane_piston_mesh(r, l, 6, h, 0.9e-3, 240); }), "thinner or fewer");
  EXPECT_HAS(error_of([&] { shapes::make_vane_piston_mesh(r, -l, 6, h, t, 240); }), "length must be positive");
  EXPECT_HAS(error_of([&] { shapes::make_vane_piston_mesh(r, l, 6, h, t, 12); }), "3 segments per vane");
}

// Independent reference: projection onto the plane if inside, else the nearest of the three
// edges as clamped segments. Returns the feature or 255 when the point is too close to a
// region boundary for the feature to be well defined.
narrowphase::TrianglePoint reference_closest(const Vec3& p, const std::array<Vec3, 3>& v) {
  const Vec3 n = normalized(cross(v[1] - v[0], v[2] - v[0]));
  const Vec3 q = p - dot(p - v[0], n) * n;
  double bary[3];
  const double area = dot(cross(v[1] - v[0], v[2] - v[0]), n);
  for (int k = 0; k < 3; ++k) bary[k] = dot(cross(v[(k + 1) % 3] - q, v[(k + 2) % 3] - q), n) / area;
  if (bary[0] > 1e-9 && bary[1] > 1e-9 && bary[2] > 1e-9) return {q, norm2(p - q), kFeatureFace};
  narrowphase::TrianglePoint best{{}, 1e300, 255};
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = v[k], e = v[(k + 1) % 3] - v[k];
    const double s = std::clamp(dot(p - a, e) / norm2(e), 0.0, 1.0);
    const Vec3 x = a + s * e;
    if (norm2(p - x) < best.dist2) {
      std::uint8_t f = s <= 0 ? std::uint8_t(kFeatureVertex + k)
                              : (s >= 1 ? std::uint8_t(kFeatureVertex + (k + 1) % 3) : std::uint8_t(kFeatureEdge + k));
      if ((s > 0 && s < 1e-9) || (s < 1 && s > 1 - 1e-9) || std::min({bary[0], bary[1], bary[2]}) > -1e-9) f = 255;
      best = {x, norm2(p - x), f};
    }
  }
  return best;
}

TEST(SphereMesh, ClosestPointOnTriangleAgainstBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0, 1), wide(-1.5, 2.5);
  std::normal_distribution<double> offset(0, 0.4);
  int checked_features[7] = {};
  for (int trial = 0; trial < 400; ++trial) {
    const std::array<Vec3, 3> v = {Vec3{u01(rng), u01(rng), u01(rng)}, Vec3{u01(rng), u01(rng), u01(rng)},
                                   Vec3{u01(rng), u01(rng), u01(rng)}};
    // Half anywhere, half near the triangle (the face region is a thin prism).
    Vec3 p{wide(rng), wide(rng), wide(rng)};
    if (trial % 2) {
      const double s = u01(rng), t = u01(rng) * (1 - s);
      p = v[0] + s * (v[1] - v[0]) + t * (v[2] - v[0]) + Vec3{offset(rng), offset(rng), offset(rng)};
    }
    const auto cp = narrowphase::closest_point_on_triangle(p, v[0], v[1], v[2]);
    const auto ref = reference_closest(p, v);
    EXPECT_NEAR(std::sqrt(cp.dist2), std::sqrt(ref.dist2), 1e-12);
    EXPECT_LT(norm(cp.point - ref.point), 1e-9);
    EXPECT_NEAR(cp.dist2, norm2(p - cp.point), 1e-12);
    if (ref.feature != 255) {
      EXPECT_EQ(int(cp.feature), int(ref.feature)) << "trial " << trial;
      ++checked_features[ref.feature];
    }
    // Dense sampling: nothing in the triangle is closer, and the sampled minimum is close.
    constexpr int kN = 48;
    double sampled = 1e300;
    for (int i = 0; i <= kN; ++i)
      for (int j = 0; i + j <= kN; ++j) {
        const Vec3 x = v[0] + (double(i) / kN) * (v[1] - v[0]) + (double(j) / kN) * (v[2] - v[0]);
        sampled = std::min(sampled, norm(p - x));
      }
    const double longest = std::max({norm(v[1] - v[0]), norm(v[2] - v[0]), norm(v[2] - v[1])});
    EXPECT_LE(std::sqrt(cp.dist2), sampled + 1e-14);
    EXPECT_LE(sampled - std::sqrt(cp.dist2), 2.0 * longest / kN);
  }
  for (int f = 0; f < 7; ++f) EXPECT_GT(checked_features[f], 3) << "feature " << f << " barely sampled";
}

struct PlaneCase {
  TriangleMesh mesh;
  shapes::MeshIndex index;
  Vec3 origin, u, v, n;
};

PlaneCase plane_case(const Vec3& origin, const Vec3& u, const Vec3& v, bool alternate) {
  PlaneCase c{shapes::make_plane_mesh(origin, u, v, 20, 20, alternate), {}, origin, u, v, normalized(cross(u, v))};
  c.index = shapes::build_mesh_index(c.mesh);
  return c;
}

// One contact equal to the analytic plane's: distance, normal, foot point.
void expect_plane_contact(const PlaneCase& pc, const Vec3& centre, double radius, SphereMeshScratch& scratch,
                          const char* what) {
  MeshContact out[8];
  const int n = narrowphase::sphere_mesh_contacts(pc.mesh, pc.index, centre, radius, std::cos(20 * kPi / 180),
                                                  scratch, out, 8);
  const double h = dot(centre - pc.origin, pc.n);
  ASSERT_EQ(n, 1) << what << " at (" << centre.x << ", " << centre.y << ", " << centre.z << ")";
  EXPECT_LE(std::fabs(out[0].distance - std::fabs(h)), 1e-12 * std::fabs(h)) << what;
  EXPECT_LE(norm(out[0].normal - (h > 0 ? pc.n : -pc.n)), 1e-12) << what;
  EXPECT_LE(norm(out[0].point - (centre - h * pc.n)), 1e-12 * radius) << what;
}

void plane_sweep(const PlaneCase& pc) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> st(0.2, 0.8), height(0.001, 0.119), sign(-1, 1);
  const double radius = 0.12;  // the quads are 0.05 wide: the sphere reaches ~40 triangles
  SphereMeshScratch scratch;
  for (int i = 0; i < 3000; ++i) {
    const double z = height(rng) * (sign(rng) < 0 ? -1 : 1);
    expect_plane_contact(pc, pc.origin + st(rng) * pc.u + st(rng) * pc.v + z * pc.n, radius, scratch, "random");
  }
  // Exactly above vertices, edge midpoints and third points (all edges, diagonals included).
  for (std::uint32_t t = 0; t < pc.mesh.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = pc.mesh.vertex(t, k), b = pc.mesh.vertex(t, (k + 1) % 3);
      const Vec3 rel = a - pc.origin;
      const double s = dot(rel, pc.u) / norm2(pc.u), q = dot(rel, pc.v) / norm2(pc.v);
      if (s < 0.2 || s > 0.8 || q < 0.2 || q > 0.8) continue;
      for (double z : {0.05, -0.003})
        for (const Vec3& foot : {a, 0.5 * (a + b), a + (1.0 / 3.0) * (b - a)})
          expect_plane_contact(pc, foot + z * pc.n, radius, scratch, "on a feature");
    }
}

TEST(SphereMesh, FlatPlaneGivesOneExactContact) {
  plane_sweep(plane_case({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0}, false));
  plane_sweep(plane_case({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0}, true));
}

TEST(SphereMesh, TiltedPlaneGivesOneExactContact) {
  // A rectangle of 1 x 1.2 rotated by 30 deg about (1, 2, 2) and moved off the origin.
  const Vec3 axis = normalized(Vec3{1, 2, 2});
  auto rot = [&](const Vec3& x) {
    const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
    return c * x + s * cross(axis, x) + (1 - c) * dot(axis, x) * axis;
  };
  plane_sweep(plane_case({0.3, -0.7, 0.45}, rot({1, 0, 0}), rot({0, 1.2, 0}), false));
  plane_sweep(plane_case({0.3, -0.7, 0.45}, rot({1, 0, 0}), rot({0, 1.2, 0}), true));
}

double box_distance(const Vec3& c, const Vec3& lo, const Vec3& hi, Vec3& foot) {
  for (int a = 0; a < 3; ++a) foot[a] = std::clamp(c[a], lo[a], hi[a]);
  return norm(c - foot);
}

TEST(SphereMesh, ConvexBoxEdgesAndCornersGiveOneContact) {
  const Vec3 lo{0, 0, 0}, hi{1, 1, 1};
  const TriangleMesh box = shapes::make_box_mesh(lo, hi, false);
  const shapes::MeshIndex index = shapes::build_mesh_index(box);
  SphereMeshScratch scratch;
  MeshContact out[8];
  const double radius = 0.1, cos_merge = std::cos(20 * kPi / 180);
  // Edge (x = 1, z = 1) and corner (1, 1, 1).
  int n = narrowphase::sphere_mesh_contacts(box, index, {1.03, 0.37, 1.05}, radius, cos_merge, scratch, out, 8);
  ASSERT_EQ(n, 1);
  EXPECT_LT(norm(out[0].point - Vec3{1, 0.37, 1}), 1e-15);
  EXPECT_LT(norm(out[0].normal - normalized(Vec3{0.03, 0, 0.05})), 1e-15);
  EXPECT_NEAR(out[0].distance, std::sqrt(0.03 * 0.03 + 0.05 * 0.05), 1e-15);
  EXPECT_GE(out[0].feature, kFeatureEdge);
  EXPECT_LT(out[0].feature, kFeatureVertex);
  n = narrowphase::sphere_mesh_contacts(box, index, {1.02, 1.03, 1.04}, radius, cos_merge, scratch, out, 8);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(out[0].point, (Vec3{1, 1, 1}));
  EXPECT_GE(out[0].feature, kFeatureVertex);
  EXPECT_LT(norm(out[0].normal - normalized(Vec3{0.02, 0.03, 0.04})), 1e-15);
  // Anywhere outside within reach: one contact at the analytic closest point of the box, so the
  // contact moves continuously from face to edge to corner.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(-0.1, 1.1);
  int tested = 0;
  for (int i = 0; i < 6000; ++i) {
    const Vec3 c{x(rng), x(rng), x(rng)};
    Vec3 foot;
    const double d = box_distance(c, lo, hi, foot);
    if (!(d > 1e-4 && d < radius)) continue;
    ++tested;
    n = narrowphase::sphere_mesh_contacts(box, index, c, radius, cos_merge, scratch, out, 8);
    ASSERT_EQ(n, 1) << c.x << " " << c.y << " " << c.z;
    EXPECT_NEAR(out[0].distance, d, 1e-14);
    EXPECT_LT(norm(out[0].point - foot), 1e-14);
    EXPECT_LT(norm(out[0].normal - (c - foot) / d), 1e-12);
  }
  EXPECT_GT(tested, 2000);
  // The sweep of the header: around the edge (x = 1, z = 1) from the top face to the side face.
  for (int i = 0; i <= 170; ++i) {
    const double phi = (i - 40) * kPi / 180;
    const Vec3 c = Vec3{1, 0.37, 1} + 0.05 * Vec3{std::sin(phi), 0, std::cos(phi)};
    Vec3 foot;
    const double d = box_distance(c, lo, hi, foot);
    ASSERT_EQ(narrowphase::sphere_mesh_contacts(box, index, c, radius, cos_merge, scratch, out, 8), 1) << i;
    EXPECT_NEAR(out[0].distance, d, 1e-15);
    EXPECT_LT(norm(out[0].point - foot), 1e-15);
  }
}

TEST(SphereMesh, ConcaveBoxCornerGivesOneContactPerFace) {
  const TriangleMesh box = shapes::make_box_mesh({0, 0, 0}, {1, 1, 1}, true);
  const shapes::MeshIndex index = shapes::build_mesh_index(box);
  SphereMeshScratch scratch;
  MeshContact out[8];
  const double radius = 0.2, cos_merge = std::cos(20 * kPi / 180);
  int n = narrowphase::sphere_mesh_contacts(box, index, {0.5, 0.5, 0.15}, radius, cos_merge, scratch, out, 8);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(out[0].normal, (Vec3{0, 0, 1}));
  EXPECT_DOUBLE_EQ(out[0].distance, 0.15);
  // Two faces of the edge x = 0, y = 0.
  n = narrowphase::sphere_mesh_contacts(box, index, {0.12, 0.15, 0.5}, radius, cos_merge, scratch, out, 8);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(out[0].normal, (Vec3{1, 0, 0}));
  EXPECT_DOUBLE_EQ(out[0].distance, 0.12);
  EXPECT_EQ(out[0].point, (Vec3{0, 0.15, 0.5}));
  EXPECT_EQ(out[1].normal, (Vec3{0, 1, 0}));
  EXPECT_DOUBLE_EQ(out[1].distance, 0.15);
  // Three faces of the corner, by increasing distance; max_out keeps the deepest.
  const Vec3 c{0.18, 0.12, 0.15};
  n = narrowphase::sphere_mesh_contacts(box, index, c, radius, cos_merge, scratch, out, 8);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(out[0].normal, (Vec3{0, 1, 0}));
  EXPECT_EQ(out[1].normal, (Vec3{0, 0, 1}));
  EXPECT_EQ(out[2].normal, (Vec3{1, 0, 0}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i].feature, kFeatureFace);
  EXPECT_EQ(narrowphase::sphere_mesh_contacts(box, index, c, radius, cos_merge, scratch, out, 2), 2);
  EXPECT_DOUBLE_EQ(out[1].distance, 0.15);
  // Only contacts closer than reach count.
  EXPECT_EQ(narrowphase::sphere_mesh_contacts(box, index, c, 0.16, cos_merge, scratch, out, 8), 2);
  EXPECT_EQ(narrowphase::sphere_mesh_contacts(box, index, c, 0.12, cos_merge, scratch, out, 8), 0);
}

// Three fins sharing the edge along z (a non-manifold edge): near the edge in the 120 degree
// sector between two fins, the sphere touches both fins' faces; the shared edge seen from the
// third fin is not a local minimum (moving into either other fin gets closer).
TEST(SphereMesh, NonManifoldEdgeOfThreeFins) {
  TriangleMesh fins;
  fins.vertices = {{0, 0, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i) {
    const double th = 2 * kPi * i / 3;
    const std::uint32_t p = std::uint32_t(fins.vertices.size());
    fins.vertices.push_back({std::cos(th), std::sin(th), 0});
    fins.vertices.push_back({std::cos(th), std::sin(th), 1});
    fins.triangles.push_back({0, p, p + 1});
    fins.triangles.push_back({0, p + 1, 1});
  }
  shapes::finalize(fins);
  EXPECT_EQ(fins.nonmanifold_edges, 1u);
  const shapes::MeshIndex index = shapes::build_mesh_index(fins);
  SphereMeshScratch scratch;
  MeshContact out[8];
  const double rho = 0.05, cos_merge = std::cos(20 * kPi / 180);
  for (int sector = 0; sector < 3; ++sector) {
    const double a = kPi / 3 + 2 * kPi * sector / 3;
    const Vec3 c{rho * std::cos(a), rho * std::sin(a), 0.5};
    ASSERT_EQ(narrowphase::sphere_mesh_contacts(fins, index, c, 0.1, cos_merge, scratch, out, 8), 2) << sector;
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(out[k].distance, rho * std::sin(kPi / 3), 1e-15);
      EXPECT_EQ(out[k].feature, kFeatureFace);
    }
    EXPECT_NEAR(dot(out[0].normal, out[1].normal), std::cos(kPi / 3), 1e-14);
  }
}

TEST(SphereMesh, FineDrumInteriorMatchesCylinder) {
  const double R = 1.0, L = 2.0;
  const int n_around = 240;
  const TriangleMesh drum = shapes::make_cylinder_mesh(R, L, n_around, 4, true, true);
  const shapes::MeshIndex index = shapes::build_mesh_index(drum);
  SphereMeshScratch scratch;
  MeshContact out[8];
  const double radius = 0.05;  // facets are 0.026 wide: the sphere spans several
  const double sagitta = R * (1 - std::cos(kPi / n_around)), half_dihedral = kPi / n_around;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> th(0, 2 * kPi), gap(0.002, 0.049), z(0.2, 1.8);
  for (int i = 0; i < 3000; ++i) {
    const double a = th(rng), rho = R - gap(rng);
    const Vec3 c{rho * std::cos(a), rho * std::sin(a), z(rng)};
    const int n = narrowphase::sphere_mesh_contacts(drum, index, c, radius, std::cos(10 * kPi / 180), scratch, out, 8);
    ASSERT_EQ(n, 1) << "angle " << a << " radius " << rho;
    EXPECT_LE(std::fabs(out[0].distance - (R - rho)), sagitta + 1e-12);
    const Vec3 inward{-std::cos(a), -std::sin(a), 0};
    EXPECT_GE(dot(out[0].normal, inward), std::cos(half_dihedral) - 1e-12);
    // With a skin, the contacts closer than the radius are the same.
    MeshContact wide[8];
    const int m = narrowphase::sphere_mesh_contacts(drum, index, c, radius + 0.03, std::cos(10 * kPi / 180), scratch,
                                                    wide, 8);
    ASSERT_GE(m, 1);
    EXPECT_EQ(wide[0].triangle, out[0].triangle);
    EXPECT_EQ(wide[0].distance, out[0].distance);
    EXPECT_TRUE(m == 1 || wide[1].distance >= radius);
  }
  // Over a seam (the valley between two facets) the two facets are equally deep: one contact if
  // the merge angle exceeds the dihedral 1.5 deg, two if it does not.
  const double a = 2 * kPi * 17 / n_around, rho = R - 0.02;
  const Vec3 c{rho * std::cos(a), rho * std::sin(a), 0.9};
  EXPECT_EQ(narrowphase::sphere_mesh_contacts(drum, index, c, radius, std::cos(10 * kPi / 180), scratch, out, 8), 1);
  ASSERT_EQ(narrowphase::sphere_mesh_contacts(drum, index, c, radius, std::cos(1 * kPi / 180), scratch, out, 8), 2);
  EXPECT_NEAR(out[0].distance, out[1].distance, 1e-14);
  EXPECT_NEAR(std::acos(std::min(1.0, dot(out[0].normal, out[1].normal))), 2 * kPi / n_around, 1e-9);
  // A coarse drum (12 facets, 30 deg dihedral) with the same merge angle: two contacts in a
  // valley, like two flat walls.
  const TriangleMesh coarse = shapes::make_cylinder_mesh(R, L, 12, 1, true, true);
  const shapes::MeshIndex coarse_index = shapes::build_mesh_index(coarse);
  const Vec3 valley{(R - 0.02) * std::cos(kPi / 6), (R - 0.02) * std::sin(kPi / 6), 1.0};
  EXPECT_EQ(narrowphase::sphere_mesh_contacts(coarse, coarse_index, valley, 0.1, std::cos(20 * kPi / 180), scratch,
                                              out, 8),
            2);
  // Near the bottom cap: the wall and the cap.
  const Vec3 corner{(R - 0.03) * std::cos(0.3), (R - 0.03) * std::sin(0.3), 0.04};
  ASSERT_EQ(narrowphase::sphere_mesh_contacts(drum, index, corner, radius, std::cos(10 * kPi / 180), scratch, out, 8),
            2);
  EXPECT_NEAR(out[0].distance, 0.03, R * (1 - std::cos(kPi / n_around)) + 1e-12);
  EXPECT_EQ(out[1].normal, (Vec3{0, 0, 1}));
  EXPECT_DOUBLE_EQ(out[1].distance, 0.04);
}

// Every triangle whose box is within r of c, once, against brute force.
TEST(TriangleMesh, MeshIndexMatchesBruteForce) {
  const TriangleMesh meshes[] = {shapes::make_cylinder_mesh(0.5, 1.5, 60, 7, true, true),
                                 shapes::make_plane_mesh({0, 0, 0}, {1, 0.2, 0}, {0, 1, 0.3}, 13, 9, true)};
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u01(0, 1), rad(0, 0.3);
  for (const TriangleMesh& m : meshes)
    for (double cell : {0.0, 0.05, 10.0}) {
      const shapes::MeshIndex index = shapes::build_mesh_index(m, cell);
      shapes::MeshQueryScratch scratch;
      std::vector<std::uint32_t> got, want;
      for (int q = 0; q < 400; ++q) {
        Vec3 c;
        for (int a = 0; a < 3; ++a) c[a] = m.lo[a] - 0.2 + (m.hi[a] - m.lo[a] + 0.4) * u01(rng);
        const double r = q % 50 == 0 ? 0.0 : rad(rng);
        got.clear();
        want.clear();
        shapes::for_each_near(index, c, r, scratch, [&](std::uint32_t t) { got.push_back(t); });
        for (std::uint32_t t = 0; t < m.size(); ++t) {
          double d2 = 0;
          for (int a = 0; a < 3; ++a) {
            const double lo = std::min({m.vertex(t, 0)[a], m.vertex(t, 1)[a], m.vertex(t, 2)[a]});
            const double hi = std::max({m.vertex(t, 0)[a], m.vertex(t, 1)[a], m.vertex(t, 2)[a]});
            const double g = std::max({lo - c[a], c[a] - hi, 0.0});
            d2 += g * g;
          }
          if (d2 <= r * r) want.push_back(t);
        }
        std::sort(got.begin(), got.end());
        EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "a triangle reported twice";
        EXPECT_EQ(got, want) << "query " << q << " cell " << cell;
      }
    }
}

// The epoch of the stamps wraps around without reporting stale triangles.
TEST(TriangleMesh, MeshIndexStampWraps) {
  const TriangleMesh m = unit_box();
  const shapes::MeshIndex index = shapes::build_mesh_index(m);
  shapes::MeshQueryScratch scratch;
  scratch.epoch = 0xffffffffu - 1;
  for (int q = 0; q < 4; ++q) {
    int count = 0;
    shapes::for_each_near(index, {0.5, 1, 0.25}, 10.0, scratch, [&](std::uint32_t) { ++count; });
    EXPECT_EQ(count, 12);
  }
}

// Threads with a scratch each give what one thread gives; a grown scratch stops allocating.
TEST(SphereMesh, ThreadsWithOwnScratchAndNoRegrowth) {
  const TriangleMesh drum = shapes::make_cylinder_mesh(1.0, 2.0, 120, 6, true, true);
  const shapes::MeshIndex index = shapes::build_mesh_index(drum);
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-1, 1), z(-0.1, 2.1);
  std::vector<Vec3> centres(4000);
  for (Vec3& c : centres) c = {u(rng), u(rng), z(rng)};
  const double cos_merge = std::cos(10 * kPi / 180);
  auto run = [&](std::vector<int>& count, std::vector<double>& depth, bool parallel) {
    count.assign(centres.size(), 0);
    depth.assign(centres.size(), 0);
#pragma omp parallel if (parallel)
    {
      SphereMeshScratch scratch;
      MeshContact out[8];
#pragma omp for schedule(dynamic, 64)
      for (std::size_t i = 0; i < centres.size(); ++i) {
        count[i] = narrowphase::sphere_mesh_contacts(drum, index, centres[i], 0.08, cos_merge, scratch, out, 8);
        for (int k = 0; k < count[i]; ++k) depth[i] += out[k].distance;
      }
    }
  };
  std::vector<int> c1, c2;
  std::vector<double> d1, d2;
  run(c1, d1, false);
  run(c2, d2, true);
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(d1, d2);
  EXPECT_GT(std::count_if(c1.begin(), c1.end(), [](int n) { return n > 0; }), 200);

  SphereMeshScratch scratch;
  MeshContact out[8];
  for (const Vec3& c : centres) narrowphase::sphere_mesh_contacts(drum, index, c, 0.08, cos_merge, scratch, out, 8);
  const auto* stamp = scratch.query.stamp.data();
  const auto* found = scratch.found.data();
  const std::size_t capacity = scratch.found.capacity();
  for (const Vec3& c : centres) narrowphase::sphere_mesh_contacts(drum, index, c, 0.08, cos_merge, scratch, out, 8);
  EXPECT_EQ(scratch.query.stamp.data(), stamp);
  EXPECT_EQ(scratch.found.data(), found);
  EXPECT_EQ(scratch.found.capacity(), capacity);
}

TEST(SphereMesh, PointMeshClosestAgainstBruteForce) {
  const TriangleMesh meshes[] = {shapes::make_cylinder_mesh(0.5, 1.0, 40, 3, true, false), unit_box()};
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u01(0, 1);
  for (const TriangleMesh& m : meshes) {
    const shapes::MeshIndex index = shapes::build_mesh_index(m);
    SphereMeshScratch scratch;
    int found = 0;
    for (int q = 0; q < 2000; ++q) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = m.lo[a] - 0.2 + (m.hi[a] - m.lo[a] + 0.4) * u01(rng);
      const double max_distance = 0.15;
      const narrowphase::MeshClosest got = narrowphase::point_mesh_closest(m, index, p, max_distance, scratch);
      double best = 1e300;
      for (std::uint32_t t = 0; t < m.size(); ++t)
        best = std::min(best, std::sqrt(narrowphase::closest_point_on_triangle(p, m.vertex(t, 0), m.vertex(t, 1),
                                                                               m.vertex(t, 2))
                                            .dist2));
      if (best < max_distance - 1e-12) {
        EXPECT_TRUE(got.found) << q;
      } else if (best > max_distance + 1e-12) {
        EXPECT_FALSE(got.found) << q;
      }
      if (!got.found) continue;
      ++found;
      EXPECT_NEAR(got.distance, best, 1e-13);
      EXPECT_NEAR(norm(p - got.point), got.distance, 1e-13);
      EXPECT_LT(norm(got.normal * got.distance - (p - got.point)), 1e-12);
      EXPECT_EQ(got.face_normal, m.normals[got.triangle]);
    }
    EXPECT_GT(found, 300);
  }
}

}  // namespace
}  // namespace grainlab
