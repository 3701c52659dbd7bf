// Cohesion slot. "dmt": constant pull-off force subtracted from the normal force while the
// bodies overlap (Derjaguin, Muller & Toporov 1975):  Fn = F_el + F_d - F_c,
//   F_c = pull_off_force if given, else 4 pi gamma_s R* (= 2 pi w R*, w = 2 gamma_s).
// Friction limits use |Fn + Fc| (Luding 2008). History: none.
#pragma once
#include "contact/kinematics.hpp"
#include "contact/pair_params.hpp"

namespace grainlab::contact::cohesion {

struct None {
  static constexpr const char* kName = "none";
  template <class Real>
  GL_KERNEL static Real pull_off(const PairParamsT<Real>&, const Real&) { return Real(0.0); }
};

struct Dmt {
  static constexpr const char* kName = "dmt";
  template <class Real>
  GL_KERNEL static Real pull_off(const PairParamsT<Real>& p, const Real& r_eff) {
    return select(p.pull_off_force > 0, p.pull_off_force, Real(4.0 * 3.14159265358979323846) * p.surface_energy * r_eff);
  }
};

}  // namespace grainlab::contact::cohesion
