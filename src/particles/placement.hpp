// Creating the particles of a scenario: drawing radii from each species'
// distribution, then placing them without overlap on a jittered lattice that
// fills the container from the floor up; or reading them from a CSV file.
#pragma once
#include "core/rng.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

// A scenario asking for more particles than the process may hold is an input error,
// not an out-of-memory crash: about 1 KiB per particle with its contacts and outputs.
inline constexpr double kBytesPerParticle = 1024.0;
// Throws at `where` when that many particles pass 0.8 of the memory limit (the
// machine's, the address-space limit or the cgroup's, whichever is lowest).
void check_memory(double particles, const SourcePlace &where);
// "N particles need about X GiB, and <the limit> is Y GiB": for a failed allocation.
std::string memory_need(double particles);
// The particles a scenario asks for (a mass counts in grains of the smallest radius).
double expected_particles(const Scenario &sc);

double draw_radius(const RadiusDistribution &d, Rng &rng);
Particles place_particles(const Scenario &sc, Rng &rng);

}  // namespace tribo
