// Twisting slot. "sds": spring-slider about the contact normal. History: twist = torque on a
// along n.  dM = -k_tw (omega_rel . n) dt,  k_tw = 0.5 kt a^2 (Marshall 2009),
//   |M| <= mu_t R* |Fn + Fc|  (Luding 2008's torsion friction with mu_tor = mu_t R*).
// Needs a tangential slot (for kt); checked when the law is composed.
#pragma once
#include "contact/kinematics.hpp"
#include "contact/laws/normal.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::twisting {

struct None {
  static constexpr const char* kName = "none";
  static constexpr bool kHasHistory = false;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>&, const KinematicsT<Real>&,
                                        const normal::NormalResult<Real>&, const Real&, const Real&, H&) {
    return {};
  }
};

struct Sds {
  static constexpr const char* kName = "sds";
  static constexpr bool kHasHistory = true;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>& nr, const Real& kt,
                                        const Real& f_repulsive, H& h) {
    const Real a = nr.contact_radius;
    const Real ktw = 0.5 * kt * a * a;
    h.twist -= ktw * dot(k.omega_rel, k.n) * k.dt;
    const Real limit = p.twisting_friction * k.r_eff * f_repulsive;
    h.twist = select(h.twist > limit, limit, select(h.twist < -limit, -limit, h.twist));
    return h.twist * k.n;
  }
};

}  // namespace grainlab::contact::twisting
