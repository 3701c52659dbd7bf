// balanced_range: contiguous thread ranges covering all items, each with about the same work.
#include <gtest/gtest.h>

#include <vector>

#include "core/parallel.hpp"

namespace grainlab::test {
namespace {

TEST(Parallel, BalancedRangesCoverAllItemsWithEqualWork) {
  // 1,000 items with 6 units of work each, then 900 items with none (a membrane's spheres in
  // the pair loop): a split by item count would give the last of 4 parts almost nothing.
  std::vector<std::uint32_t> prefix{0};
  for (int i = 0; i < 1900; ++i) prefix.push_back(prefix.back() + (i < 1000 ? 6 : 0));
  const std::size_t n = 1900;
  for (int parts : {1, 2, 3, 4, 7}) {
    std::size_t next = 0;
    for (int t = 0; t < parts; ++t) {
      const auto [lo, hi] = balanced_range(prefix, n, parts, t);
      EXPECT_EQ(lo, next) << parts << " parts, part " << t;
      EXPECT_LE(lo, hi);
      const double work = double(prefix[hi] - prefix[lo]);
      EXPECT_NEAR(work, 6000.0 / parts, 6.0) << parts << " parts, part " << t;
      next = hi;
    }
    EXPECT_EQ(next, n) << "the last part ends at n";
  }
  // No work at all: the last part takes everything (still covered, still contiguous).
  const std::vector<std::uint32_t> none(11, 0);
  EXPECT_EQ(balanced_range(none, 10, 2, 1).second, 10u);
}

}  // namespace
}  // namespace grainlab::test
