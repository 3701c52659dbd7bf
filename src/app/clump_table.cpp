#include "app/clump_table.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "core/error.hpp"
#include "shapes/clump.hpp"

namespace grainlab::app {

ClumpShape read_clump_table(TableReader& r, int dimension, double thickness) {
  std::string name = r.string("name", std::nullopt);
  const bool planar = dimension == 2;
  const auto rows = r.number_rows("members", planar ? 3 : 4);
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double radius = rows[k].back();
    if (!(radius > 0))
      r.fail("members", "row " + std::to_string(k + 1) + ": the radius (last number) must be > 0 [m]; got " +
                            fmt::format("{}", radius) + "; rows are " + (planar ? "[x, y, r] (2D)" : "[x, y, z, r]"));
    centres.push_back({rows[k][0], rows[k][1], planar ? 0.0 : rows[k][2]});
    radii.push_back(radius);
  }
  const std::string how = r.choice("mass_properties", "union", {"union", "given", "polygon"});
  shapes::MassProperties mp;
  if (how != "polygon") {
    if (r.has("polygon")) r.fail("polygon", "only with mass_properties = \"polygon\"");
    r.known({"polygon"});
  }
  if (how == "polygon") {
    // The polygon the disc clump stands for (the crushable-polygon study): its exact area,
    // centroid and polar moment, as a plate of the run's thickness.
    if (!planar) r.fail("mass_properties", "\"polygon\" is for 2D runs (simulation.dimension = 2)");
    for (const char* k : {"volume", "centroid", "inertia"})
      if (r.has(k)) r.fail(k, "not with mass_properties = \"polygon\" (the polygon gives them)");
    r.known({"volume", "centroid", "inertia"});
    std::vector<Vec3> vertices;
    for (const auto& v : r.number_rows("polygon", 2)) vertices.push_back({v[0], v[1], 0});
    try {
      mp = shapes::polygon_mass(vertices, thickness);
    } catch (const InputError& e) {
      r.fail("polygon", e.what());
    }
  } else if (how == "union") {
    for (const char* k : {"volume", "centroid", "inertia"})
      if (r.has(k)) r.fail(k, "only with mass_properties = \"given\" (the union of the members is used now)");
    r.known({"volume", "centroid", "inertia"});
    mp = planar ? shapes::disc_union_mass(centres, radii, thickness) : shapes::sphere_union_mass(centres, radii);
  } else {
    mp.volume = r.number("volume", std::nullopt, 1e-300, 1e300, planar ? "[m^3] (area x thickness), > 0" : "[m^3], > 0");
    mp.centroid = r.vec3("centroid", std::nullopt);
    const auto t = r.numbers("inertia", 6);
    for (int k = 0; k < 6; ++k) mp.inertia[k] = t[k];
    const shapes::PrincipalFrame f = shapes::principal_axes(mp.inertia);
    const Vec3& m = f.moments;  // ascending
    if (!(m.x > 0) || m.x + m.y < m.z * (1 - 1e-9))
      r.fail("inertia", "is not the inertia tensor of a body: its principal moments per unit density (" + std::to_string(m.x) +
                            ", " + std::to_string(m.y) + ", " + std::to_string(m.z) +
                            " m^5) must be > 0 and each at most the sum of the other two; give [Ixx, Iyy, Izz, Ixy, Iyz, "
                            "Izx] about the centroid, per unit density (off-diagonal terms are the tensor's, minus the "
                            "products of inertia)");
    mp.principal = f.moments;
    mp.principal_frame = f.orientation;
  }
  return make_clump_shape(std::move(name), mp, centres, radii);
}

}  // namespace grainlab::app
