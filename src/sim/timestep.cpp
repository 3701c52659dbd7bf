#include "sim/timestep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace grainlab {

double reference_speed(const World& w) {
  const ParticleStore& ps = w.particles;
  double v = 0.1;
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  const double g = norm(w.integration.gravity);
  const Vec3 down = g > 0 ? w.integration.gravity / g : Vec3{};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    v = std::max(v, 2.0 * norm(ps.vel[i]));
    const double h = dot(ps.pos[i], down);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  for (const Wall& wall : w.walls) v = std::max(v, 2.0 * norm(wall.velocity));
  if (g > 0 && hi > lo) v = std::max(v, std::sqrt(2.0 * g * (hi - lo)));
  return v;
}

TimeStepReport time_step_report(const World& w, double v_ref) {
  TimeStepReport r;
  r.reference_speed = v_ref;
  const ParticleStore& ps = w.particles;
  const std::size_t nm = w.materials.size();
  // Lightest and smallest particle of each material.
  std::vector<double> m_min(nm, std::numeric_limits<double>::max()), r_min(nm, std::numeric_limits<double>::max());
  std::vector<bool> used(nm, false);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto m = ps.material[i];
    used[m] = true;
    m_min[m] = std::min(m_min[m], ps.mass[i]);
    const double size = w.size_of(std::uint32_t(i));
    r_min[m] = std::min(r_min[m], size);
    r.total_mass += ps.mass[i];
  }
  const bool hertz = std::holds_alternative<contact::normal::Hertz>(w.law.normal);
  const bool linear_tangential = std::holds_alternative<contact::tangential::Linear>(w.law.tangential);
  r.critical = std::numeric_limits<double>::max();
  r.contact_time = std::numeric_limits<double>::max();
  double rayleigh = std::numeric_limits<double>::max();
  std::string rayleigh_of;  // the material whose Rayleigh step is the smallest
  for (std::size_t a = 0; a < nm; ++a) {
    if (!used[a]) continue;
    const Material& ma = w.materials[a];
    if (ma.youngs_modulus > 0) {
      const double g = ma.youngs_modulus / (2.0 * (1.0 + ma.poisson_ratio));
      const double t = M_PI * r_min[a] * std::sqrt(ma.density / g) / (0.1631 * ma.poisson_ratio + 0.8766);
      if (t < rayleigh) {
        rayleigh = t;
        rayleigh_of = ma.name;
      }
    }
    // Partners: other particle materials, and wall materials (a wall is rigid and immobile).
    std::vector<std::pair<std::size_t, bool>> partners;
    for (std::size_t b = 0; b < nm; ++b) if (used[b]) partners.push_back({b, false});
    for (const Wall& wall : w.walls) partners.push_back({wall.material, true});
    for (auto [b, is_wall] : partners) {
      const contact::PairParams& p = w.pair_table(std::uint32_t(a), std::uint32_t(b));
      const double m_eff = is_wall ? m_min[a] : m_min[a] * m_min[b] / (m_min[a] + m_min[b]);
      const double r_eff = is_wall ? r_min[a] : r_min[a] * r_min[b] / (r_min[a] + r_min[b]);
      double crit, tc;
      if (hertz) {
        if (!(p.e_star > 0)) continue;
        const double d_max = std::pow(15.0 * m_eff * v_ref * v_ref / (16.0 * p.e_star * std::sqrt(r_eff)), 0.4);
        const double k_max = 2.0 * p.e_star * std::sqrt(r_eff * d_max);
        crit = 2.0 * std::sqrt(m_eff / k_max);
        tc = 2.868 * std::pow(m_eff * m_eff / (r_eff * p.e_star * p.e_star * v_ref), 0.2);
      } else {
        const double kn = p.kn + 2.0 * p.kn_r * r_eff;  // (proportional to size: of the smallest particles)
        if (!(kn > 0)) continue;
        crit = 2.0 * std::sqrt(m_eff / kn);
        const double gamma = p.beta * std::sqrt(m_eff * kn);
        const double w2 = kn / m_eff - std::pow(gamma / (2.0 * m_eff), 2);
        tc = w2 > 0 ? M_PI / std::sqrt(w2) : crit;
      }
      if (crit < r.critical) {
        r.critical = crit;
        r.stiffest = w.materials[a].name + (is_wall ? " against wall material " : " against ") + w.materials[b].name;
      }
      // The linear tangential spring turns the spheres: at lever R its rotational mode has
      // omega^2 = kt R^2 / I = kt / (0.4 m*) (I = 0.4 m R^2; two spheres spinning alike load the
      // spring twice over half the reduced mass), and its dashpot beta_t sqrt(m* kt) a damping
      // ratio zeta = beta_t / (2 sqrt 0.4). A damped oscillator's explicit step is stable below
      // (2 / omega)(sqrt(1 + zeta^2) - zeta): a stiff, strongly damped spring (the micro-shear
      // study's kt = 2/7 of 4/3 E_eff x50/2, dashpot 2 sqrt(kt m*)) sets the step, not the
      // normal contact.
      if (linear_tangential) {
        const double kt = p.kt + 2.0 * p.kt_r * r_eff;
        if (kt > 0) {
          const double omega = std::sqrt(kt / (0.4 * m_eff)), zeta = p.beta_t / (2.0 * std::sqrt(0.4));
          const double rot = 2.0 / omega * (std::sqrt(1.0 + zeta * zeta) - zeta);
          r.rotational = std::min(r.rotational == 0 ? rot : r.rotational, rot);
          if (rot < r.critical) {
            r.critical = rot;
            r.stiffest = "the tangential spring's rotational mode, " + w.materials[a].name +
                         (is_wall ? " against wall material " : " against ") + w.materials[b].name;
          }
        }
      }
      r.contact_time = std::min(r.contact_time, tc);
    }
  }
  r.rayleigh = rayleigh == std::numeric_limits<double>::max() ? 0.0 : rayleigh;
  if (hertz && r.rayleigh > 0 && r.rayleigh < r.critical) {
    r.critical = r.rayleigh;
    r.stiffest = "the Rayleigh wave in " + rayleigh_of;
  }
  if (r.critical == std::numeric_limits<double>::max()) r.critical = 0;
  if (r.contact_time == std::numeric_limits<double>::max()) r.contact_time = 0;
  return r;
}

}  // namespace grainlab
