#include "core/fractal.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

namespace grainlab {

namespace {

// Least-squares line y = a + s x: slope and R^2.
std::pair<double, double> line_fit(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
    syy += (y[k] - my) * (y[k] - my);
  }
  const double s = sxy / sxx;
  return {s, syy > 0 ? sxy * sxy / (sxx * syy) : 1.0};
}

}  // namespace

std::vector<double> sieve_sizes(double lo, double hi, std::size_t n) {
  std::vector<double> s(n);
  for (std::size_t k = 0; k < n; ++k) s[k] = lo * std::pow(hi / lo, double(k) / double(n - 1));
  if (n > 0) s.front() = lo;
  if (n > 1) s.back() = hi;  // (pow may round below it: the largest grain passes the top sieve)
  return s;
}

std::vector<double> mass_finer(const std::vector<double>& d, const std::vector<double>& m, const std::vector<double>& sieve) {
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
  const double total = std::accumulate(m.begin(), m.end(), 0.0);
  std::vector<double> out(sieve.size(), 0.0);
  double run = 0;
  std::size_t k = 0;
  for (std::size_t s = 0; s < sieve.size(); ++s) {
    while (k < order.size() && d[order[k]] <= sieve[s]) run += m[order[k++]];  // (passing: at most the sieve's size)
    out[s] = total > 0 ? run / total : 0.0;
  }
  return out;
}

FractalFit fractal_fit(const std::vector<double>& d, const std::vector<double>& m, double d_lo, double d_hi, std::size_t sieves) {
  FractalFit f;
  if (d.empty() || d.size() != m.size() || sieves < 3) return f;
  f.d_lo = d_lo > 0 ? d_lo : *std::min_element(d.begin(), d.end());
  f.d_hi = d_hi > 0 ? d_hi : *std::max_element(d.begin(), d.end());
  if (!(f.d_hi > f.d_lo)) return f;
  const std::vector<double> sieve = sieve_sizes(f.d_lo, f.d_hi, sieves);
  const std::vector<double> finer = mass_finer(d, m, sieve);
  std::vector<double> lx, ly, nx, ny;
  for (std::size_t k = 0; k < sieves; ++k) {
    if (finer[k] > 0) {
      lx.push_back(std::log(sieve[k]));
      ly.push_back(std::log(finer[k]));
    }
    const std::size_t larger = std::size_t(std::count_if(d.begin(), d.end(), [&](double v) { return v >= sieve[k]; }));
    if (larger >= kFractalMinCount) {
      nx.push_back(std::log(sieve[k]));
      ny.push_back(std::log(double(larger)));
    }
  }
  f.sieves = lx.size();
  if (lx.size() >= 3) std::tie(f.mass_slope, f.mass_r2) = line_fit(lx, ly);
  if (nx.size() >= 3) {
    const auto [s, r2] = line_fit(nx, ny);
    f.number_dimension = -s;
    f.number_r2 = r2;
  }
  return f;
}

}  // namespace grainlab
