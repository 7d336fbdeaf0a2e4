// Velocity Verlet (docs/model.md section 2): half kick v += F/m dt/2, w += T/I dt/2,
// drift x += v dt, forces, half kick.
#pragma once
#include <cstdint>

#include "core/parallel.hpp"
#include "particles/particles.hpp"

namespace tribo {

// Particles [b, e): with `end_kick` the half kick that ends a step, then with
// `start` the half kick and the drift that begin the next one. Flat loops over the
// coordinates that compile to vector instructions (verlet.cpp); each element sees
// the same operations whichever pieces run together, so the bits are the same.
// The forces and torques are p.f and p.t, or f[k] and t[k] for particle b + k when given.
void kick_block(Particles &p, std::int64_t b, std::int64_t e, double dt, bool end_kick, bool start,
                const Vec3 *f = nullptr, const Vec3 *t = nullptr);

// Both move the first `count` particles (the owned ones; ghosts are refreshed from their owners).
inline void half_kick(Particles &p, std::size_t count, double dt) {
  for_each_range(static_cast<std::int64_t>(count),
                 [&](std::int64_t b, std::int64_t e, int) { kick_block(p, b, e, dt, true, false); });
}
inline void kick_drift(Particles &p, std::size_t count, double dt) {
  for_each_range(static_cast<std::int64_t>(count),
                 [&](std::int64_t b, std::int64_t e, int) { kick_block(p, b, e, dt, false, true); });
}

}  // namespace tribo
