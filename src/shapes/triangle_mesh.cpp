// Triangle meshes for mesh walls: STL input and output, welding, adjacency, closedness,
// generators and the static grid index.
#include "shapes/triangle_mesh.hpp"

#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <string_view>
#include <unordered_map>

#include "core/error.hpp"

namespace grainlab::shapes {

namespace {

constexpr std::uint32_t kNone = TriangleMesh::kNone;

std::string point_str(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x, p.y, p.z);
  return buf;
}

const std::string& label(const TriangleMesh& m) {
  static const std::string kUnnamed = "triangle mesh";
  return m.name.empty() ? kUnnamed : m.name;
}

std::string facet_str(std::size_t t) { return "facet " + std::to_string(t + 1); }

}  // namespace

void finalize(TriangleMesh& m) {
  const std::string& who = label(m);
  if (m.triangles.empty()) throw InputError(who + ": the mesh has no facets; a wall needs at least one triangle");
  if (m.vertices.size() >= kNone) throw InputError(who + ": more than 2^32 - 1 vertices");
  const std::size_t nv = m.vertices.size(), nt = m.triangles.size();
  m.lo = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  m.hi = -m.lo;
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = m.vertices[v];
    if (!isfinite(p))
      throw InputError(who + ": vertex " + std::to_string(v + 1) + " " + point_str(p) +
                       " is not finite; every coordinate must be a finite number");
    for (int a = 0; a < 3; ++a) {
      m.lo[a] = std::min(m.lo[a], p[a]);
      m.hi[a] = std::max(m.hi[a], p[a]);
    }
  }
  m.diagonal = norm(m.hi - m.lo);

  m.normals.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k)
      if (m.triangles[t][k] >= nv)
        throw InputError(who + ": " + facet_str(t) + " refers to vertex " + std::to_string(m.triangles[t][k]) +
                         " (0-based) but the mesh has " + std::to_string(nv) + " vertices");
    const Vec3 &a = m.vertex(std::uint32_t(t), 0), &b = m.vertex(std::uint32_t(t), 1), &c = m.vertex(std::uint32_t(t), 2);
    const Vec3 cr = cross(b - a, c - a);
    const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
    // |cr| = longest edge x height: the test bounds height / longest edge, i.e. the smallest
    // angle, so it does not depend on the units.
    if (!(norm(cr) > 1e-12 * longest2))
      throw InputError(who + ": " + facet_str(t) + " is degenerate (zero area): its corners " + point_str(a) + ", " +
                       point_str(b) + ", " + point_str(c) +
                       " coincide or are collinear; remove the facet (e.g. MeshLab 'Remove Zero Area Faces')");
    m.normals[t] = normalized(cr);
  }

  // Vertex -> triangles, CSR; filled in triangle order, so each list is ascending.
  m.vertex_start.assign(nv + 1, 0);
  for (const auto& tri : m.triangles)
    for (std::uint32_t v : tri) ++m.vertex_start[v + 1];
  for (std::size_t v = 0; v < nv; ++v) m.vertex_start[v + 1] += m.vertex_start[v];
  m.vertex_triangles.resize(m.vertex_start[nv]);
  {
    std::vector<std::uint32_t> fill(m.vertex_start.begin(), m.vertex_start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      for (std::uint32_t v : m.triangles[t]) m.vertex_triangles[fill[v]++] = std::uint32_t(t);
  }

  m.neighbours.assign(nt, {kNone, kNone, kNone});
  m.nonmanifold.assign(nt, 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t mate = kNone;
      int count = 0;
      for_each_across_edge(m, std::uint32_t(t), k, [&](std::uint32_t s) {
        mate = s;
        ++count;
      });
      if (count == 1) {
        m.neighbours[t][k] = mate;
      } else if (count > 1) {
        m.nonmanifold[t] |= std::uint8_t(1u << k);
      }
    }
  // What the local-minimum tests of narrowphase read: precomputed, so that rejecting an edge or
  // vertex point costs a few dot products.
  m.across.assign(nt, {Vec3{}, Vec3{}, Vec3{}});
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t s = m.neighbours[t][k];
      if (s == kNone) continue;
      const std::uint32_t ia = m.triangles[t][k], ib = m.triangles[t][(k + 1) % 3];
      const auto& v = m.triangles[s];
      const std::uint32_t ic = v[0] != ia && v[0] != ib ? v[0] : (v[1] != ia && v[1] != ib ? v[1] : v[2]);
      const Vec3& a = m.vertices[ia];
      Vec3 into = cross(m.normals[s], normalized(m.vertices[ib] - a));
      if (dot(into, m.vertices[ic] - a) < 0) into = -into;
      m.across[t][k] = into;
    }
  m.vertex_edge_start.assign(nv + 1, 0);
  m.vertex_edges.clear();
  m.vertex_edges.reserve(2 * m.vertex_triangles.size());
  std::vector<std::uint32_t> others;
  for (std::uint32_t v = 0; v < nv; ++v) {
    others.clear();
    for (std::uint32_t q = m.vertex_start[v]; q < m.vertex_start[v + 1]; ++q)
      for (const std::uint32_t w : m.triangles[m.vertex_triangles[q]])
        if (w != v && std::find(others.begin(), others.end(), w) == others.end()) others.push_back(w);
    for (const std::uint32_t w : others) m.vertex_edges.push_back(normalized(m.vertices[w] - m.vertices[v]));
    m.vertex_edge_start[v + 1] = std::uint32_t(m.vertex_edges.size());
  }

  // Count each non-manifold edge once, at the lowest-index triangle that has it.
  m.nonmanifold_edges = 0;
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      if (!(m.nonmanifold[t] >> k & 1u)) continue;
      bool first = true;
      for_each_across_edge(m, std::uint32_t(t), k, [&](std::uint32_t s) { first = first && s > t; });
      if (first) ++m.nonmanifold_edges;
    }
}

TriangleMesh mesh_from_soup(std::string name, const std::vector<std::array<Vec3, 3>>& facets, double weld_rel) {
  TriangleMesh m;
  m.name = std::move(name);
  const std::string& who = label(m);
  const std::size_t nf = facets.size();
  if (nf == 0) throw InputError(who + ": the mesh has no facets; a wall needs at least one triangle");
  if (3 * nf >= kNone) throw InputError(who + ": too many facets (" + std::to_string(nf) + ")");
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi = -lo;
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = facets[f][k];
      if (!isfinite(p))
        throw InputError(who + ": " + facet_str(f) + ": corner " + std::to_string(k + 1) + " " + point_str(p) +
                         " is not finite; every coordinate must be a finite number");
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  const double tol = std::max(weld_rel, 0.0) * norm(hi - lo);
  // Hash grid of cell tol: two corners within tol lie in the same or adjacent cells. Cells are
  // chained through `next`, so no list is allocated per cell.
  const double h = tol > 0 ? tol : 1.0;
  struct Key {
    std::int64_t i, j, k;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& c) const {
      std::uint64_t x = std::uint64_t(c.i) * 0x9E3779B97F4A7C15ull;
      x ^= std::uint64_t(c.j) * 0xC2B2AE3D27D4EB4Full + (x << 6) + (x >> 2);
      x ^= std::uint64_t(c.k) * 0x165667B19E3779F9ull + (x << 6) + (x >> 2);
      return std::size_t(x ^ (x >> 29));
    }
  };
  std::unordered_map<Key, std::uint32_t, KeyHash> head;
  head.reserve(nf);
  std::vector<std::uint32_t> next;
  m.triangles.resize(nf);
  auto cell_of = [&](const Vec3& p) {
    return Key{std::int64_t(std::floor((p.x - lo.x) / h)), std::int64_t(std::floor((p.y - lo.y) / h)),
               std::int64_t(std::floor((p.z - lo.z) / h))};
  };
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = facets[f][k];
      const Key c = cell_of(p);
      std::uint32_t found = kNone;
      const int reach = tol > 0 ? 1 : 0;
      for (int dk = -reach; dk <= reach; ++dk)
        for (int dj = -reach; dj <= reach; ++dj)
          for (int di = -reach; di <= reach; ++di) {
            const auto it = head.find(Key{c.i + di, c.j + dj, c.k + dk});
            if (it == head.end()) continue;
            for (std::uint32_t q = it->second; q != kNone; q = next[q])
              if (q < found && norm(m.vertices[q] - p) <= tol) found = q;  // lowest index: deterministic
          }
      if (found == kNone) {
        found = std::uint32_t(m.vertices.size());
        m.vertices.push_back(p);
        const auto [it, inserted] = head.try_emplace(c, found);
        next.push_back(inserted ? kNone : it->second);
        if (!inserted) it->second = found;
      }
      m.triangles[f][k] = found;
    }
  finalize(m);
  return m;
}

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char x = a[i] >= 'A' && a[i] <= 'Z' ? char(a[i] - 'A' + 'a') : a[i];
    if (x != b[i]) return false;
  }
  return true;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// ASCII STL is text: a byte below 32 other than white space means binary.
bool looks_ascii(const std::string& bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && is_space(bytes[i])) ++i;
  if (bytes.size() - i < 5 || !iequals(std::string_view(bytes).substr(i, 5), "solid")) return false;
  for (const char c : bytes)
    if (static_cast<unsigned char>(c) < 32 && !is_space(c)) return false;
  return true;
}

struct Lexer {
  std::string_view s;
  std::size_t at = 0;
  int line = 1;        // line of `at`
  int token_line = 1;  // line of the last token returned

  std::string_view next() {
    while (at < s.size() && is_space(s[at])) {
      if (s[at] == '\n') ++line;
      ++at;
    }
    token_line = line;
    const std::size_t b = at;
    while (at < s.size() && !is_space(s[at])) ++at;
    return s.substr(b, at - b);
  }
  void skip_line() {
    while (at < s.size() && s[at] != '\n') ++at;
  }
};

std::vector<std::array<Vec3, 3>> parse_ascii(const std::string& path, const std::string& bytes) {
  Lexer lx{bytes};
  std::vector<std::array<Vec3, 3>> facets;
  auto fail = [&](const std::string& what) {
    throw InputError(path + ":" + std::to_string(lx.token_line) + ": " + what);
  };
  auto found = [](std::string_view tok) {
    return tok.empty() ? std::string("the end of the file") : "'" + std::string(tok.substr(0, 40)) + "'";
  };
  auto expect = [&](const char* word, const std::string& where) {
    const std::string_view tok = lx.next();
    if (!iequals(tok, word)) fail(std::string("expected '") + word + "' " + where + ", found " + found(tok));
  };
  auto number = [&](const std::string& what) {
    std::string_view tok = lx.next();
    std::string_view digits = tok;
    if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);  // from_chars rejects a '+'
    double x = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), x);
    if (tok.empty() || ec != std::errc() || end != digits.data() + digits.size())
      fail("expected a number (" + what + "), found " + found(tok));
    return x;
  };
  expect("solid", "at the start of an ASCII STL file");
  lx.skip_line();  // the solid's name
  static const char* kAxis[3] = {"x", "y", "z"};
  for (;;) {
    const std::string_view tok = lx.next();
    const std::string facet = facet_str(facets.size());
    if (iequals(tok, "facet")) {
      expect("normal", "after 'facet' (" + facet + ")");
      for (int a = 0; a < 3; ++a) number(std::string(kAxis[a]) + " of the normal of " + facet);  // ignored
      expect("outer", "(" + facet + ")");
      expect("loop", "after 'outer' (" + facet + ")");
      std::array<Vec3, 3> tri;
      for (int k = 0; k < 3; ++k) {
        const std::string corner = "vertex " + std::to_string(k + 1) + " of " + facet;
        expect("vertex", "(" + corner + ")");
        for (int a = 0; a < 3; ++a) tri[k][a] = number(std::string(kAxis[a]) + " of " + corner);
        if (!isfinite(tri[k]))
          fail(corner + " has a non-finite coordinate " + point_str(tri[k]) + "; every coordinate must be a finite number");
      }
      expect("endloop", "after three vertices (" + facet + "; STL facets are triangles)");
      expect("endfacet", "(" + facet + ")");
      facets.push_back(tri);
    } else if (iequals(tok, "endsolid")) {
      lx.skip_line();
      const std::string_view after = lx.next();
      if (after.empty()) break;
      if (!iequals(after, "solid")) fail("expected 'solid' or the end of the file after 'endsolid', found " + found(after));
      lx.skip_line();
    } else if (tok.empty()) {
      fail("the file ends without 'endsolid' after " + std::to_string(facets.size()) +
           " facets: truncated? re-export the file");
    } else {
      fail("expected 'facet' or 'endsolid' (after " + std::to_string(facets.size()) + " facets), found " + found(tok));
    }
  }
  return facets;
}

template <class T>
T read_le(const char* p) {
  static_assert(sizeof(T) == 4);
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if constexpr (std::endian::native == std::endian::big)
    u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  return std::bit_cast<T>(u);
}

template <class T>
void write_le(std::string& out, T v) {
  static_assert(sizeof(T) == 4);
  std::uint32_t u = std::bit_cast<std::uint32_t>(v);
  if constexpr (std::endian::native == std::endian::big)
    u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  char b[4];
  std::memcpy(b, &u, 4);
  out.append(b, 4);
}

// 80-byte header, uint32 count, then per facet: normal, three corners (12 floats), uint16.
std::vector<std::array<Vec3, 3>> parse_binary(const std::string& path, const std::string& bytes) {
  const std::uint32_t count = read_le<std::uint32_t>(bytes.data() + 80);
  std::vector<std::array<Vec3, 3>> facets(count);
  for (std::uint32_t f = 0; f < count; ++f) {
    const char* rec = bytes.data() + 84 + 50ull * f;
    for (int k = 0; k < 3; ++k) {
      Vec3& p = facets[f][k];
      for (int a = 0; a < 3; ++a) p[a] = double(read_le<float>(rec + 12 + 12 * k + 4 * a));
      if (!isfinite(p))
        throw InputError(path + ": " + facet_str(f) + ": vertex " + std::to_string(k + 1) + " " + point_str(p) +
                         " is not finite; every coordinate must be a finite number");
    }
  }
  return facets;
}

}  // namespace

TriangleMesh read_stl(const std::string& path, double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw InputError(path + ": the STL length scale must be a positive, finite factor, got " + std::to_string(scale));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the STL file (missing or unreadable); check the path");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::array<Vec3, 3>> facets;
  const std::size_t size = bytes.size();
  const std::uint64_t count = size >= 84 ? read_le<std::uint32_t>(bytes.data() + 80) : 0;
  // The size test comes first: binary headers may start with "solid" too.
  if (size >= 84 && 84 + 50 * count == size) {
    facets = parse_binary(path, bytes);
  } else if (looks_ascii(bytes)) {
    facets = parse_ascii(path, bytes);
  } else if (size < 84) {
    throw InputError(path + ": not an STL file: " + std::to_string(size) +
                     " bytes is shorter than a binary STL header (84 bytes) and the file does not start with "
                     "'solid' (ASCII STL)");
  } else {
    throw InputError(path + ": truncated or corrupt binary STL: the header announces " + std::to_string(count) +
                     " facets, which need 84 + 50 x " + std::to_string(count) + " = " + std::to_string(84 + 50 * count) +
                     " bytes, but the file has " + std::to_string(size) + " bytes (" + std::to_string((size - 84) / 50) +
                     " whole facets); re-export the file");
  }
  if (scale != 1.0)
    for (auto& tri : facets)
      for (Vec3& p : tri) p *= scale;
  return mesh_from_soup(path, facets);
}

void write_stl(const TriangleMesh& mesh, const std::string& path) {
  std::string out;
  out.reserve(84 + 50 * mesh.size());
  // Not "solid ...": other readers take such a header for ASCII.
  std::string header = "grainlab binary STL " + mesh.name;
  header.resize(80, '\0');
  out += header;
  write_le(out, std::uint32_t(mesh.size()));
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    const Vec3 n = t < mesh.normals.size() ? mesh.normals[t] : Vec3{};
    for (int a = 0; a < 3; ++a) write_le(out, float(n[a]));
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) write_le(out, float(mesh.vertex(std::uint32_t(t), k)[a]));
    out.append(2, '\0');  // attribute byte count
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw InputError("cannot write " + path + " (is the folder writable?)");
  f.write(out.data(), std::streamsize(out.size()));
  f.close();
  if (!f) throw InputError("writing " + path + " failed (disk full?)");
}

namespace {

void flip_all(TriangleMesh& m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
}

}  // namespace

TriangleMesh make_cylinder_mesh(double radius, double length, int n_around, int n_along, bool caps,
                                bool normals_inward) {
  if (!(radius > 0) || !(length > 0) || !std::isfinite(radius) || !std::isfinite(length))
    throw InputError("cylinder mesh: radius and length must be positive and finite, got " + std::to_string(radius) +
                     " and " + std::to_string(length));
  if (n_around < 3 || n_along < 1)
    throw InputError("cylinder mesh: needs at least 3 segments around and 1 along, got " + std::to_string(n_around) +
                     " and " + std::to_string(n_along));
  TriangleMesh m;
  m.name = "cylinder mesh";
  const std::uint32_t na = std::uint32_t(n_around);
  // Each ring vertex is computed once, so the seam and the caps share exact coordinates.
  for (int k = 0; k <= n_along; ++k)
    for (int j = 0; j < n_around; ++j) {
      const double th = 2.0 * std::numbers::pi * j / n_around;
      m.vertices.push_back({radius * std::cos(th), radius * std::sin(th), k == n_along ? length : length * k / n_along});
    }
  auto ring = [&](int k, int j) { return std::uint32_t(k) * na + std::uint32_t(j % n_around); };
  // (theta, z) runs counter-clockwise seen from outside: theta x z = r, outward.
  for (int k = 0; k < n_along; ++k)
    for (int j = 0; j < n_around; ++j) {
      const std::uint32_t v00 = ring(k, j), v01 = ring(k, j + 1), v10 = ring(k + 1, j), v11 = ring(k + 1, j + 1);
      m.triangles.push_back({v00, v01, v11});
      m.triangles.push_back({v00, v11, v10});
    }
  if (caps) {
    const std::uint32_t bottom = std::uint32_t(m.vertices.size());
    m.vertices.push_back({0, 0, 0});
    m.vertices.push_back({0, 0, length});
    for (int j = 0; j < n_around; ++j) {
      m.triangles.push_back({bottom, ring(0, j + 1), ring(0, j)});                  // -z
      m.triangles.push_back({bottom + 1, ring(n_along, j), ring(n_along, j + 1)});  // +z
    }
  }
  if (normals_inward) flip_all(m);
  finalize(m);
  return m;
}

TriangleMesh make_box_mesh(const Vec3& lo, const Vec3& hi, bool normals_inward) {
  if (!isfinite(lo) || !isfinite(hi) || !(hi.x > lo.x) || !(hi.y > lo.y) || !(hi.z > lo.z))
    throw InputError("box mesh: needs lo < hi on every axis, got lo " + point_str(lo) + ", hi " + point_str(hi));
  TriangleMesh m;
  m.name = "box mesh";
  for (int i = 0; i < 8; ++i) m.vertices.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  // Vertex i has bit 0 = x, bit 1 = y, bit 2 = z at hi; each face's quad is counter-clockwise
  // seen from outside.
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  if (normals_inward) flip_all(m);
  finalize(m);
  return m;
}

double vane_star_area(double radius, int vanes, double thickness) {
  const double half = 0.5 * thickness;
  return vanes * thickness * std::sqrt(radius * radius - half * half) - vanes * half * half / std::tan(std::numbers::pi / vanes);
}

TriangleMesh make_vane_piston_mesh(double radius, double length, int vanes, double height, double thickness,
                                   int around) {
  auto bad = [](const std::string& what) { throw InputError("vane piston mesh: " + what); };
  for (auto [v, name] : {std::pair{radius, "radius"}, {length, "length"}, {height, "vane height"}, {thickness, "vane thickness"}})
    if (!(v > 0) || !std::isfinite(v)) bad(std::string(name) + " must be positive and finite, got " + std::to_string(v));
  if (vanes < 2) bad("needs at least 2 vanes, got " + std::to_string(vanes));
  if (around < 3 * vanes) bad("needs at least 3 segments per vane around the rim, got " + std::to_string(around));
  const double pi = std::numbers::pi, w = 0.5 * thickness, sector = 2 * pi / vanes;
  const double alpha = std::asin(std::min(1.0, w / radius));  // half the blade's angle at the rim
  const double inner = w / std::sin(pi / vanes);               // corner between two blades, on their bisector
  if (!(w < radius) || !(2 * alpha < 0.5 * sector) || !(inner < 0.5 * radius))
    bad("vanes " + std::to_string(thickness) + " m thick do not part on a rim of radius " + std::to_string(radius) +
        " m with " + std::to_string(vanes) + " vanes: make them thinner or fewer");
  TriangleMesh m;
  m.name = "vane piston mesh";
  // The rim at z = 0 and z = -length: for each blade its two corners, then the arc to the next.
  const int arc = std::max(1, int(std::lround((sector - 2 * alpha) / (2 * pi / around))));
  std::vector<double> rim;
  std::vector<std::uint32_t> right, left;  // (indices into rim of each blade's corners)
  for (int k = 0; k < vanes; ++k) {
    const double phi = k * sector;
    right.push_back(std::uint32_t(rim.size()));
    rim.push_back(phi - alpha);
    left.push_back(std::uint32_t(rim.size()));
    rim.push_back(phi + alpha);
    for (int j = 1; j < arc; ++j) rim.push_back(phi + alpha + (sector - 2 * alpha) * j / arc);
  }
  const std::uint32_t nr = std::uint32_t(rim.size());
  auto add = [&](Vec3 v) { m.vertices.push_back(v); return std::uint32_t(m.vertices.size() - 1); };
  std::vector<std::uint32_t> top(nr), bottom(nr), high(2 * vanes);
  for (std::uint32_t j = 0; j < nr; ++j) top[j] = add({radius * std::cos(rim[j]), radius * std::sin(rim[j]), 0.0});
  for (std::uint32_t j = 0; j < nr; ++j) bottom[j] = add({radius * std::cos(rim[j]), radius * std::sin(rim[j]), -length});
  std::vector<std::uint32_t> corner(vanes), corner_high(vanes);  // between blade k and k + 1
  for (int k = 0; k < vanes; ++k) {
    const double phi = k * sector + 0.5 * sector;
    corner[k] = add({inner * std::cos(phi), inner * std::sin(phi), 0.0});
    corner_high[k] = add({inner * std::cos(phi), inner * std::sin(phi), height});
    high[2 * k] = add({radius * std::cos(rim[right[k]]), radius * std::sin(rim[right[k]]), height});
    high[2 * k + 1] = add({radius * std::cos(rim[left[k]]), radius * std::sin(rim[left[k]]), height});
  }
  const std::uint32_t axis_low = add({0, 0, -length}), axis_high = add({0, 0, height});
  auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {  // counter-clockwise from outside
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  for (std::uint32_t j = 0; j < nr; ++j) {
    const std::uint32_t n = (j + 1) % nr;
    quad(bottom[j], bottom[n], top[n], top[j]);              // the rod's side, outward
    m.triangles.push_back({axis_low, bottom[n], bottom[j]});  // its base, -z
  }
  for (int k = 0; k < vanes; ++k) {
    const int next = (k + 1) % vanes;
    const std::uint32_t prev_corner = corner[(k + vanes - 1) % vanes], prev_high = corner_high[(k + vanes - 1) % vanes];
    // The face between blade k and k + 1 (+z): a fan from their corner over the arc.
    const std::uint32_t first = left[k], last = right[next];
    for (std::uint32_t j = first; j != last; j = (j + 1) % nr) m.triangles.push_back({corner[k], top[j], top[(j + 1) % nr]});
    quad(top[right[k]], top[left[k]], high[2 * k + 1], high[2 * k]);  // the blade's end on the rim
    quad(prev_corner, top[right[k]], high[2 * k], prev_high);         // its side towards blade k - 1
    quad(top[left[k]], corner[k], corner_high[k], high[2 * k + 1]);   // its side towards blade k + 1
    // The star's top (+z): a fan from the axis.
    m.triangles.push_back({axis_high, prev_high, high[2 * k]});
    m.triangles.push_back({axis_high, high[2 * k], high[2 * k + 1]});
    m.triangles.push_back({axis_high, high[2 * k + 1], corner_high[k]});
  }
  finalize(m);
  return m;
}

TriangleMesh make_plane_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv,
                             bool alternate_diagonals) {
  if (nu < 1 || nv < 1)
    throw InputError("plane mesh: needs at least 1 x 1 quads, got " + std::to_string(nu) + " x " + std::to_string(nv));
  TriangleMesh m;
  m.name = "plane mesh";
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) m.vertices.push_back(origin + (double(i) / nu) * u + (double(j) / nv) * v);
  auto at = [&](int i, int j) { return std::uint32_t(j) * std::uint32_t(nu + 1) + std::uint32_t(i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (alternate_diagonals && (i + j) % 2 == 1) {  // diagonal b-d
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      } else {  // diagonal a-c
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  finalize(m);  // a zero u x v is reported as degenerate facets
  return m;
}

std::optional<std::string> closed_mesh_problem(const TriangleMesh& m) {
  const std::string& who = label(m);
  for (std::uint32_t t = 0; t < m.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      const std::string edge = point_str(m.vertices[a]) + " - " + point_str(m.vertices[b]);
      int count = 0;
      std::uint32_t mate = kNone;
      for_each_across_edge(m, t, k, [&](std::uint32_t s) {
        ++count;
        mate = s;
      });
      if (count == 0)
        return who + ": the mesh is not closed: " + facet_str(t) + " has an open edge " + edge +
               " that no other facet shares (a hole); add the missing facets (e.g. MeshLab 'Close Holes')";
      if (count > 1)
        return who + ": the mesh is not a closed surface: the edge " + edge + " of " + facet_str(t) + " is shared by " +
               std::to_string(count + 1) + " facets (non-manifold: at most two may share an edge); remove the extra "
               "facets or split the mesh into closed parts";
      // Consistent neighbours run their shared edge in opposite directions.
      const auto& s = m.triangles[mate];
      const int ia = s[0] == a ? 0 : (s[1] == a ? 1 : 2);
      if (s[(ia + 1) % 3] == b)
        return who + ": the mesh is inconsistently oriented: " + facet_str(t) + " and " + facet_str(mate) +
               " run their shared edge " + edge +
               " in the same direction, so their normals point to opposite sides; reverse the vertex order of one of "
               "them (e.g. MeshLab 'Re-Orient all faces coherently')";
    }
  return std::nullopt;
}

double enclosed_volume(const TriangleMesh& m) {
  // (a - o) . ((b - a) x (c - a)) equals (a - o) . ((b - o) x (c - o)) but crosses the short
  // edge vectors; the sum is compensated (Neumaier): a plain sum of the 8,000 terms of a
  // 1000-sided cylinder is off by 1e-13, this one by 1e-16.
  const Vec3 o = 0.5 * (m.lo + m.hi);
  double sum = 0, carry = 0;
  for (std::uint32_t t = 0; t < m.size(); ++t) {
    const Vec3& a = m.vertex(t, 0);
    const double x = dot(a - o, cross(m.vertex(t, 1) - a, m.vertex(t, 2) - a));
    const double s = sum + x;
    carry += std::fabs(sum) >= std::fabs(x) ? (sum - s) + x : (x - s) + sum;
    sum = s;
  }
  return (sum + carry) / 6.0;
}

MeshIndex build_mesh_index(const TriangleMesh& mesh, double cell_size) {
  MeshIndex idx;
  const std::size_t nt = mesh.size();
  idx.lo = mesh.lo;
  idx.hi = mesh.hi;
  idx.tri_lo.resize(nt);
  idx.tri_hi.resize(nt);
  std::vector<double> extent(nt);
  for (std::uint32_t t = 0; t < nt; ++t) {
    Vec3 lo = mesh.vertex(t, 0), hi = lo;
    for (int k = 1; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], mesh.vertex(t, k)[a]);
        hi[a] = std::max(hi[a], mesh.vertex(t, k)[a]);
      }
    idx.tri_lo[t] = lo;
    idx.tri_hi[t] = hi;
    extent[t] = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  }
  double cell = cell_size;
  if (!(cell > 0) || !std::isfinite(cell)) {
    if (nt == 0) {
      cell = 1;
    } else {
      std::nth_element(extent.begin(), extent.begin() + nt / 2, extent.end());
      cell = extent[nt / 2];
    }
  }
  if (!(cell > 0)) cell = mesh.diagonal > 0 ? mesh.diagonal : 1.0;
  const Vec3 span = mesh.hi - mesh.lo;
  const double max_cells = 8.0 * double(nt) + 1024.0;
  auto cells = [&](double h, int a) { return std::max(1.0, std::ceil(span[a] / h)); };
  while (cells(cell, 0) * cells(cell, 1) * cells(cell, 2) > max_cells) cell *= 1.26;
  idx.cell = cell;
  for (int a = 0; a < 3; ++a) idx.n[a] = int(cells(cell, a));
  const std::size_t nc = std::size_t(idx.n[0]) * idx.n[1] * idx.n[2];

  auto range = [&](std::uint32_t t, int c0[3], int c1[3]) {
    for (int a = 0; a < 3; ++a) {
      const double top = double(idx.n[a] - 1);
      c0[a] = int(std::clamp(std::floor((idx.tri_lo[t][a] - idx.lo[a]) / cell), 0.0, top));
      c1[a] = int(std::clamp(std::floor((idx.tri_hi[t][a] - idx.lo[a]) / cell), 0.0, top));
    }
  };
  auto cell_index = [&](int i, int j, int k) { return (std::size_t(k) * idx.n[1] + j) * idx.n[0] + i; };
  idx.start.assign(nc + 1, 0);
  int c0[3], c1[3];
  for (std::uint32_t t = 0; t < nt; ++t) {
    range(t, c0, c1);
    for (int k = c0[2]; k <= c1[2]; ++k)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int i = c0[0]; i <= c1[0]; ++i) ++idx.start[cell_index(i, j, k) + 1];
  }
  std::uint64_t total = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    total += idx.start[c + 1];
    if (total >= kNone)
      throw InputError(label(mesh) + ": the mesh index would hold more than 2^32 entries; give a larger cell size");
    idx.start[c + 1] = std::uint32_t(total);
  }
  idx.items.resize(idx.start[nc]);
  std::vector<std::uint32_t> fill(idx.start.begin(), idx.start.end() - 1);
  for (std::uint32_t t = 0; t < nt; ++t) {
    range(t, c0, c1);
    for (int k = c0[2]; k <= c1[2]; ++k)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int i = c0[0]; i <= c1[0]; ++i) idx.items[fill[cell_index(i, j, k)]++] = t;
  }
  return idx;
}

}  // namespace grainlab::shapes
