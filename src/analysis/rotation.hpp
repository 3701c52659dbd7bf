// Incremental rotation of a grain between two frames: the relative rotation q1 q0* (world
// frame) as an angle in [0, pi] and a unit axis (zero for no rotation).
#pragma once
#include <cmath>

#include "core/quat.hpp"

namespace grainlab::analysis {

struct AxisAngle {
  double angle = 0;  // [rad]
  Vec3 axis;
};

inline AxisAngle incremental_rotation(const Quat& q0, const Quat& q1) {
  Quat r = q1 * conj(q0);
  if (r.w < 0) r = {-r.w, -r.x, -r.y, -r.z};  // q and -q are the same rotation: the short way
  const Vec3 v{r.x, r.y, r.z};
  const double s = norm(v);
  return {2 * std::atan2(s, r.w), s > 0 ? v / s : Vec3{}};
}

}  // namespace grainlab::analysis
