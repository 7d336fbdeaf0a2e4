// Velocity Verlet (model.md section 1): half kick v += F/m dt/2, w += T/I dt/2,
// drift x += v dt, forces, half kick.
#pragma once
#include <cstdint>

#include "core/parallel.hpp"
#include "particles/particles.hpp"

namespace tribo {

// A half kick of one particle, h = dt / 2.
inline void half_kick_one(Particles &p, std::size_t i, double h) {
  p.v[i] += (h / p.mass[i]) * p.f[i];
  p.w[i] += (h / p.inertia[i]) * p.t[i];
}

// Both move the first n particles (the owned ones; ghosts are refreshed from their owners).
inline void half_kick(Particles &p, std::size_t count, double dt) {
  const double h = 0.5 * dt;
  const std::int64_t n = static_cast<std::int64_t>(count);
  for_each_index(n, [&](std::int64_t ii) { half_kick_one(p, static_cast<std::size_t>(ii), h); });
}

// The half kick and the drift in one pass over the particles (the same arithmetic).
inline void kick_drift(Particles &p, std::size_t count, double dt) {
  const double h = 0.5 * dt;
  const std::int64_t n = static_cast<std::int64_t>(count);
  for_each_index(n, [&](std::int64_t ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    p.v[i] += (h / p.mass[i]) * p.f[i];
    p.w[i] += (h / p.inertia[i]) * p.t[i];
    p.x[i] += dt * p.v[i];
  });
}

// The end of a step on particles [b, e) whose forces are final: the second half kick,
// and with `drift_next` the next step's first half kick and drift too. The same
// arithmetic, element by element, as half_kick_one() and kick_drift(), in flat loops
// over the coordinates that compile to vector instructions (verlet.cpp).
void kick_block(Particles &p, std::int64_t b, std::int64_t e, double dt, bool drift_next);

}  // namespace tribo
