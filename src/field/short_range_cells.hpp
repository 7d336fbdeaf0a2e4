// The short-range field's sum over the candidates near a point (short_range.cpp), as the one-lane
// reference there and the vector code beside it (short_range_avx2.cpp, short_range_avx512.cpp) share
// it: the binned charges, the rows of cells within reach, the sum's lanes. Private to those files.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/simd.hpp"
#include "core/vec3.hpp"
#include "field/erfc_kernel.hpp"

namespace tribo::short_range {

// The binned charges as one point's sum reads them.
struct Sources {
  const double *x, *y, *z, *q;  // by cell, then padded with kLanes far-away zero charges
  const std::int64_t *start;
  int nc[3];
  double inv_rc2;       // t = r^2 / r_c^2
  const double *coef;   // the kernel's polynomials (ErfcKernelFit::coef)
  const double *coef_by_segment;  // the same, segment after segment (kBySegment apart), for AVX2
  int degree;
  double (*kernel)(double, const void *);  // K(r^2) itself, for the rare charges closer than the fit's start
  const void *kernel_arg;
  // the gradient's sum only: dK/d(r^2) as polynomials of `degree` too (the lower fit padded with
  // zeros: Horner's steps from a zero leading coefficient give the same bits), and itself
  const double *slope_coef = nullptr;
  double (*kernel_slope)(double, const void *) = nullptr;
};

constexpr int kLanes = 8;
constexpr int kBySegment = (ErfcKernelFit::kMaxDegree + 4) / 4 * 4;  // (whole vectors of four)
// Cells of r_c / 3: the rows of cells that can hold a charge within r_c of a point hold about
// 8.0 r_c^3 (the sphere: 4.19 r_c^3), against 15.6 r_c^3 for the 5 x 5 x 5 cells of r_c / 2.
constexpr int kPerCutoff = 3;
constexpr int kSpan = 2 * kPerCutoff + 1;

// r^2 as both sums take it (fused, so that the vector and the scalar code agree
// on which side of a bound a candidate falls)
inline double distance2(double dx, double dy, double dz) { return std::fma(dz, dz, std::fma(dy, dy, dx * dx)); }

// The rows of cells along x that can hold a charge within r_c of the point at u (in cells from the
// first kept one, along each axis): the binned charges [b, e) of each, into `rows`; their count.
// Each row spans the cells within reach of the point itself, past its slab's distance from it (30 %
// fewer candidates than a stencil that holds the sphere around every point of the point's cell).
struct Row {
  std::int64_t b, e;
};
inline int stencil_rows(const Sources &src, const double u[3], Row rows[kSpan * kSpan]) {
  // r_c is kPerCutoff cells less a part in 1e9: a little more, for the rounding of u
  constexpr double kReach2 = kPerCutoff * kPerCutoff * (1 + 1e-6);
  // the distance along an axis from u to cell m, in cells
  const auto gap = [](double uk, int m) { return std::max({0.0, m - uk, uk - (m + 1)}); };
  const int c1 = static_cast<int>(std::floor(u[1])), c2 = static_cast<int>(std::floor(u[2]));
  int n = 0;
  for (int z = std::max(0, c2 - kPerCutoff); z <= std::min(src.nc[2] - 1, c2 + kPerCutoff); ++z) {
    const double gz = gap(u[2], z);
    for (int yy = std::max(0, c1 - kPerCutoff); yy <= std::min(src.nc[1] - 1, c1 + kPerCutoff); ++yy) {
      const double gy = gap(u[1], yy), left = kReach2 - gy * gy - gz * gz;
      if (left < 0) continue;
      const double reach = std::sqrt(left);
      const int x0 = std::max(0, static_cast<int>(std::floor(u[0] - reach)));
      const int x1 = std::min(src.nc[0] - 1, static_cast<int>(std::floor(u[0] + reach)));
      if (x0 > x1) continue;
      const std::size_t row = (static_cast<std::size_t>(z) * src.nc[1] + yy) * src.nc[0];
      rows[n++] = Row{src.start[row + x0], src.start[row + x1 + 1]};
    }
  }
  return n;
}

// The one-lane sums' walk over the stencil around p (the field's and the gradient's): term(l, m,
// dx, dy, dz, s, y) for each candidate m within the fit's range [kLowest, 1) of t = r^2 / r_c^2,
// l = (m - b) mod kLanes its running sum, s and y its segment and local coordinate; close(b, e) for
// each row [b, e) that holds a charge closer than that (r = 0 apart).
template <typename Term, typename Close>
[[gnu::always_inline]] inline void for_each_candidate(const Sources &src, const Vec3 &p, const double u[3], Term &&term,
                                                      Close &&close_row) {
  Row rows[kSpan * kSpan];
  const int n = stencil_rows(src, u, rows);
  for (int r = 0; r < n; ++r) {
    const std::int64_t b = rows[r].b, e = rows[r].e;
    bool close = false;
    for (std::int64_t m = b; m < e; ++m) {
      const int l = static_cast<int>((m - b) % kLanes);
      const double dx = p.x - src.x[m], dy = p.y - src.y[m], dz = p.z - src.z[m];
      const double r2 = distance2(dx, dy, dz), t = r2 * src.inv_rc2;
      if (t < ErfcKernelFit::kLowest) close = close || r2 > 0;
      if (!(t < 1 && t >= ErfcKernelFit::kLowest)) continue;
      double y;
      const int s = ErfcKernelFit::segment(t, y);
      term(l, m, dx, dy, dz, s, y);
    }
    if (close) close_row(b, e);
  }
}

// The charges of [b, e) closer than the fit's start (r = 0 skipped), with the kernel itself.
inline Vec3 close_sum(const Sources &src, const Vec3 &p, std::int64_t b, std::int64_t e) {
  Vec3 near{};
  for (std::int64_t m = b; m < e; ++m) {
    const Vec3 d{p.x - src.x[m], p.y - src.y[m], p.z - src.z[m]};
    const double r2 = distance2(d.x, d.y, d.z);
    if (r2 * src.inv_rc2 >= ErfcKernelFit::kLowest || r2 == 0) continue;
    near += (src.q[m] * src.kernel(r2, src.kernel_arg)) * d;
  }
  return near;
}

inline Vec3 lane_total(const double *ax, const double *ay, const double *az, const Vec3 &near) {
  Vec3 sum{};
  for (int l = 0; l < kLanes; ++l) sum += Vec3{ax[l], ay[l], az[l]};
  return sum + near;
}

using SumCells = Vec3 (*)(const Sources &, const Vec3 &, const double *);

// fn.template operator()<D>() for the kernel fit's degree D (5 to 12); else null
template <typename Fn>
SumCells of_degree(int degree, Fn &&fn) {
  switch (degree) {
    case 5: return fn.template operator()<5>();
    case 6: return fn.template operator()<6>();
    case 7: return fn.template operator()<7>();
    case 8: return fn.template operator()<8>();
    case 9: return fn.template operator()<9>();
    case 10: return fn.template operator()<10>();
    case 11: return fn.template operator()<11>();
    case 12: return fn.template operator()<12>();
    default: return nullptr;
  }
}

// The gradient's sum: q [K delta_ab + 2 K' d_a d_b] over the same candidates, as the six entries of
// a Sym3 (xx, yy, zz, xy, xz, yz), each in kLanes running sums added in a fixed order.
using GradientCells = Sym3 (*)(const Sources &, const Vec3 &, const double *);

// The charges of [b, e) closer than the fit's start (r = 0 skipped), with the kernel and its slope.
inline Sym3 close_gradient(const Sources &src, const Vec3 &p, std::int64_t b, std::int64_t e) {
  Sym3 near{};
  for (std::int64_t m = b; m < e; ++m) {
    const Vec3 d{p.x - src.x[m], p.y - src.y[m], p.z - src.z[m]};
    const double r2 = distance2(d.x, d.y, d.z);
    if (r2 * src.inv_rc2 >= ErfcKernelFit::kLowest || r2 == 0) continue;
    const double a = src.q[m] * src.kernel(r2, src.kernel_arg), c = 2 * src.q[m] * src.kernel_slope(r2, src.kernel_arg);
    near += Sym3{a + c * d.x * d.x, a + c * d.y * d.y, a + c * d.z * d.z, c * d.x * d.y, c * d.x * d.z, c * d.y * d.z};
  }
  return near;
}

inline Sym3 gradient_lane_total(const double (*g)[kLanes], const Sym3 &near) {
  Sym3 sum{};
  for (int l = 0; l < kLanes; ++l) sum += Sym3{g[0][l], g[1][l], g[2][l], g[3][l], g[4][l], g[5][l]};
  sum += near;
  return sum;
}

// The AVX-512 gradient for a fit of `degree` (short_range_gradient_avx512.cpp; null for another degree).
GradientCells avx512_gradient_cells(int degree);

// The vector code's sums for a fit of `degree`, to call where best_isa() runs them (null for a
// degree they are not compiled for).
SumCells avx2_sum_cells(int degree);    // short_range_avx2.cpp
SumCells avx512_sum_cells(int degree);  // short_range_avx512.cpp

}  // namespace tribo::short_range
