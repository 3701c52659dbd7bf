// Triangle-mesh walls against their analytic counterparts: a sphere rolling across a
// triangulated plane (across edges and through vertices) follows the analytic plane's
// trajectory; a sphere in a rotating triangulated drum follows the analytic cylinder within
// the facets' sagitta; a sphere pressed on a rotating vane moves with it and loads it with
// the torque of its weight; an empty rotating mesh carries no load; a level-set grain's nodes
// see a triangulated plane as the plane; closedness errors name the facet.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "core/error.hpp"
#include "helpers.hpp"
#include "narrowphase/levelset_levelset.hpp"
#include "shapes/sources.hpp"
#include "shapes/triangle_mesh.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

std::string temp_stl(const shapes::TriangleMesh& m, const std::string& name) {
  const std::string path = (fs::temp_directory_path() / ("grainlab_" + name + ".stl")).string();
  shapes::write_stl(m, path);
  return path;
}

const char* kSteel = R"(
[contact]
normal = "hertz"
tangential = "mindlin"
rolling = "epsd"
[[material]]
name = "m"
density = 7800
youngs_modulus = 2e8
poisson_ratio = 0.3
restitution = 0.6
friction = 0.3
rolling_friction = 0.05
)";

std::string world(const std::string& wall, const std::string& particle, const std::string& sim) {
  return fmt::format("[simulation]\n{}\n{}\n[[wall]]\nname = \"w\"\nmaterial = \"m\"\n{}\n[[particle]]\nmaterial = \"m\"\n{}\n",
                     sim, kSteel, wall, particle);
}

double rel(const Vec3& a, const Vec3& b, double scale) { return norm(a - b) / scale; }

// Runs the two worlds side by side and returns the largest relative difference of position,
// velocity, spin and wall force over all steps.
struct Compare {
  double pos = 0, vel = 0, omega = 0, force = 0;
};
Compare side_by_side(World& a, World& b, int steps, double length, double speed, double spin, double load) {
  Compare c;
  prepare(a);
  prepare(b);
  for (int s = 0; s < steps; ++s) {
    step(a);
    step(b);
    c.pos = std::max(c.pos, rel(a.particles.pos[0], b.particles.pos[0], length));
    c.vel = std::max(c.vel, rel(a.particles.vel[0], b.particles.vel[0], speed));
    c.omega = std::max(c.omega, rel(a.particles.omega[0], b.particles.omega[0], spin));
    c.force = std::max(c.force, rel(a.walls[0].force, b.walls[0].force, load));
  }
  return c;
}

TEST(MeshWall, SphereRollsAcrossATriangulatedPlaneAsOnTheAnalyticPlane) {
  // Triangles of 2 mm under a sphere of 5 mm: it touches the plane through faces, across
  // edges and (on the y = 0 line) through vertices, and goes from sliding to rolling.
  const double r = 0.005;
  // y0 = 0: the foot point runs along edges and through vertices; 0.7 mm: across edges.
  for (const auto& [alternate, y0] : {std::pair{false, 0.0}, std::pair{true, 0.0007}}) {
    const std::string stl = temp_stl(
        shapes::make_plane_mesh({-0.02, -0.02, 0}, {0.4, 0, 0}, {0, 0.04, 0}, 200, 20, alternate), "plane");
    {
      const std::string sphere = fmt::format(
          "radius = {}\nposition = [0, {}, {}]\nvelocity = [0.6, 0.15, 0]\nangular_velocity = [3, 0, -20]", r, y0, r - 1e-6);
      const std::string sim = "dt = 2e-6\nsteps = 1";
      auto analytic = scenario(world("type = \"plane\"\nnormal = [0, 0, 1]", sphere, sim));
      auto mesh = scenario(world(fmt::format("type = \"mesh\"\nfile = \"{}\"", stl), sphere, sim));
      const double weight = 7800 * 4.0 / 3.0 * M_PI * r * r * r * 9.81;
      const Compare c = side_by_side(analytic.world, mesh.world, 60000, r, 0.6, 0.6 / r, weight);
      EXPECT_LT(c.pos, 1e-9) << "alternate " << alternate << " y0 " << y0;
      std::printf("[ measured ] plane vs mesh: pos %.3g vel %.3g omega %.3g force %.3g\n", c.pos, c.vel, c.omega, c.force);
      EXPECT_LT(c.vel, 1e-9);
      EXPECT_LT(c.omega, 1e-9);
      EXPECT_LT(c.force, 1e-9);
      // It crossed many triangles, and went from sliding to rolling on them.
      EXPECT_GT(mesh.world.particles.pos[0].x, 0.03);
      const Vec3 v = mesh.world.particles.vel[0], w = mesh.world.particles.omega[0];
      const Vec3 slip = v + cross(w, Vec3{0, 0, -r});
      EXPECT_LT(norm(slip), 1e-3 * norm(v));
    }
    fs::remove(stl);
  }
}

TEST(MeshWall, SphereInARotatingTriangulatedDrumFollowsTheAnalyticCylinder) {
  // A sphere inside a drum (R 30 mm, 240 facets around) turning at 2 rad/s, gravity -y: friction
  // drags it up the side and it rolls back, as in the analytic cylinder up to what the facets
  // change: its distance from the axis by at most their sagitta R (1 - cos(pi / 240)) = 2.6 um,
  // the local slope by at most half a facet's angle, pi / 240, and so its angular position by at
  // most that and the torque on the drum by at most m g R sin(pi / 240). It touches one place.
  const double R = 0.03, r = 0.002, sag = R * (1 - std::cos(M_PI / 240));
  const std::string sphere = fmt::format("radius = {}\nposition = [0, {}, 0.01]", r, -(R - r) + 1e-6);
  const std::string sim = "dt = 2e-6\nsteps = 1\ngravity = [0, -9.81, 0]";
  auto analytic = scenario(world("type = \"cylinder\"\nradius = 0.03\nlength = 0.02\nangular_velocity = [0, 0, 2]", sphere, sim));
  auto mesh = scenario(world("type = \"mesh\"\nshape = \"cylinder\"\nradius = 0.03\nlength = 0.02\nsegments = [240, 4]\n"
                             "angular_velocity = [0, 0, 2]",
                             sphere, sim));
  World& a = analytic.world;
  World& b = mesh.world;
  prepare(a);
  prepare(b);
  double max_angle = 0, max_radial = 0, torque_a = 0, torque_b = 0, peak = 0;
  int most_places = 0;
  const int steps = 100000;
  for (int s = 0; s < steps; ++s) {
    step(a);
    step(b);
    int places = 0;
    for (double o : b.wall_contacts.overlap) places += o > 0;
    most_places = std::max(most_places, places);
    const Vec3 xa = a.particles.pos[0], xb = b.particles.pos[0];
    max_angle = std::max(max_angle, std::fabs(std::atan2(xa.x, -xa.y) - std::atan2(xb.x, -xb.y)));
    max_radial = std::max(max_radial, std::fabs(std::hypot(xa.x, xa.y) - std::hypot(xb.x, xb.y)));
    peak = std::max(peak, std::fabs(std::atan2(xa.x, -xa.y)));
    torque_a += a.walls[0].torque.z;
    torque_b += b.walls[0].torque.z;
  }
  EXPECT_GT(peak, 0.05) << "the drum should have dragged the sphere up its side";
  std::printf("[ measured ] drum: angle %.3g rad (bound %.3g), radial %.3g m (sagitta %.3g), torque %.4g vs %.4g N m\n",
              max_angle, M_PI / 240, max_radial, sag, torque_b / steps, torque_a / steps);
  EXPECT_EQ(most_places, 1);
  EXPECT_LT(max_radial, sag + 1e-7);
  EXPECT_LT(max_angle, M_PI / 240);
  const double m = 7800 * 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(torque_b / steps, torque_a / steps, m * 9.81 * R * std::sin(M_PI / 240));
}

TEST(MeshWall, RotatingMeshInAnEmptyDomainCarriesNoLoad) {
  auto sc = scenario(world("type = \"mesh\"\nshape = \"box\"\nmin = [-0.01, -0.001, 0]\nmax = [0.01, 0, 0.005]\n"
                           "angular_velocity = [0, 0, 5]",
                           "radius = 0.001\nposition = [0.5, 0.5, 0.5]", "dt = 1e-5\nsteps = 1\ngravity = [0, 0, 0]"));
  World& w = sc.world;
  prepare(w);
  for (int s = 0; s < 2000; ++s) step(w);
  EXPECT_EQ(norm(w.walls[0].force), 0.0);
  EXPECT_EQ(norm(w.walls[0].torque), 0.0);
  // The mesh turned by omega t about its point.
  const Vec3 x = rotate(w.walls[0].orientation, Vec3{1, 0, 0});
  EXPECT_NEAR(std::atan2(x.y, x.x), 5 * w.time, 1e-9);
}

TEST(MeshWall, SpherePressedOnARotatingVaneMovesWithItAndLoadsItsTorque) {
  // A vane (a plate whose face y = 0 passes through the axis z) turning at 2 rad/s; a sphere at
  // x = 10 mm pressed on the face by gravity -y. The sphere moves with the vane's face (velocity
  // omega x r), the vane carries the torque of its weight about the axis, -m g x, and the
  // analytic plane turning about the same axis gives the same bits to 1e-9.
  const double r = 0.001, x0 = 0.01, om = 2, g = 9.81;
  const std::string sphere = fmt::format("radius = {}\nposition = [{}, {}, 0.0025]", r, x0, r - 1e-7);
  const std::string sim = fmt::format("dt = 1e-6\nsteps = 1\ngravity = [0, {}, 0]", -g);
  auto vane = scenario(world(fmt::format("type = \"mesh\"\nshape = \"box\"\nmin = [-0.001, -0.001, 0]\nmax = [0.02, 0, 0.005]\n"
                                         "angular_velocity = [0, 0, {}]",
                                         om),
                             sphere, sim));
  auto plane = scenario(world(fmt::format("type = \"plane\"\nnormal = [0, 1, 0]\nangular_velocity = [0, 0, {}]", om), sphere, sim));
  const double m = 7800 * 4.0 / 3.0 * M_PI * r * r * r;
  const Compare c = side_by_side(plane.world, vane.world, 20000, r, om * x0, om, m * g);
  EXPECT_LT(c.pos, 1e-9);
  EXPECT_LT(c.vel, 1e-9);
  EXPECT_LT(c.force, 1e-9);
  std::printf("[ measured ] vane vs plane: pos %.3g vel %.3g force %.3g\n", c.pos, c.vel, c.force);
  const World& w = vane.world;
  const Vec3 x = w.particles.pos[0], v = w.particles.vel[0];
  const Vec3 surface = cross(Vec3{0, 0, om}, x);  // the vane's velocity at the sphere's centre
  EXPECT_LT(norm(v - surface), 0.01 * norm(surface));
  // About the axis: the sphere's weight at radius x, plus what accelerates it (small).
  EXPECT_NEAR(w.walls[0].torque.z, -m * g * x.x, 0.02 * m * g * x.x);
}

TEST(MeshWall, GrainNodesSeeATriangulatedPlaneAsThePlane) {
  // The same nodes penetrate, by the same depths, whatever triangle they are over.
  const Vec3 ax{1.0, 0.7, 0.5};
  const shapes::LevelSetShape g = shapes::make_level_set_shape("e", shapes::ellipsoid_implicit(ax), -1.0 * ax, ax, 0.05, 1500);
  const shapes::TriangleMesh plane = shapes::make_plane_mesh({-3, -3, 0}, {6, 0, 0}, {0, 6, 0}, 13, 11, true);
  std::vector<std::uint32_t> all(plane.size());
  for (std::uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  for (int trial = 0; trial < 20; ++trial) {
    const narrowphase::Pose pose{{0.1 * trial - 1, 0.05 * trial, 0.42 + 0.003 * trial},
                                 quat_from_rotation_vector({0.3 * trial, -0.1 * trial, 0.2})};
    const auto a = narrowphase::levelset_plane(g, pose, {0, 0, 0}, {0, 0, 1});
    const auto b = narrowphase::levelset_mesh(g, pose, plane, {{0, 0, 0}, Quat{}}, all);
    ASSERT_EQ(a.touching, b.touching) << trial;
    if (!a.touching) continue;
    EXPECT_NEAR(b.volume, a.volume, 1e-12 * a.volume);
    EXPECT_LT(norm(b.normal - a.normal), 1e-12);
    EXPECT_LT(norm(b.point - a.point), 1e-12);
  }
}

TEST(MeshWall, OpenMeshThatMustBeClosedNamesTheFacet) {
  shapes::TriangleMesh box = shapes::make_box_mesh({0, 0, 0}, {1, 1, 1}, true);
  box.triangles.erase(box.triangles.begin() + 4);
  shapes::finalize(box);
  const std::string stl = temp_stl(box, "open_box");
  try {
    scenario(world(fmt::format("type = \"mesh\"\nfile = \"{}\"\nclosed = true", stl), "radius = 0.01\nposition = [0.5, 0.5, 0.5]",
                   "dt = 1e-6\nsteps = 1"));
    ADD_FAILURE() << "an open mesh passed as closed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("facet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("closed"), std::string::npos) << e.what();
  }
  fs::remove(stl);
}

}  // namespace
}  // namespace grainlab::test
