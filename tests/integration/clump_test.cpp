// Clumps as rigid bodies against rigid-body theory: a rod and a tetrahedron of spheres come
// to rest on a stable face; a dimer slides down an incline at g (sin - mu cos) and rolls across
// one at g sin / (1 + I / (m r^2)) with the union's axial moment; contacts inside a clump are
// never made; scenario keys and their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>

#include "core/error.hpp"
#include "helpers.hpp"
#include "shapes/clump.hpp"

namespace grainlab::test {
namespace {

constexpr double kR = 1e-3;  // member radius [m]

std::string clump_world(const std::string& clump, const std::string& particle, const std::string& sim,
                        double friction = 0.5) {
  return fmt::format(R"([simulation]
{}
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "m"
density = 2500
normal_stiffness = 2e4
restitution = 0.3
friction = {}
[[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "m"
{}
[[particle]]
material = "m"
{}
)",
                     sim, friction, clump, particle);
}

void run(World& w, std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step(w);
}

// Members touching the floor (z within 1 % of r of resting on it).
int touching_members(const World& w) {
  int n = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) n += w.particles.pos[i].z < kR * 1.01;
  return n;
}

TEST(Clump, RodDroppedTiltedFallsOverAndLiesOnAllThreeMembers) {
  const std::string rod = fmt::format("[[clump]]\nname = \"rod\"\nmembers = [[0, 0, {0}, {1}], [0, 0, 0, {1}], [0, 0, {2}, {1}]]\n",
                                      -1.5 * kR, kR, 1.5 * kR);
  // Axis tilted 20 degrees from the vertical (standing on end is an unstable equilibrium).
  const double h = std::sin(10.0 * M_PI / 180), c = std::cos(10.0 * M_PI / 180);
  auto sc = scenario(clump_world(rod, fmt::format("clump = \"rod\"\nposition = [0, 0, {}]\norientation = [{}, 0, {}, 0]", 4 * kR, c, h),
                                 "dt = 5e-6\nsteps = 1\nlocal_damping = 0.2"));
  World& w = sc.world;
  ASSERT_EQ(w.clumps.size(), 1u);
  ASSERT_EQ(w.particles.size(), 3u);
  prepare(w);
  run(w, 80000);
  EXPECT_EQ(touching_members(w), 3);
  const Vec3 axis = rotate(w.clumps.body.ori[0], Vec3{1, 0, 0});  // the principal axis of least inertia
  EXPECT_LT(std::fabs(axis.z), 1e-3) << "the rod should lie flat";
  EXPECT_LT(diagnose(w).kinetic_energy + diagnose(w).rotational_energy, 1e-12);
  EXPECT_TRUE(w.contacts.size() == 0) << "members of one clump are never a candidate pair";
}

TEST(Clump, TetrahedronComesToRestOnAFace) {
  // Four members on the vertices of a regular tetrahedron of edge 1.2 r (they overlap),
  // dropped at an arbitrary orientation: it settles on three members with the centroid
  // above their triangle.
  const double a = 1.2 * kR / std::sqrt(8.0);  // vertices (+-a, +-a, +-a) with an even number of minus signs
  const std::string tet = fmt::format(
      "[[clump]]\nname = \"tet\"\nmembers = [[{0}, {0}, {0}, {1}], [{0}, {2}, {2}, {1}], [{2}, {0}, {2}, {1}], [{2}, {2}, {0}, {1}]]\n",
      a, kR, -a);
  const Quat q = normalized(Quat{0.9, 0.3, -0.2, 0.4});
  auto sc = scenario(clump_world(tet, fmt::format("clump = \"tet\"\nposition = [0, 0, {}]\norientation = [{}, {}, {}, {}]",
                                                  4 * kR, q.w, q.x, q.y, q.z),
                                 "dt = 5e-6\nsteps = 1\nlocal_damping = 0.2"));
  World& w = sc.world;
  prepare(w);
  run(w, 80000);
  EXPECT_EQ(touching_members(w), 3);
  // Centroid inside the triangle of the three lowest members (barycentric coordinates > 0).
  std::vector<Vec3> low;
  for (std::size_t i = 0; i < 4; ++i)
    if (w.particles.pos[i].z < kR * 1.01) low.push_back(w.particles.pos[i]);
  ASSERT_EQ(low.size(), 3u);
  const Vec3 x = w.clumps.body.pos[0];
  auto side = [&](const Vec3& p, const Vec3& q0, const Vec3& q1) {
    return (q1.x - q0.x) * (p.y - q0.y) - (q1.y - q0.y) * (p.x - q0.x);
  };
  const double s0 = side(x, low[0], low[1]), s1 = side(x, low[1], low[2]), s2 = side(x, low[2], low[0]);
  EXPECT_TRUE((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0));
  EXPECT_LT(diagnose(w).kinetic_energy + diagnose(w).rotational_energy, 1e-12);
}

// A dimer of two members at y = +-0.6 r on an incline (gravity tilted by theta about y, so
// that +x is downhill). Returns the mean downhill acceleration over [t1, t2] and the clump.
struct Incline {
  double accel;
  double spin;  // |omega| at the end [rad/s]
  double axial_inertia_ratio;  // I_axis / (m r^2)
};
Incline incline(double theta_deg, double mu, bool axis_across) {
  const double th = theta_deg * M_PI / 180, g = 9.81;
  const std::string dimer =
      axis_across ? fmt::format("[[clump]]\nname = \"d\"\nmembers = [[0, {0}, 0, {1}], [0, {2}, 0, {1}]]\n", 0.6 * kR, kR, -0.6 * kR)
                  : fmt::format("[[clump]]\nname = \"d\"\nmembers = [[{0}, 0, 0, {1}], [{2}, 0, 0, {1}]]\n", 0.6 * kR, kR, -0.6 * kR);
  // Resting on the plane under the normal load m g cos(theta) / 2 per member, about 1e-3 r deep.
  auto sc = scenario(clump_world(dimer, fmt::format("clump = \"d\"\nposition = [0, 0, {}]", kR * (1 - 1e-3)),
                                 fmt::format("dt = 2e-6\nsteps = 1\ngravity = [{}, 0, {}]", g * std::sin(th), -g * std::cos(th)), mu));
  World& w = sc.world;
  prepare(w);
  run(w, 5000);  // settle into rolling or sliding
  const double v1 = w.clumps.body.vel[0].x, t1 = w.time;
  run(w, 20000);
  Incline r;
  r.accel = (w.clumps.body.vel[0].x - v1) / (w.time - t1);
  r.spin = norm(w.clumps.body.omega[0]);
  r.axial_inertia_ratio = w.clumps.body.inertia[0].x / (w.clumps.body.mass[0] * kR * kR);
  return r;
}

TEST(Clump, DimerSlidesAlongAnInclineAtRigidBodyRate) {
  // Axis along the slope: it cannot roll, so it slides at g (sin - mu cos) once tan > mu.
  const double th = 30 * M_PI / 180, mu = 0.3;
  const Incline r = incline(30, mu, false);
  EXPECT_NEAR(r.accel, 9.81 * (std::sin(th) - mu * std::cos(th)), 1e-4 * 9.81);  // measured: 1e-7
  EXPECT_LT(r.spin, 1e-6);
}

TEST(Clump, DimerRollsAcrossAnInclineWithTheUnionsAxialInertia) {
  // Axis across the slope: rolling without slip while tan(theta) <= mu (1 + m r^2 / I), at
  // a = g sin / (1 + I / (m r^2)), I the axial moment of the union (not 2/5 m r^2).
  const double th = 10 * M_PI / 180;
  const Incline r = incline(10, 0.5, true);
  ASSERT_GT(r.axial_inertia_ratio, 0.2);
  EXPECT_NEAR(r.axial_inertia_ratio, 0.4, 0.1);
  const double expected = 9.81 * std::sin(th) / (1 + r.axial_inertia_ratio);
  EXPECT_NEAR(r.accel, expected, 1e-4 * expected);  // measured: 1e-6
  // The union's moment differs from a sphere's 2/5 (0.4206 here): the test tells them apart.
  EXPECT_GT(std::fabs(r.axial_inertia_ratio - 0.4), 0.01);
}

TEST(Clump, ScenarioErrorsNameTheKey) {
  auto bad = [](const std::string& clump, const std::string& particle) {
    try {
      scenario(clump_world(clump, particle, "dt = 1e-6\nsteps = 1"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string ok = "[[clump]]\nname = \"d\"\nmembers = [[0, 0, 0, 1e-3], [1e-3, 0, 0, 1e-3]]\n";
  EXPECT_NE(bad(ok, "clump = \"e\"\nposition = [0, 0, 0.01]").find("unknown clump \"e\"; defined: \"d\""), std::string::npos);
  EXPECT_NE(bad("[[clump]]\nname = \"d\"\nmembers = [[0, 0, 0, -1e-3]]\n", "clump = \"d\"\nposition = [0, 0, 0.01]").find(
                "row 1: the radius"),
            std::string::npos);
  EXPECT_NE(bad("[[clump]]\nname = \"d\"\nmembers = [[0, 0, 1e-3]]\n", "clump = \"d\"\nposition = [0, 0, 0.01]").find(
                "row 1 must be an array of 4 numbers"),
            std::string::npos);
  EXPECT_NE(bad(ok, "clump = \"d\"\nradius = 1e-3\nposition = [0, 0, 0.01]").find("not several"), std::string::npos);
  EXPECT_NE(bad(ok + "mass_properties = \"given\"\nvolume = 1e-9\ncentroid = [0, 0, 0]\ninertia = [1, 1, 3, 0, 0, 0]\n",
                "clump = \"d\"\nposition = [0, 0, 0.01]")
                .find("is not the inertia tensor of a body"),
            std::string::npos);
}

TEST(Clump, GivenMassPropertiesAreUsed) {
  // A dimer whose mass properties are given (e.g. from the shape it replaces): the body takes
  // them, the members keep their positions.
  const std::string given =
      "[[clump]]\nname = \"d\"\nmembers = [[0, 0, 0, 1e-3], [1e-3, 0, 0, 1e-3]]\nmass_properties = \"given\"\n"
      "volume = 5e-9\ncentroid = [5e-4, 0, 0]\ninertia = [2e-15, 3e-15, 3e-15, 0, 0, 0]\n";
  auto sc = scenario(clump_world(given, "clump = \"d\"\nposition = [0, 0, 0.01]", "dt = 1e-6\nsteps = 1"));
  const World& w = sc.world;
  EXPECT_DOUBLE_EQ(w.clumps.body.mass[0], 2500 * 5e-9);
  EXPECT_NEAR(w.clumps.body.pos[0].x, 5e-4, 1e-18);
  EXPECT_NEAR(w.clumps.body.inertia[0].x, 2500 * 2e-15, 1e-24);
  EXPECT_NEAR(w.particles.pos[1].x - w.particles.pos[0].x, 1e-3, 1e-15);
}

}  // namespace
}  // namespace grainlab::test
