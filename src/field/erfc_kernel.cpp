#include "field/erfc_kernel.hpp"

#include <algorithm>
#include <numbers>

namespace tribo {

namespace {

// Segment s spans t in [a, b).
void segment_bounds(int s, double &a, double &b) {
  const bool fine = s >= 8;
  const int per_octave = fine ? 4 : 2;
  const int octave = fine ? (s - 8) / 4 - 2 : s / 2 - 6, part = fine ? (s - 8) % 4 : s % 2;
  a = std::ldexp(1 + static_cast<double>(part) / per_octave, octave);
  b = std::ldexp(1 + static_cast<double>(part + 1) / per_octave, octave);
}

// The Chebyshev interpolant of f on [-1, 1] at degree + 1 nodes, as monomial coefficients.
std::vector<double> chebyshev_monomials(const std::function<double(double)> &f, int degree) {
  const int n = degree + 1;
  std::vector<double> value(static_cast<std::size_t>(n)), c(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) value[static_cast<std::size_t>(k)] = f(std::cos(std::numbers::pi * (k + 0.5) / n));
  for (int j = 0; j < n; ++j) {
    double s = 0;
    for (int k = 0; k < n; ++k) s += value[static_cast<std::size_t>(k)] * std::cos(j * std::numbers::pi * (k + 0.5) / n);
    c[static_cast<std::size_t>(j)] = s * 2 / n;
  }
  c[0] /= 2;
  // T_j in monomials by T_j = 2 y T_{j-1} - T_{j-2}
  std::vector<std::vector<double>> t(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n)));
  t[0][0] = 1;
  if (n > 1) t[1][1] = 1;
  for (std::size_t j = 2; j < t.size(); ++j)
    for (std::size_t i = 0; i < t.size(); ++i) t[j][i] = -t[j - 2][i] + (i > 0 ? 2 * t[j - 1][i - 1] : 0.0);
  std::vector<double> m(static_cast<std::size_t>(n), 0.0);
  for (std::size_t j = 0; j < t.size(); ++j)
    for (std::size_t i = 0; i < t.size(); ++i) m[i] += c[j] * t[j][i];
  return m;
}

}  // namespace

ErfcKernelFit ErfcKernelFit::fit(const std::function<double(double)> &kernel_of_t, double target) {
  ErfcKernelFit best;
  for (int degree = kMinDegree; degree <= kMaxDegree; ++degree) {
    ErfcKernelFit f;
    f.degree = degree;
    f.coef.assign(static_cast<std::size_t>((degree + 1) * kSegments), 0.0);
    for (int s = 0; s < kSegments; ++s) {
      double a, b;
      segment_bounds(s, a, b);
      const auto local = [&](double y) { return kernel_of_t(a + (y + 1) / 2 * (b - a)); };
      const std::vector<double> m = chebyshev_monomials(local, degree);
      for (int i = 0; i <= degree; ++i) f.coef[static_cast<std::size_t>(i * kSegments + s)] = m[static_cast<std::size_t>(i)];
      // checked where t itself falls, through the same mapping as the sums
      for (int k = 0; k < 256; ++k) {
        const double t = a + (b - a) * (k + 0.5) / 256;
        const double exact = kernel_of_t(t);
        f.worst = std::max(f.worst, std::fabs(f.value(t) - exact) / std::fabs(exact));
      }
    }
    best = std::move(f);
    if (best.worst < target) break;
  }
  return best;
}

}  // namespace tribo
