// The truncated normal and log-normal radius distributions: how much of the
// distribution their window holds, and exact draws inside a narrow window.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "scenario/scenario.hpp"

namespace tribo {
namespace {

double lower_tail(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }  // Phi(z)

// The normal quantile: Acklam's rational approximation (1e-9), then one Halley
// step on erfc, which brings it to round-off.
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  auto tail = [&](double q) {
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  };
  double x;
  if (p < 0.02425) {
    x = tail(std::sqrt(-2 * std::log(p)));
  } else if (p > 1 - 0.02425) {
    x = -tail(std::sqrt(-2 * std::log1p(-p)));
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  const double e = lower_tail(x) - p;
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - u / (1 + 0.5 * x * u);
}

}  // namespace

RadiusDistribution::Latent RadiusDistribution::latent() const {
  if (kind == Kind::Normal) return {mean, std, min, max};
  // a log-normal whose radius has the given mean and standard deviation: normal in log r
  const double s2 = std::log(1 + (std * std) / (mean * mean));
  return {std::log(mean) - 0.5 * s2, std::sqrt(s2), std::log(min), std::log(max)};
}

double RadiusDistribution::window_mass() const {
  if (kind == Kind::Fixed || kind == Kind::Uniform) return 1;
  const Latent l = latent();
  if (!(l.sigma > 0)) return 1;  // every draw is the mean, which the window holds
  const double za = (l.lo - l.mu) / l.sigma, zb = (l.hi - l.mu) / l.sigma;
  // from the nearer tail, so that a window far out keeps its digits
  return za > 0 ? lower_tail(-za) - lower_tail(-zb) : lower_tail(zb) - lower_tail(za);
}

double RadiusDistribution::draw_in_window(double u) const {
  const Latent l = latent();
  const double za = (l.lo - l.mu) / l.sigma, zb = (l.hi - l.mu) / l.sigma;
  double z;
  if (za > 0) {  // the upper tail, by its mirror image
    const double qa = lower_tail(-za), qb = lower_tail(-zb);
    z = -normal_quantile(qa - u * (qa - qb));
  } else {
    const double pa = lower_tail(za), pb = lower_tail(zb);
    z = normal_quantile(pa + u * (pb - pa));
  }
  const double x = std::clamp(l.mu + l.sigma * z, l.lo, l.hi);
  return std::clamp(kind == Kind::Normal ? x : std::exp(x), min, max);
}

}  // namespace tribo
