#include "integrate/verlet.hpp"

#include <cmath>

#include "core/parallel.hpp"

namespace grainlab::integrate {

namespace {

inline double damped(double f, double v, double alpha) {
  const double s = (v > 0.0) - (v < 0.0);
  return f - alpha * std::fabs(f) * s;
}

inline Vec3 mul(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline Vec3 div(const Vec3& a, const Vec3& b) { return {a.x / b.x, a.y / b.y, a.z / b.z}; }

// One NO_SQUISH sub-rotation about body axis k by the angle pi_k / I_k * h: the orientation
// turns with the body, the body-frame angular momentum turns the other way.
inline void body_axis_rotation(Quat& q, Vec3& pi, const Vec3& inertia, int k, double h) {
  const double angle = pi[k] / inertia[k] * h;
  if (angle == 0.0) return;  // (exactly the identity: a body turning about one principal axis, as in 2D, skips the others' trigonometry)
  Vec3 axis{};
  axis[k] = angle;
  q = q * quat_from_rotation_vector(axis);
  pi = rotate(quat_from_rotation_vector(-1.0 * axis), pi);
}

}  // namespace

void kick(ParticleStore& ps, const Params& p, double half_dt) {
  const std::size_t n = ps.size();
  const double alpha = p.local_damping, c = p.viscous_damping;
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t fixed = ps.fixed[i];
    if (fixed == kFixAll) continue;
    const double m = ps.mass[i];
    Vec3 f = ps.force[i] + m * p.gravity - (c * m) * ps.vel[i];
    Vec3& v = ps.vel[i];
    Vec3& w = ps.omega[i];
    if (ps.isotropic(i)) {
      const double inertia = ps.inertia[i].x;
      Vec3 t = ps.torque[i] - (c * inertia) * w;
      if (fixed == 0) {  // the common cases, without a branch per component
        const double a = half_dt / m, b = half_dt / inertia;
        if (alpha == 0) {
          v += a * f;
          w += b * t;
        } else {
          v = {v.x + a * damped(f.x, v.x, alpha), v.y + a * damped(f.y, v.y, alpha), v.z + a * damped(f.z, v.z, alpha)};
          w = {w.x + b * damped(t.x, w.x, alpha), w.y + b * damped(t.y, w.y, alpha), w.z + b * damped(t.z, w.z, alpha)};
        }
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        if (!(fixed & (1u << k))) v[k] += half_dt / m * (alpha > 0 ? damped(f[k], v[k], alpha) : f[k]);
        if (!(fixed & (8u << k))) w[k] += half_dt / inertia * (alpha > 0 ? damped(t[k], w[k], alpha) : t[k]);
      }
      continue;
    }
    for (int k = 0; k < 3; ++k)
      if (!(fixed & (1u << k))) v[k] += half_dt / m * (alpha > 0 ? damped(f[k], v[k], alpha) : f[k]);
    // L += dt/2 T, then omega = R I^-1 R^T L.
    const Quat q = ps.ori[i];
    Vec3 L = ps.angular_momentum(i);
    Vec3 t = ps.torque[i] - c * L;
    if (alpha > 0)
      for (int k = 0; k < 3; ++k) t[k] = damped(t[k], w[k], alpha);
    L += half_dt * t;
    const Vec3 w_old = w;
    w = rotate(q, div(rotate(conj(q), L), ps.inertia[i]));
    for (int k = 0; k < 3; ++k)
      if (fixed & (8u << k)) w[k] = w_old[k];
  }
}

void drift(ParticleStore& ps, double dt) {
  const std::size_t n = ps.size();
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    // (a clump's member takes its pose from its body after the body's drift, sync_members: a
    // rotation of its own here would be thrown away, and costs a quaternion's trigonometry)
    if (ps.body[i] != ParticleStore::kNoBody) continue;
    ps.pos[i] += dt * ps.vel[i];
    const Vec3 w = ps.omega[i];
    if (w.x == 0.0 && w.y == 0.0 && w.z == 0.0) continue;
    if (ps.isotropic(i)) {
      ps.ori[i] = normalized(quat_from_rotation_vector(dt * w) * ps.ori[i]);
      continue;
    }
    const Vec3& I = ps.inertia[i];
    Quat q = ps.ori[i];
    Vec3 pi = mul(I, rotate(conj(q), w));  // body-frame angular momentum
    body_axis_rotation(q, pi, I, 2, 0.5 * dt);
    body_axis_rotation(q, pi, I, 1, 0.5 * dt);
    body_axis_rotation(q, pi, I, 0, dt);
    body_axis_rotation(q, pi, I, 1, 0.5 * dt);
    body_axis_rotation(q, pi, I, 2, 0.5 * dt);
    q = normalized(q);
    ps.ori[i] = q;
    const Vec3 w_new = rotate(q, div(pi, I));
    for (int k = 0; k < 3; ++k)
      if (!(ps.fixed[i] & (8u << k))) ps.omega[i][k] = w_new[k];
  }
}

}  // namespace grainlab::integrate
