#include "app/triaxial_table.hpp"

#include <string>

namespace grainlab::app {

std::uint32_t wall_named(TableReader& r, const World& w, const char* key, const char* def) {
  const std::string name = r.string(key, std::string(def));
  std::string names;
  for (std::size_t i = 0; i < w.walls.size(); ++i) {
    if (w.walls[i].name == name) return std::uint32_t(i);
    names += (names.empty() ? "\"" : ", \"") + w.walls[i].name + "\"";
  }
  r.fail(key, "no [[wall]] named \"" + name + "\"; defined: " + (names.empty() ? "none" : names));
}

protocols::TriaxialDef read_triaxial_table(TableReader& r, const World& w) {
  protocols::TriaxialDef d;
  d.bottom_platen = wall_named(r, w, "bottom_platen", "bottom");
  d.top_platen = wall_named(r, w, "top_platen", "top");
  d.mould = wall_named(r, w, "mould", "mould");
  d.cell_pressure = r.number("cell_pressure", std::nullopt, 1e-300, 1e12, "[Pa], > 0");
  d.strain_rate = r.number("axial_strain_rate", 0.01, 0.0, 1e6, "[1/s], >= 0 (compression)");
  d.target_axial_strain = r.number("target_axial_strain", 0.1, 0.0, 0.9, "[-], 0 to 0.9");
  d.frame_every_strain = r.number("frame_every_strain", 0.01, 0.0, 0.9, "[-], 0 to 0.9 (0: frames by [output] frame_every only)");
  d.tolerance = r.number("tolerance", 0.02, 1e-6, 0.5, "[-]: |sigma / cell_pressure - 1| that counts as reached");
  d.creep_tolerance = r.number("creep_tolerance", 1e-4, 1e-9, 0.1, "[-]: relative volume change allowed over settle_steps");
  d.settle_steps = std::uint64_t(r.integer("settle_steps", 200, 1, std::int64_t(1) << 40));
  d.servo_factor = r.number("servo_factor", 0.2, 1e-6, 1.0, "share of (force error / platen contact stiffness) moved per step");
  d.max_platen_speed = r.number("max_platen_speed", 0.1, 1e-300, 1e6, "[m/s], > 0");
  if (r.has("compaction_friction"))
    d.compaction_friction = r.number("compaction_friction", std::nullopt, 0.0, 1e3, ">= 0: grain friction while compacting");
  r.known({"compaction_friction"});
  d.target_porosity = r.number("target_porosity", 0.0, 0.0, 0.99, "[-], 0 to 0.99 (0: none)");
  const std::string start = r.choice("start", "compaction", {"compaction", "given", "grown"});
  d.given_specimen = start == "given";
  d.grown_specimen = start == "grown";
  if (d.given_specimen)
    for (const char* k : {"compaction_friction", "target_porosity"})
      if (r.has(k)) r.fail(k, "belongs to the compaction stage, which start = \"given\" skips; remove it");
  if (d.grown_specimen) {
    d.growth_from = r.number("growth_from", 0.6, 0.05, 1.0, "[-]: the size the grains are placed at, a fraction of their own, 0.05 to 1");
    d.growth_steps = std::uint64_t(r.integer("growth_steps", 10000, 1, std::int64_t(1) << 40));
  } else {
    for (const char* k : {"growth_from", "growth_steps"})
      if (r.has(k)) r.fail(k, "belongs to start = \"grown\"; remove it or set start = \"grown\"");
    r.known({"growth_from", "growth_steps"});
  }
  d.platen_rotation = r.boolean("platen_rotation", false);
  d.symmetric_loading = r.choice("loading", "top", {"top", "symmetric"}) == "symmetric";
  d.pivot_arm = r.number("pivot_arm", 0.0, 0.0, 1e3, "[m], >= 0 (0: the mould radius)");
  d.platen_inertia = r.number("platen_inertia", 0.0, 0.0, 1e30, "[kg m^2], >= 0 (0: a steel disk)");
  // The platen as a solid cylinder whose top face holds the ram tip (the study's Table 1).
  if (r.has("platen_radius") || r.has("platen_height") || r.has("platen_density")) {
    const double radius = r.number("platen_radius", std::nullopt, 1e-300, 1e3, "[m], > 0");
    const double height = r.number("platen_height", std::nullopt, 1e-300, 1e3, "[m], > 0");
    const double density = r.number("platen_density", std::nullopt, 1e-12, 1e30, "[kg/m^3], > 0");
    if (!d.platen_rotation) r.fail("platen_radius", "the platen's size and density give its inertia for platen_rotation = true; set it or remove them");
    if (d.platen_inertia > 0) r.fail("platen_inertia", "give platen_inertia or platen_radius, platen_height and platen_density, not both");
    if (d.pivot_arm > 0 && d.pivot_arm != height)
      r.fail("pivot_arm", "with platen_height the ram tip is on the platen's top face: pivot_arm = platen_height; remove pivot_arm");
    d.pivot_arm = height;
    d.platen_inertia = disk_inertia_about_face(radius, height, density);
  }
  const std::string confinement = r.choice("confinement", "membrane", {"membrane", "rigid"});
  d.rigid_confinement = confinement == "rigid";
  const toml::table* mt = r.table("membrane");
  if (d.rigid_confinement) {
    if (mt) r.fail("membrane", "confinement = \"rigid\" has no membrane; remove [triaxial.membrane]");
    if (d.platen_rotation) r.fail("platen_rotation", "not available with confinement = \"rigid\"");
    r.finish();
    return d;
  }
  if (!mt) r.fail("membrane", "missing [triaxial.membrane] (spheres, sphere_radius, material, ...)");
  TableReader m(*mt, r.path() + ".membrane", r.file());
  d.outer_layer = m.choice("method", "around", {"around", "outer_layer"}) == "outer_layer";
  if (d.outer_layer) {
    for (const char* k : {"spheres", "sphere_radius", "density"})
      if (m.has(k)) m.fail(k, "not used by method = \"outer_layer\" (the layer's spheres keep their sizes and masses); remove it");
    if (m.has("fit")) m.fail("fit", "only for method = \"around\" (the layer is the specimen's surface); remove it");
    d.layer_thickness = m.number("layer_thickness", 0.0, 0.0, 1e3, "[m], >= 0 (0: the spheres' mean radius)");
  } else {
    if (m.has("layer_thickness")) m.fail("layer_thickness", "only for method = \"outer_layer\"; remove it");
    d.membrane_spheres = std::size_t(m.integer("spheres", 0, 0, 10'000'000));
    if (d.membrane_spheres > 0 && d.membrane_spheres < 60)
      m.fail("spheres", "at least 60 (or 0: neighbours touching); got " + std::to_string(d.membrane_spheres));
    d.membrane_sphere_radius = m.number("sphere_radius", 0.0, 0.0, 1e3, "[m], >= 0 (0: 0.044 x the mould radius)");
    d.membrane_density = m.number("density", 1000, 1e-12, 1e30, "[kg/m^3]");
    d.membrane_fit_specimen = m.choice("fit", "cylinder", {"cylinder", "specimen"}) == "specimen";
  }
  {
    const std::string mat = m.string("material", std::nullopt);
    bool found = false;
    std::string names;
    for (std::size_t i = 0; i < w.materials.size(); ++i) {
      if (w.materials[i].name == mat) { d.membrane_material = std::uint32_t(i); found = true; }
      names += (names.empty() ? "\"" : ", \"") + w.materials[i].name + "\"";
    }
    if (!found) m.fail("material", "unknown material \"" + mat + "\"; defined: " + names);
  }
  d.bond_kn = m.number("bond_normal_stiffness", 100, 0.0, 1e30, "[N/m]");
  d.bond_ks = m.number("bond_shear_stiffness", d.bond_kn, 0.0, 1e30, "[N/m]");
  d.bond_tensile_strength = m.number("bond_tensile_strength", 0.0, 0.0, 1e30, "[N], >= 0 (0: unbreakable)");
  d.bond_shear_strength = m.number("bond_shear_strength", 0.0, 0.0, 1e30, "[N], >= 0 (0: unbreakable)");
  d.end_rows_fixed = m.choice("end_rows", "free_radially", {"free_radially", "fixed"}) == "fixed";
  m.finish();
  r.finish();
  return d;
}

}  // namespace grainlab::app
