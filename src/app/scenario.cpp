#include "app/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "contact/registry.hpp"
#include "app/clump_table.hpp"
#include "app/templates.hpp"
#include "app/triaxial_table.hpp"
#include "io/toml_reader.hpp"
#include "scenarios/generate.hpp"
#include "scenarios/planar.hpp"
#include "scenarios/rough_wall.hpp"
#include "scenarios/spatial_order.hpp"
#include "shapes/clump.hpp"
#include "shapes/level_set.hpp"
#include "shapes/polygon.hpp"
#include "sim/step.hpp"

namespace grainlab::app {

using io::TableReader;

namespace {

constexpr double kBig = 1e300;

// --set a.b.c=value: the value is parsed as TOML ("0.5", "[0,0,-1]", "\"hertz\"", or a bare
// word taken as a string). In an array of tables a segment picks an entry by index (digits) or
// by its name key: material.0 or material.glass. A missing table on the way is created; it and
// the value carry the assignment (io::override_*), so that errors about them name this --set.
void apply_override(toml::table& root, const std::string& assignment) {
  const auto fail = [&](const std::string& why) { throw InputError("--set " + assignment + ": " + why); };
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected key.path=value, e.g. --set simulation.duration=0.01");
  const std::string path = assignment.substr(0, eq);
  toml::table parsed = io::override_value(assignment, assignment.substr(eq + 1));
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (path.back() == '.' || std::count(parts.begin(), parts.end(), "")) fail("empty segment in the key path");
  toml::node* cur = &root;
  std::string at;  // the path walked so far
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (auto* t = cur->as_table()) {
      if (!t->contains(p)) t->insert(p, io::override_table(assignment));
      cur = t->get(p);
    } else if (auto* a = cur->as_array()) {
      const std::string size = " (size " + std::to_string(a->size()) + ")";
      if (std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        std::size_t k = a->size();
        try { k = std::stoul(p); } catch (const std::out_of_range&) {}  // k stays out of range
        if (k >= a->size()) fail("'" + p + "' is not an index of the array '" + at + "'" + size);
        cur = a->get(k);
      } else {
        std::string names;
        cur = nullptr;
        for (auto& e : *a) {
          const auto* n = e.is_table() ? e.as_table()->get_as<std::string>("name") : nullptr;
          if (!n) continue;
          if (!cur && n->get() == p) cur = &e;
          names += (names.empty() ? "\"" : ", \"") + n->get() + "\"";
        }
        if (!cur)
          fail("no [[" + at + "]] has name = \"" + p + "\"; " +
               (names.empty() ? "no entry has a name: give an index" + size : "names: " + names));
      }
    } else {
      fail("'" + at + "' is not a table");
    }
    at += (at.empty() ? "" : ".") + p;
  }
  auto* t = cur->as_table();
  if (!t)
    fail("'" + at + "' is not a table" +
         (!cur->is_array() ? std::string()
          : cur->as_array()->is_array_of_tables()
              ? "; name an entry and its key, e.g. " + at + ".0." + parts.back()
              : "; set the whole array, e.g. --set " + at + "=[...]"));
  t->insert_or_assign(parts.back(), std::move(*parsed.get("v")));  // moved: a copy would drop the source
}

std::uint8_t parse_fixed(TableReader& r) {
  // fixed = true | false | ["x", "y", "z", "rx", "ry", "rz"]
  if (!r.has("fixed")) { r.known({"fixed"}); return 0; }
  if (r.boolean_or_array("fixed")) return r.boolean("fixed", false) ? kFixAll : 0;
  std::uint8_t m = 0;
  for (const std::string& s : r.strings("fixed")) {
    static const std::map<std::string, std::uint8_t> names{{"x", kFixX}, {"y", kFixY}, {"z", kFixZ}, {"rx", kFixRx},
                                                           {"ry", kFixRy}, {"rz", kFixRz}};
    auto it = names.find(s);
    if (it == names.end()) r.fail("fixed", "unknown degree of freedom \"" + s + "\"; accepted: x, y, z, rx, ry, rz");
    m |= it->second;
  }
  return m;
}

// The geometry of a [[wall]] of type "mesh" (docs/scenario.md): an STL file or a generated
// cylinder or box, in world coordinates at t = 0; a mesh that must be closed and is not is
// an error naming the facet.
WallMesh read_mesh_wall(TableReader& r, const std::string& base_dir) {
  WallMesh m;
  const Vec3 translate = r.vec3("translate", Vec3{});
  if (r.has("file") == r.has("shape"))
    r.fail(r.has("file") ? "shape" : "file", "give file (an STL mesh) or shape (\"cylinder\", \"box\"), one of them");
  if (r.has("file")) {
    std::string file = r.string("file", std::nullopt);
    if (std::filesystem::path(file).is_relative()) file = (std::filesystem::path(base_dir) / file).string();
    const double scale = r.number("scale", 1.0, 1e-300, 1e300, "length factor applied to the file's coordinates");
    try {
      m.mesh = shapes::read_stl(file, scale);
    } catch (const InputError& e) {
      r.fail("file", e.what());
    }
    r.known({"radius", "length", "segments", "caps", "min", "max"});
    for (const char* k : {"radius", "length", "segments", "caps", "min", "max"})
      if (r.has(k)) r.fail(k, "only for a generated mesh (shape = ...)");
  } else {
    r.known({"scale"});
    const std::string shape = r.choice("shape", std::nullopt, {"cylinder", "box"});
    if (shape == "cylinder") {
      const double radius = r.number("radius", std::nullopt, 1e-300, 1e300, "[m], > 0");
      const double length = r.number("length", std::nullopt, 1e-300, 1e300, "[m], > 0");
      const auto seg = r.numbers("segments", 2);
      if (!(seg[0] >= 3 && seg[1] >= 1 && seg[0] == std::floor(seg[0]) && seg[1] == std::floor(seg[1])))
        r.fail("segments", fmt::format("[around, along]: integers, around >= 3, along >= 1; got [{}, {}]", seg[0], seg[1]));
      m.mesh = shapes::make_cylinder_mesh(radius, length, int(seg[0]), int(seg[1]), r.boolean("caps", true), true);
      r.known({"min", "max"});
    } else {
      const Vec3 lo = r.vec3("min", std::nullopt), hi = r.vec3("max", std::nullopt);
      for (int k = 0; k < 3; ++k)
        if (!(hi[k] > lo[k]))
          r.fail("max", fmt::format("must exceed min on every axis; got {} <= {} along {}", hi[k], lo[k], "xyz"[k]));
      m.mesh = shapes::make_box_mesh(lo, hi, true);
      r.known({"radius", "length", "segments", "caps"});
    }
    m.mesh.name = r.where();
  }
  for (Vec3& v : m.mesh.vertices) v += translate;
  if (r.boolean("closed", false))
    if (const auto problem = shapes::closed_mesh_problem(m.mesh)) r.fail("closed", *problem);
  return m;
}

std::string ordinal_path(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

}  // namespace

const char* default_scenario_text() {
  return R"(# Built-in default (the main job): a drained triaxial compression test of ~4,000 spheres
# (r 0.4-0.6 mm, linear springs, friction 0.5) with a bonded-sphere membrane. The specimen is
# compacted densely in a rigid mould (frictionless while compacting), the membrane (~6,000
# spheres of 0.25 mm, bonds 100 N/m) is built around it and the mould removed (method (a)),
# the specimen is consolidated to 100 kPa and sheared at an axial strain rate of 5 /s
# (inertial number ~7e-4) to 15 % axial strain. history.csv has the triaxial columns;
# triaxial.png plots the stress ratio and volumetric strain.
[simulation]
dt = 5e-6                 # [s]
steps = 200000            # upper bound; the run ends when the test is done
gravity = [0, 0, 0]
local_damping = 0.3
seed = 1

[output]
history_every = 200
frame_every = 5000
checkpoint_every = 20000

[contact]
normal = "linear"
tangential = "linear"
damping = "none"

[[material]]
name = "grain"
density = 2650            # [kg/m^3]
normal_stiffness = 1e4    # [N/m]
friction = 0.5

[[material]]
name = "membrane"
density = 5000            # [kg/m^3]
normal_stiffness = 1e4    # [N/m]
friction = 0.0

[[material_pair]]
materials = ["grain", "membrane"]
friction = 0.0

[[wall]]
name = "bottom"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
material = "grain"

[[wall]]
name = "top"
type = "plane"
point = [0, 0, 0.056]
normal = [0, 0, -1]
material = "grain"

[[wall]]
name = "mould"
type = "cylinder"
point = [0, 0, -0.001]
radius = 0.0065
length = 0.058
material = "grain"

[[generate]]
count = 4000
material = "grain"
radius_range = [4e-4, 6e-4]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.0065
height = 0.056

[triaxial]
cell_pressure = 1e5          # [Pa]
axial_strain_rate = 5.0      # [1/s]
target_axial_strain = 0.15
max_platen_speed = 0.5       # [m/s]
compaction_friction = 0.0    # dense specimen

[triaxial.membrane]
spheres = 6000
sphere_radius = 2.5e-4       # [m]
density = 5000               # [kg/m^3]
material = "membrane"
bond_normal_stiffness = 100  # [N/m]
)";
}

namespace {

// Reads a scenario table by table into a Scenario: each table's reader is one method, the
// names and sizes the later tables refer to (materials, templates, clumps, the extent of
// everything placed) are members.
class ScenarioReader {
 public:
  ScenarioReader(Scenario& scenario, toml::table& root_table, TableReader& top_table, const std::string& file,
                 const std::string& dir, const Checkpoint* checkpoint)
      : sc(scenario), w(scenario.world), root(root_table), top(top_table), name(file), base_dir(dir), restart(checkpoint),
        build_particles(checkpoint == nullptr), ps(scenario.world.particles) {}

  void read_all() {
    simulation();
    contact();
    materials();
    material_pairs();
    walls();
    triaxial();
    biaxial();
    shear_cell();
    plane_shear();
    settle();
    breakage();
    templates();
    clumps();
    particles();
    generate();
    load();
    finish();
  }

 private:
  Scenario& sc;
  World& w;
  toml::table& root;
  TableReader& top;
  const std::string& name;      // the scenario file (for messages)
  const std::string& base_dir;  // relative paths in the file start here
  const Checkpoint* restart;
  const bool build_particles;
  ParticleStore& ps;
  // [simulation]
  std::optional<double> dt, duration, skin, dt_fraction;
  std::optional<double> node_area;  // contact.levelset_node_area
  std::optional<std::int64_t> steps;
  std::optional<Vec3> domain_min, domain_max;
  std::vector<const contact::SlotChoice*> chosen;  // [contact]: what each slot needs from the materials
  std::map<std::string, std::uint32_t> material_index;
  std::string material_names;
  Vec3 lo{kBig, kBig, kBig}, hi{-kBig, -kBig, -kBig};  // extent of everything placed [m]
  TemplateCatalog catalog;
  std::map<std::string, std::uint32_t> clump_index;
  std::string clump_names;
  std::vector<scenarios::GenerateDef> generates;

  void extend(const Vec3& x, double r) {
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], x[k] - r); hi[k] = std::max(hi[k], x[k] + r); }
  }
  std::uint32_t material_of(TableReader& r, const char* key = "material") const {
    const std::string s = r.string(key, std::nullopt);
    auto it = material_index.find(s);
    if (it == material_index.end()) r.fail(key, "unknown material \"" + s + "\"; defined: " + material_names);
    return it->second;
  }
  // One template named by key `key` of r (a group name is refused: it means several).
  std::uint32_t single_template(const TableReader& r, const std::string& key, const std::string& tn) const {
    const auto& ks = catalog.find(r, key, tn);
    if (ks.size() != 1)
      r.fail(key, "\"" + tn + "\" is a group of " + std::to_string(ks.size()) + " templates; name one member, e.g. \"" +
                      w.templates[ks.front()].name + "\"");
    return ks.front();
  }
  std::uint32_t clump_of(TableReader& r, const std::string& key, const std::string& cn) const {
    auto it = clump_index.find(cn);
    if (it == clump_index.end())
      r.fail(key, "unknown clump \"" + cn + "\"; defined: " + (clump_names.empty() ? "none (add a [[clump]] table)" : clump_names));
    return it->second;
  }


  // [simulation]
  void simulation() {
    {
      const toml::table* t = top.table("simulation");
      if (!t) top.fail("simulation", "missing [simulation] table (needs duration or steps)");
      TableReader r(*t, "simulation", name);
      dt = r.optional_number("dt", 1e-300, 1e3);
      duration = r.optional_number("duration", 0.0, 1e12);
      if (r.has("steps")) steps = r.integer("steps", std::nullopt, 0, std::int64_t(1) << 50);
      r.known({"steps"});
      if (duration && steps) r.fail("steps", "give either duration [s] or steps, not both");
      if (!duration && !steps) r.fail("duration", "missing; give duration [s] or steps");
      w.integration.gravity = r.vec3("gravity", Vec3{0, 0, -9.81});
      sc.seed = std::uint64_t(r.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
      skin = r.optional_number("skin", 0.0, kBig);
      dt_fraction = r.optional_number("dt_fraction", 1e-6, 1.0);
      w.integration.local_damping = r.number("local_damping", 0.0, 0.0, 0.99, "Cundall's alpha, 0 to 0.99");
      w.integration.viscous_damping = r.number("viscous_damping", 0.0, 0.0, kBig, "rate c [1/s]");
      w.max_overlap_ratio = r.number("max_overlap_ratio", 0.5, 1e-6, 10.0);
      w.remove_lost = r.choice("lost", "error", {"error", "remove"}) == "remove";
      w.sort_every = std::uint64_t(r.integer("sort_every", 20000, 0, std::int64_t(1) << 50));
      w.pair_options.kernel = r.choice("pair_kernel", "simd", {"simd", "scalar"}) == "simd" ? contact::PairKernel::Simd
                                                                                          : contact::PairKernel::Scalar;
      w.pair_options.node_skin = r.number("node_skin", contact::PairOptions{}.node_skin, 0.0, 100.0, "grid spacings");
      if (r.has("domain_min") != r.has("domain_max")) r.fail("domain_min", "give both domain_min and domain_max");
      if (r.has("domain_min")) { domain_min = r.vec3("domain_min", std::nullopt); domain_max = r.vec3("domain_max", std::nullopt); }
      r.known({"domain_min", "domain_max"});
      // periodic = ["x", "y"]: the domain box repeats along these axes.
      if (r.has("periodic")) {
        for (const std::string& a : r.strings("periodic")) {
          if (a != "x" && a != "y" && a != "z") r.fail("periodic", "unknown axis \"" + a + "\"; accepted: \"x\", \"y\", \"z\"");
          w.periodic.axis[a[0] - 'x'] = true;
        }
        if (!domain_min)
          r.fail("periodic", "needs domain_min and domain_max: along a periodic axis they are the period's box [m]");
        for (int k = 0; k < 3; ++k)
          if (w.periodic.axis[k] && !((*domain_max)[k] > (*domain_min)[k]))
            r.fail("domain_max", fmt::format("must exceed domain_min along the periodic axes; got {} <= {} along {}",
                                             (*domain_max)[k], (*domain_min)[k], "xyz"[k]));
        w.periodic.lo = *domain_min;
        w.periodic.hi = *domain_max;
      }
      r.known({"periodic"});
      w.dimension = int(r.integer("dimension", 3, 2, 3));
      if (w.dimension == 2) {
        w.thickness = r.number("thickness", 1.0, 1e-300, kBig, "[m] of the discs (mass and inertia per this thickness), > 0");
        if (w.integration.gravity.z != 0) r.fail("gravity", "must lie in the x-y plane in a 2D run (z component 0)");
        if (w.periodic.axis[2]) r.fail("periodic", "a 2D run has no z axis to repeat");
      } else if (r.has("thickness")) {
        r.fail("thickness", "only for 2D runs (simulation.dimension = 2)");
      }
      r.known({"thickness"});
      r.finish();
    }
  }

  // [contact]: one choice per slot, names and rules from contact/registry.cpp.
  void contact() {
    {
      const toml::table* t = top.table("contact");
      static const toml::table empty;
      TableReader rc(t ? *t : empty, "contact", name);
      for (const contact::Slot& s : contact::registry()) {
        const std::string c = rc.choice(s.key, contact::default_choice(s, w.law), contact::choice_names(s));
        const contact::SlotChoice& choice = contact::find_choice(s, c);
        choice.apply(w.law);
        chosen.push_back(&choice);
      }
      if (auto bad = contact::incompatibility(w.law)) rc.fail(bad->first, bad->second);
      // The keys that go with a choice; given without it, they are an error (they would do nothing).
      const bool viscoelastic = w.law.damping == contact::DampingModel::Viscoelastic;
      for (const char* key : {"viscous_damping", "spring_damping"}) {
        const std::optional<double> v = rc.optional_number(key, 0.0, kBig);
        if (v && !viscoelastic)
          rc.fail(key, "goes with damping = \"viscoelastic\"; remove it or set contact.damping = \"viscoelastic\"");
        if (v) (std::string(key) == "viscous_damping" ? w.law.viscoelastic.viscous : w.law.viscoelastic.spring) = *v;
      }
      if (rc.has("rolling_limit")) {
        if (!std::holds_alternative<contact::rolling::Sds>(w.law.rolling))
          rc.fail("rolling_limit", "goes with rolling = \"sds\"; remove it or set contact.rolling = \"sds\"");
        w.law.rolling_limit = rc.choice("rolling_limit", "friction", {"friction", "contact_size"}) == "friction"
                                  ? contact::RollingLimit::Friction
                                  : contact::RollingLimit::ContactSize;
      }
      node_area = rc.optional_number("levelset_node_area", 1e-300, kBig);
      if (node_area && w.law.levelset.law != contact::LevelSetLaw::NodeVolume)
        rc.fail("levelset_node_area", "is the reference node area of levelset = \"node_volume\"; remove it or set levelset");
      if (w.dimension == 2) {  // laws whose equations are those of spheres
        if (std::holds_alternative<contact::normal::Hertz>(w.law.normal))
          rc.fail("normal", "Hertz is the law of two spheres; a 2D run of discs takes normal = \"linear\" (normal_stiffness, "
                            "or normal_stiffness_per_radius for k = k0 r)");
        if (std::holds_alternative<contact::tangential::Mindlin>(w.law.tangential))
          rc.fail("tangential", "Mindlin follows the Hertz contact of spheres; a 2D run takes tangential = \"linear\" or \"none\"");
        if (!std::holds_alternative<contact::twisting::None>(w.law.twisting))
          rc.fail("twisting", "discs in a plane cannot twist about an in-plane normal; use twisting = \"none\" in 2D");
      }
      rc.finish();
    }
  }

  // [[material]]
  void materials() {
    {
      const toml::array* a = top.array("material");
      if (!a || a->empty()) top.fail("material", "missing; define at least one [[material]] (name, density, ...)");
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("material", "must be an array of tables: write [[material]]");
        TableReader r(*t, ordinal_path("material", i), name);
        Material m;
        m.name = r.string("name", std::nullopt);
        if (material_index.count(m.name)) r.fail("name", "material \"" + m.name + "\" is defined twice");
        m.density = r.number("density", std::nullopt, 1e-12, kBig, "[kg/m^3], > 0");
        m.youngs_modulus = r.number("youngs_modulus", 0.0, 0.0, kBig, "[Pa]");
        m.poisson_ratio = r.number("poisson_ratio", 0.25, -0.99, 0.4999, "[-]");
        m.normal_stiffness = r.number("normal_stiffness", 0.0, 0.0, kBig, "[N/m]");
        m.tangential_stiffness = r.number("tangential_stiffness", 0.0, 0.0, kBig, "[N/m]");
        m.normal_stiffness_per_radius = r.number("normal_stiffness_per_radius", 0.0, 0.0, kBig, "k0 [N/m^2]");
        m.tangential_stiffness_per_radius = r.number("tangential_stiffness_per_radius", 0.0, 0.0, kBig, "[N/m^2]");
        if (m.normal_stiffness > 0 && m.normal_stiffness_per_radius > 0)
          r.fail("normal_stiffness_per_radius", "give normal_stiffness (a constant) or normal_stiffness_per_radius (k = k0 r), not both");
        if (m.tangential_stiffness > 0 && m.normal_stiffness_per_radius > 0)
          r.fail("tangential_stiffness", "with normal_stiffness_per_radius give tangential_stiffness_per_radius instead");
        if (m.tangential_stiffness_per_radius > 0 && m.normal_stiffness_per_radius == 0)
          r.fail("tangential_stiffness_per_radius", "needs normal_stiffness_per_radius");
        m.restitution = r.number("restitution", 0.5, 1e-4, 1.0, "(0, 1]");
        m.friction = r.number("friction", 0.5, 0.0, kBig, "[-], >= 0");
        m.rolling_friction = r.number("rolling_friction", 0.0, 0.0, kBig, "[-], >= 0");
        m.twisting_friction = r.number("twisting_friction", 0.0, 0.0, kBig, "[-], >= 0");
        m.surface_energy = r.number("surface_energy", 0.0, 0.0, kBig, "[J/m^2]");
        m.pull_off_force = r.number("pull_off_force", 0.0, 0.0, kBig, "[N]");
        for (std::size_t k = 0; k < chosen.size(); ++k) {
          const contact::SlotChoice& c = *chosen[k];
          if (!c.needs || m.*c.needs > 0) continue;
          if (c.needs == &Material::normal_stiffness && m.normal_stiffness_per_radius > 0) continue;  // k = k0 r
          if (c.needs == &Material::normal_stiffness && m.tangential_stiffness > 0 &&
              std::string(contact::registry()[k].key) == "tangential")
            continue;  // the linear tangential spring may be given directly
          r.fail(c.needs_key, std::string("missing; contact.") + contact::registry()[k].key + " = \"" + c.name +
                                  "\" (" + c.summary + ") needs " + c.needs_key + " > 0");
        }
        r.finish();
        material_index[m.name] = std::uint32_t(w.materials.size());
        material_names += (material_names.empty() ? "\"" : ", \"") + m.name + "\"";
        w.materials.push_back(m);
      }
    }
    // A pair of a constant-stiffness material and a size-proportional one has no mixed stiffness.
    for (const Material& m : w.materials)
      if ((m.normal_stiffness_per_radius > 0) != (w.materials.front().normal_stiffness_per_radius > 0) &&
          std::holds_alternative<contact::normal::Linear>(w.law.normal))
        top.fail("material", "materials \"" + w.materials.front().name + "\" and \"" + m.name +
                                 "\" mix a constant normal_stiffness with normal_stiffness_per_radius; give every "
                                 "material the same kind");
  }

  // [[material_pair]]
  void material_pairs() {
    if (const toml::array* a = top.array("material_pair")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("material_pair", "must be an array of tables: write [[material_pair]]");
        TableReader r(*t, ordinal_path("material_pair", i), name);
        const auto names = r.strings("materials");
        if (names.size() != 2) r.fail("materials", "give two material names, e.g. materials = [\"sand\", \"steel\"]");
        MaterialPairOverride o;
        std::uint32_t idx[2];
        for (int k = 0; k < 2; ++k) {
          auto it = material_index.find(names[k]);
          if (it == material_index.end()) r.fail("materials", "unknown material \"" + names[k] + "\"; defined: " + material_names);
          idx[k] = it->second;
        }
        o.a = idx[0]; o.b = idx[1];
        o.restitution = r.optional_number("restitution", 1e-4, 1.0);
        o.friction = r.optional_number("friction", 0.0, kBig);
        o.rolling_friction = r.optional_number("rolling_friction", 0.0, kBig);
        o.twisting_friction = r.optional_number("twisting_friction", 0.0, kBig);
        o.pull_off_force = r.optional_number("pull_off_force", 0.0, kBig);
        o.surface_energy = r.optional_number("surface_energy", 0.0, kBig);
        o.normal_stiffness = r.optional_number("normal_stiffness", 1e-300, kBig);
        o.tangential_stiffness = r.optional_number("tangential_stiffness", 1e-300, kBig);
        o.normal_stiffness_per_radius = r.optional_number("normal_stiffness_per_radius", 1e-300, kBig);
        o.tangential_stiffness_per_radius = r.optional_number("tangential_stiffness_per_radius", 1e-300, kBig);
        r.finish();
        w.material_pairs.push_back(o);
      }
    }
    // A rolling law with no rolling friction anywhere never resists: say so instead of
    // running a silent no-op.
    const bool epsd = std::holds_alternative<contact::rolling::Epsd>(w.law.rolling);
    if (epsd || (std::holds_alternative<contact::rolling::Sds>(w.law.rolling) &&
                 w.law.rolling_limit == contact::RollingLimit::Friction)) {
      bool any = false;
      for (const Material& m : w.materials) any = any || m.rolling_friction > 0;
      for (const MaterialPairOverride& o : w.material_pairs) any = any || o.rolling_friction.value_or(0.0) > 0;
      const std::string law = epsd ? "rolling = \"epsd\"" : "rolling = \"sds\" with rolling_limit = \"friction\"";
      if (!any)
        top.fail("contact", law + " needs rolling_friction > 0 in a [[material]] (or a [[material_pair]]); "
                                  "with none the rolling spring never resists: give rolling_friction, or rolling = \"none\"" +
                                  (epsd ? "" : ", or rolling_limit = \"contact_size\""));
    }
  }

  // [[wall]]
  void walls() {
    if (const toml::array* a = top.array("wall")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("wall", "must be an array of tables: write [[wall]]");
        TableReader r(*t, ordinal_path("wall", i), name);
        Wall wall;
        wall.name = r.string("name", "wall" + std::to_string(i));
        for (const Wall& o : w.walls)
          if (o.name == wall.name) r.fail("name", "wall name \"" + wall.name + "\" is used twice");
        const std::string type = r.choice("type", std::nullopt, {"plane", "cylinder", "mesh"});
        wall.material = material_of(r);
        wall.point = r.vec3("point", Vec3{});
        wall.velocity = r.vec3("velocity", Vec3{});
        wall.angular_velocity = r.vec3("angular_velocity", Vec3{});
        if (type == "mesh") {
          wall.kind = WallKind::Mesh;
          WallMesh m = read_mesh_wall(r, base_dir);
          wall.merge_cos = std::cos(r.number("merge_angle", 20.0, 1e-3, 89.0, "[deg], the largest angle between the "
                                             "normals of two touching places of one particle that still count as one") *
                                    M_PI / 180.0);
          add_mesh(wall, std::move(m.mesh));
        } else if (type == "plane") {
          wall.kind = WallKind::Plane;
          const Vec3 n = r.vec3("normal", std::nullopt);
          if (!(norm(n) > 0)) r.fail("normal", "must not be zero");
          wall.normal = normalized(n);
        } else if (type == "cylinder") {
          wall.kind = WallKind::Cylinder;
          const Vec3 ax = r.vec3("axis", Vec3{0, 0, 1});
          if (!(norm(ax) > 0)) r.fail("axis", "must not be zero");
          wall.normal = normalized(ax);
          wall.radius = r.number("radius", std::nullopt, 1e-300, kBig, "[m], > 0");
          wall.length = r.number("length", std::nullopt, 1e-300, kBig, "[m], > 0");
          wall.inside = r.boolean("inside", true);
          extend(wall.point, wall.radius);
          extend(wall.point + wall.length * wall.normal, wall.radius);
        }
        r.finish();
        if (w.dimension == 2) {  // lines and circles of the plane
          if (wall.kind == WallKind::Mesh) r.fail("type", "mesh walls are 3D; a 2D run takes planes (lines) and cylinders about z (circles)");
          if (wall.kind == WallKind::Plane && std::fabs(wall.normal.z) > 1e-12)
            r.fail("normal", "must lie in the x-y plane in a 2D run (z component 0)");
          if (wall.kind == WallKind::Cylinder && std::fabs(std::fabs(wall.normal.z) - 1) > 1e-12)
            r.fail("axis", "a cylinder in a 2D run is a circle: its axis must be z");
          if (wall.velocity.z != 0 || wall.angular_velocity.x != 0 || wall.angular_velocity.y != 0)
            r.fail("velocity", "a wall in a 2D run moves in the x-y plane and turns about z");
        }
        for (int k = 0; k < 3; ++k)
          if (w.periodic.axis[k] && wall.kind == WallKind::Plane && std::fabs(wall.normal[k]) > 1e-9)
            r.fail("normal", std::string("a plane wall must lie along the periodic axis ") + "xyz"[k] +
                                 " (its normal must have no " + "xyz"[k] + " component): the cell repeats across it");
        w.walls.push_back(wall);
      }
    }
  }

  // A mesh wall's geometry (world coordinates at t = 0) into World::meshes, in the wall's frame:
  // origin at `point` (the centre of rotation), axes the world's at t = 0.
  void add_mesh(Wall& wall, shapes::TriangleMesh mesh) {
    wall.mesh = std::uint32_t(w.meshes.size());
    WallMesh m;
    m.mesh = std::move(mesh);
    for (Vec3& v : m.mesh.vertices) {
      extend(v, 0);
      v -= wall.point;
      m.reach = std::max(m.reach, norm(v));
    }
    shapes::finalize(m.mesh);
    m.index = shapes::build_mesh_index(m.mesh);
    w.meshes.push_back(std::move(m));
  }

  // A shear's rate, as one of two keys: a rate (rate_key, in `unit`, up to rate_max) or the
  // dimensionless number (number_key, in (0, 1]) it is derived from when shearing begins; the
  // one not given is 0.
  static void rate_or_number(TableReader& r, const char* rate_key, const char* unit, double rate_max, const char* number_key,
                             const char* number_meaning, double& rate, double& number) {
    if (r.has(rate_key) == r.has(number_key))
      r.fail(rate_key, fmt::format("give {} [{}] or {} ({}), one of them", rate_key, unit, number_key, number_meaning));
    rate = r.has(rate_key) ? r.number(rate_key, std::nullopt, 1e-300, rate_max, fmt::format("[{}], > 0", unit).c_str()) : 0.0;
    number = r.has(number_key) ? r.number(number_key, std::nullopt, 1e-300, 1.0, "(0, 1]") : 0.0;
  }

  // The keys of a normal-load servo (the shear cell's lower piston, the plane shear's top wall):
  // the window that ends compression and the servo's gain and largest speed (key speed_key).
  static void normal_load_servo(TableReader& r, const char* speed_key, double& tolerance, std::uint64_t& settle_steps,
                                protocols::Servo& servo) {
    tolerance = r.number("tolerance", 0.02, 1e-6, 0.5, "[-]: |sigma / normal_stress - 1| that counts as reached");
    settle_steps = std::uint64_t(r.integer("settle_steps", 2000, 1, std::int64_t(1) << 40));
    servo.gain = r.number("servo_gain", 0.05, 1e-6, 1.0, "share of (force error / the contacts' stiffness) moved per step");
    servo.max_speed = r.number(speed_key, 0.01, 1e-300, 1e6, "[m/s], > 0");
  }

  // [shear_cell] (after walls and materials): builds the cell's three walls after the file's
  // own (protocols/shear_cell.hpp).
  void shear_cell() {
    const toml::table* t = top.table("shear_cell");
    if (!t) return;
    if (w.dimension != 3) top.fail("shear_cell", "the shear cell is 3D (simulation.dimension = 3)");
    if (sc.triaxial || sc.biaxial) top.fail("shear_cell", "a run is one lab test: [triaxial], [biaxial] or [shear_cell], not two");
    TableReader r(*t, "shear_cell", name);
    protocols::ShearCellDef d;
    d.radius = r.number("radius", std::nullopt, 1e-300, kBig, "[m], > 0: the cylinder's");
    const double gap = r.number("gap", std::nullopt, 1e-300, kBig, "[m], > 0: between the pistons' rims and the cylinder");
    if (!(gap < d.radius)) r.fail("gap", fmt::format("must be smaller than radius ({} m)", d.radius));
    d.piston_radius = d.radius - gap;
    const int vanes = int(r.integer("vanes", 6, 2, 64));
    d.vane_height = r.number("vane_height", std::nullopt, 1e-300, kBig, "[m], > 0");
    const double thickness = r.number("vane_thickness", std::nullopt, 1e-300, kBig, "[m], > 0");
    const double rod = r.number("piston_length", 2 * d.radius, 1e-300, kBig, "[m], > 0: each piston's rod below (above) its face");
    const int around = int(r.integer("around", 120, 3, 100000));
    d.lower_face = r.number("lower_face", 0.0, -kBig, kBig, "[m]: z of the lower piston's face");
    d.upper_face = r.number("upper_face", std::nullopt, -kBig, kBig, "[m]: z of the upper piston's face");
    if (!(d.upper_face - d.lower_face > 2 * d.vane_height))
      r.fail("upper_face", fmt::format("must lie more than two vane heights ({} m) above lower_face ({} m)", 2 * d.vane_height,
                                       d.lower_face));
    const std::uint32_t material = material_of(r);
    d.normal_stress = r.number("normal_stress", std::nullopt, 1e-300, 1e12, "[Pa], > 0: on the lower piston");
    rate_or_number(r, "angular_velocity", "rad/s", 1e12, "quasi_static_number", "omega sqrt(rho x50^2 / sigma)", d.angular_velocity,
                   d.quasi_static_number);
    d.target_angle = r.number("target_angle", std::nullopt, 1e-300, 1e6, "[deg], > 0: the shear angle that ends the test");
    d.frame_every_angle = r.number("frame_every_angle", 1.0, 0.0, 1e6, "[deg], >= 0 (0: frames by [output] frame_every only)");
    d.relax_damping = r.number("relax_damping", 0.0, 0.0, 1e12, "[1/s], >= 0 (0: no relaxation stage)");
    d.relax_overlap = r.number("relax_overlap", 0.01, 1e-12, 1.0, "[-]: largest overlap / smaller radius that ends the relaxation");
    d.scenario_damping = w.integration.viscous_damping;
    normal_load_servo(r, "max_piston_speed", d.tolerance, d.settle_steps, d.servo);
    r.finish();
    for (const char* n : {"cylinder", "lower_piston", "upper_piston"})
      for (const Wall& o : w.walls)
        if (o.name == n) r.fail("radius", fmt::format("builds a wall \"{}\" and the file has one: rename wall \"{}\"", n, n));
    shapes::TriangleMesh piston;
    try {
      piston = shapes::make_vane_piston_mesh(d.piston_radius, rod, vanes, d.vane_height, thickness, around);
    } catch (const InputError& e) {
      r.fail("vane_thickness", e.what());
    }
    d.star_area = shapes::vane_star_area(d.piston_radius, vanes, thickness);
    Wall cyl;
    cyl.name = "cylinder";
    cyl.kind = WallKind::Cylinder;
    cyl.material = material;
    cyl.point = {0, 0, d.lower_face - rod};
    cyl.normal = {0, 0, 1};
    cyl.radius = d.radius;
    cyl.length = d.upper_face - d.lower_face + 2 * rod;
    extend(cyl.point, cyl.radius);
    extend(cyl.point + cyl.length * cyl.normal, cyl.radius);
    d.cylinder = std::uint32_t(w.walls.size());
    w.walls.push_back(cyl);
    for (bool up : {false, true}) {
      Wall p;
      p.name = up ? "upper_piston" : "lower_piston";
      p.kind = WallKind::Mesh;
      p.material = material;
      p.point = {0, 0, up ? d.upper_face : d.lower_face};
      p.normal = {0, 0, up ? -1.0 : 1.0};  // (towards the specimen: plane_load's direction)
      shapes::TriangleMesh m = piston;
      for (Vec3& v : m.vertices) {
        if (up) v = {v.x, -v.y, -v.z};  // (turned half a turn about x: vanes down)
        v += p.point;
      }
      (up ? d.upper : d.lower) = std::uint32_t(w.walls.size());
      add_mesh(p, std::move(m));
      w.walls.push_back(p);
    }
    try {
      (void)protocols::start_shear_cell(w, d);
    } catch (const InputError& e) {
      r.fail("normal_stress", e.what());
    }
    sc.shear_cell = d;
  }

  // [plane_shear] (after [simulation] and materials): the two rough walls' layers, added after
  // the specimen (finish), and the test's definition (protocols/plane_shear.hpp).
  std::optional<scenarios::RoughWallDef> bottom_wall, top_wall;
  void plane_shear() {
    const toml::table* t = top.table("plane_shear");
    if (!t) return;
    if (w.dimension != 3) top.fail("plane_shear", "the plane shear test is 3D (simulation.dimension = 3)");
    if (sc.triaxial || sc.biaxial || sc.shear_cell)
      top.fail("plane_shear", "a run is one lab test: [triaxial], [biaxial], [shear_cell] or [plane_shear], not two");
    TableReader r(*t, "plane_shear", name);
    if (!w.periodic.axis[0] || !w.periodic.axis[1] || w.periodic.axis[2])
      r.fail("normal_stress", "the plane shear runs in a box periodic along x and y: set simulation.periodic = [\"x\", \"y\"] "
                              "and domain_min / domain_max");
    protocols::PlaneShearDef d;
    d.normal_stress = r.number("normal_stress", std::nullopt, 1e-300, 1e12, "[Pa], > 0: on the top wall");
    rate_or_number(r, "wall_speed", "m/s", 1e6, "inertial_number", "gamma' x50 sqrt(rho / sigma)", d.wall_speed, d.inertial_number);
    d.target_strain = r.number("target_strain", std::nullopt, 1e-300, 1e6, "[-], > 0: the shear strain that ends the test");
    d.steady_strain = r.number("steady_strain", 0.5 * d.target_strain, 0.0, 1e6, "[-], >= 0: mu_macro is averaged from it on");
    if (!(d.steady_strain < d.target_strain))
      r.fail("steady_strain", fmt::format("must be below target_strain ({})", d.target_strain));
    normal_load_servo(r, "max_wall_speed", d.tolerance, d.settle_steps, d.servo);
    scenarios::RoughWallDef b;
    b.lo = w.periodic.lo;
    b.hi = w.periodic.hi;
    b.radius = r.number("wall_radius", std::nullopt, 1e-300, kBig, "[m], > 0: the walls' beads'");
    b.spacing = r.number("wall_spacing", 2.5 * b.radius, 1e-300, kBig, "[m], > 0: between neighbouring beads of a wall");
    b.roughness = r.number("roughness", 0.5, 0.0, 10.0, "[-], >= 0: the beads' z scatter / wall_radius");
    b.material = material_of(r);
    b.density = w.materials[b.material].density;
    b.seed = std::uint64_t(r.integer("seed", std::int64_t(sc.seed), 0, std::numeric_limits<std::int64_t>::max()));
    b.z = r.number("bottom", std::nullopt, -kBig, kBig, "[m]: z of the bottom wall's layer");
    scenarios::RoughWallDef u = b;
    u.z = r.number("top", std::nullopt, -kBig, kBig, "[m]: z of the top wall's layer");
    u.seed = b.seed + 1;
    if (!(u.z > b.z + 2 * b.radius)) r.fail("top", fmt::format("must lie more than a bead's diameter above bottom ({} m)", b.z));
    r.finish();
    bottom_wall = b;
    top_wall = u;
    sc.plane_shear = d;
  }

  // [triaxial] (after walls and materials, which it names)
  void triaxial() {
    if (w.dimension == 2 && top.has("triaxial")) top.fail("triaxial", "the triaxial test is 3D (simulation.dimension = 3)");
    if (w.dimension == 2 && top.has("template"))
      top.fail("template", "level-set grains are 3D shapes; a 2D run takes discs and [[clump]]s of discs");
    if (const toml::table* t = top.table("triaxial")) {
      TableReader r(*t, "triaxial", name);
      sc.triaxial = read_triaxial_table(r, w);
      try {
        (void)protocols::start_triaxial(w, *sc.triaxial);
      } catch (const InputError& e) {
        r.fail("bottom_platen", e.what());
      }
    }
  }

  // [biaxial] (after walls and materials, which it names): protocols/biaxial.hpp.
  void biaxial() {
    const toml::table* t = top.table("biaxial");
    if (!t) return;
    if (w.dimension != 2) top.fail("biaxial", "the biaxial test is 2D (simulation.dimension = 2); a 3D test is [triaxial]");
    if (sc.triaxial) top.fail("biaxial", "a run is one lab test: [triaxial] or [biaxial], not both");
    TableReader r(*t, "biaxial", name);
    protocols::BiaxialDef d;
    d.left = wall_named(r, w, "left_wall", "left");
    d.right = wall_named(r, w, "right_wall", "right");
    d.bottom = wall_named(r, w, "bottom_platen", "bottom");
    d.top = wall_named(r, w, "top_platen", "top");
    d.confining_pressure = r.number("confining_pressure", std::nullopt, 1e-300, 1e12, "[Pa], > 0");
    d.platen_speed = r.number("platen_speed", 0.05, 0.0, 1e3, "[m/s], >= 0: each platen's speed while shearing");
    d.target_axial_strain = r.number("target_axial_strain", 0.2, 0.0, 0.9, "[-], 0 to 0.9");
    d.frame_every_strain = r.number("frame_every_strain", 0.01, 0.0, 0.9, "[-], 0 to 0.9 (0: frames by [output] frame_every only)");
    d.tolerance = r.number("tolerance", 0.02, 1e-6, 0.5, "[-]: |sigma / confining_pressure - 1| that counts as reached");
    d.settle_steps = std::uint64_t(r.integer("settle_steps", 200, 1, std::int64_t(1) << 40));
    d.servo_factor = r.number("servo_factor", 0.2, 1e-6, 1.0, "share of (force error / wall contact stiffness) moved per step");
    d.max_wall_speed = r.number("max_wall_speed", 0.1, 1e-300, 1e6, "[m/s], > 0");
    d.membrane_radius = r.number("membrane_radius", 0.0, 0.0, 1e3, "[m], >= 0 (0: a sixth of the smallest grain's diameter)");
    d.membrane_material = material_of(r, "membrane_material");
    d.membrane_density = r.number("membrane_density", 1000.0, 1e-12, 1e30, "[kg/m^3], > 0");
    d.bond_kn = r.number("bond_normal_stiffness", 0.0, 0.0, 1e30, "[N/m], >= 0 (0: the contact stiffness of two of the discs)");
    d.bond_ks = r.number("bond_shear_stiffness", 0.0, 0.0, 1e30, "[N/m], >= 0 (0: the contact's tangential stiffness)");
    d.growth_from = r.number("growth_from", 1.0, 0.05, 1.0, "[-]: the size the grains are placed at, a share of their own, 0.05 to 1 (1: no growth)");
    d.growth_steps = std::uint64_t(r.integer("growth_steps", 20000, 1, std::int64_t(1) << 40));
    d.prepare_only = r.boolean("prepare_only", false);
    d.compaction_friction = r.has("compaction_friction")
                                ? r.number("compaction_friction", std::nullopt, 0.0, 1e3, ">= 0: grain friction while growing and compressing")
                                : -1.0;
    r.finish();
    try {
      (void)protocols::start_biaxial(w, d);
    } catch (const InputError& e) {
      r.fail("bottom_platen", e.what());
    }
    sc.biaxial = d;
  }

  // [settle]: run until the packing is at rest (protocols/settle.hpp).
  void settle() {
    const toml::table* t = top.table("settle");
    if (!t) return;
    TableReader r(*t, "settle", name);
    if (sc.triaxial) top.fail("settle", "a [triaxial] test settles its specimen itself; remove [settle]");
    if (sc.biaxial) top.fail("settle", "a [biaxial] test settles its specimen itself; remove [settle]");
    if (sc.shear_cell) top.fail("settle", "a [shear_cell] test settles its specimen itself; remove [settle]");
    if (sc.plane_shear) top.fail("settle", "a [plane_shear] test compresses its specimen itself; remove [settle]");
    protocols::SettleDef d;
    d.unbalanced_force = r.number("unbalanced_force", 0.0, 0.0, 1e3,
                                  "[-], >= 0: settled when YADE's unbalanced-force ratio is below it (0: not a criterion)");
    d.kinetic_energy = r.number("kinetic_energy", 0.0, 0.0, 1e300,
                                "[J], >= 0: settled when the kinetic energy is below it (0: not a criterion)");
    if (!(d.unbalanced_force > 0) && !(d.kinetic_energy > 0))
      r.fail("unbalanced_force", "give unbalanced_force [-] or kinetic_energy [J] (or both), > 0");
    d.check_every = std::uint64_t(r.integer("check_every", 100, 1, std::int64_t(1) << 40));
    d.confirm = std::uint64_t(r.integer("confirm", 3, 1, 1'000'000));
    d.min_steps = std::uint64_t(r.integer("min_steps", 0, 0, std::int64_t(1) << 50));
    r.finish();
    sc.settle = d;
  }

  // [breakage]: crushable disc clumps (sim/breakage.hpp, docs/models/breakage.md).
  void breakage() {
    const toml::table* t = top.table("breakage");
    if (!t) return;
    TableReader r(*t, "breakage", name);
    if (w.dimension != 2)
      top.fail("breakage", "grain breakage is a 2D model (simulation.dimension = 2: disc clumps split along a line)");
    breakage::Model& m = w.breakage;
    m.enabled = true;
    m.strength = r.number("strength", std::nullopt, 1e-300, kBig,
                          "[Pa], > 0: tau_f^0, the characteristic shear strength (37 % of grains of diameter "
                          "reference_diameter are stronger)");
    m.weibull_modulus = r.number("weibull_modulus", std::nullopt, 0.5, 100.0, "[-], 0.5 to 100: the Weibull modulus m of the strengths");
    m.size_exponent = r.number("size_exponent", 0.0, -10.0, 10.0,
                               "[-]: k of tau_a = tau_f^0 (d_0 / d)^k (0: strength independent of size)");
    if (m.size_exponent != 0 || r.has("reference_diameter"))
      m.reference_diameter = r.number("reference_diameter", std::nullopt, 1e-300, kBig,
                                      "[m], > 0: d_0, the area-equivalent diameter whose characteristic strength is `strength`");
    m.seed = std::uint64_t(r.integer("seed", std::int64_t(sc.seed), 0, std::numeric_limits<std::int64_t>::max()));
    m.enabled = r.boolean("enabled", true);
    r.finish();
    if (sc.biaxial) sc.biaxial->breakable = m.enabled;  // (the test switches it on for shearing)
  }

  // [[template]]: level-set shapes, built here (deterministically, so restarts rebuild them).
  void templates() {
    const std::vector<shapes::LevelSetShape>* saved = restart && !restart->templates.empty() ? &restart->templates : nullptr;
    if (const toml::array* a = top.array("template")) catalog.read(*a, name, base_dir, w.templates, saved);
  }

  // [[clump]]: rigid bodies of several member spheres.
  void clumps() {
    if (const toml::array* a = top.array("clump")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("clump", "must be an array of tables: write [[clump]]");
        TableReader r(*t, ordinal_path("clump", i), name);
        ClumpShape cs = read_clump_table(r, w.dimension, w.thickness);
        if (clump_index.count(cs.name)) r.fail("name", "clump \"" + cs.name + "\" is defined twice");
        r.finish();
        clump_index[cs.name] = std::uint32_t(w.clump_shapes.size());
        clump_names += (clump_names.empty() ? "\"" : ", \"") + cs.name + "\"";
        w.clump_shapes.push_back(std::move(cs));
      }
    }
  }

  // [[particle]]: one body each.
  void particles() {
    if (const toml::array* a = top.array("particle")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("particle", "must be an array of tables: write [[particle]]");
        TableReader r(*t, ordinal_path("particle", i), name);
        const std::uint32_t m = material_of(r);
        const Vec3 x = r.vec3("position", std::nullopt);
        const Quat q = r.quat("orientation", Quat{});
        std::uint32_t k;
        double radius;
        if (r.has("clump")) {
          // A clump placed by the coordinates its members were given in: member p goes to x + q p.
          for (const char* other : {"radius", "template"})
            if (r.has(other)) r.fail(other, "give clump, template or radius, not several");
          r.known({"radius", "template"});
          const std::uint32_t ci = clump_of(r, "clump", r.string("clump", std::nullopt));
          const ClumpShape& cs = w.clump_shapes[ci];
          const Vec3 xc = x + rotate(q, cs.source_centroid);
          const std::uint32_t c = w.clumps.add(ps, cs, ci, xc, normalized(q * cs.source_frame), w.materials[m].density, m);
          w.clumps.body.vel[c] = r.vec3("velocity", Vec3{});
          w.clumps.body.omega[c] = r.vec3("angular_velocity", Vec3{});
          w.clumps.body.fixed[c] = parse_fixed(r);
          r.finish();
          extend(xc, cs.bounding_radius);
          continue;
        }
        r.known({"clump"});
        if (r.has("template")) {
          if (r.has("radius")) r.fail("radius", "give radius (a sphere) or template (a level-set grain), not both");
          r.known({"radius"});
          const std::uint32_t ti = single_template(r, "template", r.string("template", std::nullopt));
          const shapes::LevelSetShape& s = w.templates[ti];
          radius = s.bounding_radius;
          k = ps.add_grain(x, q, ti, s.bounding_radius, s.volume, s.inertia_per_density, w.materials[m].density, m);
        } else {
          r.known({"template"});
          radius = r.number("radius", std::nullopt, 1e-300, kBig, "[m], > 0 (or give template = a [[template]] name)");
          k = ps.add_sphere(x, radius, w.materials[m].density, m);
          ps.ori[k] = q;
        }
        ps.vel[k] = r.vec3("velocity", Vec3{});
        ps.omega[k] = r.vec3("angular_velocity", Vec3{});
        ps.fixed[k] = parse_fixed(r);
        r.finish();
        extend(x, radius);
      }
    }
  }

  // [[generate]]: blocks of bodies placed at random (made in finish(), after every table is read).
  void generate() {
    if (const toml::array* a = top.array("generate")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("generate", "must be an array of tables: write [[generate]]");
        TableReader r(*t, ordinal_path("generate", i), name);
        scenarios::GenerateDef g;
        g.where = r.where();
        // lattice = "fcc" | "hcp": spheres of one radius on a close-packed lattice filling the
        // region; their count is what fits.
        if (r.has("lattice")) {
          const std::string lat = r.choice("lattice", std::nullopt, {"fcc", "hcp"});
          g.lattice = lat == "fcc" ? scenarios::Lattice::Fcc : scenarios::Lattice::Hcp;
          if (w.dimension == 2) r.fail("lattice", "lattices are 3D close packings; a 2D run places discs at random");
          for (const char* k : {"count", "template", "clump", "radius_range", "radius_median", "radius_sigma", "distribution",
                                "size_classes", "max_attempts"})
            if (r.has(k))
              r.fail(k, std::string("a lattice fills its region with spheres of one radius") +
                            (std::string(k) == "count" ? ": their count is what fits; remove count" : "; remove this key"));
          if (!r.has("radius")) r.fail("lattice", "needs radius [m] (the spheres touch: the lattice spacing is 2 radius)");
          g.position_noise = r.number("position_noise", 0.0, 0.0, 0.5,
                                      "[radii]: centres moved up to this, every sphere shrunk by as much; 0 to 0.5");
          g.radius_noise = r.number("radius_noise", 0.0, 0.0, 0.5, "[-]: radii drawn down to (1 - this) of the largest; 0 to 0.5");
        } else {
          for (const char* k : {"position_noise", "radius_noise"})
            if (r.has(k)) r.fail(k, "only for a lattice (lattice = \"fcc\" or \"hcp\")");
          g.count = std::size_t(r.integer("count", std::nullopt, 0, 100'000'000));
        }
        g.material = material_of(r);
        g.density = w.materials[g.material].density;
        // polygon = { ... }: 2D grains that are random polygons (the crushable-polygon study,
        // eqs 1-4), each a clump of the discs of its mesh with the polygon's mass properties; the
        // size keys below give their area-equivalent radius d* / 2.
        const toml::table* polygon = r.table("polygon");
        if (polygon) {
          if (w.dimension != 2) r.fail("polygon", "random polygons are 2D grains: set simulation.dimension = 2");
          if (g.lattice != scenarios::Lattice::None) r.fail("polygon", "not with a lattice");
          for (const char* k : {"clump", "template", "size_classes"})
            if (r.has(k)) r.fail(k, "not with polygon (each polygon is a clump of its own discs)");
        }
        // template = "name" | ["a", "b", ...]: level-set grains of these templates (drawn at random)
        // instead of spheres. Without size keys they keep the templates' size; with them the
        // radius is the equivalent-volume radius, drawn like a sphere's and met by scaled copies
        // of the templates, one per size class.
        std::vector<std::string> tnames;
        std::vector<std::uint32_t> bases;
        if (r.has("clump")) {
          // clump = "name" | ["a", "b", ...]: clumps of these shapes at their own size, drawn at
          // random, kept apart by their bounding spheres, uniformly random orientations.
          if (r.has("template")) r.fail("template", "give template (level-set grains) or clump, not both");
          for (const char* k : {"radius", "radius_range", "radius_median", "radius_sigma", "distribution", "size_classes"})
            if (r.has(k)) r.fail(k, "clumps are generated at the size of their [[clump]] shape; remove this key");
          std::vector<std::string> cnames;
          if (t->get("clump")->is_array()) cnames = r.strings("clump");
          else cnames.push_back(r.string("clump", std::nullopt));
          if (cnames.empty()) r.fail("clump", "give at least one [[clump]] name");
          for (const std::string& cn : cnames) {
            const std::uint32_t ci = clump_of(r, "clump", cn);
            const ClumpShape& cs = w.clump_shapes[ci];
            g.grains.push_back({ci, cs.bounding_radius, cs.volume, cs.inertia_per_density});
            g.placement_radius_max = std::max(g.placement_radius_max, cs.bounding_radius);
          }
          g.clumps = true;
          r.known({"template"});
        }
        r.known({"clump"});
        if (!g.clumps && r.has("template")) {
          if (t->get("template")->is_array()) tnames = r.strings("template");
          else tnames.push_back(r.string("template", std::nullopt));
          if (tnames.empty()) r.fail("template", "give at least one [[template]] name");
          for (const std::string& tn : tnames)
            for (std::uint32_t ti : catalog.find(r, "template", tn)) bases.push_back(ti);
        }
        r.known({"template"});
        if (g.clumps) {
          g.radius_max = g.placement_radius_max;
        } else {
          const bool graded = r.has("grading");
          const bool sized = r.has("radius") || r.has("radius_range") || r.has("radius_median") || graded;
          const std::string dist = r.choice("distribution", "uniform", {"uniform", "lognormal"});
          r.known({"radius", "radius_range", "radius_median", "radius_sigma"});
          if (graded) {
            // grading = [[d, passing], ...]: a grading curve, the mass fraction finer than the
            // diameter d, linear between its points.
            for (const char* k : {"radius", "radius_range", "radius_median", "radius_sigma", "distribution"})
              if (r.has(k)) r.fail(k, "give a grading or a size distribution, not both");
            const auto rows = r.number_rows("grading", 2);
            if (rows.size() < 2) r.fail("grading", "needs at least two points [diameter [m], mass fraction finer [-]]");
            for (std::size_t k = 0; k < rows.size(); ++k) {
              const double d = rows[k][0], f = rows[k][1];
              if (!(d > 0) || !(f >= 0 && f <= 1))
                r.fail("grading", fmt::format("point {}: [{}, {}]: needs a diameter > 0 [m] and a fraction in [0, 1]", k + 1, d, f));
              if (k > 0 && !(d > rows[k - 1][0] && f >= rows[k - 1][1]))
                r.fail("grading", fmt::format("point {}: diameters must increase and fractions not decrease", k + 1));
            }
            if (rows.front()[1] != 0 || rows.back()[1] != 1)
              r.fail("grading", "must start at fraction 0 (the smallest diameter) and end at 1 (the largest)");
            g.distribution = scenarios::SizeDistribution::Grading;
            for (const auto& row : rows) g.grading.push_back({row[0], row[1]});
            g.grading_exponent = w.dimension;
            g.radius_min = 0.5 * rows.front()[0];
            g.radius_max = 0.5 * rows.back()[0];
          } else if (bases.empty() || sized) {
            if (r.has("radius") && r.has("radius_range")) r.fail("radius", "give radius or radius_range, not both");
            if (dist == "lognormal" && r.has("radius"))
              r.fail("radius", "a lognormal distribution takes radius_median, radius_sigma and optionally radius_range (a clip)");
            if (r.has("radius")) {
              g.radius_min = g.radius_max = r.number("radius", std::nullopt, 1e-300, kBig, "[m], > 0");
            } else if (r.has("radius_range")) {
              const auto rr = r.numbers("radius_range", 2);
              if (!(rr[0] > 0 && rr[1] >= rr[0]))
                r.fail("radius_range", fmt::format("needs 0 < min <= max [m]; got [{}, {}]", rr[0], rr[1]));
              g.radius_min = rr[0]; g.radius_max = rr[1];
            } else if (dist != "lognormal") {
              r.fail("radius", "missing; give radius [m] or radius_range = [min, max] [m]");
            }
            if (dist == "lognormal") {
              g.distribution = scenarios::SizeDistribution::LogNormal;
              g.radius_median = r.number("radius_median", std::nullopt, 1e-300, kBig, "[m], > 0");
              g.radius_sigma = r.number("radius_sigma", std::nullopt, 0.0, 3.0, "standard deviation of ln r");
              if (!r.has("radius_range")) {  // clip at 3 sigma so that sizes (and region checks) are bounded
                g.radius_min = g.radius_median * std::exp(-3.0 * g.radius_sigma);
                g.radius_max = g.radius_median * std::exp(3.0 * g.radius_sigma);
              } else if (!(g.radius_median > g.radius_min && g.radius_median < g.radius_max)) {
                r.fail("radius_median", fmt::format("must lie inside radius_range; got {} outside [{}, {}]", g.radius_median,
                                                    g.radius_min, g.radius_max));
              }
            } else if (r.has("radius_median") || r.has("radius_sigma")) {
              r.fail("radius_median", "radius_median and radius_sigma need distribution = \"lognormal\"");
            }
          } else if (r.has("distribution") || r.has("radius_sigma")) {
            r.fail(r.has("distribution") ? "distribution" : "radius_sigma",
                   "a size distribution of templates needs radius, radius_range or radius_median (equivalent radius [m])");
          }
          const auto classes = std::size_t(r.integer("size_classes", 15, 1, 1000));
          if (!bases.empty() && !sized) {
            if (r.has("size_classes")) r.fail("size_classes", "needs a size distribution (radius, radius_range or radius_median)");
            for (std::uint32_t ti : bases) {
              const shapes::LevelSetShape& s = w.templates[ti];
              g.grains.push_back({ti, s.bounding_radius, s.volume, s.inertia_per_density});
              g.radius_max = std::max(g.radius_max, s.bounding_radius);
            }
          } else if (!bases.empty()) {
            // Size classes log-spaced over [radius_min, radius_max]; class c holds scaled copies
            // of every template with the class's geometric-mean equivalent radius.
            g.size_classes = g.radius_max > g.radius_min ? classes : 1;
            const double ratio = g.radius_max / g.radius_min;
            double reach = 0;
            for (std::uint32_t ti : bases)
              for (std::size_t c = 0; c < g.size_classes; ++c) {
                const double r_c = g.radius_min * std::pow(ratio, (c + 0.5) / double(g.size_classes));
                const shapes::LevelSetShape& base = w.templates[ti];
                char label[64];
                std::snprintf(label, sizeof label, "@%.4g", r_c);
                w.templates.push_back(shapes::scaled(base, r_c / base.equivalent_radius, base.name + label));
                const shapes::LevelSetShape& s = w.templates.back();
                g.grains.push_back({std::uint32_t(w.templates.size() - 1), s.bounding_radius, s.volume, s.inertia_per_density});
                reach = std::max(reach, s.bounding_radius);
              }
            g.placement_radius_max = reach;
          } else if (r.has("size_classes")) {
            r.fail("size_classes", "only for level-set grains (with template = ...)");
          }
        }
        if (polygon && g.count > 1'000'000) r.fail("count", "at most 1,000,000 polygons per block (each is its own clump shape)");
        if (polygon) add_polygon_kinds(g, *polygon, ordinal_path("generate", i) + ".polygon", sc.seed * 1000003ULL + i);
        const double r_place = g.size_classes || polygon ? g.placement_radius_max : g.radius_max;  // bounding radius
        const std::string region = r.choice("region", std::nullopt, {"box", "cylinder"});
        if (region == "box") {
          g.region = scenarios::Region::Box;
          g.box_min = r.vec3("min", std::nullopt);
          g.box_max = r.vec3("max", std::nullopt);
          for (int k = 0; k < (w.dimension == 2 ? 2 : 3); ++k)  // (2D: a rectangle; z is not used)
            if (!(g.box_max[k] - g.box_min[k] > 2 * r_place))
              r.fail("max", "box must be wider than the largest particle (bounding sphere) on every axis");
          extend(g.box_min, 0); extend(g.box_max, 0);
        } else {
          if (w.dimension == 2) r.fail("region", "a 2D run fills rectangles: region = \"box\" (min, max in x-y)");
          g.region = scenarios::Region::Cylinder;
          g.cylinder_base = r.vec3("base_center", std::nullopt);
          g.cylinder_radius = r.number("cylinder_radius", std::nullopt, 1e-300, kBig, "[m], > 0");
          // A grown triaxial specimen without a height: that of the specimen at its target porosity.
          const bool grown = sc.triaxial && sc.triaxial->grown_specimen && sc.triaxial->target_porosity > 0;
          if (grown && !r.has("height") && g.lattice == scenarios::Lattice::None) {
            g.fill_porosity = sc.triaxial->target_porosity;
          } else {
            g.cylinder_height = r.number("height", std::nullopt, 1e-300, kBig,
                                         "[m], > 0 (may be left out for [triaxial] start = \"grown\" with target_porosity)");
            if (!(g.cylinder_height > 2 * r_place))
              r.fail("height", fmt::format("the cylinder height must exceed the largest particle diameter (bounding sphere); "
                                           "got {} <= {} [m]", g.cylinder_height, 2 * r_place));
          }
          if (!(g.cylinder_radius > r_place))
            r.fail("cylinder_radius", fmt::format("the cylinder radius must exceed the largest particle radius (bounding "
                                                  "sphere); got {} <= {} [m]", g.cylinder_radius, r_place));
          extend(g.cylinder_base, g.cylinder_radius);
          extend(g.cylinder_base + Vec3{0, 0, g.cylinder_height}, g.cylinder_radius);
        }
        g.velocity = r.vec3("velocity", Vec3{});
        g.max_attempts = std::size_t(r.integer("max_attempts", 0, 0, std::int64_t(1) << 40));
        g.planar = w.dimension == 2;
        g.seed = sc.seed * 1000003ULL + i;
        if (sc.biaxial) g.sphere_scale = sc.biaxial->growth_from;  // (a grown specimen: placed smaller)
        r.finish();
        generates.push_back(g);
      }
    }
  }

  // The clump shapes of a [[generate]] block of random polygons, one per grain, in the order
  // drawn: the polygon by eqs 1-4 scaled to a radius d* / 2 drawn from the block's size
  // distribution, its discs, its mass properties. Made on restart too (the same shapes, by the
  // same seed), so that the checkpoint's shapes are checked against them.
  void add_polygon_kinds(scenarios::GenerateDef& g, const toml::table& t, const std::string& path, std::uint64_t seed) {
    TableReader r(t, path, name);
    shapes::RandomPolygonDef pd;
    const auto n = r.numbers("vertices", 2);
    if (!(n[0] == std::floor(n[0]) && n[1] == std::floor(n[1])))
      r.fail("vertices", fmt::format("needs whole numbers [n_min, n_max]; got [{}, {}]", n[0], n[1]));
    pd.vertices_min = int(std::clamp(n[0], -1.0, 1e6));
    pd.vertices_max = int(std::clamp(n[1], -1.0, 1e6));
    pd.angle_noise = r.number("angle_noise", 0.0);
    pd.radial_noise = r.number("radial_noise", 0.0);
    const double h = r.number("mesh_size", std::nullopt, 1e-300, kBig, "[m], > 0: the longest edge of a mesh cell");
    r.finish();
    shapes::check_random_polygon(pd, r.where().c_str());
    // The shapes' own stream, apart from the placement's (seed): a block keeps its shapes when
    // its region changes.
    Rng rng(seed ^ 0x706f6c79676f6e73ULL);
    g.grains.reserve(g.count);
    g.placement_radius_max = 0;
    for (std::size_t k = 0; k < g.count; ++k) {
      std::vector<Vec3> p = shapes::random_polygon(pd, 1.0, rng);
        const double scale = scenarios::draw_radius(g, rng) / shapes::equivalent_radius(p);
      for (Vec3& v : p) v = v * scale;
      shapes::PolygonDiscs discs;
      try {
        discs = shapes::polygon_discs(p, h);  // (meshed at the grain's own size)
      } catch (const InputError& e) {
        r.fail("mesh_size", e.what());
      }
      // A grown specimen's grains are placed at growth_from of their size: polygon, discs and
      // cells scaled alike, so that the grown grain is the one meshed.
      if (const double f = sc.biaxial ? sc.biaxial->growth_from : 1.0; f != 1.0) {
        for (Vec3& v : p) v = f * v;
        for (Vec3& c : discs.centres) c = f * c;
        for (double& rd : discs.radii) rd *= f;
        for (auto& cell : discs.cells)
          for (Vec3& v : cell) v = f * v;
      }
      shapes::MassProperties mp;
      try {
        mp = shapes::polygon_mass(p, w.thickness);
      } catch (const InputError& e) {
        r.fail("vertices", std::string("polygon ") + std::to_string(k) + ": " + e.what());
      }
      w.clump_shapes.push_back(make_clump_shape(path + "#" + std::to_string(k), mp, discs.centres, discs.radii, discs.cells));
      const ClumpShape& cs = w.clump_shapes.back();
      g.grains.push_back({std::uint32_t(w.clump_shapes.size() - 1), cs.bounding_radius, cs.volume, cs.inertia_per_density});
      g.placement_radius_max = std::max(g.placement_radius_max, cs.bounding_radius);
    }
    g.clumps = true;
    g.one_per_kind = true;
  }

  // [[load]]: bodies from files.
  void load() {
    if (const toml::array* a = top.array("load")) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        if (!t) top.fail("load", "must be an array of tables: write [[load]]");
        TableReader r(*t, ordinal_path("load", i), name);
        std::string file = r.string("file", std::nullopt);
        const std::string format = r.choice("format", "xyzr", {"xyzr", "grains"});
        // grains: "body" poses place the template's centroid and principal frame; "source" poses
        // map the template's source coordinates (the CT volume, the mesh file, the analytic
        // shape's own axes) to the world: x + q s, so the grain's centroid lands at x + q c.
        const std::string frame =
            format == "grains" ? r.choice("frame", "body", {"body", "source"}) : (r.known({"frame"}), std::string("body"));
        if (format != "grains" && r.has("frame")) r.fail("frame", "only for format = \"grains\"");
        const std::uint32_t m = material_of(r);
        const Vec3 v = r.vec3("velocity", Vec3{});
        const double scale = r.number("scale", 1.0, 1e-300, kBig, "length factor applied to the file's positions and radii");
        r.finish();
        if (!build_particles) continue;
        if (std::filesystem::path(file).is_relative()) file = (std::filesystem::path(base_dir) / file).string();
        std::ifstream f(file);
        if (!f) r.fail("file", "cannot open \"" + file + "\"");
        std::string line;
        std::size_t lineno = 0;
        std::vector<Vec3> xs;
        std::vector<double> rs;
        std::vector<Quat> qs;
        std::vector<std::size_t> kind;           // index into kinds
        std::vector<scenarios::GrainKind> kinds;  // the templates met so far
        std::map<std::uint32_t, std::size_t> kind_of;
        while (std::getline(f, line)) {
          ++lineno;
          const auto hash = line.find('#');
          if (hash != std::string::npos && format == "xyzr") line.resize(hash);
          std::istringstream ls(line);
          const std::string at = file + ":" + std::to_string(lineno) + ": ";
          if (format == "xyzr") {
            double x, y, z, rad;
            if (!(ls >> x)) continue;
            if (!(ls >> y >> z >> rad) || !(rad > 0) || !std::isfinite(x + y + z + rad))
              throw InputError(at + "expected 'x y z r' with r > 0 [m] (from " + r.where() + ")");
            xs.push_back(scale * Vec3{x, y, z});
            rs.push_back(scale * rad);
            extend(xs.back(), rs.back());
            continue;
          }
          // grains: x y z qw qx qy qz template (template names may contain '#': comments are
          // whole lines starting with '#').
          std::string first;
          if (!(ls >> first) || first[0] == '#') continue;
          double x = 0, y = 0, z = 0;
          Quat q;
          std::string tn;
          std::size_t used = 0;
          try {
            x = std::stod(first, &used);
          } catch (...) {
            used = 0;
          }
          std::string extra;
          if (used != first.size() || !(ls >> y >> z >> q.w >> q.x >> q.y >> q.z >> tn) || (ls >> extra) ||
              !std::isfinite(x + y + z + q.w + q.x + q.y + q.z))
            throw InputError(at + "expected 'x y z qw qx qy qz template' (position [m], unit quaternion, [[template]] name)");
          const double qn = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
          if (std::fabs(qn - 1.0) > 1e-3)
            throw InputError(at + "the orientation quaternion has norm " + std::to_string(qn) + "; give a unit quaternion (w x y z)");
          const auto* ks = catalog.lookup(tn);
          if (!ks)
            throw InputError(at + "unknown template \"" + tn + "\"; defined: " + (catalog.listed().empty() ? "none" : catalog.listed()));
          if (ks->size() != 1)
            throw InputError(at + "\"" + tn + "\" is a group of " + std::to_string(ks->size()) +
                             " templates; name one member, e.g. \"" + w.templates[ks->front()].name + "\"");
          const std::uint32_t ti = ks->front();
          auto [it, fresh] = kind_of.emplace(ti, kinds.size());
          if (fresh) {
            const shapes::LevelSetShape& s = w.templates[ti];
            kinds.push_back({ti, s.bounding_radius, s.volume, s.inertia_per_density});
          }
          const shapes::LevelSetShape& tpl = w.templates[ti];
          Vec3 pos = scale * Vec3{x, y, z};
          q = normalized(q);
          if (frame == "source") {
            pos += rotate(q, tpl.source_centroid);
            q = normalized(q * tpl.source_frame);
          }
          xs.push_back(pos);
          qs.push_back(q);
          kind.push_back(it->second);
          extend(xs.back(), kinds[it->second].bounding_radius);
        }
        if (format == "xyzr") scenarios::append_spheres(ps, xs, rs, w.materials[m].density, m, v);
        else scenarios::append_grains(ps, xs, qs, kind, kinds, w.materials[m].density, m, v);
      }
    }
  }

  // [output], then what needs every table: generation, domain, skin, time step, output settings.
  // The node-based level-set laws: what they need of the rest of the scenario, and A_ref.
  void level_set_nodes() {
    const toml::table* t = top.table("contact");
    TableReader rc(*t, "contact", name);  // (contact.levelset was given: the table exists)
    const std::string law = w.law.levelset.law == contact::LevelSetLaw::NodeSprings ? "node_springs" : "node_volume";
    if (w.templates.empty())
      rc.fail("levelset", "= \"" + law + "\" is a law of level-set grains, and the scenario has no [[template]]");
    for (const Wall& wall : w.walls)
      if (wall.kind == WallKind::Mesh)
        rc.fail("levelset", "= \"" + law + "\": mesh walls (wall \"" + wall.name +
                                "\") take the equivalent-sphere contact only; use plane or cylinder walls");
    for (const Material& m : w.materials)
      if (m.normal_stiffness_per_radius > 0)
        rc.fail("levelset", "= \"" + law + "\" takes a stiffness per node, normal_stiffness; material \"" + m.name +
                                "\" gives normal_stiffness_per_radius");
    if (w.law.levelset.law != contact::LevelSetLaw::NodeVolume) return;
    if (node_area) {
      w.law.levelset.node_area = *node_area;
      return;
    }
    double area = 0, nodes = 0;  // the mean node area of the templates
    for (const shapes::LevelSetShape& s : w.templates) {
      for (const shapes::SurfaceNode& n : s.nodes) area += n.area;
      nodes += double(s.nodes.size());
    }
    w.law.levelset.node_area = area / nodes;
  }

  // [triaxial] start = "grown": the templates at the size the specimen has at this step
  // (growth_from for a new run), the [[generate]]d bodies made at it; the test keeps the
  // full-size templates to grow them.
  void grown_start() {
    protocols::TriaxialDef& d = *sc.triaxial;
    TableReader r(*top.table("triaxial"), "triaxial", name);
    if (build_particles && ps.size() > 0)
      r.fail("start", "= \"grown\" grows the [[generate]]d specimen; it takes no [[particle]] or [[load]] bodies");
    if (generates.empty()) r.fail("start", "= \"grown\" grows the [[generate]]d specimen; the scenario has no [[generate]]");
    for (const auto& g : generates) {
      if (g.clumps) r.fail("start", "= \"grown\" grows spheres and level-set grains; " + g.where + " makes clumps");
      if (g.lattice != scenarios::Lattice::None)
        r.fail("start", "= \"grown\" grows a random packing; " + g.where + " is a lattice, already dense: use start = \"mould\"");
    }
    d.full_templates = w.templates;
    // (a restart: the size the test had reached, from its state in the checkpoint)
    const double s = restart ? protocols::load_triaxial(restart->controller, name + ": checkpoint").growth_scale : d.growth_from;
    if (!w.templates.empty()) protocols::set_grown_templates(w, d, s);
    for (auto& g : generates) {
      g.sphere_scale = s;
      for (scenarios::GrainKind& k : g.grains) {
        const shapes::LevelSetShape& t = w.templates[k.shape];
        k.bounding_radius = t.bounding_radius;
        k.volume = t.volume;
        k.inertia_per_density = t.inertia_per_density;
      }
    }
  }

  // The plane shear's walls, under and over the specimen, in contact groups no other
  // particle has (the protocol keeps them in its state).
  void plane_shear_walls() {
    TableReader r(*top.table("plane_shear"), "plane_shear", name);
    std::uint32_t g = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      g = std::max(g, ps.group[i]);
      if (ps.pos[i].z - ps.radius[i] < bottom_wall->z || ps.pos[i].z + ps.radius[i] > top_wall->z)
        r.fail("bottom", fmt::format("the specimen must lie between the walls' layers (z from {} to {} m); particle {} "
                                     "reaches from {} to {} m", bottom_wall->z, top_wall->z, ps.id[i],
                                     ps.pos[i].z - ps.radius[i], ps.pos[i].z + ps.radius[i]));
    }
    bottom_wall->group = sc.plane_shear->bottom_group = g + 1;
    top_wall->group = sc.plane_shear->top_group = g + 2;
    double smallest = kBig;
    for (std::size_t i = 0; i < ps.size(); ++i) smallest = std::min(smallest, ps.radius[i]);
    try {
      for (const auto* def : {&*bottom_wall, &*top_wall}) {
        const scenarios::RoughWall made = scenarios::add_rough_wall(*def, ps);
        if (!(made.hole < smallest))
          r.fail("wall_spacing", fmt::format("the walls' beads leave holes a sphere of radius {:.4g} m passes through, and the "
                                             "smallest grain's radius is {:.4g} m: a smaller wall_spacing or a larger wall_radius",
                                             made.hole, smallest));
      }
    } catch (const InputError& e) {
      r.fail("wall_spacing", e.what());
    }
    if (bottom_wall->z - bottom_wall->radius * (1 + bottom_wall->roughness) < w.periodic.lo.z ||
        top_wall->z + top_wall->radius * (1 + top_wall->roughness) > w.periodic.hi.z)
      r.fail("top", fmt::format("the walls' beads must lie inside simulation.domain_min / domain_max along z ({} to {} m)",
                                w.periodic.lo.z, w.periodic.hi.z));
  }

  void finish() {
    // [output] (read after the step count is known, below)
    const toml::table* out_table = top.table("output");
    top.finish();

    if (w.law.levelset.nodes()) level_set_nodes();  // (A_ref from the templates at full size)
    if (sc.triaxial && sc.triaxial->grown_specimen) grown_start();
    if (sc.biaxial && sc.biaxial->growth_from < 1) {
      // The growth scales every body up by 1 / growth_from: only the generated discs and
      // polygons are placed at growth_from of their size.
      TableReader r(*top.table("biaxial"), "biaxial", name);
      if (build_particles && ps.size() > 0)
        r.fail("growth_from", "grows the [[generate]]d specimen; it takes no [[particle]] or [[load]] bodies (they would grow too)");
      for (const auto& g : generates)
        if ((g.clumps && !g.one_per_kind) || g.lattice != scenarios::Lattice::None)
          r.fail("growth_from", "grows generated discs and polygons; " + g.where + " makes [[clump]]s or a lattice at their own size");
    }
    if (build_particles) {
      for (const auto& g : generates) scenarios::generate_particles(g, ps, &w.clumps, &w.clump_shapes);
    } else {
      ps = restart->particles;
      // Templates made during the run come after the scenario's in the checkpoint's library.
      if (restart->templates.size() > w.templates.size()) {
        bool prefix = true;
        for (std::size_t k = 0; k < w.templates.size(); ++k) prefix = prefix && restart->templates[k].name == w.templates[k].name;
        if (prefix) w.templates.insert(w.templates.end(), restart->templates.begin() + std::ptrdiff_t(w.templates.size()),
                                       restart->templates.end());
      }
      for (std::uint32_t m : ps.material)
        if (m >= w.materials.size()) throw InputError(name + ": the checkpoint refers to more materials than the scenario has");
      for (std::uint32_t s : ps.shape)
        if (s != ParticleStore::kSphere && s >= w.templates.size())
          throw InputError(name + ": the checkpoint refers to more [[template]] shapes than the scenario has");
      // (A grown specimen's checkpoints refer to its templates at full size.)
      const bool grown = sc.triaxial && sc.triaxial->grown_specimen;
      if (restart->templates_hash != 0 &&
          shapes::template_library_hash(grown ? sc.triaxial->full_templates : w.templates) != restart->templates_hash)
        throw InputError(name + ": the level-set templates " +
                         (restart->templates.empty() ? std::string("rebuilt from the scenario") : std::string("of the scenario")) +
                         " differ from those the checkpoint was made with (a source file or a [[template]] key changed?); "
                         "keep checkpoints/templates*.gllib next to the checkpoint, or restart with the original scenario");
    }
    if (ps.size() == 0)
      throw InputError(name + ": the scenario has no particles; add [[particle]], [[generate]] or [[load]]");
    if (sc.plane_shear && build_particles) plane_shear_walls();

    if (w.dimension == 2 && build_particles) scenarios::make_planar(w, name);

    // Domain: the extent of everything, grown by its size on each side (a particle leaving
    // it means the run went wrong).
    if (restart) {
      w.domain_lo = restart->domain_lo;
      w.domain_hi = restart->domain_hi;
    } else if (domain_min) {
      w.domain_lo = *domain_min;
      w.domain_hi = *domain_max;
    } else {
      if (!(hi.x >= lo.x)) { lo = {-1, -1, -1}; hi = {1, 1, 1}; }
      const Vec3 size = hi - lo;
      const double pad = std::max({size.x, size.y, size.z, 1e-6});
      w.domain_lo = lo - Vec3{pad, pad, pad};
      w.domain_hi = hi + Vec3{pad, pad, pad};
    }

    // Skin: 0.4 x median radius unless given.
    if (skin) {
      w.neighbors.skin = *skin;
    } else if (ps.size() > 0) {
      std::vector<double> r(ps.radius);
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      w.neighbors.skin = 0.4 * r[r.size() / 2];
    }

    // A periodic axis must hold 3 neighbour cells: then a pair has one image within reach.
    if (w.periodic.any()) {
      if (sc.triaxial) top.fail("triaxial", "a triaxial test cannot run in a periodic cell (simulation.periodic)");
      double r_max = 0;
      for (double r : ps.radius) r_max = std::max(r_max, r);
      const double need = 3 * (2 * r_max + w.neighbors.skin);
      TableReader r(*root["simulation"].as_table(), "simulation", name);
      for (int k = 0; k < 3; ++k)
        if (w.periodic.axis[k] && w.periodic.length(k) < need)
          r.fail("periodic", std::string("the periodic box is ") + std::to_string(w.periodic.length(k)) + " m long along " +
                                 "xyz"[k] + "; it must be at least 3 x (largest diameter + skin) = " + std::to_string(need) +
                                 " m (widen domain_min / domain_max, or a smaller simulation.skin)");
    }

    // Time step.
    w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
    {
      sc.time_step = time_step_report(w, reference_speed(w));
      const double crit = sc.time_step.critical;
      TableReader r(*root["simulation"].as_table(), "simulation", name);
      if (restart) {
        w.dt = restart->dt;  // the run continues with its own step (a dt in the file is not used)
        sc.dt_from_file = false;
      } else if (dt) {
        if (crit > 0 && *dt > crit) {
          std::ostringstream s;
          s << "time step " << *dt << " s is above the critical time step " << crit << " s of the stiffest contact ("
            << sc.time_step.stiffest << "); use dt <= " << crit * dt_fraction.value_or(0.15)
            << " s (simulation.dt_fraction of it), or omit dt to get that one";
          r.fail("dt", s.str());
        }
        w.dt = *dt;
        sc.dt_from_file = true;
      } else {
        double d = dt_fraction.value_or(0.15) * crit;
        if (sc.time_step.contact_time > 0) d = std::min(d, sc.time_step.contact_time / 30.0);
        if (!(d > 0)) r.fail("dt", "cannot derive a time step (no contact stiffness); give dt [s]");
        w.dt = d;
      }
      sc.total_steps = steps ? std::uint64_t(*steps) : std::uint64_t(std::ceil(*duration / w.dt - 1e-9));
    }

    {
      static const toml::table empty;
      TableReader r(out_table ? *out_table : empty, "output", name);
      const std::int64_t n = std::int64_t(std::max<std::uint64_t>(sc.total_steps, 1));
      auto& o = sc.output;
      o.history_every = std::uint64_t(r.integer("history_every", std::max<std::int64_t>(1, n / 1000), 1, std::int64_t(1) << 50));
      // Frames by steps or by simulated time, one of them (the other 0 or not given, so that a
      // --set can switch a file's frame_every to frame_interval).
      o.frame_interval = r.number("frame_interval", 0.0, 0.0, kBig, "[s] of simulated time, >= 0 (0: frames by frame_every)");
      o.frame_every = std::uint64_t(
          r.integer("frame_every", o.frame_interval > 0 ? 0 : std::max<std::int64_t>(1, n / 50), 0, std::int64_t(1) << 50));
      if (o.frame_every > 0 && o.frame_interval > 0 && r.has("frame_every"))
        r.fail("frame_interval", "give frame_every [steps] or frame_interval [s], not both (set the other to 0)");
      o.checkpoint_every = std::uint64_t(r.integer("checkpoint_every", std::max<std::int64_t>(1, n / 10), 0, std::int64_t(1) << 50));
      o.checkpoints_kept = int(r.integer("checkpoints_kept", 3, 1, 1000));
      o.contacts = r.boolean("contacts", true);
      o.log_every = r.number("log_every", 10.0, 0.0, kBig, "[s] of wall time");
      r.finish();
    }
  }
};

}  // namespace

Scenario load_scenario(const std::string& text, const std::string& name, const std::vector<std::string>& overrides,
                       const Checkpoint* restart) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": invalid TOML: " << e.description();
    throw InputError(s.str());
  }
  for (const auto& o : overrides) apply_override(root, o);

  Scenario sc;
  sc.name = name;
  {
    std::ostringstream s;
    s << root;
    sc.text = s.str();
  }
  const std::string base_dir = std::filesystem::path(name).has_parent_path()
                                   ? std::filesystem::path(name).parent_path().string()
                                   : std::string(".");
  TableReader top(root, "", name);

  ScenarioReader(sc, root, top, name, base_dir, restart).read_all();
  return sc;
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open scenario file");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  return load_scenario(read_text(path), path, overrides);
}

std::vector<shapes::LevelSetShape> load_templates_file(const std::string& path, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(read_text(path), path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": invalid TOML: " << e.description();
    throw InputError(s.str());
  }
  for (const auto& o : overrides) apply_override(root, o);
  std::vector<shapes::LevelSetShape> templates;
  const toml::array* a = root["template"].as_array();
  if (!a) throw InputError(path + ": defines no [[template]]");
  const std::string base_dir =
      std::filesystem::path(path).has_parent_path() ? std::filesystem::path(path).parent_path().string() : std::string(".");
  TemplateCatalog catalog;
  catalog.read(*a, path, base_dir, templates);
  return templates;
}

}  // namespace grainlab::app
