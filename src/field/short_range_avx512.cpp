// The short-range sum in AVX-512 vectors (short_range_cells.hpp), where the processor runs them.
#include <immintrin.h>

#include "field/short_range_cells.hpp"

namespace tribo::short_range {
namespace {

// The same sum, kLanes candidates to a vector without a branch (half of them lie
// past r_c, at random): the segment and y from the exponent and the mantissa,
// the coefficients picked from registers by the segment. Each operation is the
// one sum_cells_lanes does, so the bits are the same.
// (GCC 12's getexp, getmant and roundscale start from an undefined vector, which
// -Wmaybe-uninitialized takes for a read of one)
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <int D>
TRIBO_TARGET_AVX512 Vec3 sum_cells_avx512(const Sources &src, const Vec3 &p, const double u[3]) {
  static_assert(kLanes == 8);
  constexpr int S = ErfcKernelFit::kSegments;
  __m512d lo[D + 1], hi[D + 1];
  for (int i = 0; i <= D; ++i) {
    lo[i] = _mm512_loadu_pd(src.coef + i * S);
    hi[i] = _mm512_loadu_pd(src.coef + i * S + 8);
  }
  __m512d ax = _mm512_setzero_pd(), ay = _mm512_setzero_pd(), az = _mm512_setzero_pd();
  Vec3 near{};
  const __m512d px = _mm512_set1_pd(p.x), py = _mm512_set1_pd(p.y), pz = _mm512_set1_pd(p.z);
  const __m512d inv_rc2 = _mm512_set1_pd(src.inv_rc2), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lowest = _mm512_set1_pd(ErfcKernelFit::kLowest), two = _mm512_set1_pd(2.0),
                four = _mm512_set1_pd(4.0), minus_two = _mm512_set1_pd(-2.0), twelve = _mm512_set1_pd(12.0),
                sixteen = _mm512_set1_pd(16.0), shift = _mm512_set1_pd(0x1p52);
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
      const __m512d o = _mm512_getexp_pd(t);
      const __m512d mant = _mm512_getmant_pd(t, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_src);
      const __mmask8 fine = _mm512_cmp_pd_mask(o, minus_two, _CMP_GE_OQ);
      const __m512d w = _mm512_mul_pd(_mm512_sub_pd(mant, one), _mm512_mask_blend_pd(fine, two, four));
      const __m512d s = _mm512_roundscale_pd(w, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
      const __m512d y = _mm512_sub_pd(_mm512_mul_pd(two, _mm512_sub_pd(w, s)), one);
      const __m512d base = _mm512_mask_blend_pd(fine, _mm512_add_pd(_mm512_mul_pd(two, o), twelve),
                                                _mm512_add_pd(_mm512_mul_pd(four, o), sixteen));
      // a small whole number plus 2^52 holds it in the low bits, which are all the permutes read
      const __m512i seg = _mm512_castpd_si512(_mm512_add_pd(_mm512_add_pd(base, s), shift));
      __m512d poly = _mm512_permutex2var_pd(lo[D], seg, hi[D]);
      for (int i = D - 1; i >= 0; --i) poly = _mm512_fmadd_pd(poly, y, _mm512_permutex2var_pd(lo[i], seg, hi[i]));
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
