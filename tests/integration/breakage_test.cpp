// [breakage]: crushable disc clumps (sim/breakage.hpp). The particle stress against the mean
// stress of the elastic solution of a diametrally loaded grain (the Brazilian test); the split
// line along the largest force; a split conserves mass, momentum and angular momentum and its
// fragments do not push each other apart; Weibull strengths with their size effect; the same
// breakage sequence on 1 and 2 threads and across a restart; bad keys refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "app/runner.hpp"
#include "core/error.hpp"
#include "helpers.hpp"
#include "shapes/clump.hpp"
#include "sim/breakage.hpp"
#include "sim/topology.hpp"

namespace grainlab::test {
namespace {

constexpr double kPi = 3.141592653589793;

// One regular polygon of `n` vertices (angle and radial noise 0) of area-equivalent radius 10 mm,
// meshed into cells of at most 4 mm, in a 2D world of frictionless rock (contacts normal only
// at rest), with two plane walls to load it.
std::string one_polygon(int n, const std::string& extra = "") {
  return fmt::format(R"([simulation]
dimension = 2
steps = 10
dt = 1e-6
seed = 3
gravity = [0, 0, 0]
[contact]
normal = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e9
restitution = 0.5
friction = 0.0
[[wall]]
name = "bottom"
type = "plane"
point = [0, -0.5, 0]
normal = [0, 1, 0]
material = "rock"
[[wall]]
name = "top"
type = "plane"
point = [0, 0.5, 0]
normal = [0, -1, 0]
material = "rock"
[[generate]]
count = 1
material = "rock"
radius_range = [0.01, 0.01]
region = "box"
min = [-0.02, -0.02, 0]
max = [0.02, 0.02, 0]
polygon = {{ vertices = [{}, {}], angle_noise = 0.0, radial_noise = 0.0, mesh_size = 0.004 }}
{}
)",
                     n, n, extra);
}

// Puts the grain at the origin, turned by `turn` [rad], and the walls across the direction
// `n_dir` (unit, in the plane) so that each overlaps the grain's outermost disc by `overlap`.
// Returns the distance between the two planes [m].
double squeeze(World& w, const Vec3& n_dir, double turn, double overlap) {
  ClumpStore& c = w.clumps;
  c.body.pos[0] = {0, 0, 0};
  c.body.ori[0] = Quat{std::cos(0.5 * turn), 0, 0, std::sin(0.5 * turn)} * c.body.ori[0];
  c.body.vel[0] = {};
  c.body.omega[0] = {};
  update_derived(w);
  double low = 0, high = 0;  // the grain's extent along n_dir, each side's outermost disc
  for (std::uint32_t k = c.member_start[0]; k < c.member_start[1]; ++k) {
    const std::uint32_t i = w.particles.find(c.member_id[k]);
    low = std::min(low, dot(w.particles.pos[i], n_dir) - w.particles.radius[i]);
    high = std::max(high, dot(w.particles.pos[i], n_dir) + w.particles.radius[i]);
  }
  w.walls[0].point = (low + overlap) * n_dir;
  w.walls[0].normal = n_dir;
  w.walls[1].point = (high - overlap) * n_dir;
  w.walls[1].normal = -1.0 * n_dir;
  prepare(w);
  return high - low - 2 * overlap;
}

TEST(Breakage, ParticleStressOfADiscIsTheBrazilianTestsMeanStress) {
  // A clump of one disc of diameter D between two walls pressing it with line loads P = F / t:
  // the mean of the elastic (Hertz 1883, Frocht) stress field over the disc is 4 P / (pi D) along
  // the load and 0 across it, exactly (the mean-stress theorem), so tau = 2 P / (pi D).
  std::string text = one_polygon(6);
  text.replace(text.find("[[generate]]"), std::string::npos, R"([[clump]]
name = "disc"
members = [[0, 0, 0.01]]
[[particle]]
clump = "disc"
position = [0, 0, 0]
material = "rock"
)");
  for (const double angle : {0.5 * kPi, kPi / 6}) {
    auto sc = scenario(text);
    World& w = sc.world;
    const Vec3 n{std::cos(angle), std::sin(angle), 0};
    squeeze(w, n, 0.0, 2e-6);
    const double f = dot(w.walls[0].force, -1.0 * n), p = f / w.thickness, d = 0.02;
    ASSERT_GT(f, 0);
    const breakage::GrainLoad g = breakage::grain_load(w, 0);
    const double s = 4 * p / (kPi * d);
    EXPECT_NEAR(breakage::grain_diameter(w, 0), d, 1e-12);
    // (contact points mid-overlap: the load lines are D - overlap apart, 1e-4 D)
    EXPECT_NEAR(g.sxx, s * n.x * n.x, 2e-4 * s) << angle;
    EXPECT_NEAR(g.syy, s * n.y * n.y, 2e-4 * s) << angle;
    EXPECT_NEAR(g.sxy, s * n.x * n.y, 2e-4 * s) << angle;
    EXPECT_NEAR(g.tau, 0.5 * s, 2e-4 * s) << angle;
    EXPECT_EQ(g.contacts, 2u);
  }
}

TEST(Breakage, ParticleStressOfAPolygonUnderDiametralLoad) {
  // Two opposite walls press a near-circular grain (a regular 24-gon of its mesh's discs) on its
  // outermost discs along the load, with forces F_0 and F_1 of mean F: nearly the disc's
  // 4 P / (pi D) n n (P = F / t), within 5 %: the two discs are not quite opposite nor of one
  // size (the grain is a little off equilibrium) and the 24-gon is not a disc.
  for (const double angle : {0.5 * kPi, kPi / 6}) {
    auto sc = scenario(one_polygon(24));
    World& w = sc.world;
    const Vec3 n{std::cos(angle), std::sin(angle), 0};
    const double h = squeeze(w, n, 0.3, 2e-6);
    // (the grain pushes the first wall away along -n, the second along n; the two outermost
    // discs need not be of one size, so the forces differ a little: their mean is the load)
    const double f0 = dot(w.walls[0].force, -1.0 * n), f1 = dot(w.walls[1].force, n), f = 0.5 * (f0 + f1);
    ASSERT_GT(f0, 0);
    ASSERT_GT(f1, 0);
    EXPECT_NEAR(f1, f0, 0.5 * f0);
    const breakage::GrainLoad g = breakage::grain_load(w, 0);
    const double d = breakage::grain_diameter(w, 0), s = 4 * f / w.thickness / (kPi * d);
    EXPECT_NEAR(h, d, 0.02 * d);
    EXPECT_NEAR(g.sxx, s * n.x * n.x, 0.05 * s) << angle;
    EXPECT_NEAR(g.syy, s * n.y * n.y, 0.05 * s) << angle;
    EXPECT_NEAR(g.sxy, s * n.x * n.y, 0.05 * s) << angle;
    EXPECT_NEAR(g.tau, 0.5 * s, 0.05 * s) << angle;
    // The largest force is one of the walls', along the load.
    EXPECT_NEAR(std::fabs(dot(normalized(g.largest), n)), 1.0, 1e-9);
    EXPECT_GE(g.contacts, 2u);
  }
}

TEST(Breakage, ParticleStressAcrossAPeriodicBoundaryIsTheSame) {
  // A disc clump pressed by two free discs along x, once in the middle of a cell periodic in x
  // and once with one contact across the cell's boundary: the same stress (the lever arm is the
  // minimum image's, not a period long).
  auto load_at = [](double x) {
    auto sc = scenario(R"([simulation]
dimension = 2
steps = 1
dt = 1e-6
gravity = [0, 0, 0]
periodic = ["x"]
domain_min = [0, -0.05, 0]
domain_max = [0.1, 0.05, 0]
[contact]
normal = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e9
restitution = 0.5
friction = 0.0
[[clump]]
name = "disc"
members = [[0, 0, 0.01]]
[[particle]]
position = [0.0351, 0, 0]
radius = 0.005
material = "rock"
[[particle]]
position = [0.0649, 0, 0]
radius = 0.005
material = "rock"
[[particle]]
clump = "disc"
position = [0.05, 0, 0]
material = "rock"
)");  // (the free discs first: smaller ids, so they are the contacts' a side)
    World& w = sc.world;
    // Shift everything by x - 0.05 (wrapped into the cell by prepare()).
    for (std::size_t i = 0; i < w.particles.size(); ++i) w.particles.pos[i].x += x - 0.05;
    w.clumps.body.pos[0].x += x - 0.05;
    prepare(w);
    return breakage::grain_load(w, 0);
  };
  const breakage::GrainLoad inside = load_at(0.05), across = load_at(0.094);
  ASSERT_EQ(inside.contacts, 2u);
  ASSERT_EQ(across.contacts, 2u);
  EXPECT_GT(inside.sxx, 0);
  EXPECT_NEAR(across.sxx, inside.sxx, 1e-9 * inside.sxx);
  EXPECT_NEAR(across.tau, inside.tau, 1e-9 * inside.tau);
}

// The members of the two fragments (ids) lie on either side of the line through x along e.
void expect_sides(const World& w, const std::array<std::uint32_t, 2>& ids, const Vec3& x, const Vec3& e) {
  const ClumpStore& c = w.clumps;
  for (int s = 0; s < 2; ++s) {
    const std::uint32_t b = c.body.find(ids[s]);
    ASSERT_NE(b, ParticleStore::kNoSlot);
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      const Vec3 d = w.particles.pos[w.particles.find(c.member_id[k])] - x;
      const double side = e.x * d.y - e.y * d.x;
      if (s == 0) EXPECT_GE(side, 0) << "fragment a, member " << k;
      else EXPECT_LT(side, 0) << "fragment b, member " << k;
    }
  }
}

TEST(Breakage, AFailedGrainSplitsAlongItsLargestForce) {
  // A 9-gon squeezed along 60 degrees off x with a strength below its shear stress splits once,
  // into fragments on either side of the load line through its centroid; they then stay whole
  // (the strength of the fragments is set high through the size effect: k = 10).
  const double angle = kPi / 3;
  const Vec3 n{std::cos(angle), std::sin(angle), 0};
  auto sc = scenario(one_polygon(9, "[breakage]\nstrength = 50\nweibull_modulus = 100\nsize_exponent = 10\n"
                                    "reference_diameter = 0.0201"));
  World& w = sc.world;
  squeeze(w, n, 0.1, 2e-6);
  const std::uint32_t parent = w.clumps.body.id[0];
  const Vec3 x = w.clumps.body.pos[0];
  const double volume = w.clumps.volume[0];
  const std::size_t members = w.particles.size();
  breakage::crush(w);
  ASSERT_EQ(w.breakage.last.size(), 1u);
  const breakage::Split& s = w.breakage.last[0];
  EXPECT_EQ(s.parent, parent);
  EXPECT_NEAR(std::fabs(dot(s.direction, n)), 1.0, 1e-9);
  EXPECT_GT(s.tau, s.strength);
  EXPECT_EQ(w.clumps.size(), 2u);
  EXPECT_EQ(w.particles.size(), members);
  EXPECT_EQ(s.discs[0] + s.discs[1], members);
  EXPECT_EQ(w.breakage.splits, 1u);
  expect_sides(w, s.fragments, x, s.direction);
  // The fragments are whole cells of the polygon: their volumes sum to its volume.
  EXPECT_NEAR(w.clumps.volume[0] + w.clumps.volume[1], volume, 1e-12 * volume);
}

TEST(Breakage, SplitConservesMassAndMomentaAndFragmentsDoNotPushApart) {
  // A 7-gon flying and spinning freely (no contacts) split along an arbitrary line: total mass,
  // linear and angular momentum are the same to round-off; the fragments' mass properties are
  // those of their cells; their overlapping discs exert no force on each other until apart.
  auto sc = scenario(one_polygon(7));
  World& w = sc.world;
  for (Wall& wall : w.walls) wall.active = false;
  w.clumps.body.vel[0] = {0.3, -1.2, 0};
  w.clumps.body.omega[0] = {0, 0, 40};
  prepare(w);
  const Momenta before = total_momenta(w);
  const ClumpShape parent = w.clump_shapes[w.clumps.body.shape[0]];
  TopologyChange change(w);
  const breakage::Fragments f = breakage::split_grain(change, w, 0, normalized(Vec3{0.6, 0.8, 0}));
  ASSERT_TRUE(f.split);
  change.commit();
  const Momenta after = total_momenta(w);
  EXPECT_NEAR(after.mass, before.mass, 1e-13 * before.mass);
  EXPECT_NEAR(norm(after.linear - before.linear), 0, 1e-13 * norm(before.linear));
  EXPECT_NEAR(norm(after.angular - before.angular), 0, 1e-12 * norm(before.angular));
  ASSERT_EQ(w.clumps.size(), 2u);
  double volume = 0;
  for (std::uint32_t c = 0; c < 2; ++c) {
    const ClumpShape& s = w.clump_shapes[w.clumps.body.shape[c]];
    ASSERT_EQ(s.cell.size(), s.offset.size());
    const shapes::MassProperties mp = shapes::cells_mass(s.cell, w.thickness);
    EXPECT_NEAR(mp.volume, s.volume, 1e-12 * s.volume);
    EXPECT_NEAR(norm(mp.centroid), 0, 1e-12);  // (the cells in the body frame: centroid at 0)
    EXPECT_NEAR(mp.principal.z, s.inertia_per_density.z, 1e-10 * s.inertia_per_density.z);
    volume += s.volume;
  }
  EXPECT_NEAR(volume, parent.volume, 1e-12 * parent.volume);
  EXPECT_FALSE(w.neighbors.excluded.empty()) << "the cut runs between overlapping discs";
  for (const Vec3& fc : w.particles.force) EXPECT_EQ(norm(fc), 0.0);
  // They fly on with the parent's rigid motion: no contact force ever, and apart after a while
  // (the exclusions released as each pair stops overlapping).
  w.breakage.enabled = true;  // (only the release; no contacts, nothing breaks)
  w.breakage.weibull_modulus = 1;
  w.breakage.strength = 1;
  for (int k = 0; k < 200; ++k) {
    step(w);
    for (const Vec3& fc : w.particles.force) ASSERT_EQ(norm(fc), 0.0) << "step " << k;
  }
  EXPECT_TRUE(w.breakage.last.empty());
}

TEST(Breakage, WeibullStrengthsWithTheSizeEffect) {
  breakage::Model m;
  m.strength = 2.5e6;
  m.reference_diameter = 0.016;
  m.weibull_modulus = 3;
  m.size_exponent = 0.5;
  m.seed = 11;
  // tau_a = tau_f^0 (d_0 / d)^k.
  EXPECT_DOUBLE_EQ(breakage::characteristic_strength(m, 0.016), 2.5e6);
  EXPECT_NEAR(breakage::characteristic_strength(m, 0.004), 5e6, 1e-6);
  // 37 % (e^-1) of the strengths exceed tau_a, at any size; the mean is tau_a Gamma(1 + 1/m).
  const int n = 40000;
  for (const double d : {0.009, 0.016, 0.021}) {
    const double ta = breakage::characteristic_strength(m, d);
    int above = 0;
    double sum = 0;
    for (int id = 0; id < n; ++id) {
      const double s = breakage::grain_strength(m, std::uint32_t(id), d);
      ASSERT_GT(s, 0);
      above += s > ta;
      sum += s;
    }
    const double p = std::exp(-1.0), sd = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(double(above) / n, p, 4 * sd) << d;
    EXPECT_NEAR(sum / n / ta, std::tgamma(1 + 1.0 / 3), 0.01) << d;
  }
  // A grain's strength depends on its id and the seed only.
  EXPECT_EQ(breakage::grain_strength(m, 7, 0.01), breakage::grain_strength(m, 7, 0.01));
  breakage::Model other = m;
  other.seed = 12;
  EXPECT_NE(breakage::grain_strength(other, 7, 0.01), breakage::grain_strength(m, 7, 0.01));
}

// 80 crushable polygons compressed in a box by a lid moving down at 3 m/s: grains break from
// about step 700 (56 splits by 1200, 122 by 3000), fragments break again.
std::string crushing_box() {
  return R"([simulation]
dimension = 2
steps = 3000
dt = 2e-6
seed = 5
gravity = [0, -9.81, 0]
[contact]
normal = "linear"
tangential = "linear"
[[material]]
name = "rock"
density = 2650
normal_stiffness_per_radius = 1e9
restitution = 0.3
friction = 0.5
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
material = "rock"
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
material = "rock"
[[wall]]
type = "plane"
point = [0.2, 0, 0]
normal = [-1, 0, 0]
material = "rock"
[[wall]]
name = "lid"
type = "plane"
point = [0, 0.2, 0]
normal = [0, -1, 0]
velocity = [0, -3, 0]
material = "rock"
[[generate]]
count = 80
material = "rock"
radius_range = [0.0045, 0.0105]
region = "box"
min = [0, 0, 0]
max = [0.2, 0.2, 0]
polygon = { vertices = [5, 9], angle_noise = 0.3, radial_noise = 0.0, mesh_size = 0.006 }
[breakage]
strength = 5e4
weibull_modulus = 3
size_exponent = 0.5
reference_diameter = 0.016
)";
}

TEST(Breakage, SameBreakageOnThreadsAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  std::uint64_t splits = 0;
  std::size_t grains = 0;
  expect_same_bits_on_threads_and_restart(crushing_box(), 1500, "breakage", [&](const World& w, int) {
    splits = w.breakage.splits;
    grains = w.clumps.size();
  });
  EXPECT_GT(splits, 20u) << "the test needs grains that break";
  EXPECT_EQ(grains, 80 + splits);
}

TEST(Breakage, RunLogsEverySplit) {
  const std::string out = (std::filesystem::temp_directory_path() / "grainlab_breakage_run").string();
  std::filesystem::remove_all(out);
  auto sc = scenario(crushing_box(), {"simulation.steps=1200", "output.history_every=100", "output.frame_every=0"});
  app::RunOptions opt;
  opt.out_dir = out;
  opt.progress = false;
  const app::RunResult r = app::run_scenario(sc, opt);
  ASSERT_EQ(r.status, app::RunStatus::Completed) << r.message;
  std::ifstream csv(out + "/breakage.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("step,time,parent,fragment_a,fragment_b", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(csv, line)) rows += !line.empty();
  EXPECT_EQ(rows, sc.world.breakage.splits);
  EXPECT_GT(rows, 0u);
  std::filesystem::remove_all(out);
}

TEST(Breakage, BadKeysAreRefused) {
  const std::string base = one_polygon(6, "[breakage]\nstrength = 2e6\nweibull_modulus = 3\n");
  EXPECT_NO_THROW(scenario(base));
  auto refused = [&](const std::vector<std::string>& sets, const char* says) {
    try {
      scenario(base, sets);
      ADD_FAILURE() << "accepted: " << sets.front();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused({"breakage.strength=-1"}, "strength");
  refused({"breakage.weibull_modulus=0"}, "weibull_modulus");
  refused({"breakage.size_exponent=0.5"}, "reference_diameter");
  refused({"breakage.strenght=1"}, "strenght");
  EXPECT_THROW(scenario(R"([simulation]
steps = 1
[[material]]
name = "m"
density = 1000
youngs_modulus = 1e7
[[particle]]
position = [0, 0, 0]
radius = 0.01
material = "m"
[breakage]
strength = 1e6
weibull_modulus = 3
)"),
               InputError);
}

}  // namespace
}  // namespace grainlab::test
