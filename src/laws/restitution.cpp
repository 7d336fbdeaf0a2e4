#include "laws/restitution.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <utility>

namespace tribo {
namespace {

struct State {
  double x, v;
};

State deriv(DampingLaw law, double alpha, State s) {
  const double xp = s.x > 0 ? s.x : 0.0;
  // the two laws' exponents, without pow() in the inner loop
  const double elastic = law.p == 1.5 ? xp * std::sqrt(xp) : std::pow(xp, law.p);
  const double damp = law.q == 0.25 ? std::sqrt(std::sqrt(xp)) : std::pow(xp, law.q);
  const double force = elastic + alpha * damp * s.v;
  return {s.v, -(force > 0 ? force : 0.0)};
}

}  // namespace

double restitution_for_alpha(DampingLaw law, double alpha) {
  // RK4 in tau; the contact lasts about 3.2 (Hertz) or pi (linear) time units.
  // The x^q damping is stiff near x = 0, so the step is small; once the force
  // clamps to zero the velocity no longer changes and the loop stops.
  const double h = 1e-5;
  State s{0.0, 1.0};
  for (long step = 0; step < 50'000'000; ++step) {
    const State k1 = deriv(law, alpha, s);
    const State k2 = deriv(law, alpha, {s.x + 0.5 * h * k1.x, s.v + 0.5 * h * k1.v});
    const State k3 = deriv(law, alpha, {s.x + 0.5 * h * k2.x, s.v + 0.5 * h * k2.v});
    const State k4 = deriv(law, alpha, {s.x + h * k3.x, s.v + h * k3.v});
    const State next{s.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
                     s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
    if (next.x <= 0 && step > 0) return -next.v;
    if (next.v < 0 && deriv(law, alpha, next).v == 0.0) return -next.v;  // clamped: free flight out
    s = next;
  }
  return 0.0;
}

double alpha_for_restitution(DampingLaw law, double e) {
  if (e >= 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<std::pair<double, double>, double> cache;  // (p, e) -> alpha
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find({law.p, e}); it != cache.end()) return it->second;
  }
  // restitution falls monotonically and smoothly with alpha: bracket, then
  // false position with the Illinois rule (a few collisions instead of ~40 bisections)
  double lo = 0.0, hi = 1.0;
  double f_lo = 1.0 - e, f_hi = restitution_for_alpha(law, hi) - e;
  while (f_hi > 0 && hi < 1e4) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2;
    f_hi = restitution_for_alpha(law, hi) - e;
  }
  double alpha = hi;
  int side = 0;
  for (int it = 0; it < 100; ++it) {
    alpha = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double f = restitution_for_alpha(law, alpha) - e;
    if (std::fabs(f) < 1e-10 || hi - lo < 1e-12 * hi) break;
    if (f > 0) {
      lo = alpha;
      f_lo = f;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = alpha;
      f_hi = f;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  std::lock_guard lock(mutex);
  cache[{law.p, e}] = alpha;
  return alpha;
}

}  // namespace tribo
