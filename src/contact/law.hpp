// A contact law is one choice per slot (normal / damping / tangential / rolling / twisting /
// cohesion). Each alternative is a plain struct with a stateless kernel; the composed kernel
// below is instantiated once per combination and chosen once per batch (no per-contact
// dispatch). The damping slot is a set of coefficients in PairParams: beta and beta_t
// ("restitution"; 0 for "none"), or gamma_hv and beta_t ("viscoelastic").
#pragma once
#include <string>
#include <variant>

#include "contact/kinematics.hpp"
#include "contact/laws/cohesion.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/rolling.hpp"
#include "contact/laws/tangential.hpp"
#include "contact/laws/twisting.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact {

using NormalModel = std::variant<normal::Linear, normal::Hertz>;
using TangentialModel = std::variant<tangential::None, tangential::Linear, tangential::Mindlin>;
using RollingModel = std::variant<rolling::None, rolling::Epsd, rolling::Sds>;
using TwistingModel = std::variant<twisting::None, twisting::Sds>;
using CohesionModel = std::variant<cohesion::None, cohesion::Dmt>;
enum class DampingModel { Restitution, None, Viscoelastic };

// Coefficients of the "viscoelastic" damping (docs/models/damping_viscoelastic.md): gamma_n =
// viscous sqrt(E* m*) on the normal, beta_t = spring on the friction springs. The defaults
// are the micro-shear-tester study's (gamma_n = sqrt(4/3 E* m*), gamma = 2 sqrt(k m*)).
struct ViscoelasticDamping {
  double viscous = 1.1547005383792515;  // sqrt(4/3) [-]
  double spring = 2.0;                  // [-]
};

// What limits the "sds" rolling torque: mu_r R* |Fn + Fc|, or sqrt(2 R* overlap) |Fn + Fc|.
enum class RollingLimit { Friction, ContactSize };

// How level-set contacts are turned into forces (contact.levelset; contact/node_law.hpp): one
// equivalent-sphere contact per pair through the slots above, or a spring at every node inside.
enum class LevelSetLaw { EquivalentSphere, NodeSprings, NodeVolume };
struct LevelSetOptions {
  LevelSetLaw law = LevelSetLaw::EquivalentSphere;
  double node_area = 0;  // A_ref of node_volume (contact.levelset_node_area) [m^2]
  bool nodes() const { return law != LevelSetLaw::EquivalentSphere; }
  // A node's share of the per-node stiffness: 1 (node_springs), or A / A_ref (node_volume)
  // times `passes_share`: 1/2 where both bodies' nodes are summed (two grains), else 1.
  double weight(double area, double passes_share) const {
    return law == LevelSetLaw::NodeSprings ? 1.0 : passes_share * area / node_area;
  }
};

struct ContactLaw {
  NormalModel normal = normal::Hertz{};
  DampingModel damping = DampingModel::Restitution;
  ViscoelasticDamping viscoelastic;
  TangentialModel tangential = tangential::Mindlin{};
  RollingModel rolling = rolling::None{};
  TwistingModel twisting = twisting::None{};
  CohesionModel cohesion = cohesion::None{};
  RollingLimit rolling_limit = RollingLimit::Friction;
  LevelSetOptions levelset;
};

// Keep the history springs in the current tangent plane (project, keep length) and turn them
// with the spin of the pair about n, so a rigid motion of the pair leaves them unchanged
// relative to the pair (objectivity; cf. YADE ScGeom::rotate).
template <bool kShear, bool kRoll, class Real, class H>
GL_KERNEL void rotate_history(H& h, const KinematicsT<Real>& k) {
  using V = simd::Vec<Real>;
  const V axis = (dot(k.omega_mean, k.n) * k.dt) * k.n;  // small twist about n
  auto carry = [&](V& s) __attribute__((always_inline)) {
    const Real len2 = norm2(s);
    V t = s - dot(s, k.n) * k.n;
    t += cross(axis, t);
    const Real t2 = norm2(t);
    s = select(t2 > 0, sqrt(len2 / t2), Real(0.0)) * t;  // (a zero spring stays zero)
  };
  if constexpr (kShear) carry(h.shear);
  if constexpr (kRoll) carry(h.roll);
}

// Normal force with dashpot; the dashpot is not allowed to pull (the restitution
// calibration assumes the same). Returns the repulsive part |Fn + Fc| in f_repulsive.
// Dashpot: beta sqrt(m* k) ("restitution") or gamma_hv sqrt(m* overlap) ("viscoelastic");
// the other coefficient is zero.
template <class N, class Real>
GL_KERNEL normal::NormalResult<Real> normal_with_damping(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                                         Real& f_repulsive) {
  normal::NormalResult<Real> nr = N::eval(p, k.overlap, k.r_eff);
  nr.sqrt_mk = sqrt(k.m_eff * nr.stiffness);
  const Real v_n = dot(k.v_rel, k.n);  // > 0 separating
  Real gamma = p.beta * nr.sqrt_mk;
  if (simd::any(p.gamma_hv > 0)) {  // (one test per batch; "restitution" pays nothing)
    const Real m_overlap = k.m_eff * k.overlap;
    gamma += p.gamma_hv * sqrt(select(m_overlap > 0, m_overlap, Real(0.0)));
  }
  const Real f = nr.force - gamma * v_n;
  f_repulsive = select(f > 0, f, Real(0.0));
  return nr;
}

// The composed law on one contact (Real = double, H = ContactHistory) or on a batch, one
// contact per lane (Real = simd::Pack, H = PackHistory): the same operations either way.
template <class N, class T, class R, class W, class C, class Real, class H>
GL_KERNEL ResultT<Real> evaluate_law(const PairParamsT<Real>& p, const KinematicsT<Real>& k, H& h) {
  using V = simd::Vec<Real>;
  if constexpr (T::kHasHistory || R::kHasHistory) rotate_history<T::kHasHistory, R::kHasHistory>(h, k);
  Real f_rep = 0;
  const normal::NormalResult<Real> nr = normal_with_damping<N>(p, k, f_rep);
  const Real fn = f_rep - C::pull_off(p, k.r_eff);
  const V v_t = k.v_rel - dot(k.v_rel, k.n) * k.n;
  Real kt = 0;
  const V ft = T::template eval<N>(p, k, nr, v_t, f_rep, h, kt);
  const V couple = R::eval(p, k, nr, kt, f_rep, h) + W::eval(p, k, nr, kt, f_rep, h);
  return {fn * k.n + ft, couple};
}

// Calls fn with a pointer-free tag of the composed kernel types. Used once per batch.
template <class Fn>
decltype(auto) with_law(const ContactLaw& law, Fn&& fn) {
  return std::visit(
      [&](auto n, auto t, auto r, auto w, auto c) -> decltype(auto) {
        return fn(n, t, r, w, c);
      },
      law.normal, law.tangential, law.rolling, law.twisting, law.cohesion);
}

}  // namespace grainlab::contact
