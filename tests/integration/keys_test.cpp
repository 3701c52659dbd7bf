// The key reference (`grainlab keys`, app/keys): the key tables of a markdown page by the
// table they document, and docs/scenario.md in step with the reader: every key the reader
// accepts in a table (as its unknown-key error lists them) is documented in that table.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>

#include "app/keys.hpp"
#include "core/error.hpp"
#include "helpers.hpp"

namespace grainlab::test {
namespace {

TEST(Keys, TablesOfAPageByTheirHeadingOrParagraph) {
  const auto t = app::read_key_tables(R"(# Page
## `[output]`
| Key | Type | Default | Meaning |
|---|---|---|---|
| `every` | integer | 1 | steps \| frames |
| `kept` | integer | 3 | count |

Text.

`[out.sub]` (optional):

| Key | Type |
|---|---|
| `x` | number |
## Other heading
| Key | Type |
|---|---|
| `orphan` | number |
)");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].table, "output");
  EXPECT_EQ(t[0].columns, (std::vector<std::string>{"Key", "Type", "Default", "Meaning"}));
  ASSERT_EQ(t[0].rows.size(), 2u);
  EXPECT_EQ(t[0].rows[0], (std::vector<std::string>{"every", "integer", "1", "steps | frames"}));
  EXPECT_EQ(t[1].table, "out.sub");
  EXPECT_EQ(t[1].rows, (std::vector<std::vector<std::string>>{{"x", "number"}}));
  EXPECT_EQ(app::describe_keys(t, "[out.sub]"), "[out.sub]\nKey  Type\nx    number\n");
  EXPECT_THROW(app::describe_keys(t, "nothing"), InputError);
}

// The keys the reader accepts in a table: those its unknown-key error lists.
std::set<std::string> accepted(const std::string& text, const std::string& path) {
  try {
    scenario(text, {path + ".no_such_key=1"});
  } catch (const InputError& e) {
    const std::string m = e.what();
    const auto a = m.find("accepted keys in ");
    if (a == std::string::npos) { ADD_FAILURE() << m; return {}; }
    const auto colon = m.find(": ", a), end = m.find(" (see docs/scenario.md)", a);
    std::set<std::string> keys;
    std::stringstream ss(m.substr(colon + 2, end - colon - 2));
    for (std::string k; std::getline(ss, k, ',');) keys.insert(k.substr(k.find_first_not_of(' ')));
    return keys;
  }
  ADD_FAILURE() << path << ": no error";
  return {};
}

// The keys documented for a table: the Key cells ("a, b" name two keys; "<x>" placeholders skipped).
std::set<std::string> documented(const std::vector<app::KeyTable>& tables, const std::string& table) {
  std::set<std::string> keys;
  static const std::regex word("[a-z_][a-z0-9_]*");
  for (const auto& t : tables)
    if (t.table == table)
      for (const auto& r : t.rows)
        for (auto it = std::sregex_iterator(r[0].begin(), r[0].end(), word); it != std::sregex_iterator(); ++it)
          keys.insert(it->str());
  return keys;
}

TEST(Keys, EachTableOfTheReferenceIsOneKeyTable) {
  // A line of prose that starts with a backticked table name (`[[wall]]`s ...) would take the
  // next key table for that table: each table's keys must come once, under its own name.
  std::set<std::string> seen;
  for (const auto& t : app::scenario_key_tables()) EXPECT_TRUE(seen.insert(t.table).second) << t.table << " twice";
  for (const char* t : {"shear_cell", "plane_shear", "biaxial", "breakage", "settle"}) EXPECT_TRUE(seen.count(t)) << t;
}

TEST(Keys, EveryKeyTheReaderAcceptsIsDocumented) {
  const auto tables = app::scenario_key_tables();
  const std::string def = app::default_scenario_text();
  const std::string settle = R"([simulation]
steps = 10
dt = 1e-6
[[material]]
name = "m"
density = 2500
youngs_modulus = 1e7
[[particle]]
material = "m"
radius = 1e-3
position = [0, 0, 0]
[settle]
unbalanced_force = 0.01
)";
  const std::string cells = R"([simulation]
steps = 10
gravity = [0, 0, 0]
periodic = ["x", "y"]
domain_min = [0, 0, -0.1e-3]
domain_max = [0.2e-3, 0.2e-3, 0.6e-3]
[[material]]
name = "m"
density = 2230
youngs_modulus = 15e6
[[particle]]
material = "m"
radius = 15e-6
position = [0.1e-3, 0.1e-3, 0.25e-3]
[plane_shear]
normal_stress = 15e3
inertial_number = 1e-2
target_strain = 1
wall_radius = 15e-6
bottom = 0.0
top = 0.5e-3
material = "m"
)";
  const std::string cell = replace(replace(cells, "periodic = [\"x\", \"y\"]\n", ""), R"([plane_shear]
normal_stress = 15e3
inertial_number = 1e-2
target_strain = 1
wall_radius = 15e-6
bottom = 0.0
top = 0.5e-3
)",
                                   R"([shear_cell]
radius = 0.89e-3
gap = 0.1e-3
vane_height = 0.1e-3
vane_thickness = 0.05e-3
upper_face = 0.6e-3
normal_stress = 500
angular_velocity = 10
target_angle = 30
)");
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {def, "simulation", "simulation"}, {def, "output", "output"},     {def, "contact", "contact"},
      {def, "material.0", "material"},   {def, "wall.0", "wall"},       {def, "material_pair.0", "material_pair"},
      {def, "generate.0", "generate"},   {def, "triaxial", "triaxial"}, {def, "triaxial.membrane", "triaxial.membrane"},
      {settle, "settle", "settle"},      {settle, "particle.0", "particle"}, {cells, "plane_shear", "plane_shear"},
      {cell, "shear_cell", "shear_cell"}};
  for (const auto& [text, path, table] : cases) {
    const std::set<std::string> docs = documented(tables, table);
    EXPECT_FALSE(docs.empty()) << "no key table for [" << table << "] in docs/scenario.md";
    for (const std::string& k : accepted(text, path)) {
      if (!documented(tables, table + "." + k).empty()) continue;  // a sub-table, documented as a table of its own
      EXPECT_TRUE(docs.count(k)) << "[" << table << "] " << k << " undocumented";
    }
  }
}

}  // namespace
}  // namespace grainlab::test
