#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "field/bspline.hpp"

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
