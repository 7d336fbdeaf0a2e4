// Creating the particles of a scenario: drawing radii from each species'
// distribution, then placing them without overlap on a jittered lattice that
// fills the container from the floor up; or reading them from a CSV file.
#pragma once
#include "core/rng.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

double draw_radius(const RadiusDistribution &d, Rng &rng);
Particles place_particles(const Scenario &sc, Rng &rng);

}  // namespace tribo
