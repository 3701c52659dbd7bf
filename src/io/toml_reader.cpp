#include "io/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "core/error.hpp"

namespace grainlab::io {

namespace {
// Shortest text that reads back as v: a range error must not print 1 for 1.0000001.
std::string format_number(double v) { return fmt::format("{}", v); }

// A value as written, for messages: 1e5 reads 100000.0, "heavy", [0, 0]; a table is only named.
std::string shown(const toml::node& n) {
  std::string out;
  if (auto s = n.value_exact<std::string>()) {
    out = "\"" + *s + "\"";
  } else if (const toml::array* a = n.as_array()) {
    for (const auto& e : *a) out += (out.empty() ? "" : ", ") + shown(e);
    out = "[" + out + "]";
  } else if (n.is_table()) {
    out = "a table";
  } else {
    std::ostringstream os;  // numbers, booleans, dates as TOML writes them
    n.visit([&](const auto& v) { os << v; });
    out = os.str();
  }
  return out.size() > 80 ? out.substr(0, 77) + "..." : out;
}
std::string got(const toml::node& n) { return "; got " + shown(n); }

// The source path of nodes inserted by --set (override_value, override_table).
constexpr std::string_view kSet = "--set ", kCreated = "created by ";
struct SetBy {
  std::string assignment;  // "--set a.b=v"
  bool created;            // a table made on the way to the key
};
std::optional<SetBy> set_by(const toml::node& n) {
  const auto& p = n.source().path;
  if (!p) return std::nullopt;
  const std::string_view s = *p;
  if (s.starts_with(kSet)) return SetBy{std::string(s), false};
  if (s.starts_with(kCreated)) return SetBy{std::string(s.substr(kCreated.size())), true};
  return std::nullopt;
}
}  // namespace

toml::table override_value(const std::string& assignment, const std::string& raw) {
  const std::string origin = std::string(kSet) + assignment;
  try {
    return toml::parse("v = " + raw, origin);
  } catch (const toml::parse_error&) {
    std::ostringstream s;  // a bare word: written as a TOML string, parsed again to carry the origin
    s << toml::table{{"v", raw}};
    return toml::parse(s.str(), origin);
  }
}

toml::table override_table(const std::string& assignment) {
  toml::table doc = toml::parse("[t]", std::string(kCreated) + std::string(kSet) + assignment);
  return std::move(*doc.get_as<toml::table>("t"));  // moved: a copy would drop the source
}

TableReader::TableReader(const toml::table& t, std::string path, std::string file)
    : t_(t), path_(std::move(path)), file_(std::move(file)) {}

std::string TableReader::locate(const toml::node& n) const {
  if (auto s = set_by(n)) return file_ + " (" + s->assignment + ")";
  const auto& src = n.source();
  std::ostringstream s;
  s << file_;
  if (src.begin.line > 0) s << ":" << src.begin.line << ":" << src.begin.column;
  return s.str();
}

std::string TableReader::where(const std::string& key) const {
  const toml::node* n = key.empty() ? nullptr : t_.get(key);
  return locate(n ? *n : t_);
}

// "<where n is>: <text>"; for a table that a --set created (`name`), a note naming the --set.
std::string TableReader::report(const toml::node& n, const std::string& name, const std::string& text) const {
  const auto s = set_by(n);
  if (!s || !s->created) return locate(n) + ": " + text;
  return file_ + ": " + text + " (the table [" + name + "] was created by " + s->assignment + "; is the path right?)";
}

void TableReader::fail(const std::string& key, const std::string& message) const {
  std::string full = path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
  const toml::node* n = key.empty() ? nullptr : t_.get(key);
  throw InputError(report(n ? *n : t_, n ? full : path_, (full.empty() ? "" : "'" + full + "': ") + message));
}

bool TableReader::has(const std::string& key) const { return t_.contains(key); }

const toml::node* TableReader::get(const std::string& key) {
  if (std::find(seen_.begin(), seen_.end(), key) == seen_.end()) seen_.push_back(key);
  return t_.get(key);
}

double TableReader::number(const std::string& key, std::optional<double> def, double min, double max, const char* what) {
  const toml::node* n = get(key);
  if (!n) {
    if (def) return *def;
    fail(key, std::string("missing; give ") + (what ? what : "a number"));
  }
  double v;
  if (auto f = n->value_exact<double>()) v = *f;
  else if (auto i = n->value_exact<std::int64_t>()) v = double(*i);
  else fail(key, std::string("must be a number") + (what ? std::string(" (") + what + ")" : "") + got(*n));
  if (!std::isfinite(v) || v < min || v > max) {
    // (fmt rather than operator+: GCC 12 reports a false -Wrestrict on "literal" + string&&)
    std::string accepted;
    if (min > 0 && min < 1e-200 && max > 1e200) accepted = "> 0";
    else if (max > 1e200) accepted = fmt::format(">= {}", format_number(min));
    else accepted = fmt::format("[{}, {}]", format_number(min), format_number(max));
    fail(key, "value " + format_number(v) + " is out of range; accepted: " + accepted +
                  (what ? std::string(" (") + what + ")" : ""));
  }
  return v;
}

std::optional<double> TableReader::optional_number(const std::string& key, double min, double max) {
  if (!has(key)) { get(key); return std::nullopt; }
  return number(key, std::nullopt, min, max);
}

std::int64_t TableReader::integer(const std::string& key, std::optional<std::int64_t> def, std::int64_t min,
                                  std::int64_t max) {
  const toml::node* n = get(key);
  if (!n) {
    if (def) return *def;
    fail(key, "missing; give an integer");
  }
  auto i = n->value_exact<std::int64_t>();
  if (!i) fail(key, "must be an integer" + got(*n));
  if (*i < min || *i > max)
    fail(key, "value " + std::to_string(*i) + " is out of range; accepted: [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  return *i;
}

bool TableReader::boolean(const std::string& key, std::optional<bool> def) {
  const toml::node* n = get(key);
  if (!n) {
    if (def) return *def;
    fail(key, "missing; give true or false");
  }
  auto b = n->value_exact<bool>();
  if (!b) fail(key, "must be true or false" + got(*n));
  return *b;
}

bool TableReader::boolean_or_array(const std::string& key) {
  const toml::node* n = get(key);
  if (n && n->is_boolean()) return true;
  if (n && n->is_array()) return false;
  fail(key, "must be true, false or an array of degrees of freedom" + (n ? got(*n) : ""));
}

std::string TableReader::string(const std::string& key, std::optional<std::string> def) {
  const toml::node* n = get(key);
  if (!n) {
    if (def) return *def;
    fail(key, "missing; give a string");
  }
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "must be a string (in quotes)" + got(*n));
  return *s;
}

std::string TableReader::choice(const std::string& key, std::optional<std::string> def,
                                std::initializer_list<const char*> accepted) {
  return choice(key, std::move(def), std::vector<std::string>(accepted.begin(), accepted.end()));
}

std::string TableReader::choice(const std::string& key, std::optional<std::string> def,
                                const std::vector<std::string>& accepted) {
  std::string list;
  for (const std::string& a : accepted) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  const toml::node* n = get(key);
  if (!n) {
    if (def) return *def;
    fail(key, "missing; accepted: " + list);
  }
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "must be a string" + got(*n) + "; accepted: " + list);
  for (const std::string& a : accepted)
    if (*s == a) return *s;
  fail(key, "unknown value \"" + *s + "\"; accepted: " + list);
}

std::vector<double> TableReader::numbers(const std::string& key, std::size_t count) {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing; give an array of " + std::to_string(count) + " numbers");
  const toml::array* a = n->as_array();
  if (!a || a->size() != count) fail(key, "must be an array of " + std::to_string(count) + " numbers" + got(*n));
  std::vector<double> out;
  for (const auto& e : *a) {
    if (auto f = e.value_exact<double>()) out.push_back(*f);
    else if (auto i = e.value_exact<std::int64_t>()) out.push_back(double(*i));
    else fail(key, "must be an array of " + std::to_string(count) + " numbers" + got(*n));
    if (!std::isfinite(out.back())) fail(key, "must hold finite numbers" + got(*n));
  }
  return out;
}

std::vector<std::vector<double>> TableReader::number_rows(const std::string& key, std::size_t width) {
  const toml::node* n = get(key);
  const std::string shape = "an array of arrays of " + std::to_string(width) + " numbers";
  if (!n) fail(key, "missing; give " + shape);
  const toml::array* a = n->as_array();
  if (!a || a->empty()) fail(key, "must be " + shape + " (at least one)" + got(*n));
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::array* row = a->get(i)->as_array();
    if (!row || row->size() != width)
      fail(key, "row " + std::to_string(i + 1) + " must be an array of " + std::to_string(width) + " numbers" +
                    got(*a->get(i)));
    std::vector<double>& out = rows.emplace_back();
    for (const auto& e : *row) {
      if (auto f = e.value_exact<double>()) out.push_back(*f);
      else if (auto k = e.value_exact<std::int64_t>()) out.push_back(double(*k));
      else fail(key, "row " + std::to_string(i + 1) + " must hold numbers only" + got(*row));
      if (!std::isfinite(out.back())) fail(key, "row " + std::to_string(i + 1) + " must hold finite numbers" + got(*row));
    }
  }
  return rows;
}

Vec3 TableReader::vec3(const std::string& key, std::optional<Vec3> def) {
  if (!has(key) && def) { get(key); return *def; }
  const auto v = numbers(key, 3);
  return {v[0], v[1], v[2]};
}

Quat TableReader::quat(const std::string& key, std::optional<Quat> def) {
  if (!has(key) && def) { get(key); return *def; }
  const auto v = numbers(key, 4);
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  if (!(n > 0)) fail(key, "quaternion [w, x, y, z] must not be zero");
  return {v[0] / n, v[1] / n, v[2] / n, v[3] / n};
}

const toml::table* TableReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->as_table()) fail(key, "must be a table" + got(*n));
  return n->as_table();
}

const toml::array* TableReader::array(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->as_array()) fail(key, "must be an array" + got(*n));
  return n->as_array();
}

std::vector<std::string> TableReader::strings(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<std::string> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "must be an array of strings" + got(*n));
  for (const auto& e : *a) {
    auto s = e.value_exact<std::string>();
    if (!s) fail(key, "must be an array of strings" + got(*n));
    out.push_back(*s);
  }
  return out;
}

void TableReader::known(std::initializer_list<const char*> keys) {
  for (const char* k : keys) get(k);
}

void TableReader::finish() const {
  for (const auto& [k, v] : t_) {
    const std::string key(k.str());
    if (std::find(seen_.begin(), seen_.end(), key) != seen_.end()) continue;
    std::string list;
    for (const auto& s : seen_) list += (list.empty() ? "" : ", ") + s;
    const std::string full = path_.empty() ? key : path_ + "." + key;
    throw InputError(report(v, full, "unknown key '" + full + "'; accepted keys" + (path_.empty() ? "" : " in [" + path_ + "]") +
                                         ": " + list + " (see docs/scenario.md)"));
  }
}

}  // namespace grainlab::io
