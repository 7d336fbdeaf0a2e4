// Cardinal B-spline charge assignment of order p (smooth particle-mesh Ewald,
// Essmann et al. 1995): a charge at lattice coordinate u goes to the p nodes
// nearest it with weights M_p(u - m + p/2), which sum to one; the field is
// gathered with their derivatives. In Fourier space one assignment multiplies
// a wave of wavenumber kappa (per node spacing) by spectrum(p, kappa); the
// Green's function divides by it once for the spreading and once for the gather.
#pragma once
#include <cmath>

namespace tribo {

inline constexpr int kMaxOrder = 8;

// Nodes start .. start + p - 1 of a point at lattice coordinate u, their weights w
// and the weights' derivatives dw with respect to u.
inline int bspline_weights(int p, double u, double *w, double *dw) {
  const double g = u - 0.5 * p;
  const double base = std::floor(g);
  const double f = g - base;
  // a[k] = M_n(f + k), built up from M_1 = 1 on [0, 1)
  double a[kMaxOrder + 1] = {1.0};
  double prev[kMaxOrder + 1];
  for (int n = 2; n <= p; ++n) {
    for (int k = 0; k < n - 1; ++k) prev[k] = a[k];
    prev[n - 1] = 0;
    const double inv = 1.0 / (n - 1);
    for (int k = 0; k < n; ++k)
      a[k] = ((f + k) * prev[k] + (k > 0 ? (n - f - k) * prev[k - 1] : 0.0)) * inv;
    if (n == p)  // M_p' = M_{p-1}(x) - M_{p-1}(x - 1)
      for (int k = 0; k < n; ++k) dw[p - 1 - k] = prev[k] - (k > 0 ? prev[k - 1] : 0.0);
  }
  if (p == 1) dw[0] = 0;
  for (int j = 0; j < p; ++j) w[j] = a[p - 1 - j];
  return static_cast<int>(base) + 1;
}

// How the assignment scales a wave exp(i kappa m) sampled at the nodes:
// sum over node offsets l of M_p(l + p/2) cos(kappa l).
inline double bspline_spectrum(int p, double kappa) {
  double w[kMaxOrder], dw[kMaxOrder];
  const int start = bspline_weights(p, 0.0, w, dw);
  double s = 0;
  for (int j = 0; j < p; ++j) s += w[j] * std::cos(kappa * (start + j));
  return s;
}

}  // namespace tribo
