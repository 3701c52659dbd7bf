// Thread helpers. Work is split into contiguous static chunks so that any per-chunk output
// concatenated in chunk order is independent of the number of threads.
#pragma once
#include <algorithm>
#include <cstddef>
#include <utility>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace grainlab {

// Loops shorter than this run on one thread: forking a team costs more than the work.
// (Results do not depend on it: every parallel loop writes per-item outputs only.)
constexpr std::size_t kMinParallel = 2048;
// The same for loops whose items cost ~100x more: the wall contacts of level-set grains
// (hundreds of nodes each). Not for light loops of small worlds: with more threads than
// cores (two test processes of two threads on two cores) every parallel region's barrier can
// wait a whole time slice for a descheduled thread, and small worlds then ran 10x slower.
constexpr std::size_t kMinParallelHeavy = 256;

inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
inline void set_threads(int n) {
#ifdef _OPENMP
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}
inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

// Thread t's share [lo, hi) of items 0..n-1 split into `parts` contiguous ranges of about
// equal work, from the work's prefix sums (work of item i = prefix[i + 1] - prefix[i]).
// Items with no work are spread like the others; the last range ends at n.
template <class Prefix>
std::pair<std::size_t, std::size_t> balanced_range(const Prefix& prefix, std::size_t n, int parts, int t) {
  const double total = double(prefix[n]);
  auto bound = [&](int k) -> std::size_t {
    if (k <= 0) return 0;
    if (k >= parts) return n;
    const double target = total * double(k) / double(parts);
    return std::size_t(std::lower_bound(prefix.begin(), prefix.begin() + std::ptrdiff_t(n), target,
                                        [](auto v, double x) { return double(v) < x; }) -
                       prefix.begin());
  };
  return {bound(t), bound(t + 1)};
}

}  // namespace grainlab
