// The 2D mode (simulation.dimension = 2; docs/models/two_d.md): every body moves in the x-y
// plane and turns about z only. Its particles are discs: mass rho pi r^2 t and moment
// 1/2 m r^2 per thickness t (PFC2D's convention, t = 1 m by default); clumps of discs take the
// planar mass properties of their members' union (or given ones). The out-of-plane degrees of
// freedom are held (fixed z, rx, ry), so one integrator serves both modes.
#pragma once
#include "sim/world.hpp"

namespace grainlab::scenarios {

// Checks that every body lies in the plane z = 0 and moves in it (InputError naming the first
// that does not, from `where`), gives the discs their 2D mass and inertia and holds z, rx, ry.
void make_planar(World& w, const std::string& where);

}  // namespace grainlab::scenarios
