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

}  // namespace
}  // namespace grainlab::test
