#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "field/bspline.hpp"
#include "field/mesh_axis.hpp"
#include "field/mesh_rows.hpp"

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

namespace {

// A stencil on a grid of kNx x kNy x kNz nodes with random weights: planes and rows dropped as
// faces drop them, and (run = false) x nodes that wrap from the last node to the first, with a
// face at node 1.
constexpr int kNx = 20, kNy = 9, kNz = 9;
MeshStencil random_stencil(Rng &rng, int p, int trial) {
  MeshStencil g;
  g.nz = 1 + trial % p, g.ny = 1 + (trial / 2) % p;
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
  for (int a = 0; a < 8; ++a) {
    g.x[a] = a >= p ? -1 : g.run ? first + a : ((kNx - 2 + a) % kNx == 1 ? -1 : (kNx - 2 + a) % kNx);
    g.wx[a] = a < p ? rng.uniform(-1.0, 1.0) : 0.0;
  }
  return g;
}

}  // namespace

// The gather's inner sums (weigh_rows): for every order, on stencils whose x nodes run on and on
// stencils that wrap and meet a face, the vector code gives the one-lane code's bits, and both are
// the sums written out here (in long double, to a few units in the last place).
TEST(Bspline, TheGathersRowSumsAreTheSameBitsInEveryCode) {
  Rng rng(11);
  std::vector<double> phi(kNx * kNy * kNz);
  for (double &v : phi) v = rng.uniform(-3.0, 5.0);
  for (int p = 1; p <= kMaxOrder; ++p)
    for (int trial = 0; trial < 60; ++trial) {
      const MeshStencil g = random_stencil(rng, p, trial);
      RowSums fast, lanes;
      weigh_rows(p, phi.data(), g, fast, RowCode::Fastest);
      weigh_rows(p, phi.data(), g, lanes, RowCode::OneLaneAtATime);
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

// The spread's additions (spread_rows): each node gets llrint of its share, in integers, in every
// code: with shares up to 2^51 units (where the vector code converts by adding 1.5 2^52) and past
// (where it must not), halves included (ties to even), and nothing outside the stencil changes.
TEST(Bspline, TheSpreadsSharesAreRoundedAsLlrintInEveryCode) {
  Rng rng(12);
  for (int p = 1; p <= kMaxOrder; ++p)
    for (int trial = 0; trial < 60; ++trial) {
      MeshStencil g = random_stencil(rng, p, trial);
      const bool small = trial % 4 != 1;
      // |q| scale just under 2^51, or past it
      double scale = small ? std::ldexp(1.0, 51) * (1 - 1e-9) : std::ldexp(1.0, 60);
      double q = rng.uniform(-1.0, 1.0);
      if (trial % 4 == 2) {  // weights of one and shares of a whole number and a half, -3.5 to 4.5
        for (int k = 0; k < 8; ++k) g.wz[k] = g.wy[k] = 1.0, g.wx[k] = k < p ? (k % 2 ? -1.0 : 1.0) : 0.0;
        scale = std::ldexp(1.0, 50);
        q = (trial % 9 - 4 + 0.5) / scale;
      }
      std::vector<std::int64_t> start(kNx * kNy * kNz);
      for (auto &v : start) v = static_cast<std::int64_t>(rng.uniform(-1e12, 1e12));
      std::vector<std::int64_t> fast = start, lanes = start, expected = start;
      spread_rows(p, fast.data(), g, q, scale, small, RowCode::Fastest);
      spread_rows(p, lanes.data(), g, q, scale, small, RowCode::OneLaneAtATime);
      for (int c = 0; c < g.nz; ++c)
        for (int b = 0; b < g.ny; ++b)
          for (int a = 0; a < p; ++a)
            if (g.x[a] >= 0)
              expected[static_cast<std::size_t>(g.plane[c] + g.row[b] + g.x[a])] +=
                  std::llrint(q * g.wz[c] * g.wy[b] * scale * g.wx[a]);
      ASSERT_EQ(lanes, expected) << "order " << p << ", trial " << trial;
      ASSERT_EQ(fast, expected) << "order " << p << ", trial " << trial;
    }
}

// A stencil that Axis::plain_run takes in one go has the nodes and signs that map() gives one by one,
// on every kind of axis, and every stencil map() gives so (within a period, off the faces) is taken.
TEST(Bspline, PlainRunsOfAnAxisAreWhatMapGivesNodeByNode) {
  for (AxisKind kind : {AxisKind::Periodic, AxisKind::Free, AxisKind::DirichletBoth, AxisKind::DirichletLow}) {
    Axis ax;
    ax.kind = kind;
    ax.n = 12;
    for (int count = 1; count <= kMaxOrder; ++count)
      for (int start = -30; start <= 60; ++start) {
        bool plain = true;
        double sign;
        const int first = ax.map(start, sign);
        for (int j = 0; j < count; ++j) plain = plain && first >= 0 && ax.map(start + j, sign) == first + j && sign == 1;
        const int run = ax.plain_run(start, count);
        if (run >= 0) {
          EXPECT_EQ(run, first) << "kind " << static_cast<int>(kind) << ", start " << start;
        }
        // (one node is a run of its own anywhere, and a whole period away is a wrap: both are mapped one by one)
        if (count >= 2 && start >= 0 && start + count <= ax.period()) {
          EXPECT_EQ(run >= 0, plain) << "kind " << static_cast<int>(kind) << ", start " << start << ", count " << count;
        } else if (run >= 0) {
          EXPECT_TRUE(plain) << "kind " << static_cast<int>(kind) << ", start " << start << ", count " << count;
        }
      }
  }
}
