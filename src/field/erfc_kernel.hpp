// The mesh field's short-range kernel K as a piecewise polynomial, so that a
// vector loop evaluates it with in-register table lookups instead of gathers.
// K is taken in t = r^2 / r_c^2 over [2^-6, 1): the octave of t (its binary
// exponent) and the leading bits of its mantissa pick one of 16 segments (two
// a half octave wide over the four lowest octaves, four a quarter octave wide
// over the two highest, where the Gaussian falls fastest), and in each a
// polynomial in the local coordinate y in [-1, 1) gives K. Both the segment and
// y come out of t exactly, so every code path gets the same bits.
#pragma once
#include <cmath>
#include <functional>
#include <vector>

namespace tribo {

struct ErfcKernelFit {
  static constexpr int kSegments = 16;
  static constexpr int kMinDegree = 5, kMaxDegree = 12;
  static constexpr double kLowest = 1.0 / 64;  // t below this is left to the kernel itself

  int degree = 0;
  double worst = 0;          // the largest relative error found at the check points
  std::vector<double> coef;  // coef[i * kSegments + s]: the coefficient of y^i in segment s

  // The lowest degree whose largest relative error stays under `target` (kMaxDegree at most).
  static ErfcKernelFit fit(const std::function<double(double)> &kernel_of_t, double target);

  // t in [kLowest, 1): its segment, and y.
  static int segment(double t, double &y) {
    int e;
    const double m = 2 * std::frexp(t, &e);  // t = m 2^o, m in [1, 2)
    const double o = e - 1;
    const bool fine = o >= -2;
    const double w = (m - 1) * (fine ? 4 : 2);
    const double s = std::floor(w);
    y = 2 * (w - s) - 1;
    return static_cast<int>((fine ? 4 * o + 16 : 2 * o + 12) + s);
  }
  // The polynomial of segment s at y, in Horner's form with fused multiply-adds
  // (the order and rounding of the vector code).
  static double horner(const double *coef, int degree, int s, double y) {
    double p = coef[degree * kSegments + s];
    for (int i = degree - 1; i >= 0; --i) p = std::fma(p, y, coef[i * kSegments + s]);
    return p;
  }
  double value(int s, double y) const { return horner(coef.data(), degree, s, y); }
  double value(double t) const {
    double y;
    const int s = segment(t, y);
    return value(s, y);
  }
};

}  // namespace tribo
