// The free-rotating platen: pushed down by its ram onto an eccentric support it tilts (towards
// the free side), onto a symmetric one it stays level, and the ram tip (pivot) never moves
// laterally; the face stays at the arm's distance from the pivot.
#include <gtest/gtest.h>

#include <cmath>

#include "boundaries/pivot.hpp"
#include "helpers.hpp"
#include "sim/step.hpp"

namespace grainlab::test {
namespace {

// Fixed spheres (r 1 mm) at the given x under a platen at z = 1.05 mm (normal -z).
World platen_over(std::initializer_list<double> xs) {
  std::string toml = R"([simulation]
steps = 1
dt = 1e-6
gravity = [0, 0, 0]
[contact]
normal = "linear"
damping = "none"
tangential = "none"
[[material]]
name = "m"
density = 2650
normal_stiffness = 1e5
[[wall]]
name = "top"
type = "plane"
point = [0, 0, 0.00105]
normal = [0, 0, -1]
material = "m"
)";
  for (double x : xs)
    toml += "[[particle]]\nmaterial = \"m\"\nradius = 0.001\nfixed = true\nposition = [" + std::to_string(x) + ", 0, 0]\n";
  return scenario(toml).world;
}

double run_tilt(World& w, PivotedWall& pw, int steps, double& max_load) {
  prepare(w);
  max_load = 0;
  for (int s = 0; s < steps; ++s) {
    drive_pivoted_wall(pw, w.walls[0], {0, 0, -0.01}, w.dt);  // the ram goes down at 1 cm/s
    step(w);
    max_load = std::max(max_load, std::fabs(w.walls[0].force.z));
    // The pivot stays on the ram's line; the face at the arm's distance.
    EXPECT_EQ(pw.pivot.x, 0.0);
    EXPECT_EQ(pw.pivot.y, 0.0);
  }
  const Wall& top = w.walls[0];
  EXPECT_NEAR(norm(top.point - pw.pivot) / pw.arm, 1.0, 1e-3);
  return std::atan2(top.normal.x, -top.normal.z);  // tilt about y, + when the normal leans to +x
}

TEST(PivotedPlaten, EccentricLoadTiltsSymmetricLoadDoesNot) {
  const double arm = 0.005;
  {
    World w = platen_over({0.003});  // a support under +x only
    PivotedWall pw{{0, 0, 0.00105 + arm}, {0, 0, 1}, arm, disk_inertia_about_face(0.006, arm, 7850), {}};
    double load = 0;
    const double tilt = run_tilt(w, pw, 8000, load);
    // The support pushes the +x side up: the platen turns about -y, so its (downward) normal
    // leans towards +x.
    EXPECT_GT(tilt, 1e-3) << "tilts";
    EXPECT_GT(load, 0.1);
  }
  {
    World w = platen_over({-0.003, 0.003});
    PivotedWall pw{{0, 0, 0.00105 + arm}, {0, 0, 1}, arm, disk_inertia_about_face(0.006, arm, 7850), {}};
    double load = 0;
    const double tilt = run_tilt(w, pw, 8000, load);
    EXPECT_LT(std::fabs(tilt), 1e-9) << "stays level";
    EXPECT_GT(load, 0.1);
  }
}

// A load F up at the distance e from the axis along the face (the point tilts with the face):
// about the pivot its lever arm is e cos(theta) + arm sin(theta), so
//   I theta'' = F (e cos(theta) + arm sin(theta)),
// solved here by RK4 on a fine step; the platen (semi-implicit Euler) follows it to O(dt),
// and its face stays on the circle of radius arm about the pivot. The inertia is that of the
// study's platen (Table 1: radius 7.5 mm, height 11.4 mm, density 2500).
TEST(PivotedPlaten, TiltUnderAnEccentricLoadFollowsTheRigidBodyEquationAboutThePivot) {
  World w = platen_over({0.1});  // (a particle far from the platen: the load is set by hand)
  const double arm = 0.0114, inertia = disk_inertia_about_face(0.0075, arm, 2500);
  const double m = 2500 * 3.14159265358979323846 * 0.0075 * 0.0075 * arm;
  EXPECT_NEAR(inertia, m * (0.0075 * 0.0075 / 4 + arm * arm / 3), 1e-15);  // disk about a face point
  PivotedWall pw{{0, 0, 0.00105 + arm}, {0, 0, 1}, arm, inertia, {}};
  prepare(w);
  const double F = 0.02, e = 0.004;
  const int n = 4000;
  for (int s = 0; s < n; ++s) {
    Wall& top = w.walls[0];
    const Vec3 along = cross(Vec3{0, 1, 0}, -1.0 * top.normal);  // the face's x axis
    top.force = {0, 0, F};
    top.torque = cross(e * along, top.force);  // about the face centre
    drive_pivoted_wall(pw, top, {0, 0, 0}, w.dt);
    step(w);
  }
  const Wall& top = w.walls[0];
  const double t_end = n * w.dt;
  double th = 0, om = 0;  // the reference
  const int k = 100000;
  const double h = t_end / k;
  auto acc = [&](double x) { return F * (e * std::cos(x) + arm * std::sin(x)) / inertia; };
  for (int s = 0; s < k; ++s) {
    const double k1x = om, k1v = acc(th);
    const double k2x = om + 0.5 * h * k1v, k2v = acc(th + 0.5 * h * k1x);
    const double k3x = om + 0.5 * h * k2v, k3v = acc(th + 0.5 * h * k2x);
    const double k4x = om + h * k3v, k4v = acc(th + h * k3x);
    th += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    om += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  const double theta = std::atan2(top.normal.x, -top.normal.z);
  EXPECT_GT(theta, 1e-4);
  EXPECT_NEAR(theta / th, 1.0, 2.0 / n);
  EXPECT_NEAR(norm(pw.omega) / om, 1.0, 2.0 / n);
  // Without the lever arm's growth (theta = 1/2 e F t^2 / I) it would be off by more.
  EXPECT_GT(th / (0.5 * e * F / inertia * t_end * t_end) - 1, 4.0 / n);
  EXPECT_NEAR(norm(top.point - pw.pivot) / arm, 1.0, 1e-9);
  EXPECT_NEAR(top.point.x, arm * std::sin(theta), 1e-6 * arm * theta);
}

}  // namespace
}  // namespace grainlab::test
