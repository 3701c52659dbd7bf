#include "scenarios/planar.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace grainlab::scenarios {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint8_t kOutOfPlane = kFixZ | kFixRx | kFixRy;

void check_in_plane(const ParticleStore& s, std::size_t i, const char* what, const std::string& where) {
  const double scale = std::max(s.radius[i], 1e-300);
  if (std::fabs(s.pos[i].z) > 1e-9 * scale || s.vel[i].z != 0 || s.omega[i].x != 0 || s.omega[i].y != 0)
    throw InputError(where + ": " + what + " " + std::to_string(s.id[i]) + " is not in the plane of a 2D run (z = " +
                     std::to_string(s.pos[i].z) + " m, velocity z " + std::to_string(s.vel[i].z) +
                     " m/s, angular velocity x, y " + std::to_string(s.omega[i].x) + ", " + std::to_string(s.omega[i].y) +
                     " rad/s); with simulation.dimension = 2 give z = 0 and motion in x-y, rotation about z");
}

}  // namespace

void make_planar(World& w, const std::string& where) {
  ParticleStore& ps = w.particles;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.shape[i] != ParticleStore::kSphere)
      throw InputError(where + ": level-set grains are 3D shapes; a 2D run (simulation.dimension = 2) takes discs and clumps of discs");
    if (ps.body[i] != ParticleStore::kNoBody) continue;  // a member: its clump is checked below
    check_in_plane(ps, i, "particle", where);
    ps.pos[i].z = 0;
    const double m = w.materials[ps.material[i]].density * kPi * ps.radius[i] * ps.radius[i] * w.thickness;
    const double inertia = 0.5 * m * ps.radius[i] * ps.radius[i];
    ps.mass[i] = m;
    ps.inertia[i] = {inertia, inertia, inertia};  // only the z moment acts: x, y rotations are held
    ps.fixed[i] |= kOutOfPlane;
  }
  ParticleStore& cb = w.clumps.body;
  for (std::size_t c = 0; c < cb.size(); ++c) {
    check_in_plane(cb, c, "clump", where);
    if (norm(rotate(cb.ori[c], Vec3{0, 0, 1}) - Vec3{0, 0, 1}) > 1e-9)
      throw InputError(where + ": clump " + std::to_string(cb.id[c]) +
                       " is turned out of the plane; in a 2D run an orientation is a rotation about z");
    cb.pos[c].z = 0;
    cb.fixed[c] |= kOutOfPlane;
  }
}

}  // namespace grainlab::scenarios
