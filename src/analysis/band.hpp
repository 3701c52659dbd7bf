// Shear-band geometry from a per-grain field (incremental deviatoric strain or rotation).
//
// Band grains: the usable grains (not on the hull, field defined) whose value exceeds
// mean + k sd over the usable grains. Three models are fitted to them, each by RANSAC (a fixed
// seed, so results repeat) and least-squares refinement on its inliers (band grains within
// w = 1.5 D50 of the surface):
//   single - one plane;
//   x      - two planes, the second fitted to the grains the first leaves (at least 30 % of
//            the first's inliers and more than 20 degrees apart);
//   cone   - an axisymmetric band about the vertical axis through the grains' centroid:
//            |z - z0| = c + s r (r the distance from the axis): a double cone (the PFC3D
//            study's rotational "X", two hoppers) or a single one.
// A surface counts only if its band is resolved (thickness below, at least one D50). The
// simplest model is kept unless another has 20 % more inliers; none is reported when the
// best model holds fewer than 40 % of the band grains (scattered, not localised), when its
// contrast is below kMinBandContrast (the mean field of the usable grains inside the band,
// within its half width of a surface, exceeds the mean outside by under one standard deviation
// of the outside), or when it does not cross the specimen's core: fewer than kMinCoreShare of
// its band grains lie within kCoreRadius of the usable grains' largest distance from the
// vertical axis through their centroid (a layer of strained grains along a membrane fits a
// vertical plane or a steep "cone" hugging the boundary, which is no band).
// Inclination: angle between the band plane and the horizontal (x-y) plane, [0, 90] degrees
// (cone: of its generatrix, atan s). Orientation: azimuth of the horizontal projection of the
// plane's normal from +x towards +y, [0, 180) (cone: NaN). Planar (2D): the line's inclination
// from the x axis, and its direction from +x, [0, 180).
// Thickness: the full width at half maximum of the profile of the field against the signed
// distance from the surface (bins of D50 / 2, usable grains; background = the median bin,
// maximum within 3 D50 of the surface), interpolated linearly between bins.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::analysis {

enum class BandKind : std::uint8_t { None, Single, X, Cone };
constexpr double kMinBandContrast = 1.0;  // (mean inside - mean outside) / sd outside
constexpr double kMinCoreShare = 0.15;    // band grains within the core / band grains held
constexpr double kCoreRadius = 0.6;       // the core's radius / the specimen's
const char* band_kind_name(BandKind k);

struct BandSurface {
  Vec3 normal{0, 0, 1};  // plane: unit normal with n_z >= 0; cone: the axis
  Vec3 point;            // plane: a point on it (centroid of its inliers); cone: apex (axis, z0)
  double cone_offset = 0, cone_slope = 0;  // cone: |z - z0| = c + s r
  double inclination_deg = 0, orientation_deg = 0;
  double thickness = 0;  // [length]; NaN if the profile has no clear peak
  std::size_t n_grains = 0;  // band grains assigned to it (within w)
  bool cone = false;
};

// Signed distance from a surface (plane: along its normal; cone: perpendicular in the
// meridian plane, positive above the surface away from z0).
double surface_distance(const BandSurface& s, const Vec3& x);

struct BandOptions {
  double k = 2;      // band grains: field > mean + k sd
  double d50 = 0;    // [length], > 0
  std::uint64_t seed = 1;
  // The band volume (in_band): the grains within half this thickness [D50] of a surface, as
  // the LS-DEM study's 10 D50; 0: within each surface's half width (max(1.5 D50, FWHM / 2)).
  double thickness_d50 = 0;
  // 2D (a biaxial run): the grains in the x-y plane, the axial direction y. A band is a line
  // (a plane holding z), fitted through two points; no cone model; the core is about the
  // axial line through the centroid; angles of the line from the horizontal x axis.
  bool planar = false;
};

struct BandResult {
  BandKind kind = BandKind::None;
  std::vector<BandSurface> surfaces;    // 1 (single, cone) or 2 (x)
  std::vector<std::uint8_t> in_band;    // per grain: 1 + index of its surface, 0 outside the band volume
  double threshold = std::numeric_limits<double>::quiet_NaN();  // mean + k sd (NaN: too few usable grains)
  std::size_t n_band_grains = 0;
  // The best model's share of the band grains, and its contrast (see above); NaN without a model.
  double explained = std::numeric_limits<double>::quiet_NaN();
  double contrast = std::numeric_limits<double>::quiet_NaN();
  double core_share = std::numeric_limits<double>::quiet_NaN();
};

BandResult find_bands(const std::vector<Vec3>& x, const std::vector<double>& field, const std::vector<std::uint8_t>& usable,
                      const BandOptions& opt);

// The band volume of given surfaces (in_band, as find_bands sets it: per usable grain 1 + the
// index of the nearest surface within its half width, or opt.thickness_d50 / 2, else 0), for
// a band found in another increment (the peak's, reused before it).
std::vector<std::uint8_t> band_volume(const std::vector<BandSurface>& surfaces, const std::vector<Vec3>& x,
                                      const std::vector<std::uint8_t>& usable, const BandOptions& opt);

// Mean of `field` over usable grains in bins of the signed distance from `s` (bin width `bin`,
// centred on 0, out to +-range), for the profiles of strain and rotation across a band.
struct Profile {
  std::vector<double> distance, mean;
  std::vector<std::size_t> count;
};
Profile band_profile(const BandSurface& s, const std::vector<Vec3>& x, const std::vector<double>& field,
                     const std::vector<std::uint8_t>& usable, double bin, double range);

// The usable grains nearer to surface s than to the result's other surfaces (for its profile).
std::vector<std::uint8_t> nearest_to(const BandResult& r, std::size_t s, const std::vector<Vec3>& x,
                                     const std::vector<std::uint8_t>& usable);

// Histograms of `field` inside the band volume (in_band > 0) and outside it, over the usable
// grains with a finite value, on common bins [0, upper) where upper is the 99th percentile of
// those values (values beyond it go into the last bin), as the LS-DEM study's Fig. 17.
struct BandHistogram {
  std::vector<double> edges;                    // bins + 1 edges
  std::vector<std::size_t> inside, outside;     // counts per bin
};
BandHistogram band_histogram(const std::vector<double>& field, const std::vector<std::uint8_t>& usable,
                             const std::vector<std::uint8_t>& in_band, std::size_t bins = 40);

// FWHM of a profile (see above); NaN without a peak above the background.
double profile_fwhm(const Profile& p, double peak_window);

}  // namespace grainlab::analysis
