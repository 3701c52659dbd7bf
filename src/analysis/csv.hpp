// The CSV reading shared by the analysis inputs (grain tables, history.csv, measurement
// spheres): fields split at commas and trimmed, numbers parsed whole, errors that name the
// file, the line and the column.
#pragma once
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"

namespace grainlab::analysis {

// Fields of one line, without surrounding blanks (and without a trailing '\r').
inline std::vector<std::string_view> split_csv(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t s = 0;
  for (std::size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      std::string_view f = line.substr(s, i - s);
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
      out.push_back(f);
      s = i + 1;
    }
  return out;
}

// A header field without a trailing unit: "x [m]" -> "x" (grainlab export writes units so).
inline std::string_view csv_column_name(std::string_view field) {
  if (!field.empty() && field.back() == ']')
    if (const auto open = field.rfind('['); open != std::string_view::npos) {
      field = field.substr(0, open);
      while (!field.empty() && (field.back() == ' ' || field.back() == '\t')) field.remove_suffix(1);
    }
  return field;
}

// The index of column `name` in a header, -1 if it has none.
inline int csv_column(const std::vector<std::string>& header, std::string_view name) {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return int(k);
  return -1;
}

// A blank line or a '#' comment.
inline bool skip_csv_line(std::string_view line) {
  return line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string_view::npos;
}

// The whole field as a number (finite unless `nonfinite`: nan and inf accepted, as a blown-up
// run's history may hold); else InputError "<file>:<line>: column '<name>': ...".
inline double csv_number(std::string_view field, const std::string& file, std::size_t line, std::string_view column,
                         bool nonfinite = false) {
  double v = 0;
  const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
  if (r.ec != std::errc() || r.ptr != field.data() + field.size() || (!nonfinite && !std::isfinite(v)))
    throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a {}number", file, line, column, field,
                                 nonfinite ? "" : "finite "));
  return v;
}

}  // namespace grainlab::analysis
