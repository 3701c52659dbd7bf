#include "sim/breakage.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/rng.hpp"
#include "shapes/clump.hpp"
#include "sim/topology.hpp"
#include "sim/world.hpp"

namespace grainlab::breakage {

double characteristic_strength(const Model& m, double d) {
  return m.size_exponent == 0 ? m.strength : m.strength * std::pow(m.reference_diameter / d, m.size_exponent);
}

double grain_strength(const Model& m, std::uint32_t id, double d) {
  // One stream per (seed, id): its first number. U in (0, 1], so -ln U is finite.
  Rng rng(m.seed ^ (0x9e3779b97f4a7c15ULL * (std::uint64_t{id} + 1)));
  const double u = 1.0 - rng.uniform();
  return characteristic_strength(m, d) * std::pow(-std::log(u), 1.0 / m.weibull_modulus);
}

double grain_diameter(const World& w, std::uint32_t c) { return 2.0 * w.clump_equivalent_radius(c); }

GrainLoad grain_load(const World& w, std::uint32_t c) {
  const ClumpStore& cs = w.clumps;
  const ParticleStore& ps = w.particles;
  const PairContacts& pc = w.contacts;
  const WallContacts& wc = w.wall_contacts;
  const Vec3 X = cs.body.pos[c];
  const bool stored = !pc.normal.empty();
  double mxx = 0, myy = 0, mxy = 0, largest2 = 0;
  GrainLoad g;
  auto add = [&](const Vec3& point, const Vec3& f) {
    // (periodic cells: the point is built from a's stored position, which may be a period away
    // from this grain when it is b)
    const Vec3 d = w.periodic.any() ? w.periodic.minimum_image(point - X) : point - X;
    mxx += d.x * f.x;
    myy += d.y * f.y;
    mxy += 0.5 * (d.x * f.y + d.y * f.x);
    ++g.contacts;
    const double f2 = norm2(f);
    if (f2 > largest2) {
      largest2 = f2;
      g.largest = f;
    }
  };
  // The contact point of pair row q: stored for level-set rows, mid-overlap on the line of
  // centres for two spheres (b at its minimum image in a periodic cell).
  auto point = [&](std::uint32_t q) {
    if (stored && norm2(pc.normal[q]) > 0) return pc.point[q];
    const Vec3 xa = ps.pos[pc.a[q]];
    const Vec3 d = w.periodic.any() ? w.periodic.minimum_image(xa - ps.pos[pc.b[q]]) : xa - ps.pos[pc.b[q]];
    return xa - (ps.radius[pc.a[q]] - 0.5 * pc.overlap[q]) * normalized(d);
  };
  for (std::uint32_t k = cs.member_start[c]; k < cs.member_start[c + 1]; ++k) {
    const std::uint32_t i = cs.member_slot[k];
    for (std::uint32_t e = pc.b_start[i]; e < pc.b_start[i + 1]; ++e) {  // i is b: partners of smaller id
      const std::uint32_t q = pc.b_adj[e];
      if (pc.overlap[q] > 0) add(point(q), -1.0 * pc.force[q]);
    }
    for (std::uint32_t q = pc.a_start[i]; q < pc.a_start[i + 1]; ++q)  // i is a: larger ids
      if (pc.overlap[q] > 0) add(point(q), pc.force[q]);
    for (std::uint32_t q = wc.row_begin[i]; q < wc.row_end[i]; ++q)
      if (wc.overlap[q] > 0) add(wc.point[q], wc.force[q]);
  }
  const double v = cs.volume[c];
  g.sxx = -mxx / v;
  g.syy = -myy / v;
  g.sxy = -mxy / v;
  g.tau = std::sqrt(0.25 * (g.sxx - g.syy) * (g.sxx - g.syy) + g.sxy * g.sxy);
  return g;
}

Fragments split_grain(TopologyChange& change, World& w, std::uint32_t c, const Vec3& dir) {
  const ClumpStore& cs = w.clumps;
  Fragments out;
  // Sides of the line through the centroid along dir, in the body frame.
  const Quat q = cs.body.ori[c];
  const Vec3 e = rotate(conj(q), dir);
  auto left_of = [&](const Vec3& o) { return e.x * o.y - e.y * o.x >= 0; };
  {
    const std::vector<Vec3>& offsets = w.clump_shapes[cs.body.shape[c]].offset;
    const auto on_left = std::count_if(offsets.begin(), offsets.end(), left_of);
    if (on_left == 0 || on_left == std::ptrdiff_t(offsets.size())) return out;  // all on one side: no split
  }
  // The parent as it is now (the stores grow below).
  const ClumpShape parent = w.clump_shapes[cs.body.shape[c]];
  const Vec3 X = cs.body.pos[c];
  const double mass = cs.body.mass[c];
  const std::uint32_t id = cs.body.id[c], material = cs.body.material[c];
  const std::uint32_t first = cs.member_start[c];
  std::vector<std::uint32_t> old_member(cs.member_id.begin() + first, cs.member_id.begin() + cs.member_start[c + 1]);
  std::array<std::vector<std::uint32_t>, 2> side;
  for (std::uint32_t k = 0; k < parent.offset.size(); ++k) side[left_of(parent.offset[k]) ? 0 : 1].push_back(k);
  std::array<ClumpShape, 2> frag;
  for (int s = 0; s < 2; ++s) {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    std::vector<std::array<Vec3, 3>> cells;
    for (const std::uint32_t k : side[s]) {
      centres.push_back(parent.offset[k]);
      radii.push_back(parent.radius[k]);
      if (!parent.cell.empty()) cells.push_back(parent.cell[k]);
    }
    const shapes::MassProperties mp =
        cells.empty() ? shapes::disc_union_mass(centres, radii, w.thickness) : shapes::cells_mass(cells, w.thickness);
    frag[s] = make_clump_shape(parent.name + (s == 0 ? "/a" : "/b"), mp, centres, radii, cells);
  }
  // The fragments share the parent's mass: for cells their volumes sum to the parent's (the
  // density is the parent's); for a union of discs they need not.
  const double density = mass / (frag[0].volume + frag[1].volume);
  std::array<BodyPart, 2> parts;
  for (int s = 0; s < 2; ++s) {
    BodyPart& p = parts[s];
    p.kind = BodyPart::Kind::Clump;
    p.shape = std::uint32_t(w.clump_shapes.size());
    p.position = X + rotate(q, frag[s].source_centroid);
    p.orientation = q * frag[s].source_frame;
    p.density = density;
    p.material = material;
    w.clump_shapes.push_back(std::move(frag[s]));
  }
  const std::vector<std::uint32_t> ids = split_body(change, w, id, parts);
  // The new members' ids, by the parent's member index.
  std::vector<std::uint32_t> new_member(old_member.size());
  for (int s = 0; s < 2; ++s) {
    const std::uint32_t slot = cs.body.find(ids[s]);
    for (std::size_t j = 0; j < side[s].size(); ++j) new_member[side[s][j]] = cs.member_id[cs.member_start[slot] + j];
    out.id[s] = ids[s];
    out.discs[s] = std::uint32_t(side[s].size());
  }
  out.split = true;
  // Exclusions: those of the parent's members carry over to their new ids; the members of the
  // two fragments that overlap now are added.
  std::vector<std::uint64_t>& ex = w.neighbors.excluded;
  auto renamed = [&](std::uint32_t m) {
    const auto it = std::find(old_member.begin(), old_member.end(), m);
    return it == old_member.end() ? m : new_member[std::size_t(it - old_member.begin())];
  };
  for (std::uint64_t& key : ex) key = pair_key(renamed(std::uint32_t(key >> 32)), renamed(std::uint32_t(key)));
  for (const std::uint32_t k : side[0])
    for (const std::uint32_t l : side[1]) {
      const double reach = parent.radius[k] + parent.radius[l];
      if (norm2(parent.offset[k] - parent.offset[l]) < reach * reach) ex.push_back(pair_key(new_member[k], new_member[l]));
    }
  std::sort(ex.begin(), ex.end());
  ex.erase(std::unique(ex.begin(), ex.end()), ex.end());
  return out;
}

namespace {

// Excluded pairs whose discs no longer overlap (or are gone) may touch again: dropped, and the
// lists rebuilt at the next step.
void release_separated(World& w) {
  std::vector<std::uint64_t>& ex = w.neighbors.excluded;
  if (ex.empty()) return;
  const ParticleStore& ps = w.particles;
  const std::size_t before = ex.size();
  std::erase_if(ex, [&](std::uint64_t key) {
    const std::uint32_t a = ps.find(std::uint32_t(key >> 32)), b = ps.find(std::uint32_t(key));
    if (a == ParticleStore::kNoSlot || b == ParticleStore::kNoSlot) return true;
    const Vec3 d = w.periodic.any() ? w.periodic.minimum_image(ps.pos[a] - ps.pos[b]) : ps.pos[a] - ps.pos[b];
    const double reach = ps.radius[a] + ps.radius[b];
    return norm2(d) >= reach * reach;
  });
  if (ex.size() != before) w.neighbors.invalidate();
}

}  // namespace

namespace {
// A grain that can split (two members or more) whose shear stress reaches its strength.
// (strength: the cached one of slot c, or drawn if the cache holds another grain there)
bool fails(const World& w, std::uint32_t c, const GrainLoad& g) {
  const ClumpStore& cs = w.clumps;
  if (cs.member_start[c + 1] - cs.member_start[c] < 2 || g.contacts == 0) return false;
  const Model& m = w.breakage;
  const double strength = c < m.strength_of.size() && m.strength_of[c] == cs.body.id[c]
                              ? m.strength_cache[c]
                              : grain_strength(m, cs.body.id[c], grain_diameter(w, c));
  return g.tau >= strength;
}

// The strengths of the clumps in their slots, drawn again where a slot holds another grain
// (after splits or a storage sort).
void cache_strengths(World& w) {
  Model& m = w.breakage;
  const ClumpStore& cs = w.clumps;
  const std::size_t n = cs.size();
  m.strength_cache.resize(n);
  m.strength_of.resize(n, ParticleStore::kNoBody);
  for (std::size_t c = 0; c < n; ++c)
    if (m.strength_of[c] != cs.body.id[c]) {
      m.strength_of[c] = cs.body.id[c];
      m.strength_cache[c] = grain_strength(m, cs.body.id[c], grain_diameter(w, std::uint32_t(c)));
    }
}
}  // namespace

namespace {
// The shear stress of every clump from one pass over the contacts (storage order), into
// m.screen (per slot: mxx, myy, mxy, contacts). Its sums run in another order than
// grain_load's, so it only screens: a grain whose screened tau is within kScreenMargin of its
// strength is loaded again by grain_load, which decides (the same splits as loading every
// grain, at a pass over the contacts instead of over every member's).
constexpr double kScreenMargin = 1e-6;

void screen_loads(World& w) {
  Model& m = w.breakage;
  const ClumpStore& cs = w.clumps;
  const ParticleStore& ps = w.particles;
  const PairContacts& pc = w.contacts;
  const WallContacts& wc = w.wall_contacts;
  m.screen.assign(4 * cs.size(), 0.0);
  const bool stored = !pc.normal.empty();
  auto add = [&](std::uint32_t particle, const Vec3& point, const Vec3& f) {
    const std::uint32_t body = ps.body[particle];
    if (body == ParticleStore::kNoBody) return;
    const std::uint32_t c = cs.body.find(body);
    const Vec3 X = cs.body.pos[c];
    const Vec3 d = w.periodic.any() ? w.periodic.minimum_image(point - X) : point - X;
    double* row = &m.screen[4 * std::size_t(c)];
    row[0] += d.x * f.x;
    row[1] += d.y * f.y;
    row[2] += 0.5 * (d.x * f.y + d.y * f.x);
    row[3] += 1;
  };
  for (std::size_t q = 0; q < pc.size(); ++q) {
    if (!(pc.overlap[q] > 0)) continue;
    const std::uint32_t a = pc.a[q], b = pc.b[q];
    Vec3 point;
    if (stored && norm2(pc.normal[q]) > 0) {
      point = pc.point[q];
    } else {
      const Vec3 xa = ps.pos[a];
      const Vec3 d = w.periodic.any() ? w.periodic.minimum_image(xa - ps.pos[b]) : xa - ps.pos[b];
      point = xa - (ps.radius[a] - 0.5 * pc.overlap[q]) * normalized(d);
    }
    add(a, point, pc.force[q]);
    add(b, point, -1.0 * pc.force[q]);
  }
  for (std::size_t q = 0; q < wc.size(); ++q)
    if (wc.overlap[q] > 0) add(wc.particle[q], wc.point[q], wc.force[q]);
}
}  // namespace

void crush(World& w) {
  Model& m = w.breakage;
  std::vector<Split>& out = m.last;
  out.clear();
  release_separated(w);  // (also without the model: a restart may have dropped [breakage])
  if (!m.enabled) return;
  const ParticleStore& bodies = w.clumps.body;
  const std::size_t n = w.clumps.size();
  m.load.resize(n);
  cache_strengths(w);
  screen_loads(w);
  std::uint32_t failing = 0;
  for (std::size_t c = 0; c < n; ++c) {
    GrainLoad& g = m.load[c];
    g.fails = false;
    const double* row = &m.screen[4 * c];
    if (row[3] == 0 || w.clumps.member_start[c + 1] - w.clumps.member_start[c] < 2) continue;
    const double v = w.clumps.volume[c];
    const double sxx = -row[0] / v, syy = -row[1] / v, sxy = -row[2] / v;
    const double tau = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    if (tau < (1 - kScreenMargin) * m.strength_cache[c]) continue;
    g = grain_load(w, std::uint32_t(c));
    g.fails = fails(w, std::uint32_t(c), g);
    failing += g.fails;
  }
  if (failing == 0) return;
  // Rounds: the grains that fail, by ascending id; then the fragments that fail under the forces
  // after their split.
  std::vector<std::pair<std::uint32_t, GrainLoad>> round;  // slot, load
  for (const std::uint32_t c : bodies.by_id)
    if (m.load[c].fails) round.emplace_back(c, m.load[c]);
  while (!round.empty()) {
    TopologyChange change(w);
    std::vector<std::uint32_t> made;
    for (const auto& [c, g] : round) {
      Split s;
      s.step = w.step;
      s.time = w.time;
      s.parent = w.clumps.body.id[c];
      s.position = w.clumps.body.pos[c];
      s.direction = normalized(g.largest);
      s.diameter = grain_diameter(w, c);
      s.tau = g.tau;
      s.strength = grain_strength(m, s.parent, s.diameter);
      const Fragments f = split_grain(change, w, c, s.direction);
      if (!f.split) continue;
      s.fragments = f.id;
      s.discs = f.discs;
      out.push_back(s);
      made.push_back(f.id[0]);
      made.push_back(f.id[1]);
    }
    if (made.empty()) break;
    change.commit();
    m.splits += made.size() / 2;
    round.clear();
    std::sort(made.begin(), made.end());
    for (const std::uint32_t id : made) {
      const std::uint32_t c = w.clumps.body.find(id);
      const GrainLoad g = grain_load(w, c);
      if (fails(w, c, g)) round.emplace_back(c, g);
    }
  }
}

}  // namespace grainlab::breakage
