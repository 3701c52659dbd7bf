// Rolling slot. "epsd": elastic-plastic spring ("type C" of Ai, Chen, Rotter & Ooi 2011,
// Powder Technol. 206:269, with the viscous term omitted). History: roll = spring torque on a.
//   dM = -k_r (omega_rel)_t dt,  k_r = 2.25 k_n mu_r^2 R*^2,  |M| <= mu_r R* |Fn + Fc|.
// A sphere rolling on a plane then decelerates at 5/7 mu_r g (fully mobilised torque).
// "sds": spring-dashpot-slider in Luding's (2008) form, the rolling "displacement" R* theta
// on a spring k_t (the tangential slot's) with a dashpot, as torques (history: roll = spring
// torque on a):
//   dM_s = -K (omega_rel)_t dt,  K = kt R*^2;  M = M_s - beta_t sqrt(m* kt) R*^2 (omega_rel)_t;
//   if |M| > L: M = L M/|M|, M_s = M (no dashpot in slip);  L = l |Fn + Fc| with the lever
//   l = mu_r R* (rolling_limit = "friction") or sqrt(2 R* overlap) ("contact_size").
#pragma once
#include "contact/kinematics.hpp"
#include "contact/laws/normal.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::rolling {

struct None {
  static constexpr const char* kName = "none";
  static constexpr bool kHasHistory = false;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>&, const KinematicsT<Real>&,
                                        const normal::NormalResult<Real>&, const Real&, const Real&, H&) {
    return {};
  }
};

struct Epsd {
  static constexpr const char* kName = "epsd";
  static constexpr bool kHasHistory = true;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>& nr, const Real&, const Real& f_repulsive,
                                        H& h) {
    const Real mr_r = p.rolling_friction * k.r_eff;
    const Real kr = 2.25 * nr.stiffness * mr_r * mr_r;
    const simd::Vec<Real> w_roll = k.omega_rel - dot(k.omega_rel, k.n) * k.n;
    h.roll -= (kr * k.dt) * w_roll;
    const Real limit = mr_r * f_repulsive;
    const Real m2 = norm2(h.roll);
    const auto slip = m2 > limit * limit;
    if (simd::any(slip)) h.roll = select(slip, (limit / sqrt(m2)) * h.roll, h.roll);
    return h.roll;
  }
};

struct Sds {
  static constexpr const char* kName = "sds";
  static constexpr bool kHasHistory = true;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>&, const Real& kt,
                                        const Real& f_repulsive, H& h) {
    const Real r2 = k.r_eff * k.r_eff;
    const simd::Vec<Real> w_roll = k.omega_rel - dot(k.omega_rel, k.n) * k.n;
    h.roll -= (kt * r2 * k.dt) * w_roll;
    simd::Vec<Real> m = h.roll - (p.beta_t * sqrt(k.m_eff * kt) * r2) * w_roll;
    const Real lever = select(p.rolling_contact_lever > 0, sqrt(select(k.overlap > 0, 2.0 * k.r_eff * k.overlap, Real(0.0))), p.rolling_friction * k.r_eff);
    const Real limit = lever * f_repulsive;
    const Real m2 = norm2(m);
    const auto slip = m2 > limit * limit;
    if (simd::any(slip)) {
      m = select(slip, (limit / sqrt(m2)) * m, m);
      h.roll = select(slip, m, h.roll);
    }
    return m;
  }
};

}  // namespace grainlab::contact::rolling
