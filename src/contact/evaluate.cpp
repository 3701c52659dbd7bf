#include "contact/evaluate.hpp"

#include <algorithm>

#include "contact/node_law.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"

namespace grainlab::contact {

namespace {

// Only the columns the composed law uses are read and written.
template <class T, class R, class W>
inline ContactHistory load_history(const HistoryColumns& hc, std::size_t q) {
  ContactHistory h;
  if constexpr (T::kHasHistory) h.shear = hc.shear[q];
  if constexpr (R::kHasHistory) h.roll = hc.roll[q];
  if constexpr (W::kHasHistory) h.twist = hc.twist[q];
  return h;
}
template <class T, class R, class W>
inline void store_history(HistoryColumns& hc, std::size_t q, const ContactHistory& h) {
  if constexpr (T::kHasHistory) hc.shear[q] = h.shear;
  if constexpr (R::kHasHistory) hc.roll[q] = h.roll;
  if constexpr (W::kHasHistory) hc.twist[q] = h.twist;
}

// The state of body a, loaded once for all its contacts.
struct BodyA {
  Vec3 x, v, w;
  double r, inv_m, m;
  std::uint32_t material, shape;
  Quat q;
};

inline narrowphase::ShapeKind kind_of(std::uint32_t shape) {
  return shape == ParticleStore::kSphere ? narrowphase::ShapeKind::Sphere : narrowphase::ShapeKind::LevelSet;
}
inline const shapes::LevelSetShape* grain_of(const Shapes& shapes, std::uint32_t shape) {
  return shape == ParticleStore::kSphere ? nullptr : &shapes[shape];
}

// Two level-set grains, by their near-node list (state/contacts.hpp): while their motion since
// the last full evaluation stays below the list's bound only the listed nodes are evaluated
// (none for a pair found apart), else a full evaluation lists them anew. Both give the same
// bits. The list goes to this thread's buffer of this evaluation.
// With `touched` the nodes inside are appended to it (the node-based laws).
inline narrowphase::ContactGeometry grain_pair(const shapes::LevelSetShape& sa, const shapes::LevelSetShape& sb,
                                               const narrowphase::Pose& pa, const narrowphase::Pose& pb, const Vec3& d,
                                               PairContacts& c, std::uint32_t q, double node_skin,
                                               std::uint64_t& node_checks,
                                               std::vector<narrowphase::TouchingNode>* touched = nullptr,
                                               narrowphase::Passes passes = narrowphase::Passes::Both) {
  if (node_skin == 0) {  // the reference: every node in the other grain's box, every step
    const narrowphase::LevelSetContact lc = narrowphase::levelset_levelset(sa, pa, sb, pb, nullptr, touched, passes);
    node_checks += lc.nodes_checked;
    return narrowphase::rows::from_level_set(lc, pa.x, pb.x);
  }
  NearNodes& nn = c.near[q];
  const std::uint32_t buffer = 2 * std::uint32_t(thread_index()) + c.node_list_parity;
  std::vector<std::uint32_t>& out = c.node_lists[buffer];
  const auto begin = std::uint32_t(out.size());
  narrowphase::LevelSetContact lc;
  if (nn.unlisted > 0 && narrowphase::motion_bound(nn.d, nn.qa, nn.qb, d, pa.q, pb.q, sa.reach, sb.reach) < nn.unlisted) {
    if (nn.n_a + nn.n_b == 0) return {};
    const std::uint32_t* from = c.node_lists[nn.buffer].data() + nn.begin;
    out.insert(out.end(), from, from + nn.n_a + nn.n_b);
    lc = narrowphase::levelset_levelset_listed(sa, pa, sb, pb, {out.data() + begin, nn.n_a},
                                               {out.data() + begin + nn.n_a, nn.n_b}, touched);
  } else {
    narrowphase::NodeListing listing{node_skin * std::min(sa.grid.spacing, sb.grid.spacing), &out};
    lc = narrowphase::levelset_levelset(sa, pa, sb, pb, &listing, touched, passes);
    nn.d = d;
    nn.qa = pa.q;
    nn.qb = pb.q;
    nn.unlisted = listing.unlisted;
    nn.n_a = listing.n_a;
    nn.n_b = std::uint32_t(out.size()) - begin - listing.n_a;
  }
  nn.buffer = buffer;
  nn.begin = begin;
  node_checks += lc.nodes_checked;
  return narrowphase::rows::from_level_set(lc, pa.x, pb.x);
}

// The node law on row q's nodes inside: its springs read from the last evaluation, written anew
// to this thread's buffer (NodeSprings).
template <bool kShear>
NodeForces row_node_forces(NodeSprings& ns, std::size_t q, const PairParams& p, const LevelSetOptions& ls, double share,
                           double m_eff, std::span<const narrowphase::TouchingNode> touched, const NodeBody& a,
                           const NodeBody& b, double dt) {
  const std::uint32_t buffer = ns.buffer_of(thread_index());
  std::vector<NodeSpring>& out = ns.buffers[buffer];
  const auto begin = std::uint32_t(out.size());
  const NodeForces f = node_forces<kShear>(p, ls, share, m_eff, touched, a, b, dt, ns.of(q), out);
  ns.ref[q] = {buffer, begin, std::uint32_t(out.size()) - begin};
  return f;
}

// A pair with a level-set grain under a node-based law (contact/node_law.hpp): the nodes
// inside, by the near-node list of two grains or against a sphere's exact surface, their
// springs carried over from the last evaluation. Returns false if no node is inside.
template <bool kShear>
bool node_pair(const PairTable& table, const Shapes& shapes, const ParticleStore& ps, PairContacts& c, const BodyA& a,
               std::uint32_t j, std::uint32_t q, const Vec3& d, const Vec3& xj, double dt, Vec3& ta,
               std::uint64_t& node_checks, const LevelSetOptions& ls, double node_skin) {
  static thread_local std::vector<narrowphase::TouchingNode> touched;  // grows once
  touched.clear();
  const bool grain_a = a.shape != ParticleStore::kSphere, grain_b = ps.shape[j] != ParticleStore::kSphere;
  if (grain_a && grain_b) {
    grain_pair(shapes[a.shape], shapes[ps.shape[j]], {a.x, a.q}, {xj, ps.ori[j]}, d, c, q, node_skin, node_checks,
               &touched, passes_of(ls));
  } else if (grain_a) {
    const auto lc = narrowphase::levelset_sphere(shapes[a.shape], {a.x, a.q}, xj, ps.radius[j], &touched);
    node_checks += lc.nodes_checked;
  } else {  // the grain is b: its nodes
    const auto lc = narrowphase::levelset_sphere(shapes[ps.shape[j]], {xj, ps.ori[j]}, a.x, a.r, &touched);
    node_checks += lc.nodes_checked;
    for (narrowphase::TouchingNode& t : touched) t.node |= narrowphase::kNodeOfB;
  }
  if (touched.empty()) return false;
  const double inv_m = a.inv_m + ps.contact_inv_mass[j];
  const double m_eff = inv_m > 0 ? 1.0 / inv_m : a.m * ps.mass[j] / (a.m + ps.mass[j]);
  const double share = grain_a && grain_b ? 0.5 : 1.0;
  const NodeForces f = row_node_forces<kShear>(c.node_springs, q, table(a.material, ps.material[j]), ls, share, m_eff, touched,
                                               {a.x, a.v, a.w}, {xj, ps.vel[j], ps.omega[j]}, dt);
  c.overlap[q] = f.depth;
  c.force[q] = f.force_a;
  c.torque_b[q] = f.torque_b;
  c.normal[q] = f.normal;
  c.point[q] = f.point;
  ta += f.torque_a;
  return true;
}

// One candidate pair (a, j = b) of a world with level-set grains or periodic axes: returns the
// force on a, adds a's torque to ta, and stores the force and the torques for the scatter.
template <class N, class T, class R, class W, class C>
GL_KERNEL ContactResult pair_contact(const PairTable& table, const Shapes& shapes, const ParticleStore& ps,
                                     PairContacts& c, const BodyA& a, std::uint32_t j, std::uint32_t q, double dt,
                                     Vec3& ta, std::uint64_t& node_checks, const PeriodicCell* cell, double node_skin,
                                     const LevelSetOptions& ls) {
  // Periodic axes (the general loop only): b's minimum image, at x_a - d.
  const Vec3 d = cell ? cell->minimum_image(a.x - ps.pos[j]) : a.x - ps.pos[j];
  const double ri = a.r, rj = ps.radius[j];  // bounding radii for grains
  const double rsum = ri + rj;
  const double dist2 = norm2(d);
  auto separated = [&]() -> ContactResult {
    if (c.overlap[q] == 0.0) return {};  // already cleared: skip the stores
    c.clear_row(q);
    return {};
  };
  if (dist2 >= rsum * rsum) {
    // A list is kept only by evaluations that copy it forward: drop it.
    if (!c.near.empty() && c.near[q].n_a + c.near[q].n_b > 0) c.near[q].unlisted = 0;
    return separated();
  }
  ContactKinematics k;
  Vec3 la, lb;  // centre of a / of b -> contact point
  if (a.shape == ParticleStore::kSphere && ps.shape[j] == ParticleStore::kSphere) {
    const narrowphase::ContactGeometry g = narrowphase::sphere_sphere(d, dist2, ri, rj);
    k.n = g.normal;
    k.overlap = g.overlap;
    k.r_eff = g.r_eff;
    la = g.arm_a;
    lb = g.arm_b;
  } else {
    const Vec3 xj = cell ? a.x - d : ps.pos[j];
    if (ls.nodes()) {
      if (!node_pair<T::kHasHistory>(table, shapes, ps, c, a, j, q, d, xj, dt, ta, node_checks, ls, node_skin))
        return separated();
      return {c.force[q], {}};
    }
    narrowphase::ContactGeometry g;
    if (a.shape != ParticleStore::kSphere && ps.shape[j] != ParticleStore::kSphere) {
      g = grain_pair(shapes[a.shape], shapes[ps.shape[j]], {a.x, a.q}, {xj, ps.ori[j]}, d, c, q, node_skin,
                     node_checks);
    } else {
      g = narrowphase::pair_geometry({kind_of(a.shape), {a.x, a.q}, a.r, grain_of(shapes, a.shape)},
                                     {kind_of(ps.shape[j]), {xj, ps.ori[j]}, rj, grain_of(shapes, ps.shape[j])});
      node_checks += g.nodes_checked;
    }
    if (!g.touching) return separated();
    c.normal[q] = g.normal;
    c.point[q] = g.point;
    k.n = g.normal;
    k.overlap = g.overlap;
    k.r_eff = g.r_eff;
    la = g.arm_a;
    lb = g.arm_b;
  }
  const double inv_m = a.inv_m + ps.contact_inv_mass[j];
  k.m_eff = inv_m > 0 ? 1.0 / inv_m : a.m * ps.mass[j] / (a.m + ps.mass[j]);
  const Vec3 wj = ps.omega[j];
  k.v_rel = (a.v + cross(a.w, la)) - (ps.vel[j] + cross(wj, lb));
  k.omega_rel = a.w - wj;
  k.omega_mean = 0.5 * (a.w + wj);
  k.dt = dt;
  ContactHistory h = load_history<T, R, W>(c.history, q);
  const ContactResult r = evaluate_law<N, T, R, W, C>(table(a.material, ps.material[j]), k, h);
  store_history<T, R, W>(c.history, q, h);
  c.overlap[q] = k.overlap;
  c.force[q] = r.force;
  ta += cross(la, r.force) + r.couple;
  c.torque_b[q] = -cross(lb, r.force) - r.couple;
  return r;
}

// Parallel over particles: particle i evaluates its a-side contacts (one contiguous range,
// ascending partner id) and sums their force and torque on i on the fly; the b side is
// stored per contact for the scatter. Dynamic schedule: a grain contact costs hundreds of
// node checks and contacts crowd where the specimen is dense (each particle writes only its
// own outputs, so the schedule does not change results).
template <class N, class T, class R, class W, class C>
std::uint64_t grain_loop(const PairTable& table, const Shapes& shapes, const ParticleStore& ps, PairContacts& c,
                         double dt, const PeriodicCell* cell, double node_skin, const LevelSetOptions& ls) {
  const std::size_t n = ps.size();
  std::uint64_t checks = 0;  // an integer sum: the same for any schedule
  if (!c.near.empty()) {  // this evaluation writes the other buffer of each thread
    c.node_list_parity ^= 1;
    c.node_lists.resize(std::max(c.node_lists.size(), 2 * std::size_t(max_threads())));
    for (std::size_t t = c.node_list_parity; t < c.node_lists.size(); t += 2) c.node_lists[t].clear();
  }
  if (ls.nodes()) {
    if (c.node_springs.ref.size() != c.size()) c.node_springs.ref.assign(c.size(), {});  // (first evaluation)
    c.node_springs.begin_evaluation(std::size_t(max_threads()));
  }
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : checks) if (c.size() >= 64)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 fa{}, ta{};
    const std::uint32_t q0 = c.a_start[i], q1 = c.a_start[i + 1];
    const BodyA a{ps.pos[i],  ps.vel[i],      ps.omega[i], ps.radius[i], ps.contact_inv_mass[i],
                  ps.mass[i], ps.material[i], ps.shape[i], ps.ori[i]};
    for (std::uint32_t q = q0; q < q1; ++q)
      fa += pair_contact<N, T, R, W, C>(table, shapes, ps, c, a, c.b[q], q, dt, ta, checks, cell, node_skin, ls).force;
    c.a_force[i] = fa;
    c.a_torque[i] = ta;
  }
  return checks;
}

// Sphere pairs (no grains, no periodic axes): the law on a batch of touching rows, one row per
// lane of Real (simd::Pack), or one row (double: the scalar kernel, the same operations).
// Lanes past `count` repeat the last row and store nothing. Stores the rows' forces, b-side
// torques, overlaps and springs, and their a-side torques to torque_a[0 .. count).
template <class N, class T, class R, class W, class C, class Real>
GL_KERNEL void sphere_batch(const PairTable& table, const ParticleStore& ps, PairContacts& c,
                            const std::uint32_t* rows, int count, double dt, Vec3* torque_a) {
  using V = simd::Vec<Real>;
  constexpr int kLanes = simd::width<Real>;
  alignas(64) std::uint32_t q[kLanes], ia[kLanes], ib[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    q[l] = rows[l < count ? l : count - 1];
    ia[l] = c.a[q[l]];
    ib[l] = c.b[q[l]];
  }
  const V d = simd::gather<Real>(ps.pos.data(), ia) - simd::gather<Real>(ps.pos.data(), ib);
  const Real ra = simd::gather<Real>(ps.radius.data(), ia), rb = simd::gather<Real>(ps.radius.data(), ib);
  const auto g = narrowphase::sphere_contact(d, norm2(d), ra, rb);
  KinematicsT<Real> k;
  k.n = g.normal;
  k.overlap = g.overlap;
  k.r_eff = g.r_eff;
  const Real inv_m = simd::gather<Real>(ps.contact_inv_mass.data(), ia) + simd::gather<Real>(ps.contact_inv_mass.data(), ib);
  k.m_eff = 1.0 / inv_m;
  if (!simd::all(inv_m > 0)) {  // two bodies of fixed motion: their masses (rare)
    const Real ma = simd::gather<Real>(ps.mass.data(), ia), mb = simd::gather<Real>(ps.mass.data(), ib);
    k.m_eff = select(inv_m > 0, k.m_eff, ma * mb / (ma + mb));
  }
  const V wa = simd::gather<Real>(ps.omega.data(), ia), wb = simd::gather<Real>(ps.omega.data(), ib);
  const V va = simd::gather<Real>(ps.vel.data(), ia), vb = simd::gather<Real>(ps.vel.data(), ib);
  k.v_rel = (va + cross(wa, g.arm_a)) - (vb + cross(wb, g.arm_b));
  k.omega_rel = wa - wb;
  k.omega_mean = 0.5 * (wa + wb);
  k.dt = dt;
  // The pairs' parameters: one broadcast when the batch has one material pair (the usual case).
  alignas(64) const PairParams* pp[kLanes];
  bool one_pair = true;
  for (int l = 0; l < kLanes; ++l) {
    pp[l] = &table(ps.material[ia[l]], ps.material[ib[l]]);
    one_pair &= pp[l] == pp[0];
  }
  const PairParamsT<Real> p = one_pair ? PairParamsT<Real>::from([&](auto m) { return Real(pp[0]->*m); })
                                       : PairParamsT<Real>::from([&](auto m) {
                                           alignas(64) double v[kLanes];
                                           for (int l = 0; l < kLanes; ++l) v[l] = pp[l]->*m;
                                           if constexpr (kLanes == 1) return v[0];
                                           else return Real(v, simd::stdx::vector_aligned);
                                         });
  HistoryT<Real> h;
  if constexpr (T::kHasHistory) h.shear = simd::gather<Real>(c.history.shear.data(), q);
  if constexpr (R::kHasHistory) h.roll = simd::gather<Real>(c.history.roll.data(), q);
  if constexpr (W::kHasHistory) h.twist = simd::gather<Real>(c.history.twist.data(), q);
  const ResultT<Real> r = evaluate_law<N, T, R, W, C>(p, k, h);
  simd::scatter(c.overlap.data(), q, k.overlap, count);
  simd::scatter(c.force.data(), q, r.force, count);
  simd::store(torque_a, cross(g.arm_a, r.force) + r.couple, count);
  simd::scatter(c.torque_b.data(), q, -cross(g.arm_b, r.force) - r.couple, count);
  if constexpr (T::kHasHistory) simd::scatter(c.history.shear.data(), q, h.shear, count);
  if constexpr (R::kHasHistory) simd::scatter(c.history.roll.data(), q, h.roll, count);
  if constexpr (W::kHasHistory) simd::scatter(c.history.twist.data(), q, h.twist, count);
}

// The sphere force loop over the a-side particles [lo, hi), in blocks of particles. Each block
// (1) lists its touching rows in c.touching (and clears the rows that stopped touching),
// (2) runs the law on them in batches, (3) sums each particle's a-side forces and torques in
// row order. Only (2) depends on the kernel, and not in its bits (ADR 0004).
template <class N, class T, class R, class W, class C, class Real>
void sphere_range(const PairTable& table, const ParticleStore& ps, PairContacts& c, double dt, std::size_t lo,
                  std::size_t hi) {
  constexpr std::size_t kBlock = 64;  // particles: the block's rows stay in the L1 cache
  constexpr int kLanes = simd::width<Real>;
  // The block's a-side torques by position in its touching list: summed in pass (3) and not
  // kept, so a block-sized scratch (in cache) instead of a column per row (grows once).
  static thread_local std::vector<Vec3> torque_a;
  for (std::size_t i0 = lo; i0 < hi; i0 += kBlock) {
    const std::size_t i1 = std::min(hi, i0 + kBlock);
    std::uint32_t* rows = c.touching.data() + c.a_start[i0];
    if (torque_a.size() < c.a_start[i1] - c.a_start[i0]) torque_a.resize(c.a_start[i1] - c.a_start[i0]);
    int m = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      const Vec3 xi = ps.pos[i];
      const double ri = ps.radius[i];
      const std::uint32_t q1 = c.a_start[i + 1];
      for (std::uint32_t q = c.a_start[i]; q < q1; ++q) {
        const std::uint32_t j = c.b[q];
        const double rsum = ri + ps.radius[j];
        const int touching = norm2(xi - ps.pos[j]) < rsum * rsum;
        const int was = c.overlap[q] != 0.0;
        rows[m] = q;  // (kept only if touching: no branch on a coin toss)
        m += touching;
        if (was > touching) c.clear_row(q);  // stopped touching: cleared once (rare: a predictable branch)
      }
    }
    for (int k = 0; k < m; k += kLanes)
      sphere_batch<N, T, R, W, C, Real>(table, ps, c, rows + k, std::min(kLanes, m - k), dt, torque_a.data() + k);
    for (std::size_t i = i0; i < i1; ++i) { c.a_force[i] = {}; c.a_torque[i] = {}; }
    for (int k = 0; k < m; ++k) {
      const std::uint32_t q = rows[k];
      c.a_force[c.a[q]] += c.force[q];
      c.a_torque[c.a[q]] += torque_a[k];
    }
  }
}

// Contiguous ranges of equal a-side contact counts per thread: particles appended after the
// specimen (a membrane, never the a side) would leave a plain static split unbalanced.
template <class N, class T, class R, class W, class C>
void sphere_loop(const PairTable& table, const ParticleStore& ps, PairContacts& c, double dt, PairKernel kernel) {
  const std::size_t n = ps.size();
#pragma omp parallel if (c.size() >= kMinParallel)
  {
    const auto [lo, hi] = balanced_range(c.a_start, n, team_size(), thread_index());
    if (kernel == PairKernel::Simd) sphere_range<N, T, R, W, C, simd::Pack>(table, ps, c, dt, lo, hi);
    else sphere_range<N, T, R, W, C, double>(table, ps, c, dt, lo, hi);
  }
}

// Row q of a wall contact list stopped touching (or still does not).
inline void clear_wall_row(WallContacts& c, std::size_t q) {
  if (c.overlap[q] == 0.0) return;
  c.overlap[q] = 0.0;
  c.force[q] = {}; c.torque[q] = {}; c.couple[q] = {};
  c.history.set(q, {});
  if (c.node_springs.active()) c.node_springs.ref[q] = {};
}

// Row q of a wall contact list: the law on a touching contact, or the row cleared.
template <class N, class T, class R, class W, class C>
GL_KERNEL void wall_contact(const PairTable& table, const ParticleStore& ps, const Wall& w, WallContacts& c,
                            std::size_t q, const narrowphase::ContactGeometry& g, double dt) {
  const std::uint32_t i = c.particle[q];
  if (!g.touching) {
    clear_wall_row(c, q);
    return;
  }
  ContactKinematics k;
  k.n = g.normal;
  k.overlap = g.overlap;
  k.r_eff = g.r_eff;
  const Vec3 la = g.arm_a;
  k.m_eff = ps.mass[i];
  const Vec3 point = ps.pos[i] + la;
  k.v_rel = ps.vel[i] + cross(ps.omega[i], la) - wall_velocity_at(w, point);
  k.omega_rel = ps.omega[i] - w.angular_velocity;
  k.omega_mean = 0.5 * (ps.omega[i] + w.angular_velocity);
  k.dt = dt;
  ContactHistory h = load_history<T, R, W>(c.history, q);
  const ContactResult res = evaluate_law<N, T, R, W, C>(table(ps.material[i], w.material), k, h);
  store_history<T, R, W>(c.history, q, h);
  c.overlap[q] = k.overlap;
  c.force[q] = res.force;
  c.couple[q] = res.couple;
  c.torque[q] = cross(la, res.force) + res.couple;
  c.point[q] = point;
  c.normal[q] = k.n;
}

// Row q of a level-set grain against a plane or cylinder under a node-based law: the grain's
// nodes inside the wall, each with its spring. The row's point is the force-weighted mean
// node and its couple what the nodes' moments add to the lever arm of the total there, so
// that the wall's load (measure_walls) is the sum of the nodes'.
template <bool kShear>
void node_wall_row(const PairTable& table, const Shapes& shapes, const ParticleStore& ps, const Wall& w,
                   WallContacts& c, std::size_t q, double dt, const LevelSetOptions& ls) {
  static thread_local std::vector<narrowphase::TouchingNode> touched;  // grows once
  touched.clear();
  const std::uint32_t i = c.particle[q];
  narrowphase::levelset_wall(shapes[ps.shape[i]], {ps.pos[i], ps.ori[i]}, w, &touched);
  if (touched.empty()) {
    clear_wall_row(c, q);
    return;
  }
  const NodeForces f = row_node_forces<kShear>(c.node_springs, q, table(ps.material[i], w.material), ls, 1.0, ps.mass[i],
                                               touched, {ps.pos[i], ps.vel[i], ps.omega[i]},
                                               {w.point, w.velocity, w.angular_velocity}, dt);
  c.overlap[q] = f.depth;
  c.force[q] = f.force_a;
  c.torque[q] = f.torque_a;
  c.point[q] = f.point;
  c.couple[q] = f.torque_a - cross(f.point - ps.pos[i], f.force_a);
  c.normal[q] = f.normal;
}

// The kMeshSlots rows q0 ... of a (particle, mesh) candidate. Each place the particle touches
// keeps the slot (and so the history) of the last step's contact whose normal is closest to
// its own within the merge angle; a new place takes a free slot with fresh history. Places
// are visited deepest first, slots in order: deterministic.
template <class N, class T, class R, class W, class C>
void mesh_group(const PairTable& table, const ParticleStore& ps, const narrowphase::ShapeRef& a, const Wall& w,
                const WallMesh& mesh, WallContacts& c, std::size_t q0, double dt) {
  constexpr int K = int(kMeshSlots);
  narrowphase::ContactGeometry found[K];
  const std::span<const std::uint32_t> tris(c.mesh_tris.data() + c.tri_begin[q0], c.tri_end[q0] - c.tri_begin[q0]);
  const int n = narrowphase::wall_geometry(a, {&w, &mesh, tris}, found, K);
  int slot_of[K];
  bool taken[K] = {};
  auto was_touching = [&](int s) { return c.overlap[q0 + s] != 0.0; };
  for (int k = 0; k < n; ++k) {
    slot_of[k] = -1;
    double best = w.merge_cos;
    for (int s = 0; s < K; ++s) {
      if (taken[s] || !was_touching(s)) continue;
      const double d = dot(c.normal[q0 + s], found[k].normal);
      if (d >= best) { best = d; slot_of[k] = s; }
    }
    if (slot_of[k] >= 0) taken[slot_of[k]] = true;
  }
  for (int k = 0; k < n; ++k) {
    if (slot_of[k] >= 0) continue;
    for (int pass = 0; pass < 2 && slot_of[k] < 0; ++pass)  // an empty slot first, else a stale one
      for (int s = 0; s < K && slot_of[k] < 0; ++s)
        if (!taken[s] && (pass == 1 || !was_touching(s))) slot_of[k] = s;
    taken[slot_of[k]] = true;
    c.history.set(q0 + slot_of[k], {});
  }
  const narrowphase::ContactGeometry apart{};
  for (int s = 0; s < K; ++s)
    if (!taken[s]) wall_contact<N, T, R, W, C>(table, ps, w, c, q0 + s, apart, dt);
  for (int k = 0; k < n; ++k) wall_contact<N, T, R, W, C>(table, ps, w, c, q0 + slot_of[k], found[k], dt);
}

template <class N, class T, class R, class W, class C>
void wall_loop(const PairTable& table, const Shapes& shapes, const ParticleStore& ps, const std::vector<Wall>& walls,
               const std::vector<WallMesh>& meshes, WallContacts& c, double dt, const LevelSetOptions& ls) {
  if (ls.nodes()) {
    if (c.node_springs.ref.size() != c.size()) c.node_springs.ref.assign(c.size(), {});  // (first evaluation)
    c.node_springs.begin_evaluation(std::size_t(max_threads()));
  }
  auto row = [&](std::size_t q) {
    const std::uint32_t i = c.particle[q];
    const Wall& w = walls[c.wall[q]];
    narrowphase::ContactGeometry g;
    if (ps.shape[i] == ParticleStore::kSphere && w.kind != WallKind::Mesh) {
      // A sphere against a plane or a cylinder, the common case: its row directly (it reads
      // neither the orientation nor a template).
      narrowphase::rows::sphere_wall_row({narrowphase::ShapeKind::Sphere, {ps.pos[i], Quat{}}, ps.radius[i], nullptr},
                                         {&w}, &g, 1);
      wall_contact<N, T, R, W, C>(table, ps, w, c, q, g, dt);
      return;
    }
    if (ls.nodes() && ps.shape[i] != ParticleStore::kSphere && w.kind != WallKind::Mesh) {
      node_wall_row<T::kHasHistory>(table, shapes, ps, w, c, q, dt, ls);
      return;
    }
    const narrowphase::ShapeRef a{kind_of(ps.shape[i]), {ps.pos[i], ps.ori[i]}, ps.radius[i], grain_of(shapes, ps.shape[i])};
    if (w.kind == WallKind::Mesh) {  // the group's first row evaluates the whole group
      if (c.slot[q] == 0) mesh_group<N, T, R, W, C>(table, ps, a, w, meshes[w.mesh], c, q, dt);
      return;
    }
    narrowphase::wall_geometry(a, {&w}, &g, 1);
    wall_contact<N, T, R, W, C>(table, ps, w, c, q, g, dt);
  };
  const std::size_t nc = c.size();
  if (shapes.empty()) {
#pragma omp parallel for schedule(static) if (nc >= kMinParallel)
    for (std::size_t q = 0; q < nc; ++q) row(q);
  } else {
    // Level-set rows cost hundreds of nodes each, and few of a grain's rows touch: dynamic.
#pragma omp parallel for schedule(dynamic, 64) if (nc >= kMinParallelHeavy)
    for (std::size_t q = 0; q < nc; ++q) row(q);
  }
}

}  // namespace

std::uint64_t evaluate_pairs(const ContactLaw& law, const PairTable& table, const Shapes& shapes,
                             const ParticleStore& ps, PairContacts& c, double dt, const PeriodicCell& periodic,
                             const PairOptions& options) {
  std::uint64_t checks = 0;
  const PeriodicCell* cell = periodic.any() ? &periodic : nullptr;
  with_law(law, [&](auto n, auto t, auto r, auto w, auto co) {
    using Nt = decltype(n); using Tt = decltype(t); using Rt = decltype(r); using Wt = decltype(w);
    using Ct = decltype(co);
    if (shapes.empty() && !cell) sphere_loop<Nt, Tt, Rt, Wt, Ct>(table, ps, c, dt, options.kernel);
    else checks = grain_loop<Nt, Tt, Rt, Wt, Ct>(table, shapes, ps, c, dt, cell, options.node_skin, law.levelset);
  });
  return checks;
}

void evaluate_walls(const ContactLaw& law, const PairTable& table, const Shapes& shapes, const ParticleStore& ps,
                    const std::vector<Wall>& walls, const std::vector<WallMesh>& meshes, WallContacts& c, double dt) {
  with_law(law, [&](auto n, auto t, auto r, auto w, auto co) {
    wall_loop<decltype(n), decltype(t), decltype(r), decltype(w), decltype(co)>(table, shapes, ps, walls, meshes, c, dt, law.levelset);
  });
}

void scatter(const PairContacts& pairs, const WallContacts& walls, ParticleStore& ps) {
  const std::size_t n = ps.size();
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f{}, t{};
    // Partners with smaller ids (i is b) in ascending order, then the a-side sum (larger
    // ids, summed in ascending order by the force loop), then walls in wall order.
    for (std::uint32_t e = pairs.b_start[i]; e < pairs.b_start[i + 1]; ++e) {
      const std::uint32_t q = pairs.b_adj[e];
      f -= pairs.force[q];
      t += pairs.torque_b[q];
    }
    f += pairs.a_force[i];
    t += pairs.a_torque[i];
    for (std::uint32_t q = walls.row_begin[i]; q < walls.row_end[i]; ++q) { f += walls.force[q]; t += walls.torque[q]; }
    ps.force[i] = f;
    ps.torque[i] = t;
  }
}

void measure_walls(const WallContacts& c, std::vector<Wall>& walls) {
  for (Wall& w : walls) { w.force = {}; w.torque = {}; }
  for (std::size_t q = 0; q < c.size(); ++q) {
    if (c.overlap[q] <= 0.0) continue;
    Wall& w = walls[c.wall[q]];
    w.force -= c.force[q];
    w.torque -= cross(c.point[q] - w.point, c.force[q]) + c.couple[q];
  }
}

}  // namespace grainlab::contact
