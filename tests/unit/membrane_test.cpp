// Bonded-sphere membrane: lattice topology, volume of a known cylinder and barrel, pressure
// resultant, a bonded pair's oscillation, and a membrane pressed onto an empty rigid core
// (radial balance, nothing escapes, faces stay outward under large deformation); a membrane
// made of a specimen's outer layer (selection, closed band topology, volume, pressure).
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "bonds/bonds.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "helpers.hpp"
#include "scenarios/lattice.hpp"
#include "scenarios/membrane.hpp"
#include "sim/step.hpp"

namespace grainlab::test {
namespace {

// Every face of the membrane points away from the axis (and, with areas0, keeps half its area).
void expect_faces_outward(const World& w, const std::vector<double>* areas0 = nullptr) {
  const ParticleStore& ps = w.particles;
  for (std::size_t f = 0; f < w.membrane.size(); ++f) {
    const auto& t = w.membrane.vertex[f];
    const Vec3 c = (ps.pos[t[0]] + ps.pos[t[1]] + ps.pos[t[2]]) / 3.0;
    const Vec3 n = cross(ps.pos[t[1]] - ps.pos[t[0]], ps.pos[t[2]] - ps.pos[t[0]]);
    EXPECT_GT(dot(n, Vec3{c.x, c.y, 0}), 0) << "face " << f;
    if (areas0) {
      EXPECT_GT(norm(n), 0.5 * (*areas0)[f]) << "face " << f;
    }
  }
}

// The same for faces just built on a particle store.
void expect_faces_outward(const ParticleStore& ps, const bonds::MembraneFaces& mf) {
  World w;
  w.particles = ps;
  w.membrane = mf;
  expect_faces_outward(w);
}

// A membrane with its end rows held fixed, added to w.
scenarios::Membrane add_membrane_with_fixed_ends(World& w, const scenarios::MembraneDef& d) {
  const auto m = scenarios::build_membrane(d, w.particles, w.bonds, w.membrane);
  for (std::uint32_t i : m.bottom) w.particles.fixed[i] = kFixAll;
  for (std::uint32_t i : m.top) w.particles.fixed[i] = kFixAll;
  return m;
}

// A scenario needs a particle: one fixed sphere of material "skin", out of the membrane's way.
const char* kAnchor = R"([[particle]]
material = "skin"
radius = 1e-4
position = [0, 0, -0.004]
fixed = true
)";

scenarios::MembraneDef membrane_def(std::size_t spheres) {
  scenarios::MembraneDef d;
  d.base_center = {0, 0, 0};
  d.radius = 5e-3;
  d.height = 10e-3;
  d.sphere_radius = 0.25e-3;
  d.density = 1000;
  d.bond_kn = d.bond_ks = 100;
  scenarios::choose_membrane_counts(d, spheres);
  return d;
}

TEST(Membrane, HexagonalLatticeTopology) {
  ParticleStore ps;
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  const auto d = membrane_def(2000);
  const auto m = scenarios::build_membrane(d, ps, bs, mf);
  EXPECT_NEAR(double(ps.size()), 2000, 150);
  EXPECT_EQ(ps.size(), m.around * m.rows);
  // Neighbour spacing around and between rows within a few % of each other (near equilateral).
  const double around = 2 * M_PI * d.radius / double(m.around), up = d.height / double(m.rows - 1);
  EXPECT_NEAR(up / (around * std::sqrt(3.0) / 2.0), 1.0, 0.08);
  std::vector<int> degree(ps.size(), 0);
  for (std::size_t q = 0; q < bs.size(); ++q) { ++degree[bs.a[q]]; ++degree[bs.b[q]]; }
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const std::size_t row = (i - m.first) / m.around;
    EXPECT_EQ(degree[i], row == 0 || row + 1 == m.rows ? 4 : 6) << i;
    EXPECT_EQ(ps.group[i], 1u);
  }
  // Open cylinder (an annulus): V - E + F = 0, and every face points outwards.
  EXPECT_EQ(std::int64_t(ps.size()) - std::int64_t(bs.size()) + std::int64_t(mf.size()), 0);
  for (const auto& t : mf.vertex) {
    const Vec3 c = (ps.pos[t[0]] + ps.pos[t[1]] + ps.pos[t[2]]) / 3.0;
    EXPECT_GT(dot(cross(ps.pos[t[1]] - ps.pos[t[0]], ps.pos[t[2]] - ps.pos[t[0]]), Vec3{c.x, c.y, 0}), 0);
  }
}

TEST(Membrane, VolumeOfACylinderAndABarrel) {
  ParticleStore ps;
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  const auto d = membrane_def(4000);
  const auto m = scenarios::build_membrane(d, ps, bs, mf);
  // The lattice polyhedron is inscribed in the cylinder: error ~ (2 pi / n)^2 / 6.
  const double chord = std::pow(2 * M_PI / double(m.around), 2) / 6;
  const double cyl = M_PI * d.radius * d.radius * d.height;
  EXPECT_NEAR(bonds::enclosed_volume(mf, ps) / cyl, 1.0, 1.5 * chord);
  EXPECT_LT(bonds::enclosed_volume(mf, ps), cyl);
  EXPECT_NEAR(bonds::total_face_area(mf, ps) / (2 * M_PI * d.radius * d.height), 1.0, 1.5 * chord);
  // Barrel r(z) = R (1 + b sin(pi z / H)): V = pi R^2 H (1 + 4 b / pi + b^2 / 2).
  const double b = 0.15;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3 x = ps.pos[i];
    const double s = 1 + b * std::sin(M_PI * x.z / d.height);
    ps.pos[i] = {x.x * s, x.y * s, x.z};
  }
  const double barrel = cyl * (1 + 4 * b / M_PI + b * b / 2);
  // Rows are discrete in z too: allow the chord error plus that of the row spacing.
  const double rows = std::pow(M_PI / double(m.rows - 1), 2) / 12;
  EXPECT_NEAR(bonds::enclosed_volume(mf, ps) / barrel, 1.0, 1.5 * (chord + rows));
}

TEST(Membrane, PressureResultantIsPressureTimesProjectedArea) {
  ParticleStore ps;
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  const auto d = membrane_def(3000);
  scenarios::build_membrane(d, ps, bs, mf);
  mf.pressure = 1e5;
  bonds::evaluate_pressure(mf, ps);
  // Sum of inward radial components = p x lateral area; the net force vanishes (the open ends
  // aside: their caps carry no pressure, so the axial parts cancel by symmetry).
  double radial = 0;
  Vec3 net;
  for (std::size_t f = 0; f < mf.size(); ++f) {
    const auto& t = mf.vertex[f];
    const Vec3 c = (ps.pos[t[0]] + ps.pos[t[1]] + ps.pos[t[2]]) / 3.0;
    radial -= 3 * dot(mf.force[f], normalized(Vec3{c.x, c.y, 0}));
    net += 3 * mf.force[f];
  }
  EXPECT_NEAR(radial / (mf.pressure * bonds::total_face_area(mf, ps)), 1.0, 2e-3);
  EXPECT_LT(norm(net), 1e-9 * radial);
}

TEST(PressureChains, ForcesAreEq8AndTheAreaIsTheLoops) {
  // Two chains of touching discs of radius r round a 60 x 120 mm rectangle (the right side up,
  // the left side down: the specimen on their left). With thickness t, an inner disc of a
  // straight chain gets p t 2 r along the inward normal (eq 8: p r (n_1 + n_2) per unit
  // thickness), an end disc half that; a disc at a bend the sum over its two segments. The
  // loop's area is the rectangle's; the pressure's resultant on a closed loop vanishes.
  ParticleStore ps;
  const double r = 1e-3, w = 0.06, h = 0.12, t = 0.5, p = 1e6;
  std::vector<std::uint32_t> right, left;
  const int n = int(std::lround(h / (2 * r))) + 1;  // touching: spacing 2 r
  for (int k = 0; k < n; ++k) right.push_back(ps.id[ps.add_sphere({w, 2 * r * k, 0}, r, 1000, 0)]);
  for (int k = 0; k < n; ++k) left.push_back(ps.id[ps.add_sphere({0, h - 2 * r * k, 0}, r, 1000, 0)]);
  ps.reindex();
  bonds::PressureChains pc;
  pc.add_chain(right);
  pc.add_chain(left);
  pc.pressure = p;
  pc.resolve(ps);
  bonds::evaluate_chain_pressure(pc, ps, t);
  for (std::size_t k = 0; k < pc.size(); ++k) {
    const bool end = k == 0 || k == std::size_t(n - 1) || k == std::size_t(n) || k == pc.size() - 1;
    const double inward_x = k < std::size_t(n) ? -1.0 : 1.0;  // right chain pushed to -x, left to +x
    EXPECT_NEAR(pc.force[k].x, inward_x * p * t * 2 * r * (end ? 0.5 : 1.0), 1e-9 * p * t * r) << k;
    EXPECT_NEAR(pc.force[k].y, 0.0, 1e-9 * p * t * r) << k;
  }
  EXPECT_NEAR(bonds::enclosed_area(pc, ps), w * h, 1e-12 * w * h);
  // A bent chain: a ring of 24 discs round a circle of radius R (one chain, closed by its
  // end-to-start segment missing): each inner disc gets p t |x_k+1 - x_k-1| / 2 towards the
  // centre; the forces sum to p t times the chord that closes it (the missing segment).
  ParticleStore ring;
  std::vector<std::uint32_t> ids;
  const double R = 0.05;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    ids.push_back(ring.id[ring.add_sphere({R * std::cos(a), R * std::sin(a), 0}, r, 1000, 0)]);
  }
  ring.reindex();
  bonds::PressureChains loop;
  loop.add_chain(ids);
  loop.pressure = p;
  loop.resolve(ring);
  bonds::evaluate_chain_pressure(loop, ring, t);
  Vec3 net;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    net += loop.force[k];
    if (k == 0 || k + 1 == loop.size()) continue;
    const Vec3 x = ring.pos[loop.slot[k]];
    EXPECT_NEAR(dot(loop.force[k], -1.0 / R * x), p * t * R * std::sin(2 * M_PI / 24), 1e-9 * p * t * R) << k;  // |x_k+1 - x_k-1| = 2 R sin(2 pi / 24)
  }
  const Vec3 chord = ring.pos[loop.slot[0]] - ring.pos[loop.slot[23]];
  EXPECT_NEAR(norm(net), p * t * norm(chord), 1e-9 * p * t * R);
  // A disc listed twice is refused.
  bonds::PressureChains twice;
  twice.add_chain({right[0], right[1]});
  twice.add_chain({right[1], right[2]});
  EXPECT_THROW(twice.resolve(ps), InputError);
  EXPECT_THROW(twice.add_chain({right[0]}), InputError);
}

TEST(Bonds, PairOscillatesAtTheSpringFrequency) {
  // Two equal spheres joined by a bond of stiffness k, stretched by 1 %: x(t) = cos(w t) with
  // w = sqrt(2 k / m); the shear spring holds a transverse push the same way.
  ParticleStore ps;
  ps.add_sphere({0, 0, 0}, 1e-3, 1000, 0);
  ps.add_sphere({2e-3, 0, 0}, 1e-3, 1000, 0);
  bonds::BondStore bs;
  bonds::MembraneFaces none;
  ps.reindex();
  bs.add(ps, 0, 1, 2e-3, 50, 50);
  bs.finalize(ps);
  ps.pos[1].x = 2.02e-3;
  const double m = ps.mass[0], w = std::sqrt(2 * 50 / m), dt = 2e-3 / w;
  ps.force.assign(2, Vec3{});
  bonds::evaluate_bonds(bs, ps, 0);
  bonds::add_forces(bs, none, {}, ps);
  const int steps = int(std::round(M_PI / w / dt));  // half a period: stretch -> compression
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < 2; ++i) { ps.vel[i] += (0.5 * dt / m) * ps.force[i]; ps.pos[i] += dt * ps.vel[i]; }
    ps.force.assign(2, Vec3{});
    bonds::evaluate_bonds(bs, ps, dt);
    bonds::add_forces(bs, none, {}, ps);
    for (int i = 0; i < 2; ++i) ps.vel[i] += (0.5 * dt / m) * ps.force[i];
  }
  const double stretch = ps.pos[1].x - ps.pos[0].x - 2e-3;
  EXPECT_NEAR(stretch / -0.02e-3, std::cos(w * steps * dt) / std::cos(M_PI), 2e-3);
  // A strength breaks it for good.
  bonds::BondStore weak;
  weak.add(ps, 0, 1, 2e-3, 50, 50, /*tensile=*/1e-4);
  weak.finalize(ps);
  ps.pos[0] = {0, 0, 0};
  ps.pos[1] = {2.01e-3, 0, 0};  // 50 N/m x 10 um = 5e-4 N > 1e-4 N
  bonds::evaluate_bonds(weak, ps, dt);
  EXPECT_EQ(weak.broken[0], 1);
  EXPECT_EQ(norm(weak.force[0]), 0.0);
}

TEST(Membrane, PressedOntoARigidCoreNothingEscapes) {
  // Membrane (end rows fixed) around an empty rigid core 0.1 mm inside its spheres; a cell
  // pressure of 100 kPa presses it on: the core's radial reaction balances p x area (within
  // the hoop compression of the bonds), every sphere stays outside the core, and the faces
  // stay outward.
  const double R = 5e-3, r = 0.25e-3, core = R - r - 1e-4;
  auto sc = scenario(R"([simulation]
steps = 1
dt = 4e-7
gravity = [0, 0, 0]
local_damping = 0.7
[contact]
normal = "linear"
damping = "none"
tangential = "none"
[[material]]
name = "skin"
density = 1000
normal_stiffness = 3e4
[[wall]]
name = "core"
type = "cylinder"
point = [0, 0, -0.002]
radius = )" + std::to_string(core) + R"(
length = 0.014
inside = false
material = "skin"
)" + std::string(kAnchor));
  World& w = sc.world;
  // Bonds of 100 N/m (the LS-DEM study's): stiff against the in-plane drive of the pressure
  // (~p x spacing = 40 N/m), soft enough that the hoop compression carries < 1 % of it.
  const auto d = membrane_def(2000);
  const auto m = add_membrane_with_fixed_ends(w, d);
  w.membrane.pressure = 1e5;
  prepare(w);
  for (int s = 0; s < 5000; ++s) step(w);
  // Radial reaction of the core against the pressure on the spheres' faces, over the middle
  // half of the height (near the fixed end rows the bonds carry part of the pressure).
  auto middle = [&](std::size_t i) {
    const double z = w.particles.pos[i].z;
    return z > 0.25 * d.height && z < 0.75 * d.height;
  };
  double reaction = 0;
  for (std::size_t q = 0; q < w.wall_contacts.size(); ++q) {
    const std::uint32_t i = w.wall_contacts.particle[q];
    const Vec3 x = w.particles.pos[i];
    if (middle(i)) reaction += dot(w.wall_contacts.force[q], normalized(Vec3{x.x, x.y, 0}));
  }
  double pressed = 0, vmax = 0;
  for (std::size_t i = m.first; i < w.particles.size(); ++i) {
    const Vec3 x = w.particles.pos[i];
    EXPECT_GT(std::hypot(x.x, x.y), core) << "sphere " << i << " inside the core";
    vmax = std::max(vmax, norm(w.particles.vel[i]));
    if (!middle(i)) continue;
    for (std::uint32_t e = w.membrane.start[i]; e < w.membrane.start[i + 1]; ++e)
      pressed -= dot(w.membrane.force[w.membrane.faces_of[e]], normalized(Vec3{x.x, x.y, 0}));
  }
  EXPECT_LT(vmax, 1e-3) << "at rest";
  EXPECT_GT(pressed, 0.0);
  EXPECT_NEAR(reaction / pressed, 1.0, 0.01);
  expect_faces_outward(w);
}

TEST(Membrane, InflatedToLargeStrainKeepsItsLattice) {
  // End rows fixed, an inner overpressure (cell pressure -15 kPa) inflates the membrane into a
  // barrel with over 15 % hoop strain at mid-height: every face stays outward and non-degenerate,
  // the enclosed volume grows, and the shape stays axisymmetric.
  auto sc = scenario(R"([simulation]
steps = 1
dt = 5e-6
gravity = [0, 0, 0]
local_damping = 0.7
[[material]]
name = "skin"
density = 1000
youngs_modulus = 1e6
)" + std::string(kAnchor));
  World& w = sc.world;
  const auto d = membrane_def(1500);
  const auto m = add_membrane_with_fixed_ends(w, d);
  w.domain_lo = {-0.02, -0.02, -0.02};
  w.domain_hi = {0.02, 0.02, 0.03};
  const double v0 = bonds::enclosed_volume(w.membrane, w.particles);
  std::vector<double> area0;
  for (const auto& t : w.membrane.vertex)
    area0.push_back(norm(cross(w.particles.pos[t[1]] - w.particles.pos[t[0]], w.particles.pos[t[2]] - w.particles.pos[t[0]])));
  w.membrane.pressure = -15e3;
  prepare(w);
  for (int s = 0; s < 8000; ++s) step(w);
  double r_mid_min = 1e9, r_mid_max = 0;
  for (std::size_t i = m.first; i < w.particles.size(); ++i) {
    const Vec3 x = w.particles.pos[i];
    if (std::fabs(x.z - 0.5 * d.height) < 0.6 * d.height / double(m.rows - 1)) {
      r_mid_min = std::min(r_mid_min, std::hypot(x.x, x.y));
      r_mid_max = std::max(r_mid_max, std::hypot(x.x, x.y));
    }
  }
  EXPECT_GT(r_mid_min / d.radius, 1.15) << "inflated";
  EXPECT_LT((r_mid_max - r_mid_min) / r_mid_min, 0.01) << "axisymmetric";
  EXPECT_GT(bonds::enclosed_volume(w.membrane, w.particles), 1.2 * v0);
  expect_faces_outward(w, &area0);
}

TEST(Membrane, DefaultCountMakesNeighboursTouch) {
  // spheres = 0: spacing 2 r around and between rows (within the rounding of the counts); for
  // the LS-DEM study's membrane (10 mm specimen, r = 0.22 mm = 0.044 x 5 mm) 2 pi R / 2 r = 74.5
  // spheres around, rounded to 75 and made even: 76.
  scenarios::MembraneDef d;
  d.radius = 5e-3 + 0.22e-3;
  d.height = 20e-3;
  d.sphere_radius = 0.22e-3;
  scenarios::choose_membrane_counts(d, 0);
  const double around = 2 * M_PI * d.radius / double(d.around), up = d.height / double(d.rows - 1);
  EXPECT_NEAR(around / (2 * d.sphere_radius), 1.0, 0.03);
  EXPECT_NEAR(up / (std::sqrt(3.0) / 2.0 * 2 * d.sphere_radius), 1.0, 0.03);
  EXPECT_EQ(d.around, 76u);
}

TEST(Membrane, OuterLayerOfASpecimenBecomesAClosedBand) {
  // A cylinder of radius R = 5 mm, height 10 mm: an outer layer of 600 spheres (r 0.4-0.6 mm)
  // touching it at jittered places, and 300 spheres further in. Only the layer joins; its
  // triangulation is an annulus (V - E + F = 0, every vertex in faces, rings ordered around,
  // faces outward), the enclosed volume is that of the polyhedron through the centres (close
  // to the cylinder of their mean radius), and the pressure resultant has no net radial part.
  const double R = 5e-3, H = 10e-3;
  ParticleStore ps;
  Rng rng(5);
  const std::size_t layer = 600;
  const std::size_t around = 60, rows = layer / around;
  double rc_mean = 0;
  for (std::size_t row = 0; row < rows; ++row)
    for (std::size_t k = 0; k < around; ++k) {
      const double r = 4e-4 + 2e-4 * rng.uniform();
      const double theta = 2 * M_PI * (double(k) + 0.5 * double(row % 2) + 0.3 * (rng.uniform() - 0.5)) / double(around);
      const double z = H * (double(row) + 0.3 * (rng.uniform() - 0.5)) / double(rows - 1);
      const double rho = R - r - 2e-5 * rng.uniform();
      ps.add_sphere({rho * std::cos(theta), rho * std::sin(theta), z}, r, 2650, 0);
      rc_mean += rho / double(layer);
    }
  for (std::size_t k = 0; k < 300; ++k) {
    const double rho = (R - 1.8e-3) * std::sqrt(rng.uniform()), theta = 2 * M_PI * rng.uniform();
    ps.add_sphere({rho * std::cos(theta), rho * std::sin(theta), H * rng.uniform()}, 5e-4, 2650, 0);
  }
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  scenarios::LayerMembraneDef d;
  d.radius = R;
  d.thickness = 5e-4;
  d.material = 1;
  d.group = 3;
  d.bond_kn = d.bond_ks = 100;
  d.tensile_strength = d.shear_strength = 100;
  const auto m = scenarios::turn_layer_into_membrane(d, ps, bs, mf);
  ASSERT_EQ(m.spheres, layer);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    EXPECT_EQ(ps.group[i], i < layer ? 3u : 0u) << i;
    EXPECT_EQ(ps.material[i], i < layer ? 1u : 0u) << i;
  }
  EXPECT_EQ(layer - bs.size() + mf.size(), 0u) << "an annulus: V - E + F = 0";
  for (std::size_t i = 0; i < layer; ++i) EXPECT_GE(mf.start[i + 1] - mf.start[i], 1u) << i;
  EXPECT_EQ(bs.tensile_strength[0], 100);
  // The rings run around once, counter-clockwise seen from above, at the ends.
  for (const auto* ring : {&m.bottom, &m.top}) {
    ASSERT_GE(ring->size(), around / 2);
    double turned = 0;
    for (std::size_t k = 0; k < ring->size(); ++k) {
      const Vec3 a = ps.pos[(*ring)[k]], b = ps.pos[(*ring)[(k + 1) % ring->size()]];
      turned += std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    }
    EXPECT_NEAR(turned, 2 * M_PI, 1e-9);
  }
  for (std::uint32_t i : m.bottom) EXPECT_LT(ps.pos[i].z, 0.5 * H / double(rows - 1));
  for (std::uint32_t i : m.top) EXPECT_GT(ps.pos[i].z, H - 0.5 * H / double(rows - 1));
  World w;
  w.particles = ps;
  w.membrane = mf;
  expect_faces_outward(w);
  // The polyhedron through the centres: a little under the cylinder of their mean radius and
  // the ring heights (chords of 6 degrees lose ~0.1 %, the jitter a little more).
  auto mean_z = [&](const std::vector<std::uint32_t>& ring) {
    double z = 0;
    for (std::uint32_t i : ring) z += ps.pos[i].z;
    return z / double(ring.size());
  };
  const double v_cyl = M_PI * rc_mean * rc_mean * (mean_z(m.top) - mean_z(m.bottom));
  EXPECT_NEAR(bonds::enclosed_volume(mf, ps) / v_cyl, 1.0, 0.02);
  // Pressure: no net force on the band but the end caps' (which the platens carry).
  w.membrane.pressure = 1e5;
  bonds::evaluate_pressure(w.membrane, ps);
  Vec3 total{};
  double inward = 0;
  for (std::size_t f = 0; f < mf.size(); ++f) {
    total += w.membrane.force[f];
    const auto& t = mf.vertex[f];
    const Vec3 c = (ps.pos[t[0]] + ps.pos[t[1]] + ps.pos[t[2]]) / 3.0;
    inward -= 3 * dot(w.membrane.force[f], normalized(Vec3{c.x, c.y, 0}));
  }
  EXPECT_LT(std::hypot(total.x, total.y), 1e-3 * inward);
  EXPECT_NEAR(inward / (1e5 * bonds::total_face_area(mf, ps)), 1.0, 0.02) << "p x area, inward";
}

TEST(Membrane, FittedOntoASpecimenTouchesItsSurfaceAndOverlapsNothing) {
  // A rough specimen surface: spheres of 1 mm at 3.0-4.0 mm from the axis (bumps and pits), in
  // rings 2 mm apart up to 8 mm, the membrane up to 10 mm. Fitted, every membrane sphere (0.4 mm) whose radial line meets
  // a specimen sphere touches the first one it meets and overlaps none; the others stay on
  // the cylinder; the bonds start at the fitted distances (no force).
  ParticleStore ps;
  Rng rng(3);
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int ring = 0; ring <= 4; ++ring)
    for (int k = 0; k < 10; ++k) {
      const double a = 2 * M_PI * (k + 0.5 * (ring % 2)) / 10, rho = 3e-3 + 1e-3 * rng.uniform();
      c.push_back({rho * std::cos(a), rho * std::sin(a), 2e-3 * ring});
      r.push_back(1e-3);
    }
  scenarios::MembraneDef d;
  d.base_center = {0, 0, 0};
  d.radius = 5.4e-3;
  d.height = 10e-3;
  d.sphere_radius = 4e-4;
  d.density = 1000;
  d.bond_kn = d.bond_ks = 100;
  scenarios::choose_membrane_counts(d, 0);
  d.fit_centres = c;
  d.fit_radii = r;
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  const auto m = scenarios::build_membrane(d, ps, bs, mf);
  std::size_t touching = 0, on_cylinder = 0;
  for (std::size_t i = 0; i < m.spheres; ++i) {
    const Vec3 x = ps.pos[i];
    double gap = 1e300;
    for (std::size_t g = 0; g < c.size(); ++g) gap = std::min(gap, norm(x - c[g]) - (r[g] + d.sphere_radius));
    EXPECT_GE(gap, -1e-12) << i;
    const double rho = std::hypot(x.x, x.y);
    if (std::fabs(gap) < 1e-12) ++touching;
    else {
      EXPECT_NEAR(rho, d.radius, 1e-12) << "not touching: on the cylinder";
      ++on_cylinder;
    }
    EXPECT_LE(rho, d.radius + 1e-12);
  }
  EXPECT_GT(touching, m.spheres / 2);
  EXPECT_GT(on_cylinder, 0u) << "above the last ring the lines meet nothing";
  for (std::size_t q = 0; q < bs.size(); ++q)
    EXPECT_NEAR(bs.rest_length[q], norm(ps.pos[ps.find(bs.a_id[q])] - ps.pos[ps.find(bs.b_id[q])]), 1e-15)
        << "bonds start at the fitted distances";
  expect_faces_outward(ps, mf);
}

TEST(Membrane, OuterLayerOfALatticeIsOneSurface) {
  // The outer layer of an FCC lattice in a cylinder (the PFC3D study's method (b) specimen, here
  // 6 mm x 16 mm of 2 mm spheres): a lattice mirror-symmetric about the seam at theta = 0, with
  // co-circular points in the unrolled layer. The triangulation must split them the same way on
  // both sides of the seam: an annulus (V - E + F = 0), every sphere in a face, faces outward.
  ParticleStore ps;
  for (const Vec3& p : scenarios::lattice_sites_cylinder(scenarios::Lattice::Fcc, 2e-3, 1e-3, {0, 0, 0}, 6e-3, 16e-3))
    ps.add_sphere(p, 1e-3, 2650, 0);
  double R = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) R = std::max(R, std::hypot(ps.pos[i].x, ps.pos[i].y) + ps.radius[i]);
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  scenarios::LayerMembraneDef d;
  d.radius = R;
  d.thickness = 1e-3;
  d.material = 1;
  d.group = 3;
  d.bond_kn = d.bond_ks = 100;
  const auto m = scenarios::turn_layer_into_membrane(d, ps, bs, mf);
  ASSERT_GT(m.spheres, 60u);
  EXPECT_EQ(m.spheres - bs.size() + mf.size(), 0u) << "an annulus: V - E + F = 0";
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.group[i] == 3) {
      EXPECT_GE(mf.start[i + 1] - mf.start[i], 1u) << i;
    }
  }
  expect_faces_outward(ps, mf);
}

TEST(Membrane, OuterLayerNeedsALayer) {
  ParticleStore ps;
  for (int k = 0; k < 20; ++k) ps.add_sphere({1e-3 * std::cos(k), 1e-3 * std::sin(k), 1e-4 * k}, 4e-4, 2650, 0);
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  scenarios::LayerMembraneDef d;
  d.radius = 5e-3;
  d.thickness = 4e-4;
  EXPECT_THROW(scenarios::turn_layer_into_membrane(d, ps, bs, mf), InputError);
}

}  // namespace
}  // namespace grainlab::test

namespace grainlab::test {
namespace {

TEST(Membrane, ContainmentByRaysAgreesWithTheWindingNumber) {
  // The binned ray test against the winding number at 8,000 random points around a lattice
  // membrane (R 5 mm, H 10 mm): as built, bulged into a barrel and wrinkled at random, and
  // tilted and dented so that it is far from a cylinder about the axis it is asked about.
  ParticleStore ps;
  bonds::BondStore bs;
  bonds::MembraneFaces mf;
  const auto d = membrane_def(2000);
  scenarios::build_membrane(d, ps, bs, mf);
  Rng rng(17);
  bonds::MembraneContainment box;
  auto compare = [&](const char* what, const Vec3& axis) {
    box.build(mf, ps, axis);
    int mismatched = 0, inside = 0;
    for (int k = 0; k < 8000; ++k) {
      const Vec3 x{rng.uniform(-7e-3, 7e-3), rng.uniform(-7e-3, 7e-3), rng.uniform(-1e-3, 11e-3)};
      const bool in = bonds::inside_membrane(mf, ps, x);
      mismatched += box.inside(x) != in;
      inside += in;
    }
    EXPECT_EQ(mismatched, 0) << what;
    EXPECT_GT(inside, 2000) << what;  // (the test asks on both sides)
    EXPECT_LT(inside, 6000) << what;
    EXPECT_TRUE(box.inside({axis.x, axis.y, 5e-3})) << what;  // on the axis itself
    EXPECT_FALSE(box.inside({0, 0, 12e-3})) << what;
    // Past the end rings (z 0 and 10 mm), within the lateral surface prolonged: only laterally inside.
    for (const double z : {-5e-4, 10.5e-3}) {
      EXPECT_FALSE(box.inside({axis.x, axis.y, z})) << what;
      EXPECT_TRUE(box.inside_laterally({axis.x, axis.y, z})) << what;
      EXPECT_FALSE(box.inside_laterally({axis.x + 6.5e-3, axis.y, z})) << what;
    }
  };
  compare("cylinder", {0, 0, 0});
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3 x = ps.pos[i];
    const double s = 1 + 0.2 * std::sin(M_PI * x.z / d.height) + 0.02 * rng.uniform(-1, 1);
    ps.pos[i] = {x.x * s, x.y * s, x.z + 5e-5 * rng.uniform(-1, 1)};
  }
  compare("wrinkled barrel", {0, 0, 0});
  for (std::size_t i = 0; i < ps.size(); ++i) {
    Vec3& x = ps.pos[i];
    x.x += 0.15 * (x.z - 5e-3);  // sheared sideways, top to the right
    if (x.x > 0 && std::fabs(x.z - 5e-3) < 2e-3) x.x *= 0.6;  // dented on one side
  }
  compare("sheared and dented, off its axis", {1e-3, -5e-4, 0});

  // A ray through a vertex: points at exactly the height (and angle) of membrane spheres of the
  // undeformed lattice are inside, once.
  ParticleStore ps2;
  bonds::BondStore bs2;
  bonds::MembraneFaces mf2;
  scenarios::build_membrane(d, ps2, bs2, mf2);
  box.build(mf2, ps2, {0, 0, 0});
  int rows_tested = 0;
  for (std::size_t i = 0; i < ps2.size(); i += 7) {
    const Vec3 v = ps2.pos[i];
    if (v.z <= 1e-4 || v.z >= d.height - 1e-4) continue;  // (the end rows: the caps)
    const Vec3 inward{0.5 * v.x, 0.5 * v.y, v.z}, beyond{1.5 * v.x, 1.5 * v.y, v.z};
    EXPECT_TRUE(box.inside(inward)) << i;
    EXPECT_FALSE(box.inside(beyond)) << i;
    EXPECT_TRUE(bonds::inside_membrane(mf2, ps2, inward)) << i;
    ++rows_tested;
  }
  EXPECT_GT(rows_tested, 100);
}

TEST(Membrane, InsideTestStabilityRuleAndTheBlowUpMessage) {
  // A lattice membrane (R 5 mm, H 10 mm, 100 N/m bonds) at 100 kPa: inside/outside by the
  // winding number of the closed surface, its mean bond length and the rule's stiffness; a
  // grain outside it that leaves the domain is reported as passing through the membrane.
  auto sc = scenario(R"([simulation]
steps = 1
dt = 1e-7
[[material]]
name = "skin"
density = 1000
youngs_modulus = 1e7
[[particle]]
material = "skin"
radius = 1e-4
position = [0, 0, 0.005]
)");
  World& w = sc.world;
  const auto d = membrane_def(2000);
  scenarios::build_membrane(d, w.particles, w.bonds, w.membrane);
  w.membrane.pressure = 1e5;
  prepare(w);
  const ParticleStore& ps = w.particles;
  EXPECT_TRUE(bonds::inside_membrane(w.membrane, ps, {0, 0, 0.005}));
  EXPECT_TRUE(bonds::inside_membrane(w.membrane, ps, {4.5e-3, 0, 0.001}));
  EXPECT_FALSE(bonds::inside_membrane(w.membrane, ps, {5.5e-3, 0, 0.005}));
  EXPECT_FALSE(bonds::inside_membrane(w.membrane, ps, {0, 0, 0.0101}));  // above the top ring's cap
  EXPECT_FALSE(bonds::inside_membrane(w.membrane, ps, {0, 0, -1e-4}));

  const bonds::MembraneStability st = bonds::membrane_stability(w.bonds, w.membrane, ps);
  // Per sphere one bond around, two up (none from the top row), each a chord.
  const double n = double(d.around), rows = double(d.rows), dz = d.height / (rows - 1);
  const double around = 2 * d.radius * std::sin(M_PI / n), half = 2 * d.radius * std::sin(M_PI / (2 * n));
  EXPECT_NEAR(st.spacing, (rows * around + 2 * (rows - 1) * std::sqrt(half * half + dz * dz)) / (3 * rows - 2), 1e-12);
  EXPECT_EQ(st.bond_stiffness, 100);
  EXPECT_NEAR(st.needed, 1.25 * 1e5 * st.spacing, 1e-9);
  EXPECT_TRUE(st.stable());  // 100 N/m against 1.25 x 1e5 Pa x ~0.7 mm = ~85 N/m

  // The grain leaves through the membrane and the domain.
  w.particles.pos[ps.find(0)] = {1.0, 0, 0.005};
  try {
    check_sanity(w, diagnose(w));
    ADD_FAILURE() << "no blow-up";
  } catch (const BlowUpError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle 0 left the domain at step 0 (position 1, 0, 0.005 m); particle 0 passed through the membrane "
                     "(it is outside the membrane's surface). Membrane rule (docs/models/membrane.md#stability): bond stiffness "
                     "k_n >= 1.25 x cell pressure x sphere spacing"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("the bonds have 100 N/m (the rule holds: check the time step"), std::string::npos) << m;
  }
  // A membrane sphere flung out: the membrane tore or wrinkled; with softer bonds the fix.
  w.particles.pos[ps.find(0)] = {0, 0, 0.005};
  for (std::size_t q = 0; q < w.bonds.size(); ++q) w.bonds.kn[q] = 50;
  w.particles.pos[ps.find(1)] = {0, 1.0, 0.005};
  try {
    check_sanity(w, diagnose(w));
    ADD_FAILURE() << "no blow-up";
  } catch (const BlowUpError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle 1 left the domain at step 0 (position 0, 1, 0.005 m); particle 1 is a membrane sphere: the "
                     "membrane tore or wrinkled"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("the bonds have 50 N/m: raise bond_normal_stiffness and bond_shear_stiffness in [triaxial.membrane]"),
              std::string::npos)
        << m;
  }
  // A grain pressed into a membrane sphere from inside: the pair names the membrane sphere
  // (the larger id), not the grain.
  w.particles.pos[ps.find(1)] = {d.radius, 0, 0};  // back on its ring
  const std::uint32_t mid = std::uint32_t(1 + d.around * (d.rows / 2));
  const Vec3 x = ps.pos[ps.find(mid)];
  w.particles.pos[ps.find(0)] = (1 - 2e-4 / d.radius) * Vec3{x.x, x.y, 0} + Vec3{0, 0, x.z};  // 0.15 mm deep
  prepare(w);
  try {
    check_sanity(w, diagnose(w));
    ADD_FAILURE() << "no blow-up";
  } catch (const BlowUpError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(fmt::format("at step 0 particles 0 and {} overlap by ", mid), 0), 0u) << m;
    EXPECT_NE(m.find(fmt::format("; particle {} is a membrane sphere: the membrane tore or wrinkled", mid)), std::string::npos)
        << m;
  }
}

}  // namespace
}  // namespace grainlab::test
