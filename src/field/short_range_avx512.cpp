// The short-range sum in AVX-512 vectors (short_range_cells.hpp), where the processor runs them.
#include <immintrin.h>

#include "field/short_range_avx512.hpp"
#include "field/short_range_cells.hpp"

namespace tribo::short_range {
namespace {

// The same sum, kLanes candidates to a vector without a branch (half of them lie
// past r_c, at random): the segment and y, and the coefficients picked from
// registers by it (short_range_avx512.hpp). Each operation is the
// one sum_cells_lanes does, so the bits are the same. (The pragma: see short_range_avx512.hpp.)
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <int D>
TRIBO_TARGET_AVX512 Vec3 sum_cells_avx512(const Sources &src, const Vec3 &p, const double u[3]) {
  static_assert(kLanes == 8);
  __m512d lo[D + 1], hi[D + 1];
  load_coefficients<D>(src.coef, lo, hi);
  __m512d ax = _mm512_setzero_pd(), ay = _mm512_setzero_pd(), az = _mm512_setzero_pd();
  Vec3 near{};
  const __m512d px = _mm512_set1_pd(p.x), py = _mm512_set1_pd(p.y), pz = _mm512_set1_pd(p.z);
  const __m512d inv_rc2 = _mm512_set1_pd(src.inv_rc2), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lowest = _mm512_set1_pd(ErfcKernelFit::kLowest);
  const __m512d lane = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
  Row rows[kSpan * kSpan];
  const int n = stencil_rows(src, u, rows);
  for (int r = 0; r < n; ++r) {
    const std::int64_t b = rows[r].b, e = rows[r].e;
    __mmask8 close = 0;
    for (std::int64_t m = b; m < e; m += kLanes) {
      const __m512d dx = _mm512_sub_pd(px, _mm512_loadu_pd(src.x + m));
      const __m512d dy = _mm512_sub_pd(py, _mm512_loadu_pd(src.y + m));
      const __m512d dz = _mm512_sub_pd(pz, _mm512_loadu_pd(src.z + m));
      const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
      const __m512d t = _mm512_mul_pd(r2, inv_rc2);
      const __mmask8 valid = _mm512_cmp_pd_mask(lane, _mm512_set1_pd(static_cast<double>(e - m)), _CMP_LT_OQ);
      const __mmask8 above = _mm512_cmp_pd_mask(t, lowest, _CMP_GE_OQ);
      const __mmask8 in = valid & above & _mm512_cmp_pd_mask(t, one, _CMP_LT_OQ);
      close |= valid & static_cast<__mmask8>(~above) & _mm512_cmp_pd_mask(r2, zero, _CMP_GT_OQ);
      __m512d y;
      const __m512i seg = segment_avx512(t, y);
      const __m512d poly = horner_avx512<D>(lo, hi, seg, y);
      const __m512d k = _mm512_mul_pd(_mm512_loadu_pd(src.q + m), poly);
      ax = _mm512_mask3_fmadd_pd(k, dx, ax, in);
      ay = _mm512_mask3_fmadd_pd(k, dy, ay, in);
      az = _mm512_mask3_fmadd_pd(k, dz, az, in);
    }
    if (close) near += close_sum(src, p, b, e);
  }
  alignas(64) double sx[kLanes], sy[kLanes], sz[kLanes];
  _mm512_store_pd(sx, ax);
  _mm512_store_pd(sy, ay);
  _mm512_store_pd(sz, az);
  return lane_total(sx, sy, sz, near);
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace

SumCells avx512_sum_cells(int degree) {
  return of_degree(degree, []<int D>() -> SumCells { return &sum_cells_avx512<D>; });
}

}  // namespace tribo::short_range
