// [[template]] tables -> level-set shape templates (docs/scenario.md, "[[template]]").
// A table defines one template, or a group of them: kind = "sand" with variants > 1, kind =
// "voxels" with label = "all", kind = "file" with several shapes. A group is referred to by
// its name (every member, e.g. for [[generate]]); a member by "name#key" (the variant number,
// the label, or the stored name).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/toml_reader.hpp"
#include "shapes/level_set.hpp"

namespace grainlab::imaging { struct LabelVolume; }

namespace grainlab::app {

using io::TableReader;

class TemplateCatalog {
 public:
  // Reads every [[template]] table, appending the shapes to `templates`. Relative paths are
  // taken from base_dir (the scenario file's folder). With `prebuilt` (the templates saved
  // with a checkpoint, in table order) the shapes are taken from there instead of built.
  void read(const toml::array& tables, const std::string& file, const std::string& base_dir,
            std::vector<shapes::LevelSetShape>& templates, const std::vector<shapes::LevelSetShape>* prebuilt = nullptr);
  // The template indices that `name` refers to; fails on `r` (key `key`) for an unknown name.
  const std::vector<std::uint32_t>& find(const TableReader& r, const std::string& key, const std::string& name) const;
  // The same without failing: nullptr for an unknown name.
  const std::vector<std::uint32_t>* lookup(const std::string& name) const;
  const std::string& listed() const { return listed_; }
  bool empty() const { return names_.empty(); }

 private:
  void add(const std::string& name, std::uint32_t index, const TableReader& r);
  std::map<std::string, std::vector<std::uint32_t>> names_;
  std::string listed_;  // the defined names, for error messages
  std::map<std::string, std::shared_ptr<imaging::LabelVolume>> volumes_;  // each file read once
};

}  // namespace grainlab::app
