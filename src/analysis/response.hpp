// The macroscopic response of a triaxial run from its history.csv: peak stress ratio and
// friction angle, the maximum dilatancy angle, and the shear-band angles they predict.
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

namespace grainlab::analysis {

// The triaxial (or biaxial) columns of a run's history.csv (empty if it has none: not a
// triaxial or biaxial run); a biaxial run's stress ratio is sigma_axial / sigma_lateral.
// Throws InputError naming the file and line for a corrupt row.
struct TriaxialHistory {
  std::vector<double> step, axial, volumetric, ratio;
  std::vector<double> deviator;  // deviator_stress (NaN without the column; may be left empty) [Pa]
  std::vector<double> lateral_x, lateral_y;  // the top platen's horizontal travel (NaN without the columns)
  std::vector<std::uint8_t> shearing;  // stage shear or done
};
TriaxialHistory read_triaxial_history(const std::filesystem::path& path);

// Over the shear rows: the peak of sigma1/sigma3 and phi = asin((R - 1) / (R + 1)); the
// dilatancy angle of the triaxial test, sin psi = -d eps_v / (2 d eps_1 - d eps_v)
// (compression positive), from differences over 0.5 % of axial strain, at its maximum.
// Band angles: Mohr-Coulomb 45 + phi/2, Roscoe 45 + psi/2, Arthur 45 + (phi + psi)/4.
struct Macroscopic {
  bool triaxial = false;
  double peak_ratio = std::numeric_limits<double>::quiet_NaN(), peak_strain = peak_ratio, phi_deg = peak_ratio,
         psi_deg = peak_ratio, psi_strain = peak_ratio;
  double peak_deviator = peak_ratio, peak_deviator_strain = peak_ratio;  // [Pa], [-] (with deviator_stress)
  double mohr_coulomb_deg() const { return 45 + phi_deg / 2; }
  double roscoe_deg() const { return 45 + psi_deg / 2; }
  double arthur_deg() const { return 45 + (phi_deg + psi_deg) / 4; }
};
Macroscopic macroscopic_response(const TriaxialHistory& h);

}  // namespace grainlab::analysis
