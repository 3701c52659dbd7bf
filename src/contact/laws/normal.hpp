// Normal slot: elastic normal force as a function of overlap, and its tangent stiffness.
// The dashpot is common to both (see law.hpp): F_d = -beta sqrt(m* k) v_n, with beta
// calibrated per law so that the law reproduces the requested restitution (restitution.hpp).
#pragma once
#include "contact/kinematics.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::normal {

template <class Real>
struct NormalResult {
  Real force;             // elastic force, >= 0 [N]
  Real stiffness;         // dF/d(overlap) [N/m]
  Real contact_radius;    // a [m]
  Real sqrt_mk = 0;       // sqrt(m* stiffness), set with the dashpot [kg/s]
};

// Linear spring: F = k d with k = kn, or k = 2 kn_r R* for a stiffness proportional to size
// (kn_r = k0 of the crushable-polygon study). History: none. Contact radius a = sqrt(R* d)
// (geometric), used only by the twisting and Mindlin slots.
struct Linear {
  static constexpr const char* kName = "linear";
  template <class Real>
  GL_KERNEL static NormalResult<Real> eval(const PairParamsT<Real>& p, Real overlap, Real r_eff) {
    const Real k = p.kn + 2.0 * p.kn_r * r_eff;  // (one term is zero: kn exactly when kn_r = 0)
    return {k * overlap, k, sqrt(r_eff * overlap)};
  }
};

// Hertz: F = 4/3 E* sqrt(R*) d^(3/2), k = 2 E* a, a = sqrt(R* d). Johnson (1985) ch. 4.
// Regime: small strain, non-conforming elastic spheres. History: none.
struct Hertz {
  static constexpr const char* kName = "hertz";
  template <class Real>
  GL_KERNEL static NormalResult<Real> eval(const PairParamsT<Real>& p, Real overlap, Real r_eff) {
    const Real a = sqrt(r_eff * overlap);
    const Real k = 2.0 * p.e_star * a;
    return {(2.0 / 3.0) * k * overlap, k, a};
  }
};

}  // namespace grainlab::contact::normal
