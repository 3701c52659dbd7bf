// Random non-overlapping particles in a box or a vertical cylinder (random sequential addition,
// largest first): polydisperse spheres, or level-set grains of given templates (chosen at
// random, bounding spheres kept apart, uniformly random orientations). Deterministic for a
// given seed.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "core/vec3.hpp"
#include "scenarios/lattice.hpp"
#include "state/clumps.hpp"
#include "state/particles.hpp"

namespace grainlab::scenarios {

enum class Region { Box, Cylinder };
// Uniform in radius; lognormal; or a grading curve by mass (GenerateDef::grading).
enum class SizeDistribution { Uniform, LogNormal, Grading };

// A level-set template or a clump shape as the generator needs it.
struct GrainKind {
  std::uint32_t shape = 0;           // template index (clump shape index if GenerateDef::clumps)
  double bounding_radius = 0;        // [m]
  double volume = 0;                 // [m^3]
  Vec3 inertia_per_density;          // [m^5]
};

struct GenerateDef {
  // Empty: spheres with the size distribution below. Else grains of these kinds, one drawn
  // uniformly; with size_classes > 0 the kinds are T templates x size_classes scaled copies
  // (kind t * size_classes + c), the class from a radius drawn from the distribution below
  // (log-spaced classes over [radius_min, radius_max], equivalent radius).
  std::vector<GrainKind> grains;
  bool clumps = false;                         // the kinds are clump shapes (state/clumps.hpp)
  bool one_per_kind = false;                   // grain k is kind k (count = kinds; each grain its own shape)
  std::size_t size_classes = 0;
  double placement_radius_max = 0;             // [m] largest bounding radius of the kinds
  std::size_t count = 0;
  std::uint32_t material = 0;
  double density = 0;                          // [kg/m^3] (from the material)
  SizeDistribution distribution = SizeDistribution::Uniform;
  double radius_min = 0, radius_max = 0;       // [m] uniform in radius between these; lognormal clip
  double radius_median = 0, radius_sigma = 0;  // lognormal: median [m], sigma of ln r [-]
  // Grading: (diameter [m], mass fraction finer [-]) ascending from (d_min, 0) to (d_max, 1),
  // linear between points; a grain's mass goes as d^grading_exponent (3: volume, 2: area).
  std::vector<std::pair<double, double>> grading;
  double grading_exponent = 3;
  Region region = Region::Box;
  Vec3 box_min, box_max;                       // [m]
  Vec3 cylinder_base;                          // centre of the bottom face [m]
  double cylinder_radius = 0, cylinder_height = 0;  // [m]
  Vec3 velocity;                               // initial velocity [m/s]
  std::size_t max_attempts = 0;                // 0 -> 200 per particle
  bool planar = false;                         // 2D: centres at z = 0, orientations about z
  std::uint64_t seed = 1;
  std::string where;                           // "file:line" for error messages
  // Sphere radii are drawn from the distribution above times this (a grown specimen starts
  // small); grains take the sizes of their kinds, which the scenario scales with their templates.
  double sphere_scale = 1;
  // > 0: the region's height (cylinder; a box's z extent from box_min.z) is set so that the
  // drawn particles at full size (their volume / sphere_scale^3) fill it at this porosity.
  double fill_porosity = 0;
  // Not None: spheres of radius radius_max on the sites of this lattice that fit in the region
  // (count is what fits; sites on particles already there are left empty). position_noise
  // moves each centre by up to that many radii (uniform in a ball) and shrinks every sphere
  // by as much, so none overlap; radius_noise then draws each radius uniformly down to
  // (1 - radius_noise) of that.
  Lattice lattice = Lattice::None;
  double radius_noise = 0, position_noise = 0;
};

// A radius from the size distribution of `def` (uniform in [radius_min, radius_max], or
// lognormal clipped to it) [m].
double draw_radius(const GenerateDef& def, Rng& rng);

// Appends the particles to ps (avoiding those already there), clumps to `clumps` (their members
// to ps). Throws InputError with advice if the region cannot hold them.
void generate_particles(const GenerateDef& def, ParticleStore& ps, ClumpStore* clumps = nullptr,
                        const std::vector<ClumpShape>* clump_shapes = nullptr);

}  // namespace grainlab::scenarios
