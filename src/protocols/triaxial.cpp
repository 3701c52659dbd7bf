#include "protocols/triaxial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "contact/mixing.hpp"
#include "core/error.hpp"
#include "protocols/friction.hpp"
#include "protocols/servo.hpp"
#include "sim/step.hpp"

namespace grainlab::protocols {

using scenarios::build_membrane;
using scenarios::choose_membrane_counts;
using scenarios::LayerMembraneDef;
using scenarios::MembraneDef;
using scenarios::turn_layer_into_membrane;

namespace {

constexpr double kPi = 3.14159265358979323846;
// The unbalanced-force ratio below which a grown specimen counts as relaxed (YADE's triaxial
// scripts take 0.01-0.05 as static).
constexpr double kGrowthRelaxed = 0.05;
constexpr std::uint8_t kStateVersion = 6;  // of save_triaxial's bytes; 4: membrane rows by stable id; 5: top_start; 6: growth stage

// Platen loads leave out the membrane's spheres (contact group st.membrane.group): an
// outer-layer membrane's spheres touch the platens too.
Servo servo_of(const TriaxialDef& def) { return {def.servo_factor, def.max_platen_speed}; }

}  // namespace

namespace {
// Distance between the platens along the bottom platen's normal [m].
double platen_gap(const World& w, const TriaxialDef& def) {
  const Wall& bottom = w.walls[def.bottom_platen];
  return dot(w.walls[def.top_platen].point - bottom.point, bottom.normal);
}

bool is_membrane_material(const TriaxialDef& def, std::size_t material) {
  return !def.rigid_confinement && material == def.membrane_material;
}

// The compaction friction on every material but the membrane's (protocols/friction.hpp).
void compaction_friction_on(World& w, const TriaxialDef& def, TriaxialState& st) {
  apply_compaction_friction(w, st.compaction_friction, def.rigid_confinement ? kNoMaterial : std::size_t(def.membrane_material),
                            st.own_friction);
}

// Volume of the grains outside contact group `skip` (if not 0) [m^3], clumps included;
// overlaps are not subtracted.
double solid_volume(const World& w, std::uint32_t skip) {
  const ParticleStore& ps = w.particles;
  double v = 0;
  for (double c : w.clumps.volume) v += c;  // (their members are held, kFixAll, and skipped below)
  for (const std::uint32_t i : ps.by_id) {  // (sums in id order: independent of the storage order)
    if (ps.fixed[i] == kFixAll || (skip != 0 && ps.group[i] == skip)) continue;
    const double r = w.size_of(i);
    v += 4.0 / 3.0 * kPi * r * r * r;
  }
  return v;
}

// Method (a)'s lattice for platens `gap` apart. By default the LS-DEM study's proportions:
// spheres of 0.044 x the mould radius (0.22 mm for its 10 mm specimen), neighbours touching.
MembraneDef lattice_def(const World& w, const TriaxialDef& def, double gap) {
  const Wall& bottom = w.walls[def.bottom_platen];
  const Wall& mould = w.walls[def.mould];
  const double rm = def.membrane_sphere_radius > 0 ? def.membrane_sphere_radius : 0.044 * mould.radius;
  MembraneDef md;
  md.base_center = {mould.point.x, mould.point.y, bottom.point.z + rm};
  md.radius = mould.radius + rm;
  md.height = gap - 2 * rm;
  if (!(md.height > 4 * rm)) throw InputError("triaxial: the platens are too close for a membrane");
  md.sphere_radius = rm;
  md.density = def.membrane_density;
  md.material = def.membrane_material;
  md.bond_kn = def.bond_kn;
  md.bond_ks = def.bond_ks;
  choose_membrane_counts(md, def.membrane_spheres);
  return md;
}

// Mean radius of the free spheres (0 if none) [m].
double mean_sphere_radius(const World& w) {
  double r = 0;
  std::size_t n = 0;
  for (const std::uint32_t i : w.particles.by_id)
    if (w.particles.shape[i] == ParticleStore::kSphere && w.particles.fixed[i] != kFixAll) { r += w.particles.radius[i]; ++n; }
  return n == 0 ? 0.0 : r / double(n);
}

// A given specimen (given_specimen): the platens moved to touch its ends and the mould, the
// cylinder the membrane is fitted to, to its outer radius about the mould's axis, from the
// grains' surfaces (spheres: their radii; level-set grains: their surface nodes).
void fit_to_specimen(World& w, const TriaxialDef& def) {
  const ParticleStore& ps = w.particles;
  Wall& mould = w.walls[def.mould];
  double z_lo = 1e300, z_hi = -1e300, r_out = 0;
  auto take = [&](const Vec3& x, double r) {
    z_lo = std::min(z_lo, x.z - r);
    z_hi = std::max(z_hi, x.z + r);
    r_out = std::max(r_out, std::hypot(x.x - mould.point.x, x.y - mould.point.y) + r);
  };
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.fixed[i] == kFixAll && ps.body[i] == ParticleStore::kNoBody) continue;
    if (ps.shape[i] == ParticleStore::kSphere) {
      take(ps.pos[i], ps.radius[i]);
      continue;
    }
    for (const shapes::SurfaceNode& n : w.templates[ps.shape[i]].nodes) take(ps.pos[i] + rotate(ps.ori[i], n.position()), 0.0);
  }
  if (!(r_out > 0) || !(z_hi > z_lo)) throw InputError("triaxial: start = \"given\" needs a specimen of particles");
  w.walls[def.bottom_platen].point.z = z_lo;
  w.walls[def.top_platen].point.z = z_hi;
  mould.radius = r_out;
  const double margin = 0.05 * (z_hi - z_lo);  // (the mould is off from now on; kept consistent)
  mould.point.z = mould.normal.z > 0 ? z_lo - margin : z_hi + margin;
  mould.length = z_hi - z_lo + 2 * margin;
}

// A grown start's first step: the top platen where the full-size grains fill the mould at
// target_porosity (the grains' current top if that is higher, or if no target is set).
void place_top_platen_for_growth(World& w, const TriaxialDef& def, const TriaxialState& st) {
  const ParticleStore& ps = w.particles;
  double z_top = -1e300;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.fixed[i] != kFixAll || ps.body[i] != ParticleStore::kNoBody) z_top = std::max(z_top, ps.pos[i].z + ps.radius[i]);
  Wall& top = w.walls[def.top_platen];
  const Wall& bottom = w.walls[def.bottom_platen];
  const Wall& mould = w.walls[def.mould];
  double z = z_top;
  if (def.target_porosity > 0) {
    const double s0 = def.growth_from, full = st.solid_volume / (s0 * s0 * s0);
    z = std::max(z, bottom.point.z + full / ((1 - def.target_porosity) * kPi * mould.radius * mould.radius));
  }
  top.point.z = z;
  w.neighbors.invalidate();
}

// The mean stress the grains' pair contacts carry, (1 / 3V) sum f . d over the mould's
// contents [Pa], compression positive. Growth is gated by it rather than by the platen's load:
// in a tall specimen brought to rest at every increment, the platen feels a jammed interior
// only after many increments, by when the overlaps (and the stress) far exceed their target.
double interior_mean_stress(const World& w, const TriaxialDef& def) {
  const ParticleStore& ps = w.particles;
  const PairContacts& c = w.contacts;
  double sum = 0;
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] > 0) sum += dot(c.force[q], ps.pos[c.a[q]] - ps.pos[c.b[q]]);
  });
  const double r = w.walls[def.mould].radius;
  return sum / (3 * kPi * r * r * platen_gap(w, def));
}

// One growth increment: the templates at `to` of their full size, every free body's radius,
// mass and inertia scaled from `from`, the neighbour lists rebuilt at the next step (the
// near-node lists with them), and the grains brought to rest. An increment of size is a jump
// of overlap whose elastic energy would otherwise come back as speed (some 10x the growth's
// own): collisions are elastic without contact damping and local damping does not slow a free
// grain, so the packing would heat up into a gas. At rest after each increment it relaxes
// instead, as in the grow-and-relax protocols of jamming studies (O'Hern et al. 2003).
void grow_specimen(World& w, const TriaxialDef& def, double from, double to) {
  set_grown_templates(w, def, to);
  const double f = to / from, f3 = f * f * f, f5 = f3 * f * f;
  ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.fixed[i] == kFixAll && ps.body[i] == ParticleStore::kNoBody) continue;
    ps.radius[i] = ps.shape[i] == ParticleStore::kSphere ? f * ps.radius[i] : w.templates[ps.shape[i]].bounding_radius;
    ps.mass[i] *= f3;
    ps.inertia[i] = f5 * ps.inertia[i];
    ps.vel[i] = {};
    ps.omega[i] = {};
  }
  update_derived(w);
  w.neighbors.invalidate();
}
}  // namespace

void set_grown_templates(World& w, const TriaxialDef& def, double scale) {
  if (def.full_templates.size() != w.templates.size())
    throw InputError("triaxial: start = \"grown\" with templates added during the run");
  for (std::size_t t = 0; t < w.templates.size(); ++t)
    w.templates[t] = scale == 1.0 ? def.full_templates[t] : shapes::scaled(def.full_templates[t], scale, def.full_templates[t].name);
}

const char* stage_name(TriaxialStage s) {
  switch (s) {
    case TriaxialStage::Growth: return "growth";
    case TriaxialStage::Compaction: return "compaction";
    case TriaxialStage::Isotropic: return "isotropic";
    case TriaxialStage::Shear: return "shear";
    case TriaxialStage::Done: return "done";
  }
  return "?";
}

TriaxialState start_triaxial(const World& w, const TriaxialDef& def) {
  const std::size_t nw = w.walls.size();
  if (def.bottom_platen >= nw || def.top_platen >= nw || def.mould >= nw)
    throw InputError("triaxial: platen or mould wall index out of range");
  const Wall& bottom = w.walls[def.bottom_platen];
  const Wall& top = w.walls[def.top_platen];
  const Wall& mould = w.walls[def.mould];
  if (bottom.kind != WallKind::Plane || top.kind != WallKind::Plane || std::fabs(bottom.normal.z - 1) > 1e-9 ||
      std::fabs(top.normal.z + 1) > 1e-9)
    throw InputError("triaxial: the platens must be planes with normals +z (bottom) and -z (top)");
  if (mould.kind != WallKind::Cylinder || !mould.inside || std::fabs(std::fabs(mould.normal.z) - 1) > 1e-9)
    throw InputError("triaxial: the mould must be a vertical cylinder with the specimen inside");
  if (def.membrane_sphere_radius < 0) throw InputError("triaxial: membrane sphere radius must be >= 0 (0: the default)");
  if (def.target_porosity < 0 || def.target_porosity >= 1) throw InputError("triaxial: target porosity must be in [0, 1)");
  if (def.grown_specimen && !(def.growth_from > 0 && def.growth_from <= 1))
    throw InputError("triaxial: growth_from must be in (0, 1]");
  TriaxialState st;
  st.stage = def.grown_specimen ? TriaxialStage::Growth : TriaxialStage::Compaction;
  st.top_start = top.point;
  st.height0 = dot(top.point - bottom.point, bottom.normal);
  st.volume0 = kPi * mould.radius * mould.radius * st.height0;
  st.solid_volume = solid_volume(w, 0);
  st.compaction_friction = def.compaction_friction;
  if (def.grown_specimen) st.growth_scale = def.growth_from;
  if (def.target_porosity > 0 && st.compaction_friction < 0)  // start from the grains' own
    for (std::size_t i = 0; i < w.materials.size(); ++i)
      if (!is_membrane_material(def, i)) st.compaction_friction = std::max(st.compaction_friction, w.materials[i].friction);
  return st;
}

double estimated_membrane_spacing(const World& w, const TriaxialDef& def) {
  if (def.outer_layer) return 2 * mean_sphere_radius(w);
  const Wall& mould = w.walls[def.mould];
  const double porosity = def.target_porosity > 0 ? def.target_porosity : 0.4;
  const double s = def.grown_specimen ? def.growth_from : 1.0;  // (before the run; a grown specimen: at its full size)
  const double gap = solid_volume(w, 0) / (s * s * s) / (kPi * mould.radius * mould.radius * (1 - porosity));
  try {
    const MembraneDef md = lattice_def(w, def, gap);
    // The mean bond length: one bond around per sphere, two to the row above (not from the top row).
    const double n = double(md.around), rows = double(md.rows), dz = md.height / (rows - 1);
    const double around = 2 * md.radius * std::sin(kPi / n), half = 2 * md.radius * std::sin(kPi / (2 * n));  // chords
    return (rows * around + 2 * (rows - 1) * std::sqrt(half * half + dz * dz)) / (3 * rows - 2);
  } catch (const InputError&) {
    return 0;  // (a specimen too low for a membrane: the run says so when it builds one)
  }
}

MembraneVerdict judge_membrane(const bonds::MembraneStability& s, bool estimated) {
  MembraneVerdict v;
  if (!(s.spacing > 0) || s.bond_stiffness >= s.needed) return v;
  const double ps = std::fabs(s.pressure) * s.spacing;
  v.error = s.bond_stiffness < ps;
  v.message = fmt::format(
      "the membrane is {}: bond stiffness {:.3g} N/m {} cell pressure x sphere spacing = {:.3g} Pa x {:.3g} m{} = {:.3g} N/m; "
      "the rule (docs/models/membrane.md#stability) asks for k_n >= {} x p x spacing = {:.3g} N/m: set "
      "triaxial.membrane.bond_normal_stiffness (and bond_shear_stiffness) to {:.3g} or more, or lower the cell pressure",
      v.error ? "too soft to hold the cell pressure (it would wrinkle and let grains through)"
              : "close to its stability limit",
      s.bond_stiffness, v.error ? "<" : fmt::format("is within {:.0f} % of", 100 * (bonds::kMembraneStiffnessRule - 1)),
      s.pressure, s.spacing, estimated ? " (estimated)" : "", ps,
      bonds::kMembraneStiffnessRule, s.needed, s.needed);
  return v;
}

void build_triaxial_membrane(World& w, const TriaxialDef& def, TriaxialState& st) {
  restore_own_friction(w, st.own_friction);
  if (def.rigid_confinement) {  // the mould stays, its radius becomes servo-controlled
    st.stage = TriaxialStage::Isotropic;
    st.settled_checks = 0;
    const TriaxialMeasures m = measure_triaxial(w, def, st);
    st.height0 = m.height;
    st.volume0 = m.volume;
    return;
  }
  const Wall& bottom = w.walls[def.bottom_platen];
  const Wall& top = w.walls[def.top_platen];
  Wall& mould = w.walls[def.mould];
  std::uint32_t group = 0;
  for (std::uint32_t g : w.particles.group) group = std::max(group, g);
  if (def.outer_layer) {  // method (b)
    LayerMembraneDef ld;
    ld.axis_point = mould.point;
    ld.radius = mould.radius;
    ld.thickness = def.layer_thickness;
    if (!(ld.thickness > 0)) {  // the spheres' mean radius
      ld.thickness = mean_sphere_radius(w);
      if (!(ld.thickness > 0)) throw InputError("triaxial: membrane method \"outer_layer\" needs a specimen of spheres");
    }
    ld.material = def.membrane_material;
    ld.group = group + 1;
    ld.bond_kn = def.bond_kn;
    ld.bond_ks = def.bond_ks;
    ld.tensile_strength = def.bond_tensile_strength;
    ld.shear_strength = def.bond_shear_strength;
    st.membrane = turn_layer_into_membrane(ld, w.particles, w.bonds, w.membrane);
    st.solid_volume = solid_volume(w, st.membrane.group);
    w.pair_table = contact::build_pair_table(w.materials, w.material_pairs, w.law);
  } else {  // method (a)
    MembraneDef md = lattice_def(w, def, top.point.z - bottom.point.z);
    md.group = group + 1;
    if (def.membrane_fit_specimen) {
      const ParticleStore& ps = w.particles;
      for (const std::uint32_t i : ps.by_id) {
        if (ps.fixed[i] == kFixAll || ps.group[i] != 0) continue;
        if (ps.shape[i] != ParticleStore::kSphere || ps.body[i] != ParticleStore::kNoBody)
          throw InputError("triaxial: membrane fit = \"specimen\" needs a specimen of spheres (not clumps or level-set grains); "
                           "use fit = \"cylinder\"");
        md.fit_centres.push_back(ps.pos[i]);
        md.fit_radii.push_back(ps.radius[i]);
      }
    }
    st.membrane = build_membrane(md, w.particles, w.bonds, w.membrane);
    if (def.bond_tensile_strength > 0 || def.bond_shear_strength > 0)
      for (std::size_t q = 0; q < w.bonds.size(); ++q) {
        w.bonds.tensile_strength[q] = def.bond_tensile_strength;
        w.bonds.shear_strength[q] = def.bond_shear_strength;
      }
  }
  // End rows ride on their platens: their height follows the platen (prescribed vertical
  // velocity) and they stay free to move radially, so that the cell pressure on the end rows
  // reaches the specimen instead of being held by fixed rings; or (end_rows_fixed) they move
  // with the platen in every component, held by it.
  const std::uint8_t ends = def.end_rows_fixed ? std::uint8_t(kFixAll) : std::uint8_t(kFixZ | kFixRotation);
  for (std::uint32_t id : st.membrane.bottom) w.particles.fixed[w.particles.find(id)] = ends;
  for (std::uint32_t id : st.membrane.top) w.particles.fixed[w.particles.find(id)] = ends;
  w.membrane.pressure = def.cell_pressure;
  mould.active = false;
  update_derived(w);
  // The rule on the built membrane: refused if it would surely fail, else a warning below it.
  if (const MembraneVerdict v = judge_membrane(bonds::membrane_stability(w.bonds, w.membrane, w.particles), false);
      v.error)
    throw InputError(v.message);
  else if (!v.message.empty())
    std::fprintf(stderr, "\nwarning: %s\n", v.message.c_str());
  w.neighbors.build(w.particles, w.walls, w.meshes, w.periodic, w.contacts, w.wall_contacts);  // history carried by key
  st.stage = TriaxialStage::Isotropic;
  st.settled_checks = 0;
  if (def.platen_rotation) {
    const double arm = def.pivot_arm > 0 ? def.pivot_arm : mould.radius;
    st.pivot.arm = arm;
    st.pivot.axis = {0, 0, 1};
    st.pivot.pivot = top.point - arm * top.normal;  // on the axis, above the face
    st.pivot.inertia = def.platen_inertia > 0 ? def.platen_inertia : disk_inertia_about_face(mould.radius, arm, 7850);
  }
  const TriaxialMeasures m = measure_triaxial(w, def, st);
  st.height0 = m.height;
  st.volume0 = m.volume;
}

// The platens close the gap at `speed` [m/s]: the top one alone, or (symmetric_loading) each at
// half of it. The top one is driven about its ram tip when it may tilt.
static void drive_platens(World& w, const TriaxialDef& def, TriaxialState& st, double speed, bool pivoted) {
  Wall& top = w.walls[def.top_platen];
  Wall& bottom = w.walls[def.bottom_platen];
  const double top_share = def.symmetric_loading ? 0.5 : 1.0;
  if (pivoted) drive_pivoted_wall(st.pivot, top, -top_share * speed * st.pivot.axis, w.dt);
  else top.velocity = top_share * speed * top.normal;
  bottom.velocity = (1 - top_share) * speed * bottom.normal;
}

void control_triaxial(World& w, const TriaxialDef& def, TriaxialState& st) {
  Wall& top = w.walls[def.top_platen];
  Wall& bottom = w.walls[def.bottom_platen];
  const double p = def.cell_pressure;
  double speed = 0;  // at which the platens close the gap [m/s]
  // The loads of the last step's contact forces: as measured after it (after_triaxial_step; a
  // restart has them from the checkpoint), or here if that was in another stage or not done.
  const bool measured = st.measured_step == w.step && st.measured_stage == st.stage;
  const BoundaryLoad top_load = measured ? st.top_load : plane_load(w, def.top_platen, st.membrane.group);
  auto servo = [&](double area) {  // top platen towards sigma_axial = p on this cross-section
    return servo_velocity(servo_of(def), p * area, top_load, w.dt);
  };
  if (st.stage == TriaxialStage::Compaction && def.given_specimen) {  // no compaction: fitted, then isotropic
    fit_to_specimen(w, def);
    build_triaxial_membrane(w, def, st);
  }
  if (st.stage == TriaxialStage::Growth) {
    compaction_friction_on(w, def, st);
    if (w.step == 0) place_top_platen_for_growth(w, def, st);
    const Wall& mould = w.walls[def.mould];
    const double area = kPi * mould.radius * mould.radius;
    using Next = TriaxialState::GrowthNext;
    const Next next = st.growth_next;  // (after_triaxial_step's verdict on the last step)
    st.growth_next = Next::None;
    if (next == Next::Grow) {
      const double to = std::min(1.0, st.growth_scale + (1 - def.growth_from) * double(kGrowthEvery) / double(def.growth_steps));
      grow_specimen(w, def, st.growth_scale, to);
      st.growth_scale = to;
    } else if (next != Next::None) {  // waiting or relaxing: brought to rest as after an increment
      for (std::size_t i = 0; i < w.particles.size(); ++i) {
        w.particles.vel[i] = {};
        w.particles.omega[i] = {};
      }
    }
    const bool relaxed = next == Next::Relaxed;
    speed = std::min(0.0, servo(area));  // held, or retreating to sigma_axial = p
    if (relaxed) {  // full size and relaxed: compaction from here (the porosity of the grown grains)
      st.solid_volume = solid_volume(w, 0);
      st.stage = TriaxialStage::Compaction;
      st.settled_checks = 0;
    }
  }
  if (st.stage == TriaxialStage::Compaction) {
    compaction_friction_on(w, def, st);
    const Wall& mould = w.walls[def.mould];
    const double area = kPi * mould.radius * mould.radius;
    speed = servo(area);
    const bool settled = std::fabs(top_load.force / (p * area) - 1) < def.tolerance;  // (no membrane yet: group 0)
    st.settled_checks = settled ? st.settled_checks + 1 : 0;
    if (st.settled_checks >= def.settle_steps && def.target_porosity > 0) {
      const double n = measure_triaxial(w, def, st).porosity;
      if (n > def.target_porosity) {  // too loose: less friction, compact on
        if (st.compaction_friction == 0)
          throw InputError(fmt::format("triaxial: target_porosity {:.4g} not reached: porosity {:.4g} at zero friction "
                                       "is the densest this compaction makes at cell_pressure {:.4g} Pa; raise "
                                       "target_porosity",
                                       def.target_porosity, n, p));
        st.compaction_friction = st.compaction_friction > 1e-3 ? 0.8 * st.compaction_friction : 0.0;
        st.settled_checks = 0;
      }
    }
    if (st.settled_checks >= def.settle_steps) build_triaxial_membrane(w, def, st);  // -> isotropic
  }
  if (st.stage == TriaxialStage::Growth || st.stage == TriaxialStage::Compaction) {
    drive_platens(w, def, st, std::clamp(speed, -def.max_platen_speed, def.max_platen_speed), false);
    return;
  }
  // Shearing needs only the platen gap; the full measures (a pass over all contacts and the
  // membrane's faces, serial) only while consolidating.
  const double height = platen_gap(w, def);
  if (st.stage == TriaxialStage::Isotropic) {
    const bool fresh = st.measured_step == w.step && st.measured_stage == TriaxialStage::Isotropic;
    const TriaxialMeasures m = fresh ? st.measures : measure_triaxial(w, def, st);
    speed = servo(m.volume / m.height);  // p x the current cross-section
    // Windows of settle_steps steps: the stresses' means over a window (node contacts of
    // level-set grains make them noisy) within tolerance and the volume steady end the stage.
    if (st.settled_checks == 0) {
      st.window_volume = m.volume;
      st.window_axial = st.window_radial = 0;
    }
    st.window_axial += m.sigma_axial;
    st.window_radial += m.sigma_radial;
    if (++st.settled_checks >= def.settle_steps) {
      const double n = double(st.settled_checks);
      const bool settled = std::fabs(st.window_axial / n / p - 1) < def.tolerance &&
                           std::fabs(st.window_radial / n / p - 1) < def.tolerance &&
                           std::fabs(m.volume / st.window_volume - 1) < def.creep_tolerance;
      st.settled_checks = 0;  // the next window starts
      if (settled) {
        st.stage = TriaxialStage::Shear;
        st.height0 = m.height;
        st.volume0 = m.volume;
      }
    }
  }
  if (st.stage == TriaxialStage::Shear) {
    speed = def.strain_rate * st.height0;
    if ((st.height0 - height) / st.height0 >= def.target_axial_strain) st.stage = TriaxialStage::Done;
  }
  if (st.stage == TriaxialStage::Done) speed = 0;
  drive_platens(w, def, st, std::clamp(speed, -def.max_platen_speed, def.max_platen_speed),
                def.platen_rotation && !def.rigid_confinement);
  if (def.rigid_confinement) {  // mould radius servo towards sigma_radial = p
    Wall& mould = w.walls[def.mould];
    const BoundaryLoad mould_load = measured ? st.mould_load : radial_load(w, def.mould);
    const double rate = servo_velocity(servo_of(def), p * 2 * kPi * mould.radius * height, mould_load, w.dt);
    mould.radial_velocity = st.stage == TriaxialStage::Done ? 0.0 : -rate;
    return;
  }
  // The end rows ride on their platens: the vertical velocity of the platen's material there,
  // or (fixed) all of its motion.
  ParticleStore& ps = w.particles;
  auto ride = [&](const std::vector<std::uint32_t>& ring, const Wall& platen) {
    for (std::uint32_t i : ring) {
      const Vec3 v = wall_velocity_at(platen, ps.pos[i]);
      if (def.end_rows_fixed) {
        ps.vel[i] = v;
        ps.omega[i] = platen.angular_velocity;
      } else {
        ps.vel[i].z = v.z;
      }
    }
  };
  ride(w.membrane.top_ring, top);
  ride(w.membrane.bottom_ring, bottom);
  w.membrane.pressure = p;
}

void after_triaxial_step(const World& w, const TriaxialDef& def, TriaxialState& st) {
  st.measured_step = w.step;
  st.measured_stage = st.stage;
  st.top_load = plane_load(w, def.top_platen, st.membrane.group);
  if (def.rigid_confinement) st.mould_load = radial_load(w, def.mould);
  if (st.stage == TriaxialStage::Isotropic) st.measures = measure_triaxial(w, def, st);
  if (st.stage != TriaxialStage::Growth || w.step % kGrowthEvery != 0) return;
  using Next = TriaxialState::GrowthNext;
  const double p = def.cell_pressure, interior = interior_mean_stress(w, def);
  if (st.growth_scale < 1.0) {  // an increment while the interior is below the cell pressure
    st.growth_next = interior < p ? Next::Grow : Next::Rest;
    return;
  }
  // Full size: relaxed when the net forces are small against the contact forces, or loose (the
  // contacts carry less than `tolerance` of the cell pressure: nothing is left to relax and
  // compaction will densify it); until then brought to rest every kGrowthEvery steps, so that
  // the overlaps the growth left relax instead of springing the packing apart.
  const bool relaxed = interior < def.tolerance * p || unbalanced_force(w) < kGrowthRelaxed;  // (the cheap test first)
  st.growth_next = relaxed ? Next::Relaxed : Next::Rest;
}

static void measure_membrane(const World& w, const TriaxialDef& def, const TriaxialState& st, TriaxialMeasures& m);

double shear_axial_strain(const World& w, const TriaxialDef& def, const TriaxialState& st) {
  if (st.stage != TriaxialStage::Shear && st.stage != TriaxialStage::Done) return 0;
  return (st.height0 - platen_gap(w, def)) / st.height0;
}

TriaxialMeasures measure_triaxial(const World& w, const TriaxialDef& def, const TriaxialState& st) {
  TriaxialMeasures m;
  m.height = platen_gap(w, def);
  if (def.rigid_confinement || st.stage == TriaxialStage::Growth || st.stage == TriaxialStage::Compaction) {
    const Wall& mould = w.walls[def.mould];
    const double area = kPi * mould.radius * mould.radius;
    m.volume = area * m.height;
    m.sigma_axial = plane_load(w, def.top_platen, 0).force / area;
    m.sigma_radial = radial_load(w, def.mould).force / (2 * kPi * mould.radius * m.height);
  } else {
    measure_membrane(w, def, st, m);
  }
  if (st.height0 > 0) m.axial_strain = (st.height0 - m.height) / st.height0;
  if (st.volume0 > 0) m.volumetric_strain = (st.volume0 - m.volume) / st.volume0;
  m.q = m.sigma_axial - m.sigma_radial;
  m.p = (m.sigma_axial + 2 * m.sigma_radial) / 3;
  m.stress_ratio = m.sigma_radial > 0 ? m.sigma_axial / m.sigma_radial : 0;
  m.stress_ratio_cell = m.sigma_axial / def.cell_pressure;
  const double solid = st.stage == TriaxialStage::Growth ? solid_volume(w, 0) : st.solid_volume;  // (growing: as they are)
  m.porosity = m.volume > 0 ? 1 - solid / m.volume : 0;
  return m;
}

// Volume and stresses of a membrane-confined specimen.
static void measure_membrane(const World& w, const TriaxialDef& def, const TriaxialState& st, TriaxialMeasures& m) {
  // The membrane's centre surface spans its end rows; its mean cross-section, moved in by the
  // sphere radius, is the specimen's: V = (sqrt(A_c) - sqrt(pi) r_m)^2 H.
  const ParticleStore& ps = w.particles;
  const double rm = st.membrane.sphere_radius;
  auto mean_z = [&](const std::vector<std::uint32_t>& ring) {
    double z = 0;
    for (std::uint32_t i : ring) z += ps.pos[i].z;
    return z / double(ring.size());
  };
  const double hc = mean_z(w.membrane.top_ring) - mean_z(w.membrane.bottom_ring);
  const double ac = bonds::enclosed_volume(w.membrane, ps) / hc;
  const double r_in = std::sqrt(ac / kPi) - rm;
  const double area = kPi * r_in * r_in;
  m.volume = area * m.height;
  m.sigma_axial = plane_load(w, def.top_platen, st.membrane.group).force / area;
  // Radial stress: the grains' radial push on the membrane spheres over the lateral area.
  const std::uint32_t g = st.membrane.group;
  double radial = 0;
  const PairContacts& c = w.contacts;
  for_each_pair_in_key_order(c, ps, [&](std::uint32_t q) {
    if (c.overlap[q] <= 0) return;
    const bool a_in = ps.group[c.a[q]] == g, b_in = ps.group[c.b[q]] == g;
    if (a_in == b_in) return;
    const std::uint32_t mi = a_in ? c.a[q] : c.b[q];
    const Vec3 f_on_membrane = a_in ? c.force[q] : -1.0 * c.force[q];
    const Vec3 x = ps.pos[mi] - w.walls[def.mould].point;  // from the axis
    radial += dot(f_on_membrane, normalized(Vec3{x.x, x.y, 0}));
  });
  m.sigma_radial = radial / (2 * kPi * r_in * m.height);
}

std::string save_triaxial(const TriaxialState& st) {
  BinaryWriter w;
  w.pod(kStateVersion);
  w.pod(std::uint8_t(st.stage));
  w.pod(st.membrane.group);
  w.pod(std::uint64_t(st.membrane.spheres));
  w.pod(st.membrane.sphere_radius);
  w.pod(st.membrane.first);
  w.pod(std::uint64_t(st.membrane.around));
  w.pod(std::uint64_t(st.membrane.rows));
  w.vec(st.membrane.bottom);
  w.vec(st.membrane.top);
  w.pod(st.height0);
  w.pod(st.volume0);
  w.pod(st.settled_checks);
  w.pod(st.window_volume);
  w.pod(st.window_axial);
  w.pod(st.window_radial);
  w.pod(st.pivot);
  w.pod(st.compaction_friction);
  w.pod(st.solid_volume);
  w.pod(st.top_start);
  w.pod(st.growth_scale);
  w.pod(std::uint8_t(st.growth_next));
  w.pod(st.measured_step);
  w.pod(std::uint8_t(st.measured_stage));
  write_load(w, st.top_load);
  write_load(w, st.mould_load);
  w.pod(st.measures);
  return std::move(w.buf);
}

TriaxialState load_triaxial(const std::string& bytes, const std::string& what) {
  BinaryReader r{bytes, 0, what};
  TriaxialState st;
  if (r.pod<std::uint8_t>() != kStateVersion)
    throw InputError(what + ": triaxial state of another grainlab version; restart from the scenario");
  const auto stage = r.pod<std::uint8_t>();
  if (stage > std::uint8_t(TriaxialStage::Done)) throw InputError(what + ": corrupt triaxial state (stage)");
  st.stage = TriaxialStage(stage);
  st.membrane.group = r.pod<std::uint32_t>();
  st.membrane.spheres = r.pod<std::uint64_t>();
  st.membrane.sphere_radius = r.pod<double>();
  st.membrane.first = r.pod<std::uint32_t>();
  st.membrane.around = r.pod<std::uint64_t>();
  st.membrane.rows = r.pod<std::uint64_t>();
  r.vec(st.membrane.bottom);
  r.vec(st.membrane.top);
  st.height0 = r.pod<double>();
  st.volume0 = r.pod<double>();
  st.settled_checks = r.pod<std::uint64_t>();
  st.window_volume = r.pod<double>();
  st.window_axial = r.pod<double>();
  st.window_radial = r.pod<double>();
  st.pivot = r.pod<PivotedWall>();
  st.compaction_friction = r.pod<double>();
  st.solid_volume = r.pod<double>();
  st.top_start = r.pod<Vec3>();
  st.growth_scale = r.pod<double>();
  const auto next = r.pod<std::uint8_t>();
  if (next > std::uint8_t(TriaxialState::GrowthNext::Relaxed)) throw InputError(what + ": corrupt triaxial state (growth)");
  st.growth_next = TriaxialState::GrowthNext(next);
  st.measured_step = r.pod<std::uint64_t>();
  const auto measured_stage = r.pod<std::uint8_t>();
  if (measured_stage > std::uint8_t(TriaxialStage::Done)) throw InputError(what + ": corrupt triaxial state (measured stage)");
  st.measured_stage = TriaxialStage(measured_stage);
  st.top_load = read_load(r);
  st.mould_load = read_load(r);
  st.measures = r.pod<TriaxialMeasures>();
  return st;
}

double inertial_number(const World& w, const TriaxialDef& def, const TriaxialState& st, double mean_stress) {
  if (st.stage != TriaxialStage::Shear || !(mean_stress > 0)) return 0;
  const ParticleStore& ps = w.particles;
  double d = 0, rho = 0;
  std::size_t n = 0;
  for (const std::uint32_t i : ps.by_id) {
    if (ps.fixed[i] == kFixAll || (st.membrane.group != 0 && ps.group[i] == st.membrane.group)) continue;
    const double r_eq = w.size_of(i);
    d += 2 * r_eq;
    rho += ps.mass[i] / (4.0 / 3.0 * kPi * r_eq * r_eq * r_eq);
    ++n;
  }
  if (n == 0) return 0;
  return def.strain_rate * (d / double(n)) * std::sqrt((rho / double(n)) / mean_stress);
}

TriaxialProtocol::TriaxialProtocol(const World& w, const TriaxialDef& def, const std::string& saved)
    : def_(def),
      st_(saved.empty() ? start_triaxial(w, def) : load_triaxial(saved, "checkpoint (triaxial state)")) {
  last_strain_slot_ = def_.frame_every_strain > 0 ? std::floor(shear_axial_strain(w, def_, st_) / def_.frame_every_strain) : 0.0;
  framed_stage_ = st_.stage;
}

std::vector<HistoryColumn> TriaxialProtocol::history_columns() const {
  // Strains and stresses positive in compression; strains from the start of the stage
  // (shear: of shearing).
  return {{"stage", "", "triaxial stage: growth, compaction, isotropic, shear, done"},
          {"axial_strain", "-", "axial strain of the stage, compression positive"},
          {"volumetric_strain", "-", "volumetric strain of the stage, compression positive (dilation negative)"},
          {"sigma_axial", "Pa", "axial stress on the top platen, compression positive"},
          {"sigma_radial", "Pa", "radial stress from the membrane or mould, compression positive"},
          {"q", "Pa", "deviator stress sigma_axial - sigma_radial"},
          {"p", "Pa", "mean stress (sigma_axial + 2 sigma_radial) / 3"},
          {"stress_ratio", "-", "sigma_axial / sigma_radial"},
          {"stress_ratio_cell", "-", "sigma_axial / the cell pressure (the LS-DEM study's sigma_1 / sigma_3)"},
          {"platen_tilt", "rad", "angle of the top platen's normal from the vertical"},
          {"platen_lateral_x", "m", "horizontal travel of the top platen's point since the test started, x"},
          {"platen_lateral_y", "m", "horizontal travel of the top platen's point since the test started, y"},
          {"inertial_number", "-", "inertial number of the shear stage (0 before)"},
          {"porosity", "-", "porosity of the specimen"},
          {"grains_outside", "-", "grains whose centre lies outside the membrane's lateral surface, prolonged to the platens (they passed through it; 0 without a membrane)"}};
}

std::string TriaxialProtocol::history_values(const World& w) const {
  const Wall& top = w.walls[def_.top_platen];
  // Tilt: the angle of the top platen's normal from the vertical; lateral: the horizontal
  // travel of its point since the start.
  const double tilt = std::acos(std::clamp(-top.normal.z, -1.0, 1.0));
  const Vec3 lateral = top.point - st_.top_start;
  const TriaxialMeasures m = measure_triaxial(w, def_, st_);
  return fmt::format(",{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}",
                     stage_name(st_.stage), m.axial_strain, m.volumetric_strain, m.sigma_axial, m.sigma_radial, m.q, m.p,
                     m.stress_ratio, m.stress_ratio_cell, tilt, lateral.x, lateral.y, inertial_number(w, def_, st_, m.p), m.porosity,
                     grains_outside_membrane(w, def_, st_, containment_));
}

bool TriaxialProtocol::wants_frame(const World& w, bool last) {
  // At each multiple of frame_every_strain of the shear stage's axial strain (for analysis by
  // strain increment), at its first step (strain 0) and at the end.
  if (!(def_.frame_every_strain > 0) || st_.stage == TriaxialStage::Growth || st_.stage == TriaxialStage::Compaction)
    return false;
  const double slot = std::floor(shear_axial_strain(w, def_, st_) / def_.frame_every_strain);
  const bool want = slot > last_strain_slot_ || (st_.stage != framed_stage_ && st_.stage == TriaxialStage::Shear) || last;
  last_strain_slot_ = slot;
  framed_stage_ = st_.stage;
  return want;
}

Progress TriaxialProtocol::progress(const World& w) const {
  Progress p;
  p.stage = stage_name(st_.stage);
  switch (st_.stage) {
    case TriaxialStage::Growth:
      p.measure = "size";
      p.value = st_.growth_scale;
      p.target = 1.0;
      p.fraction = 0;
      break;
    case TriaxialStage::Compaction:
    case TriaxialStage::Isotropic:
      p.fraction = 0;  // consolidation ends when it has settled: no measure to count
      break;
    case TriaxialStage::Shear:
    case TriaxialStage::Done:
      p.measure = "axial strain";
      p.value = shear_axial_strain(w, def_, st_);
      p.target = def_.target_axial_strain;
      p.fraction = st_.stage == TriaxialStage::Done ? 1.0 : std::clamp(p.value / p.target, 0.0, 1.0);
      break;
  }
  return p;
}

std::size_t grains_outside_membrane(const World& w, const TriaxialDef& def, const TriaxialState& st,
                                    bonds::MembraneContainment& scratch) {
  if (w.membrane.size() == 0) return 0;
  scratch.build(w.membrane, w.particles, w.walls[def.mould].point);
  const ParticleStore& ps = w.particles;
  std::size_t n = 0;
  for (std::uint32_t i = 0; i < ps.size(); ++i)
    if (ps.body[i] == ParticleStore::kNoBody && ps.fixed[i] != kFixAll && (st.membrane.group == 0 || ps.group[i] != st.membrane.group))
      n += !scratch.inside_laterally(ps.pos[i]);
  for (const Vec3& x : w.clumps.body.pos) n += !scratch.inside_laterally(x);
  return n;
}

void TriaxialProtocol::bodies_changed(World& w) {
  // Grains that left the domain left the specimen: the porosity counts those that remain.
  if (st_.stage == TriaxialStage::Growth) {  // (kept at the grains' starting size)
    const double s = def_.growth_from / st_.growth_scale;
    st_.solid_volume = solid_volume(w, 0) * s * s * s;
  } else {
    st_.solid_volume = solid_volume(w, st_.membrane.group);
  }
}

std::string TriaxialProtocol::summary(const World& w) const {
  return fmt::format("triaxial test done at step {} (axial strain {:.4g})", w.step, measure_triaxial(w, def_, st_).axial_strain);
}

void TriaxialProtocol::finish(const std::string& out_dir, bool /*completed*/) const {
  // The summary plot (matplotlib from Debian; a missing one costs a warning).
  if (st_.stage == TriaxialStage::Growth || st_.stage == TriaxialStage::Compaction || st_.stage == TriaxialStage::Isotropic)
    return;
  const std::string cmd = std::string("/usr/bin/python3 '") + GRAINLAB_SCRIPTS_DIR + "/plot_triaxial.py' '" + out_dir +
                          "' > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "warning: no triaxial.png (needs /usr/bin/python3 with matplotlib: %s)\n", cmd.c_str());
}

}  // namespace grainlab::protocols
