// Rolling slot. "epsd": elastic-plastic spring ("type C" of Ai, Chen, Rotter & Ooi 2011,
// Powder Technol. 206:269, with the viscous term omitted). History: roll = spring torque on a.
//   dM = -k_r (omega_rel)_t dt,  k_r = 2.25 k_n mu_r^2 R*^2,  |M| <= mu_r R* |Fn + Fc|.
// A sphere rolling on a plane then decelerates at 5/7 mu_r g (fully mobilised torque).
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
                                        const normal::NormalResult<Real>&, const Real&, H&) {
    return {};
  }
};

struct Epsd {
  static constexpr const char* kName = "epsd";
  static constexpr bool kHasHistory = true;
  template <class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>& nr, const Real& f_repulsive, H& h) {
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

}  // namespace grainlab::contact::rolling
