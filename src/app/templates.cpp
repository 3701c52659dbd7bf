#include "app/templates.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"
#include "imaging/label_volume.hpp"
#include "shapes/sources.hpp"

namespace grainlab::app {

namespace {

constexpr double kBig = 1e300;

std::string ordinal(std::size_t i) { return "template[" + std::to_string(i) + "]"; }

std::string resolve(const std::string& base_dir, const std::string& file) {
  return std::filesystem::path(file).is_relative() ? (std::filesystem::path(base_dir) / file).string() : file;
}

// Grid spacing: default a twentieth of the smallest diameter, within [1/200, 1/4] of it.
double spacing_for(TableReader& r, double smallest_diameter) {
  return r.number("grid_spacing", smallest_diameter / 20, smallest_diameter / 200, smallest_diameter / 4,
                  "[m]; between 1/200 and 1/4 of the smallest diameter (default 1/20)");
}

// surface_nodes (a count) or node_spacing (a distance [m]; the count follows from the area).
struct NodeTarget {
  std::size_t count = 1000;
  double spacing = 0;
};
NodeTarget node_count(TableReader& r) {
  NodeTarget t;
  if (r.has("node_spacing")) {
    if (r.has("surface_nodes")) r.fail("node_spacing", "give surface_nodes or node_spacing, not both");
    t.spacing = r.number("node_spacing", std::nullopt, 1e-300, 1e300, "[m], > 0: the mean distance between surface nodes");
  } else {
    t.count = std::size_t(r.integer("surface_nodes", 1000, 4, 1'000'000));
  }
  r.known({"surface_nodes", "node_spacing"});
  return t;
}

Vec3 semi_axes(TableReader& r) {
  const auto s = r.numbers("semi_axes", 3);
  for (double v : s)
    if (!(v > 0)) r.fail("semi_axes", fmt::format("needs three semi-axes > 0 [m]; got [{}, {}, {}]", s[0], s[1], s[2]));
  return {s[0], s[1], s[2]};
}

}  // namespace

void TemplateCatalog::add(const std::string& name, std::uint32_t index, const TableReader& r) {
  if (names_.count(name)) r.fail("name", "template \"" + name + "\" is defined twice");
  names_[name] = {index};
  listed_ += (listed_.empty() ? "\"" : ", \"") + name + "\"";
}

const std::vector<std::uint32_t>& TemplateCatalog::find(const TableReader& r, const std::string& key,
                                                        const std::string& name) const {
  auto it = names_.find(name);
  if (it == names_.end())
    r.fail(key, "unknown template \"" + name + "\"; defined: " + (listed_.empty() ? "none" : listed_));
  return it->second;
}

const std::vector<std::uint32_t>* TemplateCatalog::lookup(const std::string& name) const {
  auto it = names_.find(name);
  return it == names_.end() ? nullptr : &it->second;
}

void TemplateCatalog::read(const toml::array& tables, const std::string& file, const std::string& base_dir,
                           std::vector<shapes::LevelSetShape>& templates,
                           const std::vector<shapes::LevelSetShape>* prebuilt) {
  std::size_t cursor = 0;  // next prebuilt template
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const toml::table* t = tables.get(i)->as_table();
    if (!t) throw InputError(file + ": template must be an array of tables: write [[template]]");
    TableReader r(*t, ordinal(i), file);
    const std::string name = r.string("name", std::nullopt);
    if (name.find('#') != std::string::npos) r.fail("name", "must not contain '#' (it names members of a group)");
    if (name.find('@') != std::string::npos) r.fail("name", "must not contain '@' (it names size-class copies)");
    const std::string kind =
        r.choice("kind", std::nullopt, {"sphere", "ellipsoid", "superellipsoid", "sand", "voxels", "stl", "file"});
    // Keys of other kinds are errors, not silently ignored.
    const std::map<std::string, std::vector<const char*>> own = {
        {"sphere", {"radius", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"ellipsoid", {"semi_axes", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"superellipsoid", {"semi_axes", "exponents", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"sand", {"semi_axes", "roughness", "angularity", "seed", "variants", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"voxels", {"path", "label", "voxel_size", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"stl", {"path", "scale", "grid_spacing", "surface_nodes", "node_spacing"}},
        {"file", {"path"}}};
    for (const char* key : {"radius", "semi_axes", "exponents", "roughness", "angularity", "seed", "variants", "path",
                            "label", "voxel_size", "scale", "grid_spacing", "surface_nodes", "node_spacing"}) {
      const auto& mine = own.at(kind);
      if (std::find_if(mine.begin(), mine.end(), [&](const char* k) { return std::string(k) == key; }) != mine.end())
        continue;
      if (r.has(key)) r.fail(key, "not a parameter of kind = \"" + kind + "\"");
      r.known({key});
    }
    std::vector<std::uint32_t> group;  // the templates this table made
    auto push = [&](shapes::LevelSetShape s) {
      group.push_back(std::uint32_t(templates.size()));
      templates.push_back(std::move(s));
    };
    auto member = [&](const std::string& key) { return name + "#" + key; };
    if (prebuilt) {
      // The table's own templates: "name", or its members "name#...", consecutive.
      for (const char* key : own.at(kind)) r.known({key});
      r.finish();
      // (Size-class copies, "name#k@r", come after all tables: [[generate]] makes them.)
      auto own_member = [&](const std::string& n) {
        return n.find('@') == std::string::npos && (n == name || n.rfind(name + "#", 0) == 0);
      };
      while (cursor < prebuilt->size() && own_member((*prebuilt)[cursor].name)) push((*prebuilt)[cursor++]);
      if (group.empty())
        r.fail("name", "the templates saved with the checkpoint have no \"" + name +
                           "\"; restart with the scenario the checkpoint was made with");
    } else if (kind == "sphere" || kind == "ellipsoid" || kind == "superellipsoid") {
      shapes::Implicit f;
      Vec3 half;
      if (kind == "sphere") {
        const double rad = r.number("radius", std::nullopt, 1e-300, kBig, "[m], > 0");
        f = shapes::sphere_implicit(rad);
        half = {rad, rad, rad};
      } else {
        half = semi_axes(r);
        if (kind == "ellipsoid") {
          f = shapes::ellipsoid_implicit(half);
        } else {
          const auto e = r.numbers("exponents", 2);
          if (!(e[0] >= 0.1 && e[0] <= 4 && e[1] >= 0.1 && e[1] <= 4))
            r.fail("exponents", "needs [eps_e, eps_n], each in [0.1, 4] (1 = ellipsoid, < 1 boxy, > 1 pinched)");
          f = shapes::superellipsoid_implicit(half, e[0], e[1]);
        }
      }
      const double spacing = spacing_for(r, 2 * std::min({half.x, half.y, half.z}));
      const NodeTarget nodes = node_count(r);
      r.finish();
      push(shapes::make_level_set_shape(name, {f, -1.0 * half, half, 0.0}, spacing, nodes.count, nodes.spacing));
    } else if (kind == "sand") {
      shapes::SandParams p;
      p.semi_axes = semi_axes(r);
      p.roughness = r.number("roughness", 0.1, 0.0, 0.5, "RMS of ln(radius / ellipsoid radius), 0 to 0.5");
      p.angularity = r.number("angularity", 0.5, 0.0, 1.0, "0 (rounded) to 1 (angular)");
      const auto seed = std::uint64_t(r.integer("seed", 1, 0, std::int64_t(1) << 62));
      const auto variants = std::size_t(r.integer("variants", 1, 1, 1'000'000));
      const double spacing = spacing_for(r, 2 * std::min({p.semi_axes.x, p.semi_axes.y, p.semi_axes.z}));
      const NodeTarget nodes = node_count(r);
      r.finish();
      for (std::size_t v = 0; v < variants; ++v) {
        p.seed = seed + v;
        const shapes::ShapeSource src = shapes::sand_source(p);
        push(shapes::make_level_set_shape(variants > 1 ? member(std::to_string(v)) : name, src, spacing, nodes.count,
                                          nodes.spacing));
      }
    } else if (kind == "voxels") {
      const std::string path = resolve(base_dir, r.string("path", std::nullopt));
      const double voxel = r.number("voxel_size", std::nullopt, 1e-300, kBig, "[m] edge of one voxel, > 0");
      const double spacing = r.number("grid_spacing", voxel, voxel / 8, 8 * voxel,
                                      "[m]; between 1/8 and 8 voxel sizes (default 1 voxel)");
      const NodeTarget nodes = node_count(r);
      bool all = false;
      std::uint32_t label = 0;
      if (r.has("label") && t->get("label")->is_string()) {
        if (r.string("label", std::nullopt) != "all") r.fail("label", "give a label number > 0 or \"all\"");
        all = true;
      } else {
        label = std::uint32_t(r.integer("label", std::nullopt, 1, 0xFFFFFFFFll));
      }
      r.finish();
      auto& vol = volumes_[path];
      if (!vol) {
        try {
          vol = std::make_shared<imaging::LabelVolume>(imaging::read_label_volume(path));
        } catch (const InputError& e) {
          r.fail("path", e.what());
        }
      }
      const auto boxes = imaging::label_boxes(*vol);
      bool found = false;
      for (const auto& [l, box] : boxes) {
        if (!all && l != label) continue;
        found = true;
        if (box.voxels < 8)
          r.fail("label", "label " + std::to_string(l) + " of " + path + " has only " + std::to_string(box.voxels) +
                              " voxels; a grain needs at least 8 (remove it from the volume or raise the resolution)");
        const shapes::ShapeSource src = shapes::voxel_source(*vol, l, voxel, path, &box);
        push(shapes::make_level_set_shape(all ? member(std::to_string(l)) : name, src, spacing, nodes.count, nodes.spacing));
      }
      if (!found)
        r.fail("label", all ? path + " holds no label > 0" : "label " + std::to_string(label) + " is not in " + path);
    } else if (kind == "stl") {
      const std::string path = resolve(base_dir, r.string("path", std::nullopt));
      const double scale = r.number("scale", 1.0, 1e-300, kBig, "metres per unit of the file's coordinates, e.g. 1e-3 for mm");
      shapes::ShapeSource src;
      try {
        src = shapes::mesh_source(path, scale);
      } catch (const InputError& e) {
        r.fail("path", e.what());
      }
      const Vec3 size = src.hi - src.lo;
      const double spacing = spacing_for(r, std::min({size.x, size.y, size.z}));
      const NodeTarget nodes = node_count(r);
      r.finish();
      push(shapes::make_level_set_shape(name, src, spacing, nodes.count, nodes.spacing));
    } else {  // file
      const std::string path = resolve(base_dir, r.string("path", std::nullopt));
      r.finish();
      std::vector<shapes::LevelSetShape> lib;
      try {
        lib = shapes::read_template_library(path);
      } catch (const InputError& e) {
        r.fail("path", e.what());
      }
      if (lib.empty()) r.fail("path", path + " holds no templates");
      for (auto& s : lib) {
        const std::string stored = s.name;
        s.name = lib.size() > 1 ? member(stored) : name;
        push(std::move(s));
      }
    }
    // Register the members (named name#key), then the group (or the single template) under `name`.
    for (std::uint32_t k : group)
      if (templates[k].name != name) add(templates[k].name, k, r);
    if (names_.count(name)) r.fail("name", "template \"" + name + "\" is defined twice");
    names_[name] = group;
    listed_ += (listed_.empty() ? "\"" : ", \"") + name + "\"";
  }
}

}  // namespace grainlab::app
