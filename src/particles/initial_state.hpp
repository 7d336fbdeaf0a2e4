// The particles at time zero, checked before the first step: each cause its own
// message at the place that put the particles there (a CSV row, or the
// scenario key), instead of an instability blamed on simulation.dt later.
#pragma once
#include <filesystem>
#include <vector>

#include "charging/runaway.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {


// Where the particles came from: a CSV's rows (rows[i] of particle i), or,
// with no file, the scenario's placement.
struct ParticleSource {
  std::filesystem::path csv;
  std::vector<int> rows;
};

// Throws an Error for a grain behind a face of the container or a free wall,
// two grains overlapping by more than simulation.max_overlap (a CSV), or a
// charge past kRunawayField.
void check_initial_state(const Scenario &sc, const Particles &p, const ParticleSource &from);

}  // namespace tribo
