#include "integrate/verlet.hpp"

#include <algorithm>

#include "core/simd.hpp"

namespace tribo {
namespace {

constexpr std::int64_t kChunk = 64;  // particles per pass: the factors sit on the stack

// Compiled also for wider vectors, taken where the processor has them: every
// operation is correctly rounded and none is contracted, so the bits are the same.
TRIBO_VECTOR_CLONES void kick_chunk(
    double *__restrict x, double *__restrict v, double *__restrict w, const double *__restrict f,
    const double *__restrict t, const double *__restrict mass, const double *__restrict radius, std::int64_t n,
    double dt, bool end_kick, bool start) {
  const double h = 0.5 * dt;
  double kv[3 * kChunk], kw[3 * kChunk];  // h / m and h / I, once per coordinate
  for (std::int64_t i = 0; i < n; ++i) {
    const double a = h / mass[i], c = h / Particles::sphere_inertia(mass[i], radius[i]);
    kv[3 * i] = a, kv[3 * i + 1] = a, kv[3 * i + 2] = a;
    kw[3 * i] = c, kw[3 * i + 1] = c, kw[3 * i + 2] = c;
  }
  const std::int64_t m = 3 * n;
  if (end_kick)
    for (std::int64_t k = 0; k < m; ++k) {
      v[k] += kv[k] * f[k];
      w[k] += kw[k] * t[k];
    }
  if (!start) return;
  for (std::int64_t k = 0; k < m; ++k) {
    v[k] += kv[k] * f[k];
    w[k] += kw[k] * t[k];
    x[k] += dt * v[k];
  }
}

}  // namespace

void kick_block(Particles &p, std::int64_t b, std::int64_t e, double dt, bool end_kick, bool start, const Vec3 *f,
                const Vec3 *t) {
  if (!f) f = p.f.data() + b;  // (b may be the end: an empty range)
  if (!t) t = p.t.data() + b;
  for (std::int64_t c = b; c < e; c += kChunk) {
    const auto i = static_cast<std::size_t>(c);
    kick_chunk(&p.x[i].x, &p.v[i].x, &p.w[i].x, &f[c - b].x, &t[c - b].x, &p.mass[i], &p.radius[i],
               std::min(kChunk, e - c), dt, end_kick, start);
  }
}

}  // namespace tribo
