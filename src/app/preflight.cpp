#include "app/preflight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "protocols/biaxial.hpp"
#include "protocols/triaxial.hpp"
#include "sim/step.hpp"

namespace grainlab::app {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void initial_overlaps(const World& w, std::vector<Finding>& out) {
  const WorstOverlap o = worst_overlap(w);
  if (!(o.ratio > kMaxInitialOverlap)) return;
  std::size_t deep = 0;  // contacts over the warning limit
  const ParticleStore& ps = w.particles;
  for (std::size_t q = 0; q < w.contacts.size(); ++q)
    deep += w.contacts.overlap[q] > kMaxInitialOverlap * std::min(ps.radius[w.contacts.a[q]], ps.radius[w.contacts.b[q]]);
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q)
    deep += w.wall_contacts.overlap[q] > kMaxInitialOverlap * ps.radius[w.wall_contacts.particle[q]];
  const bool fatal = o.ratio > w.max_overlap_ratio;
  std::string m = fmt::format("at the start {}", describe_overlap(w, o));
  if (deep > 1) m += fmt::format(", and {} more contacts overlap by over {:.3g} %", deep - 1, 100 * kMaxInitialOverlap);
  m += fatal ? fmt::format(": beyond simulation.max_overlap_ratio = {:.3g}, the run would blow up at once", w.max_overlap_ratio)
             : ": the first steps will push them apart violently";
  m += o.wall ? "; keep [[generate]] regions and [[particle]] positions inside the walls (a region wider than its "
                "container places grains across the wall)"
              : "; place the particles apart (generated regions avoid overlaps between the grains they place, not "
                "with [[particle]] or [[load]] bodies)";
  out.push_back({fatal, m});
}

void outside_domain(const World& w, std::vector<Finding>& out) {
  const ParticleStore& ps = w.particles;
  std::size_t n = 0;
  std::uint32_t first = 0;
  for (const std::uint32_t i : ps.by_id)
    if (w.outside_domain(ps.pos[i]) && n++ == 0) first = i;
  if (n == 0) return;
  const Vec3& x = ps.pos[first];
  out.push_back({true, fmt::format("at the start particle {} is outside the domain (position {:.6g}, {:.6g}, {:.6g} m; domain "
                                   "{:.6g}, {:.6g}, {:.6g} to {:.6g}, {:.6g}, {:.6g} m){}: enlarge simulation.domain_min / "
                                   "domain_max or move the particles",
                                   ps.id[first], x.x, x.y, x.z, w.domain_lo.x, w.domain_lo.y, w.domain_lo.z, w.domain_hi.x,
                                   w.domain_hi.y, w.domain_hi.z, n > 1 ? fmt::format(", and {} more", n - 1) : "")});
}

void membrane(const Scenario& sc, std::vector<Finding>& out) {
  const World& w = sc.world;
  bonds::MembraneStability s;
  bool estimated = false;
  if (w.membrane.size() > 0) {
    s = bonds::membrane_stability(w.bonds, w.membrane, w.particles);
  } else if (sc.triaxial && !sc.triaxial->rigid_confinement) {
    estimated = true;
    s.pressure = sc.triaxial->cell_pressure;
    s.spacing = protocols::estimated_membrane_spacing(w, *sc.triaxial);
    s.bond_stiffness = sc.triaxial->bond_kn;
    s.needed = bonds::membrane_bond_stiffness_needed(s.pressure, s.spacing);
    if (!(s.spacing > 0)) {
      out.push_back({false, "the membrane's sphere spacing cannot be estimated before it is built (no spheres for "
                            "method \"outer_layer\", or a specimen too low for a lattice); the run tests the membrane "
                            "rule (docs/models/membrane.md#stability) when it builds the membrane"});
      return;
    }
  } else {
    return;
  }
  const protocols::MembraneVerdict v = protocols::judge_membrane(s, estimated);
  if (!v.message.empty()) out.push_back({v.error, v.message});
}

// A container far wider than the grains: lengths in the wrong unit, most likely.
void container(const World& w, double r_median, std::vector<Finding>& out) {
  if (!(r_median > 0)) return;
  const double limit = kMaxContainerRadii * r_median;
  auto report = [&](const std::string& what, double span, const std::string& value) {
    if (span > limit)
      out.push_back({false, fmt::format("{} is {:.3g} grain radii across ({}; the grains' median radius is {:.3g} m): is a "
                                        "length in the wrong unit? (warned above {:.0f} radii)",
                                        what, span / r_median, value, r_median, kMaxContainerRadii)});
  };
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& a = w.walls[k];
    if (!a.active) continue;
    if (a.kind == WallKind::Cylinder) {
      report(fmt::format("wall \"{}\"", a.name), 2 * a.radius, fmt::format("radius {:.3g} m", a.radius));
    } else if (a.kind == WallKind::Mesh) {
      Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
      Vec3 hi = -1.0 * lo;
      for (const Vec3& v : w.meshes[a.mesh].mesh.vertices)
        for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], v[d]); hi[d] = std::max(hi[d], v[d]); }
      const Vec3 e = hi - lo;
      const double span = std::max({e.x, e.y, e.z});
      report(fmt::format("wall \"{}\"", a.name), span, fmt::format("{:.3g} m wide", span));
    } else {
      for (std::size_t j = k + 1; j < w.walls.size(); ++j) {  // facing planes: the gap between them
        const Wall& b = w.walls[j];
        if (!b.active || b.kind != WallKind::Plane || dot(a.normal, b.normal) > -1 + 1e-9) continue;
        const double gap = std::fabs(dot(b.point - a.point, a.normal));
        report(fmt::format("the gap between walls \"{}\" and \"{}\"", a.name, b.name), gap, fmt::format("{:.3g} m", gap));
      }
    }
  }
}

// The stress the grains are expected to carry [Pa], and what sets it.
std::pair<double, std::string> expected_stress(const Scenario& sc) {
  const World& w = sc.world;
  double stress = 0;
  std::string why;
  if (sc.triaxial) {  // mean stress p (1 + (R - 1) / 3) at a dense specimen's peak stress ratio R ~ 4
    stress = 2 * sc.triaxial->cell_pressure;
    why = fmt::format("2 x the cell pressure {:.3g} Pa, the mean stress at a dense specimen's peak", sc.triaxial->cell_pressure);
  }
  const double g = norm(w.integration.gravity);
  if (g > 0) {  // the weight of the column: rho (1 - 0.4) g H
    const Vec3 down = w.integration.gravity / g;
    double lo = std::numeric_limits<double>::max(), hi = -lo, rho = 0;
    const ParticleStore& ps = w.particles;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.fixed[i] == kFixAll && ps.body[i] == ParticleStore::kNoBody) continue;
      const double h = dot(ps.pos[i], down);
      lo = std::min(lo, h - ps.radius[i]);
      hi = std::max(hi, h + ps.radius[i]);
      rho = std::max(rho, w.materials[ps.material[i]].density);
    }
    const double weight = hi > lo ? rho * 0.6 * g * (hi - lo) : 0;
    if (weight > stress) {
      stress = weight;
      why = fmt::format("the weight of the grains' column, {:.3g} m high", hi - lo);
    }
  }
  return {stress, why};
}

// Overlaps at the expected mean stress p: the mean contact force of a packing is
// pi d^2 p / (Z phi) (from Love's formula; Z ~ 5.5 contacts per grain, solid fraction phi ~
// 0.6), about p d^2 for grains of the median diameter d of each material (2D: p d t).
void stiffness(const Scenario& sc, const std::vector<std::vector<double>>& sizes, std::vector<Finding>& out) {
  const World& w = sc.world;
  const auto [stress, why] = expected_stress(sc);
  if (!(stress > 0)) return;
  const bool hertz = std::holds_alternative<contact::normal::Hertz>(w.law.normal);
  for (std::size_t m = 0; m < sizes.size(); ++m) {
    const double r = median(sizes[m]);
    if (!(r > 0)) continue;
    const contact::PairParams& p = w.pair_table(std::uint32_t(m), std::uint32_t(m));
    const double force = w.dimension == 2 ? stress * 2 * r * w.thickness : stress * 4 * r * r;
    const double r_eff = r / 2;
    double overlap = 0;
    std::string law;
    if (hertz) {
      if (!(p.e_star > 0)) continue;
      overlap = std::cbrt(9 * force * force / (16 * r_eff * p.e_star * p.e_star));
      law = fmt::format("Young's modulus {:.3g} Pa", w.materials[m].youngs_modulus);
    } else {
      const double kn = p.kn + 2 * p.kn_r * r_eff;
      if (!(kn > 0)) continue;
      overlap = force / kn;
      law = fmt::format("normal stiffness {:.3g} N/m", kn);
    }
    if (overlap / r > kMaxExpectedOverlap)
      out.push_back({false, fmt::format("material \"{}\": at the expected stress of {:.3g} Pa ({}) two grains of radius {:.3g} m "
                                        "overlap by about {:.3g} m ({:.3g} % of the radius) with its {}: the contacts are too "
                                        "soft for the loads (a unit slip?); above a few per cent the packing is distorted "
                                        "(warned above {:.3g} %)",
                                        w.materials[m].name, stress, why, r, overlap, 100 * overlap / r, law,
                                        100 * kMaxExpectedOverlap)});
  }
}

}  // namespace

std::optional<PatchEstimate> level_set_patches(const Scenario& sc) {
  constexpr double kPi = 3.14159265358979323846;
  const World& w = sc.world;
  if (w.templates.empty()) return std::nullopt;
  const auto [stress, why] = expected_stress(sc);
  if (!(stress > 0)) return std::nullopt;
  const ParticleStore& ps = w.particles;
  std::vector<std::uint32_t> material_of(w.templates.size(), ParticleStore::kNoSlot);  // of its first grain
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.shape[i] != ParticleStore::kSphere && material_of[ps.shape[i]] == ParticleStore::kNoSlot)
      material_of[ps.shape[i]] = ps.material[i];
  const contact::LevelSetOptions& ls = w.law.levelset;
  const bool hertz = std::holds_alternative<contact::normal::Hertz>(w.law.normal);
  // The grains as they are sheared: a grown specimen's at full size.
  const std::vector<shapes::LevelSetShape>& templates =
      sc.triaxial && sc.triaxial->grown_specimen ? sc.triaxial->full_templates : w.templates;
  struct Row { double overlap, a, spacing, ratio, nodes; std::size_t t; };
  std::vector<Row> rows;
  for (std::size_t t = 0; t < templates.size(); ++t) {
    if (material_of[t] == ParticleStore::kNoSlot) continue;
    const shapes::LevelSetShape& s = templates[t];
    const contact::PairParams& p = w.pair_table(material_of[t], material_of[t]);
    double area = 0;
    for (const shapes::SurfaceNode& n : s.nodes) area += n.area;
    const double node_area = area / double(s.nodes.size());
    const double r = s.equivalent_radius, r_eff = r / 2, force = stress * 4 * r * r;
    const double kn = p.kn + 2 * p.kn_r * r_eff;
    double overlap = 0;  // the lens of two spheres holds V = pi R* delta^2
    if (ls.law == contact::LevelSetLaw::NodeSprings) {  // F = kn sum d = kn V / node area
      if (kn > 0) overlap = std::sqrt(force * node_area / (kn * kPi * r_eff));
    } else if (ls.law == contact::LevelSetLaw::NodeVolume) {  // F = kn V / A_ref
      if (kn > 0) overlap = std::sqrt(force * ls.node_area / (kn * kPi * r_eff));
    } else if (hertz) {
      if (p.e_star > 0) overlap = std::cbrt(9 * force * force / (16 * r_eff * p.e_star * p.e_star));
    } else if (kn > 0) {
      overlap = force / kn;
    }
    if (!(overlap > 0)) continue;
    const double a = std::sqrt(r_eff * overlap), spacing = std::sqrt(node_area);
    rows.push_back({overlap, a, spacing, a / spacing, kPi * a * a / node_area, t});
  }
  if (rows.empty()) return std::nullopt;
  auto med = [&](double Row::*f) {
    std::vector<double> v;
    for (const Row& r : rows) v.push_back(r.*f);
    return median(v);
  };
  PatchEstimate e;
  e.stress = stress;
  e.why = why;
  e.overlap = med(&Row::overlap);
  e.patch_radius = med(&Row::a);
  e.spacing = med(&Row::spacing);
  e.spacings = med(&Row::ratio);
  e.nodes = med(&Row::nodes);
  const Row& least = *std::min_element(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.ratio < y.ratio; });
  e.least_spacings = least.ratio;
  e.least_template = templates[least.t].name;
  return e;
}

std::vector<Finding> preflight(const Scenario& sc, bool fresh) {
  const World& w = sc.world;
  std::vector<Finding> out;
  if (fresh) {
    outside_domain(w, out);
    initial_overlaps(w, out);
  }
  membrane(sc, out);
  if (sc.biaxial && fresh) {  // (the boundary is built mid-run: its time step checked now)
    const protocols::BoundaryStep b = protocols::boundary_time_step(w, *sc.biaxial, sc.biaxial->growth_from);
    if (!b.message.empty()) out.push_back({true, b.message});
  }
  // Grain sizes by material, without the membrane's spheres (their own group).
  std::uint32_t membrane_group = 0;
  for (const auto& t : w.membrane.vertex) membrane_group = w.particles.group[t[0]];
  std::vector<std::vector<double>> sizes(w.materials.size());
  std::vector<double> all;
  for (std::uint32_t i = 0; i < w.particles.size(); ++i) {
    if (membrane_group != 0 && w.particles.group[i] == membrane_group) continue;
    sizes[w.particles.material[i]].push_back(w.size_of(i));
    if (w.particles.body[i] == ParticleStore::kNoBody) all.push_back(w.size_of(i));
  }
  // (a clump is one grain: its volume-equivalent radius, not its members')
  constexpr double kPi = 3.14159265358979323846;
  for (std::size_t c = 0; c < w.clumps.size(); ++c) {
    const double v = w.clumps.volume[c];
    all.push_back(w.dimension == 2 ? std::sqrt(v / (kPi * w.thickness)) : std::cbrt(3 * v / (4 * kPi)));
  }
  container(w, median(all), out);
  for (std::size_t m = 0; m < w.materials.size(); ++m) {
    const double rho = w.materials[m].density;
    if (!sizes[m].empty() && (rho < kMinDensity || rho > kMaxDensity))
      out.push_back({false, fmt::format("material \"{}\": density = {:.6g} kg/m^3 is outside {:.0f} to {:.0f} kg/m^3 (g/cm^3 "
                                        "for kg/m^3?)",
                                        w.materials[m].name, rho, kMinDensity, kMaxDensity)});
  }
  if (sc.triaxial && !sc.triaxial->rigid_confinement && !sc.triaxial->outer_layer &&
      (sc.triaxial->membrane_density < kMinDensity || sc.triaxial->membrane_density > kMaxDensity))
    out.push_back({false, fmt::format("triaxial.membrane.density = {:.6g} kg/m^3 is outside {:.0f} to {:.0f} kg/m^3",
                                      sc.triaxial->membrane_density, kMinDensity, kMaxDensity)});
  stiffness(sc, sizes, out);
  if (const auto e = level_set_patches(sc); e && e->least_spacings < kMinPatchSpacings)
    out.push_back({false, fmt::format("level-set contacts are under-resolved: at the expected stress of {:.3g} Pa ({}) the contact "
                                      "patch of two grains of template \"{}\" has a radius of {:.3g} node spacings (median over "
                                      "templates {:.3g}: patch {:.3g} m, node spacing {:.3g} m, about {:.3g} nodes in a patch); "
                                      "below {:.3g} spacings the force depends on where the nodes fall: give the templates more "
                                      "surface_nodes (about {:.2g}x for {:.3g} spacings) or see docs/models/levelset.md#resolution",
                                      e->stress, e->why, e->least_template, e->least_spacings, e->spacings, e->patch_radius,
                                      e->spacing, e->nodes, kMinPatchSpacings,
                                      std::pow(kMinPatchSpacings / e->least_spacings, 2), kMinPatchSpacings)});
  return out;
}

}  // namespace grainlab::app
