// Fractal dimension of a grain size distribution (Turcotte 1986; Tyler & Wheatcraft 1992), as
// the crushing literature measures it: log-log fits over sieve sizes d_k, logarithmically
// spaced from d_lo to d_hi, of
//   the mass finer,     M(< d) / M_T = (d / d_max)^b      -> mass slope b, and D = 3 - b
//                       (grains of mass ~ d^3: a 3D material's fractal dimension);
//   the number larger,  N(>= d) ~ d^-D_n                    -> number-based dimension D_n.
// The crushable-polygon study reports "D" falling from 2.903 to 2.645-2.715 as grains break;
// of these only the mass slope b falls with breakage (3 - b and D_n rise), so its D is b
// (docs/studies/crushable-biaxial.md). All three are given, with the range fitted.
#pragma once
#include <cstddef>
#include <limits>
#include <vector>

namespace grainlab {

inline constexpr std::size_t kFractalSieves = 20;

struct FractalFit {
  double d_lo = 0, d_hi = 0;  // the sieves' range [length]
  std::size_t sieves = 0;     // sieves fitted for the mass slope (M > 0 at each)
  double mass_slope = std::numeric_limits<double>::quiet_NaN();  // b
  double mass_r2 = std::numeric_limits<double>::quiet_NaN();
  double number_dimension = std::numeric_limits<double>::quiet_NaN();  // D_n (sieves with N >= kFractalMinCount)
  double number_r2 = std::numeric_limits<double>::quiet_NaN();
  double dimension() const { return 3 - mass_slope; }  // D = 3 - b
};
inline constexpr std::size_t kFractalMinCount = 5;

// Sizes d (> 0) and masses m of the grains, in any order. d_lo, d_hi: the sieves' range (0: the
// smallest and the largest grain). NaN slopes if fewer than 3 sieves hold grains.
FractalFit fractal_fit(const std::vector<double>& d, const std::vector<double>& m, double d_lo = 0, double d_hi = 0,
                       std::size_t sieves = kFractalSieves);

// n sieve sizes spaced logarithmically from lo to hi, both exactly.
std::vector<double> sieve_sizes(double lo, double hi, std::size_t n);
// Mass finer than each size of `sieve` (ascending), as a fraction of the total.
std::vector<double> mass_finer(const std::vector<double>& d, const std::vector<double>& m, const std::vector<double>& sieve);

}  // namespace grainlab
