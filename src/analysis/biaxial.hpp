// The crushable-polygon study's measures of a 2D biaxial run (`grainlab analyze` on the OUT
// folder of a 2D run; docs/analysis.md#2d-biaxial-runs). Per shear frame: the size
// distribution and its fractal fits, maps on squares of d*50 (accumulated rotation, local
// porosity, breakage density), the band(s) found on the rotation field with their inclination
// against the Mohr-Coulomb and Roscoe angles, the friction mobilisation inside and outside the
// band, the strong force chains, and the mean speeds of the fragments against all grains; over
// the run, the broken grains per 0.5 % of axial strain.
#pragma once
#include <cstdint>
#include <ostream>
#include <vector>

#include "analysis/analyze.hpp"
#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace grainlab::analysis {

// The rotation about z that carries orientation a onto b, in (-pi, pi] [rad] (a 2D body turns
// about z only, whatever its body frame).
double planar_rotation(const Quat& a, const Quat& b);

// The specimen's outline in the x-y plane: a simple polygon, counter-clockwise.
struct Outline {
  std::vector<Vec3> vertex;
  bool inside(const Vec3& x) const;     // (even-odd rule)
  double distance(const Vec3& x) const;  // to the nearest edge [m]
};
// From a flexible boundary's discs: the right chain (x above the discs' mean) upwards and the
// left one downwards, each disc moved inwards by its radius, prolonged by it to the platens
// (the end discs' centres lie a radius off them). Without boundary discs: the bounding box of
// the other discs.
Outline specimen_outline(const std::vector<Vec3>& boundary, const std::vector<double>& boundary_radius,
                         const std::vector<Vec3>& discs, const std::vector<double>& disc_radius);

// Squares of side `cell` over the outline's bounding box, row after row from its lower-left
// corner; `inside`: the square lies inside the outline (its four corners do).
struct SquareMap {
  double x0 = 0, y0 = 0, cell = 0;
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> inside;
  std::size_t size() const { return std::size_t(nx) * std::size_t(ny); }
  Vec3 centre(std::size_t k) const;
  long index_of(const Vec3& x) const;  // -1 outside the box
};
SquareMap square_map(const Outline& o, double cell);

// Local porosity per square: 1 - solid / area over the window of w x w squares centred on it,
// the solid the areas of the discs whose centres lie in the window (a disc clump's discs carry
// its mesh cells' areas); NaN where the window leaves the outline.
std::vector<double> porosity_map(const SquareMap& m, const std::vector<Vec3>& centre, const std::vector<double>& area, int window = 3);
// Per square: the mean of `value` over the points in it (NaN if none), and their count.
std::vector<double> mean_map(const SquareMap& m, const std::vector<Vec3>& x, const std::vector<double>& value);
std::vector<double> count_map(const SquareMap& m, const std::vector<Vec3>& x);

// Strong force chains (the study): normal forces above f_mean + 2 f_0, f_0 = (f_max - f_mean) / 10.
double strong_force_threshold(const std::vector<double>& normal_force);
// Friction mobilisation I_m = |f_t| / (mu f_n) of a contact (force on a, unit normal from b to
// a); NaN if f_n <= 0 or mu <= 0.
double friction_mobilisation(const Vec3& force, const Vec3& normal, double mu);

// The count of `strain` values in bins [k bin, (k + 1) bin) from 0 to `upto` [-].
std::vector<std::size_t> per_strain_bin(const std::vector<double>& strain, double bin, double upto);

// The whole analysis of a 2D run's OUT folder (called by analyze() for a 2D run).
AnalyzeSummary analyze_biaxial(const AnalyzeOptions& opt, std::ostream& log);

}  // namespace grainlab::analysis
