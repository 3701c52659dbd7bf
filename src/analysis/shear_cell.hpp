// The torsional shear cell's measurements (the micro-shear-tester study, § 3.1 and § 3.3;
// docs/analysis.md#the-torsional-shear-cell): on snapshots of grains (a run's frames or grain
// tables from scans, the same code), Gaussian coarse-grained number density and solid fraction
// (maps n(r, z), axial and radial profiles, at each width), the solid fraction against the
// shear angle, and between consecutive snapshots the grains' normalised angular velocity
//   v = (dtheta_upper - dtheta_i) / (dtheta_upper - dtheta_lower)
// (1 with the lower piston, 0 with the upper one) with the error-function band
// v(z) = 1/2 - 1/2 erf((z - z_sb) / w_sb) fitted per radial bin and over the whole section.
// z is measured up from the upper edge of the lower piston's vanes (the study's z = 0), r from
// the cell's axis.
#pragma once
#include <string>
#include <vector>

#include "analysis/analyze.hpp"
#include "analysis/grains.hpp"

namespace grainlab::analysis {

// One snapshot: the grains, the shear angle and the pistons' state.
struct CellSnapshot {
  std::string name;          // in file names and tables (the step, or the table's stem)
  GrainSet grains;
  double angle = 0;          // the upper piston's (and cylinder's) turn since shearing began [deg]
  double lower_angle = 0;    // the lower piston's turn [deg] (0 in a simulation: it does not turn)
  double vane_top = 0;       // z of the upper edge of the lower piston's vanes: z = 0 of the measures (the study's) [length]
};

struct CellAnalysisOptions {
  double radius = 0;                 // R of the cell [length]
  double axis_x = 0, axis_y = 0;     // the cell's axis [length]
  std::vector<double> widths;        // coarse-graining widths w [length]; empty: 0.29 and 0.5 x50 (the study's 8.8 and 14.9 um at 30 um)
  double radial_bin = 0;             // the band fit's radial bins [length]; 0: x50 (the study's 0.03 mm)
  double slab_top = 0;               // the radial profiles and the solid fraction over 0 < z < slab_top [length]; 0: 0.7 mm / 30 um x50
  double grid = 0;                   // spacing of maps and profiles [length]; 0: the smallest width / 2
  double x50 = 0;                    // [length]; 0: from the grains' volumes
};

struct CellAnalysisSummary {
  std::size_t snapshots = 0, increments = 0;
  double x50 = 0;
};

// Writes into dest: profiles_axial.csv, profiles_radial.csv, solid_fraction.csv, maps_<first>.csv
// and maps_<last>.csv, band.csv (one row per increment and radial bin, and one over the whole
// section), velocity_<from>_<to>.csv of the last increment (each grain's r, z, v). Throws
// InputError for fewer than one snapshot, no radius, or grains without volumes.
CellAnalysisSummary analyze_cell_snapshots(const std::vector<CellSnapshot>& snaps, const CellAnalysisOptions& opt,
                                           const std::string& dest);

// True when `grainlab analyze` is to measure a shear cell: a run whose history.csv has a
// shear_angle column ([shear_cell]), or grain tables given with --angles.
bool is_shear_cell_analysis(const AnalyzeOptions& opt);
// `grainlab analyze` of a shear cell: the snapshots are the run's frames from the start of
// shearing on (angle and lower face from history.csv, R and the vane height from the run's
// [shear_cell]) or the
// tables (angles, lower piston's angles and vane tops, R from the options); then
// analyze_cell_snapshots into OUT/analysis (or ./analysis), and the figures.
AnalyzeSummary analyze_shear_cell(const AnalyzeOptions& opt, std::ostream& log);

}  // namespace grainlab::analysis
