#include "app/keys.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"

namespace grainlab::app {

namespace {

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// The cells of a markdown table row, "\|" kept as "|", backticks dropped.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {  // (past the leading '|')
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') { cur += '|'; ++i; }
    else if (line[i] == '|') { out.push_back(trim(cur)); cur.clear(); }
    else if (line[i] != '`') cur += line[i];
  }
  return out;
}

}  // namespace

std::vector<KeyTable> read_key_tables(const std::string& markdown) {
  static const std::regex marker(R"(^(#+ +)?`\[\[?([A-Za-z_][A-Za-z0-9_.]*)\]\]?`)");
  std::vector<KeyTable> out;
  std::istringstream in(markdown);
  std::string line, context;
  KeyTable* open = nullptr;  // the table being read
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, marker)) context = m[2];
    else if (!line.empty() && line[0] == '#') context.clear();  // a heading of no table
    if (line.rfind("| Key |", 0) == 0 && !context.empty()) {
      out.push_back({context, cells(line), {}});
      open = &out.back();
      std::getline(in, line);  // the |---| rule
      continue;
    }
    if (open && line.rfind("|", 0) == 0) open->rows.push_back(cells(line));
    else open = nullptr;
  }
  return out;
}

std::vector<KeyTable> scenario_key_tables() {
  const std::string path = std::string(GRAINLAB_DOCS_DIR) + "/scenario.md";
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read the scenario reference (grainlab keys reads it from the source tree)");
  std::stringstream s;
  s << f.rdbuf();
  return read_key_tables(s.str());
}

std::string describe_keys(const std::vector<KeyTable>& tables, const std::string& table) {
  std::vector<std::string> names;
  for (const KeyTable& t : tables)
    if (std::find(names.begin(), names.end(), t.table) == names.end()) names.push_back(t.table);
  if (table.empty()) {
    std::string s = "Scenario tables (grainlab keys TABLE lists one; docs/scenario.md has the details):\n";
    for (const std::string& n : names) s += fmt::format("  {}\n", n);
    return s;
  }
  std::string want = trim(table);  // "[output]" or "[[material]]" as well as "output"
  want.erase(std::remove_if(want.begin(), want.end(), [](char c) { return c == '[' || c == ']'; }), want.end());
  std::string s;
  for (const KeyTable& t : tables) {
    if (t.table != want) continue;
    // Columns as wide as their cells (in characters: "≥" is one), the last (the meaning) left
    // to wrap on the terminal.
    auto chars = [](const std::string& c) {
      return std::size_t(std::count_if(c.begin(), c.end(), [](char b) { return (static_cast<unsigned char>(b) & 0xC0) != 0x80; }));
    };
    std::vector<std::size_t> width(t.columns.size(), 0);
    auto measure = [&](const std::vector<std::string>& r) {
      for (std::size_t c = 0; c + 1 < r.size() && c < width.size(); ++c) width[c] = std::max(width[c], chars(r[c]));
    };
    measure(t.columns);
    for (const auto& r : t.rows) measure(r);
    auto print = [&](const std::vector<std::string>& r) {
      std::string l;
      for (std::size_t c = 0; c < r.size() && c < width.size(); ++c) {
        l += r[c];
        if (c + 1 < width.size()) l += std::string(width[c] - chars(r[c]) + 2, ' ');
      }
      s += trim(l);
      s += '\n';
    };
    if (!s.empty()) s += '\n';
    s += fmt::format("[{}]\n", t.table);
    print(t.columns);
    for (const auto& r : t.rows) print(r);
  }
  if (s.empty()) {
    std::string list;
    for (const std::string& n : names) list += fmt::format("{}{}", list.empty() ? "" : ", ", n);
    throw InputError("keys: no table [" + want + "] in docs/scenario.md; tables: " + list);
  }
  return s;
}

}  // namespace grainlab::app
