#include "app/frames.hpp"

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "io/vtu.hpp"

namespace grainlab::app {

using io::Array;
using io::make_array;
using io::write_unstructured;

namespace {
// A frame's field data: its time and step, and in 2D the dimension and the thickness the
// discs' volumes are per (for readers' area-equivalent sizes).
std::map<std::string, double> frame_fields(const World& w) {
  std::map<std::string, double> field{{"TIME", w.time}, {"STEP", double(w.step)}};
  if (w.dimension == 2) {
    field["DIMENSION"] = 2;
    field["THICKNESS"] = w.thickness;
  }
  return field;
}
}  // namespace

void write_particles_vtu(const World& w, const std::string& path) {
  const ParticleStore& ps = w.particles;
  const std::size_t n = ps.size();
  std::vector<double> pts(3 * n), vel(3 * n), omg(3 * n), ori(4 * n), frc(3 * n), rad(n);
  std::vector<std::int64_t> id(n), mat(n), conn(n), offs(n), shape(n), group(n);
  std::vector<double> r_eq(n);
  std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  // Points in id order: a frame is the same whatever the storage order (ADR 0003).
  const std::vector<std::uint32_t>& order = ps.by_id;
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = order[r];
    for (int k = 0; k < 3; ++k) {
      pts[3 * r + k] = ps.pos[i][k];
      vel[3 * r + k] = ps.vel[i][k];
      omg[3 * r + k] = ps.omega[i][k];
      frc[3 * r + k] = ps.force[i][k];
    }
    ori[4 * r] = ps.ori[i].w; ori[4 * r + 1] = ps.ori[i].x; ori[4 * r + 2] = ps.ori[i].y; ori[4 * r + 3] = ps.ori[i].z;
    rad[r] = ps.radius[i];
    id[r] = ps.id[i];
    mat[r] = ps.material[i];
    group[r] = ps.group[i];
    const bool sphere = ps.shape[i] == ParticleStore::kSphere;
    shape[r] = sphere ? -1 : std::int64_t(ps.shape[i]);
    r_eq[r] = sphere ? ps.radius[i] : w.templates[ps.shape[i]].equivalent_radius;
    conn[r] = std::int64_t(r);
    offs[r] = std::int64_t(r + 1);
  }
  std::vector<Array> arrays{make_array("id", "Int64", 1, id), make_array("radius", "Float64", 1, rad),
                            make_array("velocity", "Float64", 3, vel), make_array("angular_velocity", "Float64", 3, omg),
                            make_array("orientation", "Float64", 4, ori), make_array("force", "Float64", 3, frc),
                            make_array("material", "Int64", 1, mat), make_array("shape", "Int64", 1, shape),
                            make_array("equivalent_radius", "Float64", 1, r_eq), make_array("group", "Int64", 1, group)};
  if (w.clumps.size() > 0) {  // the clump of each member, -1 for a body of its own
    std::vector<std::int64_t> body(n);
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t i = order[r];
      body[r] = ps.body[i] == ParticleStore::kNoBody ? -1 : std::int64_t(ps.body[i]);
    }
    arrays.push_back(make_array("body", "Int64", 1, body));
  }
  if (w.chains.size() > 0) {  // 1 for the discs of a flexible boundary (not grains)
    std::vector<std::uint8_t> chain(ps.size(), 0);
    for (const std::uint32_t i : w.chains.slot) chain[i] = 1;
    std::vector<std::int64_t> boundary(n);
    for (std::size_t r = 0; r < n; ++r) boundary[r] = chain[order[r]];
    arrays.push_back(make_array("boundary", "Int64", 1, boundary));
  }
  std::map<std::string, double> field = frame_fields(w);
  if (w.periodic.any()) {  // unwrapped position = Points + image * PERIOD (per axis; 0: not periodic)
    std::vector<std::int64_t> image(3 * n);
    for (std::size_t r = 0; r < n; ++r)
      for (int k = 0; k < 3; ++k) image[3 * r + k] = ps.image[order[r]][k];
    arrays.push_back(make_array("image", "Int64", 3, image));
    for (int k = 0; k < 3; ++k)
      field[std::string("PERIOD_") + "XYZ"[k]] = w.periodic.axis[k] ? w.periodic.length(k) : 0.0;
  }
  write_unstructured(path, n, pts, conn, offs, types, arrays, {}, field);
}

bool write_discs_vtu(const World& w, const std::string& path) {
  if (w.dimension != 2) return false;
  constexpr int kSides = 24;  // a 24-gon per disc: its area is 98.9 % of the disc's
  const ParticleStore& ps = w.particles;
  const std::size_t n = ps.size();
  std::vector<double> pts;
  pts.reserve(3 * n * (kSides + 1));
  std::vector<std::int64_t> conn, offs(n), id(n), body(n);
  std::vector<double> rad(n), vel(3 * n), omg(n);
  for (std::size_t r = 0; r < n; ++r) {  // in id order
    const std::size_t i = ps.by_id[r];
    const Vec3 x = ps.pos[i];
    // A mark from the centre to the rim shows the disc's rotation.
    const Vec3 e = rotate(ps.ori[i], Vec3{1, 0, 0});
    const double a0 = std::atan2(e.y, e.x);
    const std::int64_t base = std::int64_t(pts.size() / 3);
    for (int k = 0; k < kSides; ++k) {
      const double a = a0 + 2 * 3.14159265358979323846 * k / kSides;
      pts.insert(pts.end(), {x.x + ps.radius[i] * std::cos(a), x.y + ps.radius[i] * std::sin(a), 0.0});
      conn.push_back(base + k);
    }
    pts.insert(pts.end(), {x.x, x.y, 0.0});  // the centre closes the polygon through the mark
    conn.push_back(base + kSides);
    offs[r] = std::int64_t(conn.size());
    id[r] = ps.id[i];
    body[r] = ps.body[i] == ParticleStore::kNoBody ? -1 : std::int64_t(ps.body[i]);
    rad[r] = ps.radius[i];
    vel[3 * r] = ps.vel[i].x; vel[3 * r + 1] = ps.vel[i].y; vel[3 * r + 2] = 0;
    omg[r] = ps.omega[i].z;
  }
  write_unstructured(path, pts.size() / 3, pts, conn, offs, std::vector<std::uint8_t>(n, 7),  // VTK_POLYGON
                     {},
                     {make_array("id", "Int64", 1, id), make_array("body", "Int64", 1, body),
                      make_array("radius", "Float64", 1, rad), make_array("velocity", "Float64", 3, vel),
                      make_array("angular_velocity_z", "Float64", 1, omg)},
                     {{"TIME", w.time}, {"STEP", double(w.step)}});
  return true;
}

bool write_mesh_walls_vtu(const World& w, const std::string& path) {
  std::vector<double> pts;
  std::vector<std::int64_t> conn, offs, wall;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wl = w.walls[k];
    if (wl.kind != WallKind::Mesh) continue;
    const shapes::TriangleMesh& m = w.meshes[wl.mesh].mesh;
    const std::int64_t base = std::int64_t(pts.size() / 3);
    for (const Vec3& v : m.vertices) {
      const Vec3 x = wl.point + rotate(wl.orientation, v);
      pts.insert(pts.end(), {x.x, x.y, x.z});
    }
    for (const auto& t : m.triangles) {
      for (int c = 0; c < 3; ++c) conn.push_back(base + std::int64_t(t[c]));
      offs.push_back(std::int64_t(conn.size()));
      wall.push_back(std::int64_t(k));
    }
  }
  if (wall.empty()) return false;
  write_unstructured(path, pts.size() / 3, pts, conn, offs, std::vector<std::uint8_t>(wall.size(), 5),  // VTK_TRIANGLE
                     {}, {make_array("wall", "Int64", 1, wall)}, {{"TIME", w.time}, {"STEP", double(w.step)}});
  return true;
}

bool write_bodies_vtu(const World& w, const std::string& path) {
  const ClumpStore& c = w.clumps;
  const std::size_t n = c.size();
  if (n == 0) return false;
  std::vector<double> pts(3 * n), vel(3 * n), omg(3 * n), ori(4 * n), frc(3 * n), trq(3 * n), mass(n), vol(n), r_eq(n);
  std::vector<std::int64_t> id(n), shape(n), members(n), conn(n), offs(n);
  for (std::size_t b = 0; b < n; ++b) {
    for (int k = 0; k < 3; ++k) {
      pts[3 * b + k] = c.body.pos[b][k];
      vel[3 * b + k] = c.body.vel[b][k];
      omg[3 * b + k] = c.body.omega[b][k];
      frc[3 * b + k] = c.body.force[b][k];
      trq[3 * b + k] = c.body.torque[b][k];
    }
    const Quat& q = c.body.ori[b];
    ori[4 * b] = q.w; ori[4 * b + 1] = q.x; ori[4 * b + 2] = q.y; ori[4 * b + 3] = q.z;
    mass[b] = c.body.mass[b];
    vol[b] = c.volume[b];
    constexpr double kPi = 3.14159265358979323846;  // (2D: the area-equivalent disc's)
    r_eq[b] = w.dimension == 2 ? std::sqrt(c.volume[b] / (kPi * w.thickness)) : std::cbrt(3.0 * c.volume[b] / (4.0 * kPi));
    id[b] = c.body.id[b];
    shape[b] = c.body.shape[b];
    members[b] = c.member_start[b + 1] - c.member_start[b];
    conn[b] = std::int64_t(b);
    offs[b] = std::int64_t(b + 1);
  }
  std::vector<Array> arrays{make_array("id", "Int64", 1, id), make_array("velocity", "Float64", 3, vel),
                            make_array("angular_velocity", "Float64", 3, omg), make_array("orientation", "Float64", 4, ori),
                            make_array("force", "Float64", 3, frc), make_array("torque", "Float64", 3, trq),
                            make_array("mass", "Float64", 1, mass), make_array("volume", "Float64", 1, vol),
                            make_array("equivalent_radius", "Float64", 1, r_eq), make_array("shape", "Int64", 1, shape),
                            make_array("members", "Int64", 1, members)};
  if (w.periodic.any()) {  // unwrapped centroid = Points + image * period (the particle frame's PERIOD_*)
    std::vector<std::int64_t> image(3 * n);
    for (std::size_t b = 0; b < n; ++b)
      for (int k = 0; k < 3; ++k) image[3 * b + k] = c.body.image[b][k];
    arrays.push_back(make_array("image", "Int64", 3, image));
  }
  write_unstructured(path, n, pts, conn, offs, std::vector<std::uint8_t>(n, 1), arrays, {}, frame_fields(w));
  return true;
}

bool write_grain_surfaces_vtu(const World& w, const std::string& path) {
  const ParticleStore& ps = w.particles;
  std::vector<double> pts;
  std::vector<std::int64_t> gid;
  for (const std::uint32_t i : ps.by_id) {
    if (ps.shape[i] == ParticleStore::kSphere) continue;
    for (const shapes::SurfaceNode& node : w.templates[ps.shape[i]].nodes) {
      const Vec3 x = ps.pos[i] + rotate(ps.ori[i], node.position());
      pts.insert(pts.end(), {x.x, x.y, x.z});
      gid.push_back(ps.id[i]);
    }
  }
  if (gid.empty()) return false;
  std::vector<std::int64_t> conn(gid.size()), offs(gid.size());
  for (std::size_t k = 0; k < gid.size(); ++k) { conn[k] = std::int64_t(k); offs[k] = std::int64_t(k + 1); }
  write_unstructured(path, gid.size(), pts, conn, offs, std::vector<std::uint8_t>(gid.size(), 1),
                     {make_array("id", "Int64", 1, gid)}, {}, {{"TIME", w.time}, {"STEP", double(w.step)}});
  return true;
}



void write_contacts_vtu(const World& w, const std::string& path) {
  const ParticleStore& ps = w.particles;
  std::vector<double> pts, force, fn, overlap, point, normal;
  std::vector<std::int64_t> conn, offs, kind, id_a, id_b;
  auto add = [&](const Vec3& xa, const Vec3& xb, const Vec3& f, const Vec3& n, const Vec3& xc, double o, int k,
                 std::int64_t a, std::int64_t b) {
    const std::int64_t p0 = std::int64_t(pts.size() / 3);
    for (const Vec3& x : {xa, xb}) { pts.push_back(x.x); pts.push_back(x.y); pts.push_back(x.z); }
    conn.push_back(p0); conn.push_back(p0 + 1);
    offs.push_back(std::int64_t(conn.size()));
    for (int c = 0; c < 3; ++c) { force.push_back(f[c]); point.push_back(xc[c]); normal.push_back(n[c]); }
    fn.push_back(dot(f, n));
    overlap.push_back(o);
    kind.push_back(k); id_a.push_back(a); id_b.push_back(b);
  };
  // normal_force along the contact normal: stored for grain contacts and walls, the line of
  // centres for two spheres (whose contact point is then mid-overlap on that line).
  const auto& c = w.contacts;
  const bool stored = !c.normal.empty();
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {  // (the same frame for any storage order)
    if (c.overlap[q] <= 0) return;
    // (periodic cells: b at its minimum image, so the line is the contact's, not across the box)
    const Vec3 xa = ps.pos[c.a[q]];
    const Vec3 xb = w.periodic.any() ? xa - w.periodic.minimum_image(xa - ps.pos[c.b[q]]) : ps.pos[c.b[q]];
    const bool grain = stored && norm2(c.normal[q]) > 0;
    const Vec3 n = grain ? c.normal[q] : normalized(xa - xb);
    const Vec3 xc = grain ? c.point[q] : xa - (ps.radius[c.a[q]] - 0.5 * c.overlap[q]) * n;
    add(xa, xb, c.force[q], n, xc, c.overlap[q], 0, ps.id[c.a[q]], ps.id[c.b[q]]);
  });
  const auto& wc = w.wall_contacts;
  for (std::size_t q = 0; q < wc.size(); ++q) {
    if (wc.overlap[q] <= 0) continue;
    const Vec3 xa = ps.pos[wc.particle[q]];
    add(xa, wc.point[q], wc.force[q], wc.normal[q], wc.point[q], wc.overlap[q], 1, ps.id[wc.particle[q]],
        std::int64_t(wc.wall[q]));
  }
  std::vector<std::uint8_t> types(kind.size(), 3);  // VTK_LINE
  write_unstructured(path, pts.size() / 3, pts, conn, offs, types, {},
                     {make_array("force", "Float64", 3, force), make_array("normal_force", "Float64", 1, fn),
                      make_array("overlap", "Float64", 1, overlap), make_array("wall_contact", "Int64", 1, kind),
                      make_array("id_a", "Int64", 1, id_a), make_array("id_b_or_wall", "Int64", 1, id_b),
                      make_array("point", "Float64", 3, point), make_array("normal", "Float64", 3, normal)},
                     {{"TIME", w.time}, {"STEP", double(w.step)}});
}

}  // namespace grainlab::app
