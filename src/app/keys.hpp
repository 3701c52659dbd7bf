// `grainlab keys [TABLE]`: the scenario keys with their types, defaults, ranges and units, as
// docs/scenario.md gives them (the reference, kept in step with the reader by a test): the
// key tables of the page, by the table they document.
#pragma once
#include <string>
#include <vector>

namespace grainlab::app {

struct KeyTable {
  std::string table;                            // "output", "material", "triaxial.membrane", ...
  std::vector<std::string> columns;             // "Key", "Type", "Default", ...
  std::vector<std::vector<std::string>> rows;   // cells without markdown backticks
};

// The key tables of a scenario reference page (markdown), in page order. A table belongs to
// the nearest heading or paragraph before it that starts with a `[table]` or `[[table]]`.
std::vector<KeyTable> read_key_tables(const std::string& markdown);
// docs/scenario.md of this build's source tree (InputError if it cannot be read).
std::vector<KeyTable> scenario_key_tables();
// The text `grainlab keys` prints: the tables documented (empty `table`), or one table's keys
// (InputError naming the tables if it is not one of them).
std::string describe_keys(const std::vector<KeyTable>& tables, const std::string& table);

}  // namespace grainlab::app
