// Where the contact pass hands each run of particles whose contact forces and charges are
// final, on the thread that finished them, while they are in its cache (the step's body
// forces and half kicks: src/run/step_end.hpp).
#pragma once
#include <cstdint>

#include "core/vec3.hpp"

namespace tribo {

class ForceSink {
 public:
  virtual ~ForceSink() = default;
  // Particles [b, e): f[k] and t[k] hold particle b + k's contact force and torque, which it
  // may change. They are in Particles::f and ::t only when `stored`; else the sink stores
  // them there if the state needs them (a sink that spends them at once on the kicks need
  // not: 48 B a particle less to and from memory).
  virtual void finished(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t, bool stored) = 0;
};

}  // namespace tribo
