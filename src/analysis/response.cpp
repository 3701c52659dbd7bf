#include "analysis/response.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "analysis/csv.hpp"
#include "core/error.hpp"

namespace grainlab::analysis {
namespace {
constexpr double kPi = std::numbers::pi;
}

TriaxialHistory read_triaxial_history(const std::filesystem::path& path) {
  TriaxialHistory h;
  std::ifstream f(path);
  if (!f) return h;
  std::string line;
  std::vector<std::string> cols;
  int c_step = -1, c_stage = -1, c_axial = -1, c_vol = -1, c_ratio = -1, c_lx = -1, c_ly = -1;
  int c_sa = -1, c_sl = -1, c_q = -1;  // a biaxial run's: sigma_axial, sigma_lateral, deviator_stress
  for (std::size_t lineno = 1; std::getline(f, line); ++lineno) {
    if (skip_csv_line(line)) continue;
    const auto fields = split_csv(line);
    if (cols.empty()) {
      cols.assign(fields.begin(), fields.end());
      auto at = [&](const char* n) { return csv_column(cols, n); };
      c_step = at("step"), c_stage = at("stage"), c_axial = at("axial_strain"), c_vol = at("volumetric_strain");
      c_ratio = at("stress_ratio");
      c_lx = at("platen_lateral_x"), c_ly = at("platen_lateral_y");
      c_sa = at("sigma_axial"), c_sl = at("sigma_lateral"), c_q = at("deviator_stress");
      if (std::min({c_step, c_stage, c_axial, c_vol}) < 0 || (c_ratio < 0 && std::min(c_sa, c_sl) < 0)) return h;
      continue;
    }
    // (the last line of a running run's history may be half written: getline met the end of
    // the file before its newline; left out)
    if (f.eof()) break;
    if (fields.size() != cols.size())
      throw InputError(fmt::format("{}:{}: {} fields, the header has {}", path.string(), lineno, fields.size(), cols.size()));
    auto number = [&](int c) { return csv_number(fields[std::size_t(c)], path.string(), lineno, cols[std::size_t(c)], true); };
    h.step.push_back(number(c_step));
    h.axial.push_back(number(c_axial));
    h.volumetric.push_back(number(c_vol));
    h.ratio.push_back(c_ratio >= 0 ? number(c_ratio) : number(c_sa) / number(c_sl));
    h.deviator.push_back(c_q >= 0 ? number(c_q) : std::numeric_limits<double>::quiet_NaN());
    h.lateral_x.push_back(c_lx >= 0 ? number(c_lx) : std::numeric_limits<double>::quiet_NaN());
    h.lateral_y.push_back(c_ly >= 0 ? number(c_ly) : std::numeric_limits<double>::quiet_NaN());
    const std::string_view st = fields[std::size_t(c_stage)];
    h.shearing.push_back(st == "shear" || st == "done");
  }
  return h;
}

Macroscopic macroscopic_response(const TriaxialHistory& h) {
  Macroscopic m;
  std::vector<double> e1, ev, ratio;
  for (std::size_t r = 0; r < h.step.size(); ++r)
    if (h.shearing[r] && std::isfinite(h.axial[r]) && std::isfinite(h.volumetric[r]) && std::isfinite(h.ratio[r])) {
      e1.push_back(h.axial[r]);
      ev.push_back(h.volumetric[r]);
      ratio.push_back(h.ratio[r]);
    }
  if (e1.size() < 3) return m;
  m.triaxial = true;
  for (std::size_t r = 0; r < h.step.size(); ++r)
    if (r < h.deviator.size() && h.shearing[r] && std::isfinite(h.deviator[r]) && !(h.deviator[r] <= m.peak_deviator)) {
      m.peak_deviator = h.deviator[r];
      m.peak_deviator_strain = h.axial[r];
    }
  const auto peak = std::max_element(ratio.begin(), ratio.end()) - ratio.begin();
  m.peak_ratio = ratio[std::size_t(peak)];
  m.peak_strain = e1[std::size_t(peak)];
  m.phi_deg = std::asin((m.peak_ratio - 1) / (m.peak_ratio + 1)) * 180 / kPi;
  double best = -1;
  bool found = false;
  for (std::size_t i = 0, j = 0; i < e1.size(); ++i) {
    j = std::max(j, i);
    while (j < e1.size() && e1[j] < e1[i] + 0.005) ++j;
    if (j >= e1.size()) break;
    const double d1 = e1[j] - e1[i], dv = ev[j] - ev[i];
    if (!(d1 > 0)) continue;
    const double sp = -dv / (2 * d1 - dv);
    if (sp > best || !found) {
      best = sp;
      found = true;
      m.psi_strain = 0.5 * (e1[i] + e1[j]);
    }
  }
  if (found) m.psi_deg = std::asin(std::clamp(best, -1.0, 1.0)) * 180 / kPi;  // else NaN: under 0.5 % sheared
  return m;
}

}  // namespace grainlab::analysis
