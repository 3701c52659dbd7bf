// Twisting slot. "sds": spring-dashpot-slider about the contact normal. History: twist =
// spring torque on a along n.  dM_s = -k_tw w_n dt,  k_tw = 0.5 kt a^2 (Marshall 2009),
//   M = M_s - beta_t sqrt(m* kt) 0.5 a^2 w_n  (the tangential dashpot on the lever a/sqrt 2),
//   |M| <= mu_t R* |Fn + Fc|  (Luding 2008's torsion friction with mu_tor = mu_t R*); in slip
//   M_s = M. w_n = (omega_a - omega_b) . n.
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
    const Real lever2 = 0.5 * a * a;
    const Real w_n = dot(k.omega_rel, k.n);
    h.twist -= kt * lever2 * w_n * k.dt;
    const Real m = h.twist - p.beta_t * sqrt(k.m_eff * kt) * lever2 * w_n;
    const Real limit = p.twisting_friction * k.r_eff * f_repulsive;
    const Real clamped = select(m > limit, limit, select(m < -limit, -limit, m));
    h.twist = select(clamped != m, clamped, h.twist);  // (in slip the spring carries the torque)
    return clamped * k.n;
  }
};

}  // namespace grainlab::contact::twisting
