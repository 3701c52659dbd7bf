// The hierarchical Verlet list finds exactly the pairs within r_a + r_b + skin, for size
// ratios of 10 and more (levels), and the wall candidates within skin.
#include <gtest/gtest.h>

#include <set>

#include "broadphase/neighbor_list.hpp"
#include "core/rng.hpp"

namespace grainlab::broadphase {
namespace {

ParticleStore cloud(std::size_t n_small, std::size_t n_big, double r_small, double ratio, double box, std::uint64_t seed) {
  ParticleStore ps;
  Rng rng(seed);
  for (std::size_t i = 0; i < n_small + n_big; ++i) {
    const double r = i % 7 == 3 && n_big > 0 ? r_small * ratio * rng.uniform(0.8, 1.0) : r_small * rng.uniform(1.0, 1.5);
    ps.add_sphere({rng.uniform(0, box), rng.uniform(0, box), rng.uniform(0, box)}, r, 1000, 0);
  }
  return ps;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force(const ParticleStore& ps, double skin) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  for (std::uint32_t i = 0; i < ps.size(); ++i)
    for (std::uint32_t j = i + 1; j < ps.size(); ++j) {
      const double reach = ps.radius[i] + ps.radius[j] + skin;
      if (norm2(ps.pos[i] - ps.pos[j]) < reach * reach) s.insert({i, j});
    }
  return s;
}

TEST(NeighborList, MatchesBruteForceForSizeRatios) {
  for (double ratio : {1.0, 3.0, 10.0, 25.0}) {
    ParticleStore ps = cloud(2500, 400, 0.0005, ratio, 0.04, 3);
    NeighborList nl;
    nl.skin = 0.0002;
    std::vector<Wall> walls;
    PairContacts pairs;
    WallContacts wc;
    nl.build(ps, walls, {}, {}, pairs, wc);
    std::set<std::pair<std::uint32_t, std::uint32_t>> got;
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      EXPECT_LT(pairs.a[q], pairs.b[q]);
      if (q > 0) {
        EXPECT_LT(pairs.key[q - 1], pairs.key[q]) << "pairs must be sorted by key";
      }
      got.insert({pairs.a[q], pairs.b[q]});
    }
    EXPECT_EQ(got.size(), pairs.size()) << "duplicates";
    EXPECT_EQ(got, brute_force(ps, nl.skin)) << "ratio " << ratio;
    if (ratio >= 10.0) {
      EXPECT_GE(nl.levels().size(), 4u);
    }
    // Scatter adjacency: every contact appears once on each side.
    std::size_t b_entries = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      for (std::uint32_t e = pairs.b_start[i]; e < pairs.b_start[i + 1]; ++e) {
        EXPECT_EQ(pairs.b[pairs.b_adj[e]], i);
        if (e > pairs.b_start[i]) {
          EXPECT_LT(pairs.a[pairs.b_adj[e - 1]], pairs.a[pairs.b_adj[e]]);
        }
        ++b_entries;
      }
      for (std::uint32_t q = pairs.a_start[i]; q < pairs.a_start[i + 1]; ++q) EXPECT_EQ(pairs.a[q], i);
    }
    EXPECT_EQ(b_entries, pairs.size());
  }
}

TEST(NeighborList, WallCandidatesAndRebuildCriterion) {
  ParticleStore ps = cloud(3000, 0, 0.0005, 1.0, 0.02, 5);
  NeighborList nl;
  nl.skin = 0.0003;
  Wall floor;
  floor.kind = WallKind::Plane;
  floor.point = {0, 0, 0.001};
  floor.normal = {0, 0, 1};
  Wall drum;
  drum.kind = WallKind::Cylinder;
  drum.point = {0.01, 0.01, 0};
  drum.normal = {0, 0, 1};
  drum.radius = 0.008;
  drum.length = 0.02;
  std::vector<Wall> walls{floor, drum};
  PairContacts pairs;
  WallContacts wc;
  nl.build(ps, walls, {}, {}, pairs, wc);
  std::size_t expected = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (const Wall& w : walls) expected += wall_gap(w, ps.pos[i], ps.radius[i]).gap < nl.skin;
  EXPECT_EQ(wc.size(), expected);
  EXPECT_FALSE(nl.needs_rebuild(ps, walls));
  ps.pos[17].x += 0.49 * nl.skin;
  EXPECT_FALSE(nl.needs_rebuild(ps, walls));
  ps.pos[17].x += 0.02 * nl.skin;
  EXPECT_TRUE(nl.needs_rebuild(ps, walls));
  ps.pos[17].z = std::nan("");
  EXPECT_THROW(nl.needs_rebuild(ps, walls), std::runtime_error);
}

}  // namespace
}  // namespace grainlab::broadphase
