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

// The weights as polynomials in the fraction f of a point past its first node's
// offset: c[d][j] is the coefficient of f^d in the weight of node j. They come from
// the recursion M_n(x) = (x M_{n-1}(x) + (n - x) M_{n-1}(x - 1)) / (n - 1), with
// M_1 = 1 on [0, 1), run on polynomials at compile time: a[k] = M_n(f + k).
template <int P>
struct BsplinePolynomials {
  double c[P][P] = {};   // weights: w[j] = sum over d of c[d][j] f^d
  double dc[P][P] = {};  // their derivatives: dw[j] = sum over d of dc[d][j] f^d (dc[P - 1][j] = 0)
  double ddc[P][P] = {}; // their second derivatives (the field's gradient)
};
template <int P>
constexpr BsplinePolynomials<P> bspline_polynomials() {
  double a[P][P] = {}, prev[P][P] = {};  // a[k][d]: the coefficient of f^d in M_n(f + k)
  a[0][0] = 1;
  for (int n = 2; n <= P; ++n) {
    for (int k = 0; k < n; ++k)
      for (int d = 0; d < P; ++d) prev[k][d] = k < n - 1 ? a[k][d] : 0.0;
    for (int k = 0; k < n; ++k)
      for (int d = 0; d < P; ++d) {
        // (f + k) prev[k] + (n - k - f) prev[k - 1], over n - 1
        double v = k * prev[k][d] + (d > 0 ? prev[k][d - 1] : 0.0);
        if (k > 0) v += (n - k) * prev[k - 1][d] - (d > 0 ? prev[k - 1][d - 1] : 0.0);
        a[k][d] = v / (n - 1);
      }
  }
  BsplinePolynomials<P> out;
  for (int j = 0; j < P; ++j)
    for (int d = 0; d < P; ++d) {
      out.c[d][j] = a[P - 1 - j][d];
      if (d + 1 < P) out.dc[d][j] = (d + 1) * a[P - 1 - j][d + 1];
      if (d + 2 < P) out.ddc[d][j] = (d + 1) * (d + 2) * a[P - 1 - j][d + 2];
    }
  return out;
}

// Nodes start .. start + p - 1 of a point at lattice coordinate u, their weights w
// and the weights' derivatives dw with respect to u: Horner's rule in f, node by
// node (the nodes' sums are independent, so they run side by side).
// The first of the p nodes a point at lattice coordinate u reaches.
inline int bspline_first_node(int p, double u) { return static_cast<int>(std::floor(u - 0.5 * p)) + 1; }

template <int P>
[[gnu::always_inline]] inline int bspline_weights_of_order(double u, double *w, double *dw) {  // (in each stencil's loop)
  static constexpr BsplinePolynomials<P> poly = bspline_polynomials<P>();
  const double g = u - 0.5 * P;
  const double base = std::floor(g);  // (bspline_first_node is base + 1)
  const double f = g - base;
  for (int j = 0; j < P; ++j) w[j] = poly.c[P - 1][j];
  for (int d = P - 2; d >= 0; --d)
    for (int j = 0; j < P; ++j) w[j] = w[j] * f + poly.c[d][j];
  if constexpr (P == 1) {
    dw[0] = 0;
  } else {
    for (int j = 0; j < P; ++j) dw[j] = poly.dc[P - 2][j];
    for (int d = P - 3; d >= 0; --d)
      for (int j = 0; j < P; ++j) dw[j] = dw[j] * f + poly.dc[d][j];
  }
  return static_cast<int>(base) + 1;
}

// The weights' second derivatives with respect to u, for the same nodes.
template <int P>
inline void bspline_second_derivatives_of_order(double u, double *ddw) {
  static constexpr BsplinePolynomials<P> poly = bspline_polynomials<P>();
  const double g = u - 0.5 * P;
  const double f = g - std::floor(g);
  for (int j = 0; j < P; ++j) ddw[j] = 0;
  for (int d = P - 3; d >= 0; --d)
    for (int j = 0; j < P; ++j) ddw[j] = ddw[j] * f + poly.ddc[d][j];
}

// fn.template operator()<P>() for the order p (1 .. kMaxOrder) known at compile time:
// the loops over a stencil unroll (the same operations in the same order as for any p)
template <typename Fn>
inline decltype(auto) with_order(int p, Fn &&fn) {
  switch (p) {
    case 1: return fn.template operator()<1>();
    case 2: return fn.template operator()<2>();
    case 3: return fn.template operator()<3>();
    case 4: return fn.template operator()<4>();
    case 5: return fn.template operator()<5>();
    case 6: return fn.template operator()<6>();
    case 7: return fn.template operator()<7>();
    default: return fn.template operator()<8>();
  }
}

inline int bspline_weights(int p, double u, double *w, double *dw) {
  return with_order(p, [&]<int P>() { return bspline_weights_of_order<P>(u, w, dw); });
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
