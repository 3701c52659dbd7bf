// Strict reading of one TOML table: every key read is recorded, finish() rejects the rest.
// Every error names the file, the line, the key and what is accepted.
#pragma once
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace grainlab::io {

class TableReader {
 public:
  TableReader(const toml::table& t, std::string path, std::string file);

  bool has(const std::string& key) const;
  // Numbers: integer or float accepted. Range is checked when given (inclusive bounds).
  double number(const std::string& key, std::optional<double> def, double min = -1e308, double max = 1e308,
                const char* what = nullptr);
  std::optional<double> optional_number(const std::string& key, double min = -1e308, double max = 1e308);
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> def, std::int64_t min, std::int64_t max);
  bool boolean(const std::string& key, std::optional<bool> def);
  // True if the key holds a boolean, false if an array; fails otherwise.
  bool boolean_or_array(const std::string& key);
  std::string string(const std::string& key, std::optional<std::string> def);
  std::string choice(const std::string& key, std::optional<std::string> def, std::initializer_list<const char*> accepted);
  std::string choice(const std::string& key, std::optional<std::string> def, const std::vector<std::string>& accepted);
  Vec3 vec3(const std::string& key, std::optional<Vec3> def);
  Quat quat(const std::string& key, std::optional<Quat> def);
  std::vector<double> numbers(const std::string& key, std::size_t count);
  // An array of rows of `width` numbers each, e.g. members = [[x, y, z, r], ...]; at least one row.
  std::vector<std::vector<double>> number_rows(const std::string& key, std::size_t width);
  const toml::table* table(const std::string& key);
  const toml::array* array(const std::string& key);
  std::vector<std::string> strings(const std::string& key);

  // Accept these keys without reading them here (they were handled another way).
  void known(std::initializer_list<const char*> keys);
  // Throws for a key that was never asked for, listing the accepted ones.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  std::string where(const std::string& key = {}) const;  // "file:line:col", or "file (--set a.b=v)"
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }

 private:
  const toml::node* get(const std::string& key);
  std::string locate(const toml::node& n) const;
  std::string report(const toml::node& n, const std::string& name, const std::string& text) const;
  const toml::table& t_;
  std::string path_, file_;
  std::vector<std::string> seen_;
};

// --set (apply_override in src/app/scenario.cpp): the nodes it inserts carry the assignment as
// their source, so that an error about such a value names the --set instead of a line of the
// file, and an error in a table that a --set created on its way says which one (the path is
// then most likely wrong).
// The value of `raw` as key "v": TOML, or else a bare word taken as a string.
toml::table override_value(const std::string& assignment, const std::string& raw);
// An empty table marked as created by this assignment.
toml::table override_table(const std::string& assignment);

}  // namespace grainlab::io
