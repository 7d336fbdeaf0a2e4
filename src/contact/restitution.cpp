#include "contact/restitution.hpp"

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
  // restitution falls monotonically with alpha: bracket, then bisect.
  double lo = 0.0, hi = 1.0;
  while (restitution_for_alpha(law, hi) > e && hi < 1e4) hi *= 2;
  for (int it = 0; it < 48 && hi - lo > 1e-9 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution_for_alpha(law, mid) > e ? lo : hi) = mid;
  }
  const double alpha = 0.5 * (lo + hi);
  std::lock_guard lock(mutex);
  cache[{law.p, e}] = alpha;
  return alpha;
}

}  // namespace tribo
