// `grainlab analyze`: per increment (a pair of frames), the local strain, rotations and band
// geometry of the grains, written as tables and VTU point clouds. Inputs are a grainlab OUT
// folder (its particle frames and history.csv) or a series of CSV grain tables.
#pragma once
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace grainlab::analysis {

struct AnalyzeOptions {
  std::string out;                      // OUT folder of a run (or empty, with tables)
  std::vector<std::string> tables;      // CSV grain tables, in time order
  double increment = 0;                 // pairs every this much axial strain (0: see below)
  std::vector<std::int64_t> frames;     // exactly two steps: that pair
  std::vector<double> strains;          // exactly two axial strains: the shear frames nearest to them
  std::string dest;                     // default OUT/analysis, or ./analysis for tables
  double k = 2;                         // band grains: field > mean + k sd
  double d50 = 0;                       // [length]; 0: from the grain volumes
  std::string band_field;               // eps_s | rotation | effective_strain (empty: eps_s; 2D: rotation, the only one)
  double friction = -1;                 // 2D: mu of the friction mobilisation (< 0: the grains' material's, from OUT/run.json)
  std::vector<double> sieves;           // 2D: the fractal fits' sieve range LO HI [m] (empty: the smallest grain to the largest)
  std::string effective_rotation = "smallest";  // smallest | spherical: the pair rotation of the effective strain
  bool cumulative = false;              // --increment: every increment from the first shear frame
  double band_thickness = 0;            // band volume: within half this [D50] of the band (0: its measured half width)
  double slice_thickness = 0;           // [length]: all contacts within half this of the section (0: no slice file)
  bool peak_band = false;               // the band at the peak stress ratio is the band volume of the increments before it
  std::string spheres;                  // CSV x,y,z,radius of measurement spheres (default: three on the axis)
  std::string figures = "last";         // last | all | none: PNG figures of the last / every increment
  // The torsional shear cell (analysis/shear_cell.hpp): a [shear_cell] run, or tables with --angles.
  std::vector<double> angles;           // tables: the shear angle (the upper piston's turn) of each [deg]
  std::vector<double> lower_angles;     // tables: the lower piston's turn at each [deg] (empty: 0)
  std::vector<double> vane_tops;        // tables: z of the lower piston's vanes' upper edge (z = 0), one for all or one per table [length] (empty: 0)
  double cell_radius = 0;               // R [length] (a run: its [shear_cell] radius)
  std::vector<double> cg_widths;        // coarse-graining widths [length] (empty: 0.29 and 0.5 x50)
  double radial_bin = 0;                // the band fit's radial bins [length] (0: x50)
  double slab_top = 0;                  // radial profiles over 0 < z < this [length] (0: 23 x50, the study's 0.7 mm)
  bool quiet = false;
};
// Without --frames, --strains and --increment: every 1 % of axial strain for a triaxial run, else
// consecutive frames (or tables). A 2D run's OUT folder is measured by analyze_biaxial
// (analysis/biaxial.hpp): every shear frame, accumulated from the first.

struct AnalyzeSummary {
  std::size_t increments = 0;
  double seconds = 0;
};

// Throws InputError for bad input (missing frames, columns, steps).
AnalyzeSummary analyze(const AnalyzeOptions& opt, std::ostream& log);

}  // namespace grainlab::analysis
