// The machine's memory bandwidth on 1 and 2 threads (STREAM-style copy and triad over arrays
// far larger than the caches), to tell whether a stage is bound by memory: compare a stage's
// bytes per second (bench/README.md, "What bounds the dense-sphere runs") with these.
// usage: build/bench/memory_bandwidth [MEGABYTES_PER_ARRAY=256] [REPEAT=10]
// Prints one line per kernel and thread count: best GB/s over REPEAT passes, counting the
// bytes each pass reads and writes (a store to a line not in cache also reads it first: that
// read is not counted, as in STREAM).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  const std::size_t mb = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 256;
  const int repeat = argc > 2 ? std::atoi(argv[2]) : 10;
  if (mb == 0 || repeat <= 0) {
    std::fprintf(stderr, "usage: memory_bandwidth [MEGABYTES_PER_ARRAY > 0] [REPEAT > 0]\n");
    return 2;
  }
  const std::size_t n = mb * (1u << 20) / sizeof(double);
  std::vector<double> a(n), b(n), c(n);
  const int max_threads = omp_get_max_threads();
  for (int threads = 1; threads <= std::max(2, max_threads); ++threads) {
    omp_set_num_threads(threads);
    // First touch by the threads that use the data (pages land near them).
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) { a[i] = 1.0; b[i] = 2.0; c[i] = 0.0; }
    auto best = [&](auto&& kernel, double bytes) {
      double t_best = 1e30;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        kernel();
        t_best = std::min(t_best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      return bytes / t_best / 1e9;
    };
    const double s = 3.0;
    const double copy = best(
        [&] {
#pragma omp parallel for schedule(static)
          for (std::size_t i = 0; i < n; ++i) c[i] = a[i];
        },
        2.0 * sizeof(double) * n);
    const double triad = best(
        [&] {
#pragma omp parallel for schedule(static)
          for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
        },
        3.0 * sizeof(double) * n);
    std::printf("threads %d  copy %.2f GB/s  triad %.2f GB/s  (arrays of %zu MB)\n", threads, copy, triad, mb);
  }
  return a[n / 2] == 0.0;  // keeps the stores
}
