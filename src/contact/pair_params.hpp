// Parameters of one material pair, mixed once at set-up (see state/materials.hpp and
// docs/models/mixing.md). The law slots read only what they need. `Real` is double, or a
// simd::Pack holding the parameters of the pairs of a batch of contacts, lane by lane.
#pragma once

namespace grainlab::contact {

template <class Real = double>
struct PairParamsT {
  Real e_star = 0;             // effective Young's modulus E* [Pa]
  Real g_star = 0;             // effective shear modulus G* [Pa]
  Real kn = 0;                 // linear normal stiffness [N/m]
  Real kt = 0;                 // linear tangential stiffness [N/m]
  // Linear stiffness proportional to size: k = kn + 2 kn_r R* (one of kn, kn_r is zero), and
  // likewise kt [N/m^2].
  Real kn_r = 0, kt_r = 0;
  Real beta = 0;               // normal dashpot ratio: gamma = beta sqrt(m* k_tangent) [-]
  // Dashpot ratio of the friction springs (tangential, rolling, twisting): gamma = beta_t
  // sqrt(m* k). beta, or contact.spring_damping with damping = "viscoelastic" [-].
  Real beta_t = 0;
  // damping = "viscoelastic": F_d = -gamma_n sqrt(overlap) v_n, gamma_n = gamma_hv sqrt(m*),
  // gamma_hv = contact.viscous_damping sqrt(E*) [Pa^0.5]; 0 otherwise.
  Real gamma_hv = 0;
  Real friction = 0;           // mu [-]
  Real rolling_friction = 0;   // mu_r [-]
  Real twisting_friction = 0;  // mu_t [-]
  // rolling = "sds": 1 when the rolling torque limit's lever is sqrt(2 R* overlap)
  // (contact.rolling_limit = "contact_size"), 0 for mu_r R* [-]
  Real rolling_contact_lever = 0;
  Real surface_energy = 0;     // gamma_s [J/m^2] (DMT, F_c = 4 pi gamma_s R*)
  Real pull_off_force = 0;     // constant F_c [N] (DMT; overrides surface_energy when > 0)
  Real restitution = 1;        // the e that beta reproduces (kept for reports) [-]
  // Derived: sqrt(kt / kn) where it is a constant of the pair, so that the tangential dashpot
  // reuses sqrt(m* kn) of the normal one: Hertz + Mindlin (kt/kn = 4 G*/E*), linear + linear.
  Real sqrt_kt_kn_mindlin = 0; // [-]
  Real sqrt_kt_kn_linear = 0;  // [-]

  // Every field from field(&PairParamsT<double>::member): the one list of the fields, for
  // building the lanes of a batch from the pairs' own parameters.
  template <class Field>
  static PairParamsT from(Field&& field) {
    using P = PairParamsT<double>;
    PairParamsT r;
    r.e_star = field(&P::e_star); r.g_star = field(&P::g_star); r.kn = field(&P::kn); r.kt = field(&P::kt);
    r.kn_r = field(&P::kn_r); r.kt_r = field(&P::kt_r); r.beta = field(&P::beta); r.beta_t = field(&P::beta_t);
    r.gamma_hv = field(&P::gamma_hv); r.rolling_contact_lever = field(&P::rolling_contact_lever); r.friction = field(&P::friction);
    r.rolling_friction = field(&P::rolling_friction); r.twisting_friction = field(&P::twisting_friction);
    r.surface_energy = field(&P::surface_energy); r.pull_off_force = field(&P::pull_off_force);
    r.restitution = field(&P::restitution); r.sqrt_kt_kn_mindlin = field(&P::sqrt_kt_kn_mindlin);
    r.sqrt_kt_kn_linear = field(&P::sqrt_kt_kn_linear);
    return r;
  }
};

using PairParams = PairParamsT<double>;

}  // namespace grainlab::contact
