// Topology changes (bodies removed, added, split mid-run) and a storage order free of ids:
// conservation, history kept for surviving pairs, and the same bits for any thread count,
// across restarts and with or without re-sorting the storage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/parallel.hpp"
#include "core/rng.hpp"
#include "helpers.hpp"
#include "app/frames.hpp"
#include "app/runner.hpp"
#include "sim/checkpoint.hpp"
#include "shapes/level_set.hpp"
#include "sim/topology.hpp"

namespace grainlab::test {
namespace {

// Frictional spheres poured into a cylinder: many persistent contacts with shear history.
std::string pour(int count = 2500, const char* extra_sim = "") {
  return fmt::format(R"([simulation]
steps = 1
seed = 9
dt = 4e-6
{}
[contact]
normal = "hertz"
rolling = "epsd"
[[material]]
name = "m"
density = 2500
youngs_modulus = 5e7
poisson_ratio = 0.25
restitution = 0.4
friction = 0.5
rolling_friction = 0.1
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[wall]]
type = "cylinder"
radius = 0.0095
length = 0.06
material = "m"
[[generate]]
count = {}
material = "m"
radius_range = [0.0004, 0.0008]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.0094
height = 0.03
velocity = [0, 0, -1.0]
)",
                     extra_sim, count);
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The slot of the free particle with the most touching pair contacts (smallest id on ties).
std::uint32_t busiest(const World& w) {
  std::vector<int> count(w.particles.size(), 0);
  for (std::size_t q = 0; q < w.contacts.size(); ++q)
    if (w.contacts.overlap[q] > 0) { ++count[w.contacts.a[q]]; ++count[w.contacts.b[q]]; }
  std::uint32_t best = w.particles.by_id.front();
  for (const std::uint32_t i : w.particles.by_id)
    if (count[i] > count[best]) best = i;
  return best;
}

// A sphere split into two halves of its mass, side by side along `axis` about its centre.
std::vector<BodyPart> halves(const World& w, std::uint32_t slot, const Vec3& axis) {
  const ParticleStore& ps = w.particles;
  const double r = ps.radius[slot] * std::cbrt(0.5);
  const double density = w.materials[ps.material[slot]].density;
  std::vector<BodyPart> parts(2);
  for (int k = 0; k < 2; ++k) {
    parts[k].kind = BodyPart::Kind::Sphere;
    parts[k].radius = r;
    parts[k].position = ps.pos[slot] + (k == 0 ? 0.5 * r : -0.5 * r) * axis;
    parts[k].density = density;
    parts[k].material = ps.material[slot];
  }
  return parts;
}

void expect_momenta_equal(const Momenta& a, const Momenta& b, double p_scale, double l_scale) {
  EXPECT_NEAR(b.mass / a.mass, 1.0, 1e-14);
  EXPECT_LT(norm(b.linear - a.linear), 1e-13 * p_scale);
  EXPECT_LT(norm(b.angular - a.angular), 1e-13 * l_scale);
}

TEST(Topology, SplitGrainConservesMomentaAndNeighboursKeepTheirHistory) {
  set_threads(2);
  auto sc = scenario(pour(1200));
  World& w = sc.world;
  prepare(w);
  for (int s = 0; s < 6000; ++s) step(w);
  const std::uint32_t slot = busiest(w);
  const std::uint32_t id = w.particles.id[slot];
  const Momenta before = total_momenta(w);
  // Scales for "to rounding": the largest single momentum and moment of momentum.
  double p_scale = 0, l_scale = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    p_scale = std::max(p_scale, w.particles.mass[i] * norm(w.particles.vel[i]));
    l_scale = std::max(l_scale, w.particles.mass[i] * norm(cross(w.particles.pos[i], w.particles.vel[i])));
  }
  ASSERT_GT(p_scale, 0);
  // The contacts of the others, with their history, before the split.
  std::map<std::uint64_t, ContactHistory> others;
  int with_shear = 0;
  for (const SavedHistory& h : saved_contacts(w).pairs) {
    if (std::uint32_t(h.key >> 32) == id || std::uint32_t(h.key) == id) continue;
    others[h.key] = h.history;
    with_shear += norm(h.history.shear) > 0;
  }
  ASSERT_GT(with_shear, 100) << "the test needs contacts with shear history";
  const std::uint32_t next = w.particles.next_id;

  TopologyChange change(w);
  const auto ids = split_body(change, w, id, halves(w, slot, normalized(Vec3{1, 2, 0.5})));
  change.commit();
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{next, next + 1}));  // new ids, in order
  EXPECT_EQ(w.particles.find(id), ParticleStore::kNoSlot);
  EXPECT_EQ(w.particles.size(), 1201u);
  expect_momenta_equal(before, total_momenta(w), p_scale, l_scale);

  std::size_t kept = 0;
  for (const SavedHistory& h : saved_contacts(w).pairs) {
    const auto it = others.find(h.key);
    if (it == others.end()) continue;
    ++kept;
    EXPECT_EQ(std::memcmp(&h.history, &it->second, sizeof(ContactHistory)), 0)
        << "pair " << h.key << ": shear " << norm(h.history.shear) << " was " << norm(it->second.shear) << ", roll "
        << norm(h.history.roll) << " was " << norm(it->second.roll);
  }
  EXPECT_EQ(kept, others.size()) << "every contact between unchanged partners survives";
  // And the run goes on.
  for (int s = 0; s < 200; ++s) step(w);
  check_sanity(w, diagnose(w));
  set_threads(max_threads());
}

TEST(Topology, SplitClumpIntoItsMembersKeepsItsRigidMotion) {
  // A spinning, moving dimer in free space split into its two (non-overlapping) member balls:
  // the parts tile the body exactly, so each moves as the body did (v_i = V + w x r_i,
  // w_i = w), and momentum and angular momentum are those of the body.
  auto sc = scenario(R"([simulation]
steps = 1
dt = 1e-6
gravity = [0, 0, 0]
[[material]]
name = "m"
density = 2000
youngs_modulus = 1e7
[[clump]]
name = "dimer"
members = [[-1e-3, 0, 0, 8e-4], [1e-3, 0, 0, 8e-4]]
[[particle]]
clump = "dimer"
material = "m"
position = [0.01, 0.02, -0.005]
orientation = [0.9, 0.1, 0.3, 0.2]
velocity = [0.3, -0.2, 0.1]
angular_velocity = [5, 40, -30]
)");
  World& w = sc.world;
  prepare(w);
  ASSERT_EQ(w.clumps.size(), 1u);
  const Momenta before = total_momenta(w);
  const Vec3 V = w.clumps.body.vel[0], Omega = w.clumps.body.omega[0];
  const std::uint32_t cid = w.clumps.body.id[0];
  std::vector<BodyPart> parts;
  for (std::uint32_t k = 0; k < 2; ++k) {
    const std::uint32_t m = w.clumps.member_slot[k];
    BodyPart p;
    p.radius = w.particles.radius[m];
    p.position = w.particles.pos[m];
    p.density = 2000;
    parts.push_back(p);
  }
  TopologyChange change(w);
  const auto ids = split_body(change, w, cid, parts);
  change.commit();
  EXPECT_EQ(w.clumps.size(), 0u);
  ASSERT_EQ(w.particles.size(), 2u);
  const Momenta after = total_momenta(w);
  expect_momenta_equal(before, after, before.mass * norm(V), norm(before.angular));
  const Vec3 X = 0.5 * (w.particles.pos[0] + w.particles.pos[1]);
  for (std::uint32_t i = 0; i < 2; ++i) {
    EXPECT_LT(norm(w.particles.omega[i] - Omega), 1e-12 * norm(Omega));
    EXPECT_LT(norm(w.particles.vel[i] - (V + cross(Omega, w.particles.pos[i] - X))), 1e-12 * norm(Omega) * 1e-3);
  }
  EXPECT_THROW(TopologyChange(w).remove(cid), InputError);  // gone
}

// Removes five grains, adds three spheres above the pile and splits the busiest grain, at
// step `at` of a run.
void change_mid_pour(World& w) {
  TopologyChange change(w);
  for (std::uint32_t id : {10u, 200u, 999u, 1500u, 2400u}) change.remove(id);
  for (int k = 0; k < 3; ++k) {
    BodyPart p;
    p.radius = 0.0005;
    p.position = {0.003 * (k - 1), 0.001, 0.05};
    p.density = 2500;
    const std::uint32_t id = change.add(p);
    w.particles.vel[w.particles.size() - 1] = {0.1 * k, 0, -0.5};
    EXPECT_EQ(id, w.particles.id.back());
  }
  const std::uint32_t slot = busiest(w);
  split_body(change, w, w.particles.id[slot], halves(w, slot, Vec3{0, 0, 1}));
  change.commit();
}

TEST(Topology, RemoveAndAddMidPourSameBitsOnThreadsAndAcrossARestart) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  const int n = 1200, at = 700;
  const std::string text = pour();
  auto run = [&](int threads, const char* extra) {
    set_threads(threads);
    auto sc = scenario(extra[0] ? pour(2500, extra) : text);
    prepare(sc.world);
    for (int s = 0; s < 2 * n; ++s) {
      if (s == at) change_mid_pour(sc.world);
      step(sc.world);
    }
    EXPECT_EQ(sc.world.particles.size(), 2500u - 5 + 3 + 1);
    return state_hash(sc.world);
  };
  const std::uint64_t h1 = run(1, "");
  EXPECT_EQ(run(2, ""), h1) << "2 threads";
  EXPECT_EQ(run(4, ""), h1) << "4 threads";
  EXPECT_EQ(run(2, "sort_every = 30"), h1) << "re-sorted every 30 steps";
  // Checkpoint after the change, restart, go on.
  set_threads(2);
  auto first = scenario(text);
  prepare(first.world);
  for (int s = 0; s < n; ++s) {
    if (s == at) change_mid_pour(first.world);
    step(first.world);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "grainlab_topology_restart.ckpt").string();
  write_checkpoint(capture(first.world, first.text, first.name), path);
  const Checkpoint c = read_checkpoint(path);
  auto second = app::load_scenario(c.scenario_text, "restart", {}, &c);
  restore(second.world, c);
  EXPECT_EQ(second.world.particles.next_id, first.world.particles.next_id);
  for (int s = 0; s < n; ++s) step(second.world);
  EXPECT_EQ(state_hash(second.world), h1) << "across a restart after the change";
  std::remove(path.c_str());
  set_threads(max_threads());
}

TEST(Topology, ReSortedStorageGivesTheSameStateFramesAndCheckpoints) {
  GRAINLAB_SKIP_UNDER_SANITIZER();
  // The same run three ways: in generation order, re-sorted in space every 40 steps, and
  // shuffled at random once mid-run. State, diagnostics, frames and checkpoint files match.
  const auto tmp = std::filesystem::temp_directory_path();
  struct Out { std::uint64_t hash; Diagnostics d; CellStress cs; std::string frame, contacts, ckpt; };
  auto run = [&](const char* extra, bool shuffle, const std::string& tag) {
    set_threads(2);
    auto sc = scenario(pour(2500, extra));
    World& w = sc.world;
    prepare(w);
    for (int s = 0; s < 1500; ++s) {
      if (shuffle && s == 600) {
        std::vector<std::uint32_t> order(w.particles.size());
        for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
        Rng rng(17);
        for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.next() % (i + 1)]);
        reorder_storage(w, order);
        EXPECT_NE(w.particles.id[0], 0u);
      }
      step(w);
    }
    Out o{state_hash(w), diagnose(w), cell_stress(w), "", "", ""};
    const std::string f = (tmp / ("grainlab_sort_" + tag + ".vtu")).string();
    const std::string c = (tmp / ("grainlab_sort_" + tag + "_c.vtu")).string();
    const std::string k = (tmp / ("grainlab_sort_" + tag + ".ckpt")).string();
    app::write_particles_vtu(w, f);
    app::write_contacts_vtu(w, c);
    write_checkpoint(capture(w, "same text", "same name"), k);
    o.frame = read_bytes(f);
    o.contacts = read_bytes(c);
    o.ckpt = read_bytes(k);
    for (const auto& p : {f, c, k}) std::remove(p.c_str());
    if (std::string(extra) != "sort_every = 0") {
      EXPECT_GT(w.sorts, 10u);
    }
    return o;
  };
  const Out plain = run("sort_every = 0", false, "plain");
  for (const Out& o : {run("sort_every = 40", false, "sorted"), run("sort_every = 0", true, "shuffled")}) {
    EXPECT_EQ(o.hash, plain.hash);
    EXPECT_EQ(std::memcmp(&o.d, &plain.d, sizeof(Diagnostics)), 0);
    EXPECT_EQ(std::memcmp(&o.cs, &plain.cs, sizeof(CellStress)), 0);
    EXPECT_TRUE(o.frame == plain.frame) << "particle frames differ";
    EXPECT_TRUE(o.contacts == plain.contacts) << "contact frames differ";
    EXPECT_TRUE(o.ckpt == plain.ckpt) << "checkpoints differ";
  }
  set_threads(max_threads());
}

TEST(Topology, TemplateMadeDuringTheRunTravelsWithTheCheckpoint) {
  // A level-set grain split into two half-size copies of its template (a shape made during the
  // run): the checkpoint after the split finds the new template in templates_<hash>.gllib,
  // and the restart continues bitwise.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "grainlab_topology_templates";
  fs::remove_all(dir);
  fs::create_directories(dir / "checkpoints");
  const std::string toml = R"([simulation]
steps = 1
dt = 2e-6
[[material]]
name = "m"
density = 2650
youngs_modulus = 1e7
restitution = 0.5
friction = 0.4
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [4e-4, 3e-4, 2.5e-4]
grid_spacing = 5e-5
surface_nodes = 300
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
[[particle]]
material = "m"
template = "egg"
position = [0, 0, 0.0003]
velocity = [0, 0, -0.2]
[[particle]]
material = "m"
template = "egg"
position = [0.0002, 0.0001, 0.0012]
orientation = [0.9, 0.1, 0.3, 0.2]
velocity = [0, 0, -0.3]
)";
  auto split = [](World& w) {
    w.templates.push_back(shapes::scaled(w.templates[0], std::cbrt(0.5), "egg/2"));
    const std::uint32_t t = std::uint32_t(w.templates.size() - 1);
    const std::uint32_t slot = w.particles.find(1);
    std::vector<BodyPart> parts(2);
    for (int k = 0; k < 2; ++k) {
      parts[k].kind = BodyPart::Kind::Grain;
      parts[k].shape = t;
      parts[k].position = w.particles.pos[slot] + Vec3{k == 0 ? 3.5e-4 : -3.5e-4, 0, 0};
      parts[k].orientation = w.particles.ori[slot];
      parts[k].density = 2650;
    }
    TopologyChange change(w);
    split_body(change, w, 1, parts);
    change.commit();
  };
  const std::string name = (dir / "case.toml").string();
  auto straight = app::load_scenario(toml, name, {});
  prepare(straight.world);
  for (int s = 0; s < 600; ++s) {
    if (s == 100) split(straight.world);
    step(straight.world);
  }
  auto first = app::load_scenario(toml, name, {});
  prepare(first.world);
  for (int s = 0; s < 300; ++s) {
    if (s == 100) split(first.world);
    step(first.world);
  }
  ASSERT_EQ(first.world.templates.size(), 2u);
  const std::uint64_t hash = shapes::template_library_hash(first.world.templates);
  shapes::write_template_library(templates_file((dir / "checkpoints").string(), hash), first.world.templates);
  const std::string ckpt = (dir / "checkpoints" / "step.ckpt").string();
  write_checkpoint(capture(first.world, first.text, first.name, hash), ckpt);
  const Checkpoint c = read_checkpoint(ckpt);
  ASSERT_EQ(c.templates.size(), 2u);
  auto second = app::load_scenario(c.scenario_text, name, {}, &c);
  ASSERT_EQ(second.world.templates.size(), 2u);
  restore(second.world, c);
  for (int s = 300; s < 600; ++s) step(second.world);
  EXPECT_EQ(state_hash(second.world), state_hash(straight.world));
  EXPECT_EQ(second.world.particles.size(), 3u);
  fs::remove_all(dir);
}

TEST(Topology, BodiesLeavingTheDomainAreRemovedOrStopTheRun) {
  // A sphere and a dimer clump fly out of the domain in opposite directions past a pair.
  // lost = "error" (the default) stops the run there; lost = "remove" removes them in the step
  // they leave in, lists them in lost.csv and keeps the pair. The clump goes when its leading
  // member's centre leaves (1 mm ahead of its own).
  const std::string text = R"([simulation]
steps = 300
dt = 1e-5
gravity = [0, 0, 0]
domain_min = [-0.02, -0.02, -0.02]
domain_max = [0.02, 0.02, 0.02]
[output]
history_every = 100
[[material]]
name = "m"
density = 2000
youngs_modulus = 1e7
[[clump]]
name = "dimer"
members = [[-1e-3, 0, 0, 8e-4], [1e-3, 0, 0, 8e-4]]
[[particle]]
material = "m"
radius = 1e-3
position = [0, 0, 0]
[[particle]]
material = "m"
radius = 1e-3
position = [0, 0, 3e-3]
[[particle]]
material = "m"
radius = 1e-3
position = [-0.015, 0.005, 0]
velocity = [-20, 0, 0]
[[particle]]
clump = "dimer"
material = "m"
position = [0.015, -0.005, 0]
velocity = [10, 0, 0]
)";
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "grainlab_lost_bodies";
  app::RunOptions opt;
  opt.out_dir = out.string();
  opt.progress = false;
  {
    fs::remove_all(out);
    auto sc = scenario(text);
    const app::RunResult r = app::run_scenario(sc, opt);
    EXPECT_EQ(r.status, app::RunStatus::BlownUp);
    EXPECT_NE(r.message.find("particle 2 left the domain"), std::string::npos) << r.message;
  }
  fs::remove_all(out);
  auto sc = scenario(text, {"simulation.lost=\"remove\""});
  ASSERT_EQ(app::run_scenario(sc, opt).status, app::RunStatus::Completed);
  const World& w = sc.world;
  ASSERT_EQ(w.particles.size(), 2u);  // the pair
  EXPECT_EQ(w.clumps.size(), 0u);
  EXPECT_EQ(w.particles.id[w.particles.by_id[0]], 0u);
  EXPECT_EQ(w.particles.id[w.particles.by_id[1]], 1u);
  // lost.csv: the sphere (id 2) and the clump (id 3: its members take 4 and 5), each at the
  // step it left in (one step's travel past the boundary at most), by ascending id.
  std::ifstream f(out / "lost.csv");
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header, "step,time,id,x,y,z,vx,vy,vz,size");
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) ASSERT_EQ(row.size(), 10u);
  EXPECT_EQ(rows[0][2], 2.0);
  EXPECT_LT(rows[0][3], -0.02);
  EXPECT_GE(rows[0][3], -0.02 - 1e-5 * 20 * (1 + 1e-9));
  EXPECT_EQ(rows[0][6], -20.0);
  EXPECT_EQ(rows[0][9], 1e-3);
  EXPECT_NEAR(rows[0][1], rows[0][0] * 1e-5, 1e-12);
  EXPECT_EQ(rows[1][2], 3.0);
  EXPECT_GT(rows[1][3], 0.02 - 1e-3);  // (its centre; the member ahead is past 0.02)
  EXPECT_LE(rows[1][3], 0.02 - 1e-3 + 1e-5 * 10 * (1 + 1e-9));
  EXPECT_EQ(rows[1][6], 10.0);
  EXPECT_EQ(rows[1][9], 0.0);
  std::ifstream js(out / "run.json");
  const std::string run_json((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(run_json.find("\"bodies\": 2"), std::string::npos) << run_json;
  // When a body goes does not depend on the output settings: other rows, frames and
  // checkpoints, the same state.
  auto other = scenario(text, {"simulation.lost=\"remove\"", "output.history_every=7", "output.frame_every=13",
                               "output.checkpoint_every=11"});
  fs::remove_all(out);
  ASSERT_EQ(app::run_scenario(other, opt).status, app::RunStatus::Completed);
  EXPECT_EQ(state_hash(other.world), state_hash(w));
  fs::remove_all(out);
  EXPECT_THROW(scenario(text, {"simulation.lost=\"ignore\""}), InputError);
}

TEST(Topology, BadChangesAreRefused) {
  auto sc = scenario(pour(50));
  World& w = sc.world;
  prepare(w);
  TopologyChange change(w);
  EXPECT_THROW(change.remove(100000), InputError);
  BodyPart p;
  p.radius = -1;
  p.density = 1000;
  EXPECT_THROW(change.add(p), InputError);
  p.radius = 1e-3;
  p.density = 0;
  EXPECT_THROW(change.add(p), InputError);
  p.kind = BodyPart::Kind::Grain;
  p.density = 1000;
  EXPECT_THROW(change.add(p), InputError);  // no templates
  EXPECT_THROW(split_body(change, w, 1, {}), InputError);
}

}  // namespace
}  // namespace grainlab::test
