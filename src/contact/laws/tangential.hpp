// Tangential slot: incremental spring xi (history.shear, kept in the tangent plane and
// rotated with the contact frame), dashpot, Coulomb limit |Ft| <= mu |Fn + Fc|.
//   xi += v_t dt;  Ft = -kt xi - gamma_t v_t;  if |Ft| > mu |Fn + Fc|: Ft scaled to the
//   limit and xi = -Ft / kt (the spring carries the sliding force, no dashpot in slip).
// gamma_t = beta_t sqrt(m* kt): beta_t is the normal beta, or contact.spring_damping. Cundall & Strack (1979); Mindlin (1949).
#pragma once
#include <type_traits>

#include "contact/kinematics.hpp"
#include "contact/laws/normal.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::tangential {

template <class Real, class V>
GL_KERNEL V spring_slider(const Real& kt, const Real& gamma_t, const V& v_t, const Real& dt, const Real& limit, V& xi) {
  xi += dt * v_t;
  V f = -kt * xi - gamma_t * v_t;
  const Real f2 = norm2(f);
  const auto slip = f2 > limit * limit;
  if (simd::any(slip)) {
    f = select(slip, (limit / sqrt(f2)) * f, f);
    xi = select(slip, (-1.0 / kt) * f, xi);
  }
  return f;
}

struct None {
  static constexpr const char* kName = "none";
  static constexpr bool kHasHistory = false;
  template <class N, class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>&, const KinematicsT<Real>&,
                                        const normal::NormalResult<Real>&, const simd::Vec<Real>&, const Real&, H&,
                                        Real& kt) {
    kt = 0;
    return {};
  }
};

// Constant stiffness kt [N/m] (material tangential_stiffness), or 2 kt_r R* in proportion to size.
struct Linear {
  static constexpr const char* kName = "linear";
  static constexpr bool kHasHistory = true;
  template <class N, class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>& nr, const simd::Vec<Real>& v_t,
                                        const Real& f_repulsive, H& h, Real& kt) {
    kt = p.kt + 2.0 * p.kt_r * k.r_eff;
    Real sqrt_mkt;  // sqrt(m* kt)
    if constexpr (std::is_same_v<N, normal::Linear>) sqrt_mkt = nr.sqrt_mk * p.sqrt_kt_kn_linear;
    else sqrt_mkt = sqrt(k.m_eff * kt);
    const Real gamma_t = p.beta_t * sqrt_mkt;
    return spring_slider(kt, gamma_t, v_t, k.dt, p.friction * f_repulsive, h.shear);
  }
};

// No-slip Mindlin stiffness kt = 8 G* a, a the contact radius of the normal slot.
struct Mindlin {
  static constexpr const char* kName = "mindlin";
  static constexpr bool kHasHistory = true;
  template <class N, class Real, class H>
  GL_KERNEL static simd::Vec<Real> eval(const PairParamsT<Real>& p, const KinematicsT<Real>& k,
                                        const normal::NormalResult<Real>& nr, const simd::Vec<Real>& v_t,
                                        const Real& f_repulsive, H& h, Real& kt) {
    kt = 8.0 * p.g_star * nr.contact_radius;
    Real sqrt_mkt;  // sqrt(m* kt)
    if constexpr (std::is_same_v<N, normal::Hertz>) sqrt_mkt = nr.sqrt_mk * p.sqrt_kt_kn_mindlin;
    else sqrt_mkt = sqrt(k.m_eff * kt);
    const Real gamma_t = p.beta_t * sqrt_mkt;
    return spring_slider(kt, gamma_t, v_t, k.dt, p.friction * f_repulsive, h.shear);
  }
};

}  // namespace grainlab::contact::tangential
