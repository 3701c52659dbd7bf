// Level-set contact geometry: two level-set spheres (r = 1 and 1.8, 80 cells per diameter,
// 2502 nodes, as YADE's checkLSdem) against the analytic sphere-sphere overlap and normal;
// sphere on a plane; symmetry of the master choice; convergence with node refinement (the
// area-weighted volume converges, plain per-node sums grow with the node count).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "core/rng.hpp"
#include "narrowphase/levelset_levelset.hpp"
#include "shapes/sources.hpp"

namespace grainlab::narrowphase {
namespace {

shapes::LevelSetShape ls_sphere(double r, std::size_t nodes) {
  return shapes::make_level_set_shape("sphere", shapes::sphere_implicit(r), {-r, -r, -r}, {r, r, r}, 2 * r / 80, nodes);
}

TEST(LevelSetContact, SpherePairMatchesAnalyticOverlapAndNormal) {
  const auto small = ls_sphere(1.0, 2502), big = ls_sphere(1.8, 2502);
  Rng rng(1);
  for (double delta : {0.02, 0.04, 0.08}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Vec3 dir = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      const Pose pb{{0.1, -0.2, 0.3}, quat_from_rotation_vector({rng.uniform(-3, 3), rng.uniform(-3, 3), 0.4})};
      const Pose pa{pb.x + (2.8 - delta) * dir, quat_from_rotation_vector({0.3, rng.uniform(-3, 3), rng.uniform(-3, 3)})};
      const LevelSetContact c = levelset_levelset(small, pa, big, pb);
      ASSERT_TRUE(c.touching);
      EXPECT_NEAR(c.overlap / delta, 1.0, 0.03) << "delta " << delta;
      EXPECT_LT(norm(c.normal - dir), 0.02) << "delta " << delta;
      EXPECT_NEAR(c.r_eff, 1.8 / 2.8, 0.002);
      EXPECT_LT(c.nodes_checked, 2502u) << "culling leaves most nodes out";
    }
  }
  // Apart: no contact.
  EXPECT_FALSE(levelset_levelset(small, {{3, 0, 0}, {}}, big, {{0, 0, 0}, {}}).touching);
  EXPECT_FALSE(levelset_levelset(small, {{2.81, 0, 0}, {}}, big, {{0, 0, 0}, {}}).touching);
}

TEST(LevelSetContact, SymmetricInTheChoiceOfMaster) {
  const auto a = ls_sphere(1.0, 1000), b = ls_sphere(1.8, 1500);
  const Pose pa{{2.75, 0.1, 0}, quat_from_rotation_vector({0.2, 0.1, 0})}, pb{{0, 0, 0.05}, {}};
  const LevelSetContact ab = levelset_levelset(a, pa, b, pb), ba = levelset_levelset(b, pb, a, pa);
  EXPECT_EQ(ab.overlap, ba.overlap);
  EXPECT_EQ(ab.normal, -1.0 * ba.normal);
  EXPECT_EQ(ab.point, ba.point);
}

TEST(LevelSetContact, ConvergesWithNodeRefinement) {
  const double delta = 0.04;
  double prev_err = 1.0;
  double first_plain = 0, last_plain = 0;
  for (std::size_t nodes : {500u, 2000u, 8000u}) {
    const auto a = ls_sphere(1.0, nodes), b = ls_sphere(1.0, nodes);
    const LevelSetContact c = levelset_levelset(a, {{2.0 - delta, 0, 0}, {}}, b, {{0, 0, 0}, {}});
    const double err = std::fabs(c.overlap / delta - 1.0);
    EXPECT_LT(err, std::max(prev_err, 0.01)) << nodes;
    prev_err = err;
    // A plain per-node spring sum (no area weights) grows with the number of nodes.
    double plain = 0;
    for (const shapes::SurfaceNode& x : a.nodes) {
      const double phi = b.grid.value(x.position() + Vec3{2.0 - delta, 0, 0});
      if (phi < 0) plain -= phi;
    }
    if (first_plain == 0) first_plain = plain;
    last_plain = plain;
  }
  EXPECT_LT(prev_err, 0.01);
  EXPECT_GT(last_plain / first_plain, 10.0) << "per-node sums diverge (x16 nodes)";
}

TEST(LevelSetContact, GrainAgainstAnalyticSphere) {
  // Level-set sphere r = 1 against exact spheres larger and smaller than it (the large one's
  // centre lies far outside the grain's grid).
  const auto g = ls_sphere(1.0, 4000);
  Rng rng(4);
  for (double rs : {0.5, 1.8, 5.0}) {
    for (double delta : {0.03, 0.06}) {
      const Vec3 dir = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      const Pose pg{{0.2, 0.1, -0.3}, quat_from_rotation_vector({rng.uniform(-3, 3), 0.5, rng.uniform(-3, 3)})};
      const Vec3 centre = pg.x - (1.0 + rs - delta) * dir;  // sphere on the -dir side of the grain
      const LevelSetContact c = levelset_sphere(g, pg, centre, rs);
      ASSERT_TRUE(c.touching) << rs;
      EXPECT_NEAR(c.overlap / delta, 1.0, 0.03) << "r " << rs << " delta " << delta;
      EXPECT_LT(norm(c.normal - dir), 0.02) << "normal from the sphere to the grain";
      // The contact point lies in the overlap, between the two surfaces on the line of centres.
      const double along = dot(c.point - centre, dir);
      EXPECT_GT(along, rs - delta - 1e-3);
      EXPECT_LT(along, rs + 1e-3);
    }
  }
  EXPECT_FALSE(levelset_sphere(g, {{0, 0, 0}, {}}, {0, 0, 2.6}, 1.5).touching);
}

TEST(LevelSetContact, SphereOnPlane) {
  const auto s = ls_sphere(1.0, 2502);
  for (double delta : {0.01, 0.03, 0.06}) {
    const LevelSetContact c =
        levelset_plane(s, {{0, 0, 1.0 - delta}, quat_from_rotation_vector({0.4, -0.7, 0.2})}, {0, 0, 0}, {0, 0, 1});
    ASSERT_TRUE(c.touching);
    EXPECT_NEAR(c.overlap / delta, 1.0, 0.03) << delta;
    EXPECT_EQ(c.normal, (Vec3{0, 0, 1}));
    EXPECT_NEAR(c.point.x, 0.0, 0.01);
    EXPECT_NEAR(c.point.y, 0.0, 0.01);
  }
}

}  // namespace
}  // namespace grainlab::narrowphase

namespace grainlab::narrowphase {
namespace {

// Two of the YADE benchmark's superellipsoids: shape 0 (boxy) and shape 3.
std::pair<shapes::LevelSetShape, shapes::LevelSetShape> benchmark_pair() {
  const Vec3 ax{0.58e-2, 1e-2, 0.83e-2};
  return {shapes::make_level_set_shape("s0", shapes::superellipsoid_implicit(ax, 0.1, 0.5), -1.0 * ax, ax,
                                       2 * 0.58e-2 / 20, 1000),
          shapes::make_level_set_shape("s3", shapes::superellipsoid_implicit({0.5e-2, 0.7e-2, 1e-2}, 1.4, 1.2),
                                       {-0.5e-2, -0.7e-2, -1e-2}, {0.5e-2, 0.7e-2, 1e-2}, 1e-3 / 2, 1000)};
}

Quat random_orientation(Rng& rng) {
  return quat_from_rotation_vector({rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)});
}

TEST(LevelSetContact, ClearanceIsConservative) {
  // Two boxy superellipsoids (the YADE benchmark's shape 0) near contact in random poses: for
  // a pair found apart with clearance g, no motion with motion_bound < g makes it touch.
  const auto [a, b] = benchmark_pair();
  Rng rng(7);
  auto random_quat = [&] { return random_orientation(rng); };
  int apart = 0, useful = 0, moved = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Pose pb{{0, 0, 0}, random_quat()};
    const Vec3 dir = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    const Pose pa{rng.uniform(1.0e-2, 2.0e-2) * dir, random_quat()};
    const LevelSetContact c = levelset_levelset(a, pa, b, pb);
    if (c.touching) {
      EXPECT_EQ(c.clearance, 0.0);
      continue;
    }
    ++apart;
    if (c.clearance <= 0) continue;
    ++useful;
    // Random small motions scaled to use up to the whole clearance.
    for (int k = 0; k < 20; ++k) {
      const Vec3 step{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const Vec3 rot_a{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const Vec3 rot_b{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const double s = rng.uniform(0.1, 1.0) * c.clearance;
      // Rotations about the centroid and (for b) about a point off it, so that both terms count.
      const Quat ra = quat_from_rotation_vector((s / 0.02) * rot_a), rb = quat_from_rotation_vector((s / 0.02) * rot_b);
      const Vec3 pivot{0.004, -0.002, 0.003};
      Pose qa{pa.x + s * step, normalized(ra * pa.q)};
      Pose qb{pivot + rotate(rb, pb.x - pivot), normalized(rb * pb.q)};
      const double m = motion_bound(pa.x - pb.x, pa.q, pb.q, qa.x - qb.x, qa.q, qb.q, a.reach, b.reach);
      if (m >= c.clearance) continue;
      ++moved;
      EXPECT_FALSE(levelset_levelset(a, qa, b, qb).touching) << "trial " << trial << " clearance " << c.clearance;
    }
  }
  EXPECT_GT(apart, 100);
  EXPECT_GT(useful, apart / 2) << "the bound is usually positive";
  EXPECT_GT(moved, 500);
}

}  // namespace
}  // namespace grainlab::narrowphase

namespace grainlab::narrowphase {
namespace {

bool same_bits(const LevelSetContact& x, const LevelSetContact& y) {
  return x.touching == y.touching && x.volume == y.volume && x.overlap == y.overlap && x.normal == y.normal &&
         x.point == y.point && x.nodes_inside == y.nodes_inside;
}

TEST(LevelSetContact, NearNodeListGivesTheFullResultWhileTheMotionStaysBelowItsBound) {
  // Two superellipsoids touching or close, in random poses: the list made at one pose, then
  // random motions below its bound. Evaluating the listed nodes gives the full evaluation's
  // bits; larger motions must be able to change the contact (else the test proves nothing).
  const auto [a, b] = benchmark_pair();
  Rng rng(11);
  auto random_quat = [&] { return random_orientation(rng); };
  const double skin = 0.25 * std::min(a.grid.spacing, b.grid.spacing);
  int touching = 0, moved = 0, listed_smaller = 0, changed = 0;
  std::vector<std::uint32_t> list{7, 7, 7};  // appended to: earlier entries stay
  for (int trial = 0; trial < 300; ++trial) {
    const Pose pb{{0, 0, 0}, random_quat()};
    const Vec3 dir = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    const Pose pa{rng.uniform(0.8e-2, 1.6e-2) * dir, random_quat()};
    list.resize(3);
    NodeListing listing{skin, &list};
    const LevelSetContact full = levelset_levelset(a, pa, b, pb, &listing);
    ASSERT_TRUE(same_bits(full, levelset_levelset(a, pa, b, pb))) << "listing changes nothing";
    ASSERT_EQ(list[0], 7u);
    const std::span<const std::uint32_t> la(list.data() + 3, listing.n_a);
    const std::span<const std::uint32_t> lb(list.data() + 3 + listing.n_a, list.size() - 3 - listing.n_a);
    EXPECT_LE(full.nodes_inside, la.size() + lb.size());
    if (full.touching) ++touching;
    if (la.size() + lb.size() < full.nodes_checked) ++listed_smaller;
    if (!(listing.unlisted > 0)) continue;
    for (int k = 0; k < 10; ++k) {
      const Vec3 step = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      const Vec3 rot_a{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const double s = rng.uniform(0.2, 3.0) * listing.unlisted;
      const Pose qa{pa.x + s * step, normalized(quat_from_rotation_vector((s / 0.03) * rot_a) * pa.q)};
      const LevelSetContact now = levelset_levelset(a, qa, b, pb);
      if (motion_bound(pa.x - pb.x, pa.q, pb.q, qa.x - pb.x, qa.q, pb.q, a.reach, b.reach) >= listing.unlisted) {
        if (!same_bits(now, levelset_levelset_listed(a, qa, b, pb, la, lb))) ++changed;
        continue;
      }
      ++moved;
      const LevelSetContact l = levelset_levelset_listed(a, qa, b, pb, la, lb);
      ASSERT_TRUE(same_bits(now, l)) << "trial " << trial << " step " << k << " touching " << now.touching << l.touching
                                     << " inside " << now.nodes_inside << " " << l.nodes_inside << " volume "
                                     << now.volume << " " << l.volume << " unlisted " << listing.unlisted;
    }
  }
  // (Seed 11: 278 touching, 492 motions below the bound, 299 lists shorter, 506 changed.)
  EXPECT_GT(touching, 150);
  EXPECT_GT(moved, 400);
  EXPECT_GT(listed_smaller, 250) << "the list is shorter than the nodes a full pass looks up";
  EXPECT_GT(changed, 200) << "beyond the bound the listed nodes can miss the contact";
}

}  // namespace
}  // namespace grainlab::narrowphase
