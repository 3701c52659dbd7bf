// Tangential slot: incremental spring xi (history.shear, kept in the tangent plane and
// rotated with the contact frame), dashpot, Coulomb limit |Ft| <= mu |Fn + Fc|.
//   xi += v_t dt;  Ft = -kt xi - gamma_t v_t;  if |Ft| > mu |Fn + Fc|: Ft scaled to the
//   limit and xi = -Ft / kt (the spring carries the sliding force, no dashpot in slip).
// gamma_t = beta sqrt(m* kt) with the normal beta. Cundall & Strack (1979); Mindlin (1949).
#pragma once
#include <cmath>
#include <type_traits>

#include "contact/kinematics.hpp"
#include "contact/laws/normal.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::tangential {

GL_KERNEL Vec3 spring_slider(double kt, double gamma_t, const Vec3& v_t, double dt, double limit,
                             Vec3& xi) {
  xi += dt * v_t;
  Vec3 f = -kt * xi - gamma_t * v_t;
  const double f2 = norm2(f);
  if (f2 > limit * limit) {
    f *= limit / std::sqrt(f2);
    xi = (-1.0 / kt) * f;
  }
  return f;
}

struct None {
  static constexpr const char* kName = "none";
  static constexpr bool kHasHistory = false;
  template <class N>
  GL_KERNEL static Vec3 eval(const PairParams&, const ContactKinematics&, const normal::NormalResult&,
                             const Vec3&, double, ContactHistory&, double& kt) {
    kt = 0;
    return {};
  }
};

// Constant stiffness kt [N/m] (material tangential_stiffness), or 2 kt_r R* in proportion to size.
struct Linear {
  static constexpr const char* kName = "linear";
  static constexpr bool kHasHistory = true;
  template <class N>
  GL_KERNEL static Vec3 eval(const PairParams& p, const ContactKinematics& k, const normal::NormalResult& nr,
                             const Vec3& v_t, double f_repulsive, ContactHistory& h, double& kt) {
    kt = p.kt + 2.0 * p.kt_r * k.r_eff;
    double sqrt_mkt;  // sqrt(m* kt)
    if constexpr (std::is_same_v<N, normal::Linear>) sqrt_mkt = nr.sqrt_mk * p.sqrt_kt_kn_linear;
    else sqrt_mkt = std::sqrt(k.m_eff * kt);
    const double gamma_t = p.beta * sqrt_mkt;
    return spring_slider(kt, gamma_t, v_t, k.dt, p.friction * f_repulsive, h.shear);
  }
};

// No-slip Mindlin stiffness kt = 8 G* a, a the contact radius of the normal slot.
struct Mindlin {
  static constexpr const char* kName = "mindlin";
  static constexpr bool kHasHistory = true;
  template <class N>
  GL_KERNEL static Vec3 eval(const PairParams& p, const ContactKinematics& k, const normal::NormalResult& nr,
                             const Vec3& v_t, double f_repulsive, ContactHistory& h, double& kt) {
    kt = 8.0 * p.g_star * nr.contact_radius;
    double sqrt_mkt;  // sqrt(m* kt)
    if constexpr (std::is_same_v<N, normal::Hertz>) sqrt_mkt = nr.sqrt_mk * p.sqrt_kt_kn_mindlin;
    else sqrt_mkt = std::sqrt(k.m_eff * kt);
    const double gamma_t = p.beta * sqrt_mkt;
    return spring_slider(kt, gamma_t, v_t, k.dt, p.friction * f_repulsive, h.shear);
  }
};

}  // namespace grainlab::contact::tangential
