#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "field/bspline.hpp"
#include "field/weigh_rows.hpp"

using namespace tribo;

namespace {

// The cardinal B-spline written out: M_n(x) = sum over k of (-1)^k C(n, k) (x - k)_+^(n-1) / (n - 1)!
// (in long double: the alternating sum cancels about six digits at n = 8)
double cardinal_bspline(int n, double x) {
  if (n == 1) return x >= 0 && x < 1 ? 1.0 : 0.0;
  long double sum = 0, binomial = 1, factorial = 1;
  for (int k = 1; k < n; ++k) factorial *= k;
  for (int k = 0; k <= n; ++k) {
    if (x > k) sum += (k % 2 ? -1.0L : 1.0L) * binomial * std::pow(static_cast<long double>(x) - k, n - 1);
    binomial = binomial * (n - k) / (k + 1);
  }
  return static_cast<double>(sum / factorial);
}

}  // namespace

// The weights of a point at lattice coordinate u on nodes start + j are M_p(u - m + p/2), and
// their derivatives M_p' = M_{p-1}(x) - M_{p-1}(x - 1): against the B-spline written out, to a few
// units in the last place of u (|u| < 20: 3.6e-15), where the two round the node's offset apart.
TEST(Bspline, WeightsAreTheCardinalBsplineAtTheNodes) {
  Rng rng(3);
  for (int p = 2; p <= kMaxOrder; ++p)
    for (int trial = 0; trial < 200; ++trial) {
      const double u = rng.uniform(-20.0, 20.0);
      double w[kMaxOrder], dw[kMaxOrder];
      const int start = bspline_weights(p, u, w, dw);
      double sum = 0, dsum = 0;
      for (int j = 0; j < p; ++j) {
        const double x = u - (start + j) + 0.5 * p;
        ASSERT_GT(x, 0.0) << "node " << j << " within the support, p = " << p;
        ASSERT_LT(x, p);
        EXPECT_NEAR(w[j], cardinal_bspline(p, x), 1e-14) << "p = " << p << ", u = " << u << ", node " << j;
        EXPECT_NEAR(dw[j], cardinal_bspline(p - 1, x) - cardinal_bspline(p - 1, x - 1), 2e-14)
            << "p = " << p << ", u = " << u << ", node " << j;
        sum += w[j];
        dsum += dw[j];
      }
      EXPECT_NEAR(sum, 1.0, 1e-14) << "the weights sum to one";
      EXPECT_NEAR(dsum, 0.0, 1e-13);
    }
}

// The gather's inner sums (weigh_rows): for every order, on stencils whose x nodes run on and on
// stencils that wrap and meet a face, the vector code gives the one-lane code's bits, and both are
// the sums written out here (in long double, to a few units in the last place).
TEST(Bspline, TheGathersRowSumsAreTheSameBitsInEveryCode) {
  Rng rng(11);
  constexpr int kNx = 20, kNy = 9, kNz = 9;
  std::vector<double> phi(kNx * kNy * kNz);
  for (double &v : phi) v = rng.uniform(-3.0, 5.0);
  for (int p = 1; p <= kMaxOrder; ++p)
    for (int trial = 0; trial < 60; ++trial) {
      GatherStencil g;
      g.phi = phi.data();
      g.nz = 1 + trial % p, g.ny = 1 + (trial / 2) % p;  // (faces drop planes and rows)
      for (int c = 0; c < g.nz; ++c) {
        g.plane[c] = static_cast<std::ptrdiff_t>((c + trial) % kNz) * kNx * kNy;
        g.wz[c] = rng.uniform(-1.0, 1.0);
        g.dwz[c] = rng.uniform(-1.0, 1.0);
      }
      for (int b = 0; b < g.ny; ++b) {
        g.row[b] = static_cast<std::ptrdiff_t>((2 * b + trial) % kNy) * kNx;
        g.wy[b] = rng.uniform(-1.0, 1.0);
        g.dwy[b] = rng.uniform(-1.0, 1.0);
      }
      g.run = trial % 3 != 0;
      const int first = trial % (kNx - p + 1);
      for (int a = 0; a < p; ++a)  // else a row that wraps from the last node to the first, a face at node 1
        g.x[a] = g.run ? first + a : ((kNx - 2 + a) % kNx == 1 ? -1 : (kNx - 2 + a) % kNx);
      RowSums fast, lanes;
      weigh_rows(p, g, fast, WeighCode::Fastest);
      weigh_rows(p, g, lanes, WeighCode::OneLaneAtATime);
      for (int a = 0; a < p; ++a) {
        long double u = 0, v = 0, t = 0;
        for (int c = 0; c < g.nz; ++c)
          for (int b = 0; b < g.ny; ++b) {
            const long double f = g.x[a] < 0 ? 0.0 : phi[static_cast<std::size_t>(g.plane[c] + g.row[b] + g.x[a])];
            u += static_cast<long double>(g.wy[b]) * g.wz[c] * f;
            v += static_cast<long double>(g.dwy[b]) * g.wz[c] * f;
            t += static_cast<long double>(g.wy[b]) * g.dwz[c] * f;
          }
        const double tol = 1e-14 * g.nz * g.ny * 5;
        EXPECT_NEAR(lanes.u[a], static_cast<double>(u), tol) << "order " << p << ", trial " << trial << ", node " << a;
        EXPECT_NEAR(lanes.v[a], static_cast<double>(v), tol) << "order " << p << ", trial " << trial << ", node " << a;
        EXPECT_NEAR(lanes.t[a], static_cast<double>(t), tol) << "order " << p << ", trial " << trial << ", node " << a;
        EXPECT_EQ(fast.u[a], lanes.u[a]) << "order " << p << ", trial " << trial << ", node " << a;
        EXPECT_EQ(fast.v[a], lanes.v[a]) << "order " << p << ", trial " << trial << ", node " << a;
        EXPECT_EQ(fast.t[a], lanes.t[a]) << "order " << p << ", trial " << trial << ", node " << a;
      }
    }
}
