#include "broadphase/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "narrowphase/sphere_mesh.hpp"

namespace grainlab::broadphase {

namespace {

int cell_coord(double x, double lo, double h, int n) {
  const int c = static_cast<int>(std::floor((x - lo) / h));
  return std::clamp(c, 0, n - 1);
}

// Merge history from a key-sorted source into a key-sorted destination (linear, in order):
// assign(i, s) copies entry s into i, for the source entries that are contacts (in_contact(s):
// touching, or carried and not evaluated since; a row that only was a candidate has nothing
// to carry, and must not look like a contact: mesh slots are matched among contacts). A
// carried entry gets overlap -1 ("history present, not yet evaluated"), so that the force
// loop clears it if the pair no longer touches.
template <class KeyOf, class SrcKeys, class InContact, class Assign>
void carry(std::size_t n, KeyOf key_of, std::vector<double>& overlap, const SrcKeys& src_key, std::size_t src_n,
           InContact in_contact, Assign assign) {
  std::size_t s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t k = key_of(i);
    while (s < src_n && src_key(s) < k) ++s;
    if (s < src_n && src_key(s) == k && in_contact(s)) { assign(i, s); overlap[i] = -1.0; }
  }
}

}  // namespace

bool NeighborList::needs_rebuild(const ParticleStore& ps, const std::vector<Wall>& walls, const PeriodicCell& pc) const {
  const std::size_t n = ps.size();
  if (ref_pos_.size() != n) return true;
  double max_d2 = 0.0;
  bool finite = true;
#pragma omp parallel for schedule(static) reduction(max : max_d2) reduction(&& : finite) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    // (a particle wrapped across a periodic boundary has moved by its minimum image)
    const double d2 = norm2(pc.any() ? pc.minimum_image(ps.pos[i] - ref_pos_[i]) : ps.pos[i] - ref_pos_[i]);
    finite = finite && (d2 <= std::numeric_limits<double>::max());
    max_d2 = std::max(max_d2, d2);
  }
  if (!finite) throw BlowUpError("a particle position became NaN or infinite");
  double wall_move = 0.0;
  for (const Wall& w : walls) wall_move = std::max(wall_move, norm(w.displacement) + w.turn_travel);
  return std::sqrt(max_d2) + wall_move > 0.5 * skin;
}

void NeighborList::bin_levels(const ParticleStore& ps, const PeriodicCell& pc) {
  const std::size_t n = ps.size();
  double r_min = std::numeric_limits<double>::max(), r_max = 0.0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    r_min = std::min(r_min, ps.radius[i]);
    r_max = std::max(r_max, ps.radius[i]);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], ps.pos[i][k]);
      hi[k] = std::max(hi[k], ps.pos[i][k]);
    }
  }
  const int n_levels = n == 0 ? 1 : std::clamp(1 + int(std::floor(std::log2(r_max / r_min))), 1, 8);
  levels_.resize(n_levels);
  for (auto& l : levels_) { l.members.clear(); l.r_max = 0; }
  level_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int l = std::min(n_levels - 1, int(std::floor(std::log2(r_max / ps.radius[i]))));
    level_of_[i] = static_cast<std::uint8_t>(l);
    levels_[l].members.push_back(static_cast<std::uint32_t>(i));
    levels_[l].r_max = std::max(levels_[l].r_max, ps.radius[i]);
  }
  cell_of_.resize(n);
  for (auto& l : levels_) {
    if (l.members.empty()) { l.cell_start.assign(2, 0); l.items.clear(); l.n[0] = l.n[1] = l.n[2] = 1; continue; }
    l.h = 2.0 * l.r_max + skin;
    // Cap the dense grid at a few cells per member: a sparse cloud then gets bigger cells.
    for (;;) {
      double cells = 1;
      for (int k = 0; k < 3; ++k) {
        l.n[k] = std::max(1, int(std::ceil((hi[k] - lo[k]) / l.h)) + 1);
        cells *= l.n[k];
      }
      if (cells <= 8.0 * double(l.members.size()) + 64.0) break;
      l.h *= 1.26;
    }
    l.lo = lo;
    l.cell = {l.h, l.h, l.h};
    for (int k = 0; k < 3; ++k) {
      if (!pc.axis[k]) continue;  // a periodic axis: cells tile the period exactly
      const double L = pc.length(k);
      l.n[k] = int(std::floor(L / l.h));
      if (l.n[k] < 3)
        throw InputError(std::string("the periodic box is too short along ") + "xyz"[k] + " (" + std::to_string(L) +
                         " m): it must span at least 3 x (largest diameter + skin) = " + std::to_string(3 * l.h) +
                         " m so that a pair has one image within reach; enlarge simulation.domain_min / domain_max");
      l.cell[k] = L / l.n[k];
      l.lo[k] = pc.lo[k];
    }
    const std::size_t ncell = std::size_t(l.n[0]) * l.n[1] * l.n[2];
    l.cell_start.assign(ncell + 1, 0);
    for (std::uint32_t i : l.members) {
      const Vec3& x = ps.pos[i];
      const std::size_t c = (std::size_t(cell_coord(x.z, l.lo.z, l.cell.z, l.n[2])) * l.n[1] +
                             cell_coord(x.y, l.lo.y, l.cell.y, l.n[1])) * l.n[0] + cell_coord(x.x, l.lo.x, l.cell.x, l.n[0]);
      cell_of_[i] = static_cast<std::uint32_t>(c);
      ++l.cell_start[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) l.cell_start[c + 1] += l.cell_start[c];
    l.items.resize(l.members.size());
    fill_.assign(l.cell_start.begin(), l.cell_start.end() - 1);
    for (std::uint32_t i : l.members) l.items[fill_[cell_of_[i]]++] = i;
  }
}

void NeighborList::build(const ParticleStore& ps, std::vector<Wall>& walls, const std::vector<WallMesh>& meshes,
                         const PeriodicCell& pc, PairContacts& pairs,
                         WallContacts& wall_contacts, const SavedContacts* restored) {
  const std::span<const SavedHistory> restored_pairs = restored ? std::span(restored->pairs) : std::span<const SavedHistory>{};
  const std::span<const SavedHistory> restored_walls = restored ? std::span(restored->walls) : std::span<const SavedHistory>{};
  const std::size_t n = ps.size();
  bin_levels(ps, pc);
  const bool periodic = pc.any();
  const int nt = max_threads();
  pair_a_.resize(nt); pair_b_.resize(nt); wall_p_.resize(nt); wall_w_.resize(nt); cand_.resize(nt);
  wall_s_.resize(nt); wall_tb_.resize(nt); wall_te_.resize(nt); tris_.resize(nt); mesh_scratch_.resize(nt);
  const std::size_t nw = walls.size();

  for (int t = 0; t < nt; ++t) {
    pair_a_[t].clear(); pair_b_[t].clear(); wall_p_[t].clear(); wall_w_[t].clear();
    wall_s_[t].clear(); wall_tb_[t].clear(); wall_te_[t].clear(); tris_[t].clear();
  }
#pragma omp parallel if (n >= kMinParallel)
  {
    const int t = thread_index();
    const int tn = [] {
#ifdef _OPENMP
      return omp_get_num_threads();
#else
      return 1;
#endif
    }();
    auto& pa = pair_a_[t]; auto& pb = pair_b_[t]; auto& wp = wall_p_[t]; auto& ww = wall_w_[t];
    auto& ws = wall_s_[t]; auto& wtb = wall_tb_[t]; auto& wte = wall_te_[t]; auto& tris = tris_[t];
    auto& cand = cand_[t];
    const std::size_t begin = n * t / tn, end = n * (t + 1) / tn;
    for (std::size_t ii = begin; ii < end; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      const Vec3 xi = ps.pos[i];
      const double ri = ps.radius[i];
      const std::uint32_t gi = ps.group[i], bi = ps.body[i], idi = ps.id[i];
      // The excluded pairs where i is a: a contiguous run of the sorted keys (mostly none).
      const auto ex0 = std::lower_bound(excluded.begin(), excluded.end(), std::uint64_t{idi} << 32);
      const auto ex1 = std::lower_bound(ex0, excluded.end(), (std::uint64_t{idi} + 1) << 32);
      cand.clear();
      // (the periodic search is a separate instantiation: the plain one has no wrap tests)
      auto search = [&](auto periodic_tag) {
        constexpr bool kPeriodic = decltype(periodic_tag)::value;
        // Same contact group or members of the same clump: never in contact. Along periodic
        // axes the distance is the minimum image's.
        auto test = [&](std::uint32_t j) {
          // (i is a, the smaller id: each pair once, with roles independent of the storage)
          const std::uint32_t idj = ps.id[j];
          if (idj <= idi || (gi != 0 && ps.group[j] == gi) || (bi != ParticleStore::kNoBody && ps.body[j] == bi)) return;
          if (ex0 != ex1 && std::binary_search(ex0, ex1, pair_key(idi, idj))) return;
          const double reach = ri + ps.radius[j] + skin;
          const Vec3 d = kPeriodic ? pc.minimum_image(xi - ps.pos[j]) : xi - ps.pos[j];
          if (norm2(d) < reach * reach) cand.push_back((std::uint64_t{idj} << 32) | j);
        };
        // The 27-cell stencil in i's own level, a box query in the others; along a periodic axis
        // the cell range is wrapped (c0..c1 are then unwrapped indices, at most one period).
        for (std::size_t lv = 0; lv < levels_.size(); ++lv) {
          const GridLevel& l = levels_[lv];
          if (l.members.empty()) continue;
          int c0[3], c1[3];
          const double reach = lv == level_of_[i] ? 0.0 : ri + l.r_max + skin;
          for (int k = 0; k < 3; ++k) {
            if (kPeriodic && pc.axis[k]) {
              const auto raw = [&](double x) { return int(std::floor((x - l.lo[k]) / l.cell[k])); };
              c0[k] = lv == level_of_[i] ? raw(xi[k]) - 1 : raw(xi[k] - reach);
              c1[k] = lv == level_of_[i] ? raw(xi[k]) + 1 : raw(xi[k] + reach);
              if (c1[k] - c0[k] + 1 >= l.n[k]) { c0[k] = 0; c1[k] = l.n[k] - 1; }
            } else if (lv == level_of_[i]) {
              const int c = cell_coord(xi[k], l.lo[k], l.cell[k], l.n[k]);
              c0[k] = std::max(0, c - 1); c1[k] = std::min(l.n[k] - 1, c + 1);
            } else {
              c0[k] = cell_coord(xi[k] - reach, l.lo[k], l.cell[k], l.n[k]);
              c1[k] = cell_coord(xi[k] + reach, l.lo[k], l.cell[k], l.n[k]);
            }
          }
          auto wrap = [&](int c, int k) { return kPeriodic && pc.axis[k] ? ((c % l.n[k]) + l.n[k]) % l.n[k] : c; };
          for (int rz = c0[2]; rz <= c1[2]; ++rz)
            for (int ry = c0[1]; ry <= c1[1]; ++ry) {
              const std::size_t row = (std::size_t(wrap(rz, 2)) * l.n[1] + wrap(ry, 1)) * l.n[0];
              if (kPeriodic && pc.axis[0]) {
                for (int rx = c0[0]; rx <= c1[0]; ++rx) {
                  const std::size_t cell = row + wrap(rx, 0);
                  for (std::uint32_t q = l.cell_start[cell]; q < l.cell_start[cell + 1]; ++q) test(l.items[q]);
                }
              } else {
                const std::uint32_t s = l.cell_start[row + c0[0]], e = l.cell_start[row + c1[0] + 1];
                for (std::uint32_t q = s; q < e; ++q) test(l.items[q]);
              }
            }
        }
      };
      if (periodic) search(std::true_type{});
      else search(std::false_type{});
      std::sort(cand.begin(), cand.end());  // by b's id
      for (std::uint64_t c : cand) { pa.push_back(i); pb.push_back(static_cast<std::uint32_t>(c)); }

      for (std::size_t w = 0; w < nw; ++w) {
        if (!walls[w].active) continue;
        if (walls[w].kind == WallKind::Mesh) {
          // Every triangle within r + skin, in the mesh's frame: while the lists hold, any
          // triangle the particle can touch is among them.
          const WallMesh& m = meshes[walls[w].mesh];
          const Vec3 xl = rotate(conj(walls[w].orientation), xi - walls[w].point);
          const double reach = ri + skin, reach2 = reach * reach;
          const std::size_t t0 = tris.size();
          shapes::for_each_near(m.index, xl, reach, mesh_scratch_[t], [&](std::uint32_t tri) {
            const auto cp = narrowphase::closest_point_on_triangle(xl, m.mesh.vertex(tri, 0), m.mesh.vertex(tri, 1),
                                                                   m.mesh.vertex(tri, 2));
            if (cp.dist2 < reach2) tris.push_back(tri);
          });
          if (tris.size() == t0) continue;
          std::sort(tris.begin() + std::ptrdiff_t(t0), tris.end());
          for (std::uint32_t slot = 0; slot < kMeshSlots; ++slot) {
            wp.push_back(i); ww.push_back(static_cast<std::uint32_t>(w)); ws.push_back(std::uint8_t(slot));
            wtb.push_back(std::uint32_t(t0)); wte.push_back(std::uint32_t(tris.size()));
          }
          continue;
        }
        const WallGap g = wall_gap(walls[w], xi, ri);
        bool near = g.gap < skin;
        if (near && walls[w].kind == WallKind::Cylinder) {
          const double s = dot(xi - walls[w].point, walls[w].normal);
          near = s > -(ri + skin) && s < walls[w].length + ri + skin;
        }
        if (near) { wp.push_back(i); ww.push_back(static_cast<std::uint32_t>(w)); ws.push_back(0); wtb.push_back(0); wte.push_back(0); }
      }
    }
  }

  // Concatenate the chunks in order: the result is the same for any thread count.
  std::size_t np = 0, nwc = 0, ntris = 0;
  for (int t = 0; t < nt; ++t) { np += pair_a_[t].size(); nwc += wall_p_[t].size(); ntris += tris_[t].size(); }
  next_pairs_.resize(np);
  next_walls_.resize(nwc);
  next_walls_.mesh_tris.resize(ntris);
  {
    std::size_t o = 0, ow = 0, otri = 0;
    for (int t = 0; t < nt; ++t) {
      for (std::size_t q = 0; q < pair_a_[t].size(); ++q, ++o) {
        next_pairs_.a[o] = pair_a_[t][q];
        next_pairs_.b[o] = pair_b_[t][q];
        next_pairs_.key[o] = pair_key(ps.id[pair_a_[t][q]], ps.id[pair_b_[t][q]]);
      }
      for (std::size_t q = 0; q < wall_p_[t].size(); ++q, ++ow) {
        next_walls_.particle[ow] = wall_p_[t][q];
        next_walls_.wall[ow] = wall_w_[t][q];
        next_walls_.slot[ow] = wall_s_[t][q];
        next_walls_.tri_begin[ow] = std::uint32_t(otri + wall_tb_[t][q]);
        next_walls_.tri_end[ow] = std::uint32_t(otri + wall_te_[t][q]);
      }
      std::copy(tris_[t].begin(), tris_[t].end(), next_walls_.mesh_tris.begin() + std::ptrdiff_t(otri));
      otri += tris_[t].size();
    }
  }
  // Wall rows come in slot order; sums over them (wall loads, servos) and the history merge
  // want id order. Already so unless the storage was re-sorted or changed.
  {
    wall_keys_.resize(nwc);
    for (std::size_t q = 0; q < nwc; ++q)
      wall_keys_[q] = {wall_contact_key(ps.id[next_walls_.particle[q]], next_walls_.wall[q], next_walls_.slot[q]),
                       std::uint32_t(q)};
    if (!std::is_sorted(wall_keys_.begin(), wall_keys_.end())) {
      std::sort(wall_keys_.begin(), wall_keys_.end());
      auto permute = [&](auto& v) {
        std::remove_reference_t<decltype(v)> out(nwc);
        for (std::size_t q = 0; q < nwc; ++q) out[q] = v[wall_keys_[q].second];
        v.swap(out);
      };
      permute(next_walls_.particle); permute(next_walls_.wall); permute(next_walls_.slot);
      permute(next_walls_.tri_begin); permute(next_walls_.tri_end);
    }
  }
  next_pairs_.history.clear_all();
  next_walls_.history.clear_all();
  // Near-node lists are dropped (each pair is evaluated fully once again): cheap, as rebuilds are rare.
  const bool grains = std::any_of(ps.shape.begin(), ps.shape.end(), [](std::uint32_t s) { return s != ParticleStore::kSphere; });
  next_pairs_.near.assign(grains ? np : 0, NearNodes{});
  next_pairs_.normal.assign(grains ? np : 0, Vec3{});
  next_pairs_.point.assign(grains ? np : 0, Vec3{});
  std::fill(next_pairs_.overlap.begin(), next_pairs_.overlap.end(), 0.0);
  std::fill(next_walls_.overlap.begin(), next_walls_.overlap.end(), 0.0);
  for (auto* v : {&next_pairs_.force, &next_pairs_.torque_b}) std::fill(v->begin(), v->end(), Vec3{});
  for (auto* v : {&next_walls_.force, &next_walls_.torque, &next_walls_.couple, &next_walls_.point, &next_walls_.normal})
    std::fill(v->begin(), v->end(), Vec3{});

  // Carry history from the previous lists, then from saved data (a checkpoint, or the
  // contacts of a storage that was since re-sorted or changed) if given. Pair rows merge on
  // (a's slot, b's id), their order; the old list is in the same storage (a change of it
  // comes with saved data and cleared lists). Wall contacts carry their normal too: a mesh
  // contact finds its slot by it (evaluate.cpp).
  auto row_key = [](std::uint32_t a_slot, std::uint64_t key) { return (std::uint64_t{a_slot} << 32) | (key & 0xffffffffu); };
  auto pkey_next = [&](std::size_t i) { return row_key(next_pairs_.a[i], next_pairs_.key[i]); };
  auto wkey_next = [&](std::size_t i) {
    return wall_contact_key(ps.id[next_walls_.particle[i]], next_walls_.wall[i], next_walls_.slot[i]);
  };
  auto always = [](std::size_t) { return true; };  // checkpoints hold contacts only
  // Node springs: the rows' references move with the rows, the buffers they point into with
  // the lists; restored springs go to the current parity's first buffer (which the next
  // evaluation reads and does not clear).
  auto start_springs = [](NodeSprings& from, NodeSprings& to, std::size_t rows, bool restoring) {
    to.buffers.swap(from.buffers);
    to.parity = from.parity;
    to.ref.assign(from.active() || restoring ? rows : 0, {});
    if (restoring && to.buffers.size() <= to.parity) to.buffers.resize(to.parity + 1);
  };
  start_springs(pairs.node_springs, next_pairs_.node_springs, np, restored && !restored->pair_nodes.empty());
  start_springs(wall_contacts.node_springs, next_walls_.node_springs, nwc, restored && !restored->wall_nodes.empty());
  const bool pair_springs = pairs.node_springs.active(), wall_springs = wall_contacts.node_springs.active();
  carry(np, pkey_next, next_pairs_.overlap, [&](std::size_t s) { return row_key(pairs.a[s], pairs.key[s]); }, pairs.size(),
        [&](std::size_t s) { return pairs.overlap[s] != 0.0; },
        [&](std::size_t i, std::size_t s) {
          next_pairs_.history.set(i, pairs.history.get(s));
          if (pair_springs) next_pairs_.node_springs.ref[i] = pairs.node_springs.ref[s];
        });
  carry(nwc, wkey_next, next_walls_.overlap,
        [&](std::size_t s) { return wall_contact_key(ps.id[wall_contacts.particle[s]], wall_contacts.wall[s], wall_contacts.slot[s]); },
        wall_contacts.size(), [&](std::size_t s) { return wall_contacts.overlap[s] != 0.0; },
        [&](std::size_t i, std::size_t s) {
          next_walls_.history.set(i, wall_contacts.history.get(s));
          next_walls_.normal[i] = wall_contacts.normal[s];
          if (wall_springs) next_walls_.node_springs.ref[i] = wall_contacts.node_springs.ref[s];
        });
  // The saved springs of a restored contact, by binary search on its key.
  auto restore_springs = [](std::span<const SavedNodeSpring> saved, std::uint64_t key, NodeSprings& to, std::size_t i) {
    const auto lo = std::lower_bound(saved.begin(), saved.end(), key, [](const SavedNodeSpring& s, std::uint64_t k) { return s.key < k; });
    auto hi = lo;
    while (hi != saved.end() && hi->key == key) ++hi;
    std::vector<NodeSpring>& buf = to.buffers[to.parity];
    to.ref[i] = {to.parity, std::uint32_t(buf.size()), std::uint32_t(hi - lo)};
    for (auto it = lo; it != hi; ++it) buf.push_back({it->node, it->xi});
  };
  if (!restored_pairs.empty()) {
    // Saved pairs are keyed by ids: into row order (pairs of particles no longer there drop out).
    saved_keys_.clear();
    for (std::size_t s = 0; s < restored_pairs.size(); ++s) {
      const std::uint32_t a = ps.find(std::uint32_t(restored_pairs[s].key >> 32));
      if (a != ParticleStore::kNoSlot) saved_keys_.push_back({row_key(a, restored_pairs[s].key), std::uint32_t(s)});
    }
    std::sort(saved_keys_.begin(), saved_keys_.end());
    carry(np, pkey_next, next_pairs_.overlap, [&](std::size_t s) { return saved_keys_[s].first; }, saved_keys_.size(),
          always, [&](std::size_t i, std::size_t s) {
            const SavedHistory& h = restored_pairs[saved_keys_[s].second];
            next_pairs_.history.set(i, h.history);
            if (!restored->pair_nodes.empty()) restore_springs(restored->pair_nodes, h.key, next_pairs_.node_springs, i);
          });
  }
  if (!restored_walls.empty())
    carry(nwc, wkey_next, next_walls_.overlap, [&](std::size_t s) { return restored_walls[s].key; }, restored_walls.size(),
          always, [&](std::size_t i, std::size_t s) {
            next_walls_.history.set(i, restored_walls[s].history);
            next_walls_.normal[i] = restored_walls[s].normal;
            if (!restored->wall_nodes.empty()) restore_springs(restored->wall_nodes, restored_walls[s].key, next_walls_.node_springs, i);
          });

  // Scatter adjacency. Rows are grouped by a, so each particle's a-side contacts form one
  // range; its b-side ones are collected in row order, then put in ascending id of a (they
  // already are unless the storage is out of id order).
  auto& as = next_pairs_.a_start;
  auto& bs = next_pairs_.b_start;
  as.assign(n + 1, 0);
  bs.assign(n + 1, 0);
  for (std::size_t c = 0; c < np; ++c) { ++as[next_pairs_.a[c] + 1]; ++bs[next_pairs_.b[c] + 1]; }
  for (std::size_t i = 0; i < n; ++i) { as[i + 1] += as[i]; bs[i + 1] += bs[i]; }
  next_pairs_.b_adj.resize(np);
  {
    fill_.assign(bs.begin(), bs.end() - 1);
    for (std::size_t c = 0; c < np; ++c) next_pairs_.b_adj[fill_[next_pairs_.b[c]]++] = static_cast<std::uint32_t>(c);
    for (std::size_t i = 0; i < n; ++i) {  // insertion sort: a few entries, usually in order
      std::uint32_t* r = next_pairs_.b_adj.data();
      for (std::uint32_t e = bs[i] + 1; e < bs[i + 1]; ++e) {
        const std::uint32_t q = r[e];
        const std::uint32_t idq = ps.id[next_pairs_.a[q]];
        std::uint32_t k = e;
        for (; k > bs[i] && ps.id[next_pairs_.a[r[k - 1]]] > idq; --k) r[k] = r[k - 1];
        r[k] = q;
      }
    }
  }
  next_pairs_.a_force.assign(n, Vec3{});
  next_pairs_.a_torque.assign(n, Vec3{});
  next_walls_.row_begin.assign(n, 0);
  next_walls_.row_end.assign(n, 0);
  for (std::size_t c = nwc; c-- > 0;) next_walls_.row_begin[next_walls_.particle[c]] = std::uint32_t(c);
  for (std::size_t c = 0; c < nwc; ++c) next_walls_.row_end[next_walls_.particle[c]] = std::uint32_t(c + 1);

  std::swap(pairs, next_pairs_);
  std::swap(wall_contacts, next_walls_);
  ref_pos_ = ps.pos;
  for (Wall& w : walls) { w.displacement = {}; w.turn_travel = 0; }
  ++rebuilds;
}

}  // namespace grainlab::broadphase
