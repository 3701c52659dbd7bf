#include "contact/mixing.hpp"

#include <algorithm>
#include <cmath>

#include "contact/restitution.hpp"

namespace grainlab::contact {

namespace {
double harmonic(double a, double b) { return (a > 0 && b > 0) ? 2.0 * a * b / (a + b) : 0.0; }
double inv_sum(double a, double b) {  // 1 / (1/a + 1/b) with 1/inf = 0
  if (!(a > 0) || !(b > 0)) return 0.0;
  return 1.0 / (1.0 / a + 1.0 / b);
}
}  // namespace

PairParams mix(const Material& a, const Material& b) {
  PairParams p;
  auto e_term = [](const Material& m) { return m.youngs_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio); };
  auto g_term = [](const Material& m) {
    const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    return g / (2.0 - m.poisson_ratio);
  };
  p.e_star = inv_sum(e_term(a), e_term(b));
  p.g_star = inv_sum(g_term(a), g_term(b));
  p.kn = harmonic(a.normal_stiffness, b.normal_stiffness);
  const double kta = a.tangential_stiffness > 0 ? a.tangential_stiffness : 2.0 / 7.0 * a.normal_stiffness;
  const double ktb = b.tangential_stiffness > 0 ? b.tangential_stiffness : 2.0 / 7.0 * b.normal_stiffness;
  p.kt = harmonic(kta, ktb);
  p.kn_r = harmonic(a.normal_stiffness_per_radius, b.normal_stiffness_per_radius);
  const double ktra = a.tangential_stiffness_per_radius > 0 ? a.tangential_stiffness_per_radius
                                                            : 2.0 / 7.0 * a.normal_stiffness_per_radius;
  const double ktrb = b.tangential_stiffness_per_radius > 0 ? b.tangential_stiffness_per_radius
                                                            : 2.0 / 7.0 * b.normal_stiffness_per_radius;
  p.kt_r = harmonic(ktra, ktrb);
  p.friction = std::min(a.friction, b.friction);
  p.rolling_friction = std::min(a.rolling_friction, b.rolling_friction);
  p.twisting_friction = std::min(a.twisting_friction, b.twisting_friction);
  p.restitution = std::min(a.restitution, b.restitution);
  p.surface_energy = std::sqrt(a.surface_energy * b.surface_energy);
  p.pull_off_force = std::sqrt(a.pull_off_force * b.pull_off_force);
  return p;
}

PairTable build_pair_table(const std::vector<Material>& materials,
                           const std::vector<MaterialPairOverride>& overrides, const ContactLaw& law) {
  PairTable t;
  t.n = static_cast<std::uint32_t>(materials.size());
  t.params.resize(std::size_t(t.n) * t.n);
  for (std::uint32_t i = 0; i < t.n; ++i)
    for (std::uint32_t j = 0; j < t.n; ++j) t.params[i * t.n + j] = mix(materials[i], materials[j]);
  for (const auto& o : overrides) {
    for (auto [i, j] : {std::pair{o.a, o.b}, std::pair{o.b, o.a}}) {
      PairParams& p = t.params[i * t.n + j];
      if (o.restitution) p.restitution = *o.restitution;
      if (o.friction) p.friction = *o.friction;
      if (o.rolling_friction) p.rolling_friction = *o.rolling_friction;
      if (o.twisting_friction) p.twisting_friction = *o.twisting_friction;
      if (o.pull_off_force) p.pull_off_force = *o.pull_off_force;
      if (o.surface_energy) p.surface_energy = *o.surface_energy;
      if (o.normal_stiffness) p.kn = *o.normal_stiffness;
      if (o.tangential_stiffness) p.kt = *o.tangential_stiffness;
      if (o.normal_stiffness_per_radius) p.kn_r = *o.normal_stiffness_per_radius;
      if (o.tangential_stiffness_per_radius) p.kt_r = *o.tangential_stiffness_per_radius;
    }
  }
  const NormalShape shape =
      std::holds_alternative<normal::Linear>(law.normal) ? NormalShape::Linear : NormalShape::Hertz;
  for (auto& p : t.params) {
    const bool viscoelastic = law.damping == DampingModel::Viscoelastic;
    p.beta = law.damping == DampingModel::Restitution ? beta_for_restitution(shape, p.restitution) : 0.0;
    p.beta_t = viscoelastic ? law.viscoelastic.spring : p.beta;
    p.gamma_hv = viscoelastic ? law.viscoelastic.viscous * std::sqrt(p.e_star) : 0.0;
    p.rolling_contact_lever = law.rolling_limit == RollingLimit::ContactSize ? 1.0 : 0.0;
    p.sqrt_kt_kn_mindlin = p.e_star > 0 ? std::sqrt(4.0 * p.g_star / p.e_star) : 0.0;
    p.sqrt_kt_kn_linear = p.kn > 0 ? std::sqrt(p.kt / p.kn) : p.kn_r > 0 ? std::sqrt(p.kt_r / p.kn_r) : 0.0;
  }
  return t;
}

}  // namespace grainlab::contact
