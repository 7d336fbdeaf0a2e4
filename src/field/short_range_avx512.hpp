// What the AVX-512 short-range sums share (short_range_avx512.cpp, short_range_gradient_avx512.cpp):
// the segment and local coordinate y of t = r^2 / r_c^2 in each lane, from its exponent and
// mantissa, as ErfcKernelFit::segment finds them (the same bits), and a polynomial's coefficients
// picked from registers by the segment. Include only in files built for AVX-512.
#pragma once
#include <immintrin.h>

#include "core/simd.hpp"
#include "field/erfc_kernel.hpp"

namespace tribo::short_range {

// (GCC 12's getexp, getmant and roundscale start from an undefined vector, which
// -Wmaybe-uninitialized takes for a read of one)
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// t's segment (as a small whole number plus 2^52, whose low bits are all the permutes read) and y
[[gnu::always_inline]] TRIBO_TARGET_AVX512 inline __m512i segment_avx512(__m512d t, __m512d &y) {
  const __m512d one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0), four = _mm512_set1_pd(4.0);
  const __m512d o = _mm512_getexp_pd(t);
  const __m512d mant = _mm512_getmant_pd(t, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_src);
  const __mmask8 fine = _mm512_cmp_pd_mask(o, _mm512_set1_pd(-2.0), _CMP_GE_OQ);
  const __m512d w = _mm512_mul_pd(_mm512_sub_pd(mant, one), _mm512_mask_blend_pd(fine, two, four));
  const __m512d s = _mm512_roundscale_pd(w, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  y = _mm512_sub_pd(_mm512_mul_pd(two, _mm512_sub_pd(w, s)), one);
  const __m512d base = _mm512_mask_blend_pd(fine, _mm512_add_pd(_mm512_mul_pd(two, o), _mm512_set1_pd(12.0)),
                                            _mm512_add_pd(_mm512_mul_pd(four, o), _mm512_set1_pd(16.0)));
  return _mm512_castpd_si512(_mm512_add_pd(_mm512_add_pd(base, s), _mm512_set1_pd(0x1p52)));
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// The coefficients of a fit of degree D (coef[i * kSegments + s]) in registers: lo[i] for segments
// 0-7, hi[i] for 8-15.
template <int D>
[[gnu::always_inline]] TRIBO_TARGET_AVX512 inline void load_coefficients(const double *coef, __m512d *lo, __m512d *hi) {
  constexpr int S = ErfcKernelFit::kSegments;
  for (int i = 0; i <= D; ++i) {
    lo[i] = _mm512_loadu_pd(coef + i * S);
    hi[i] = _mm512_loadu_pd(coef + i * S + 8);
  }
}

// The polynomial of each lane's segment at its y, in Horner's form with fused multiply-adds.
template <int D>
[[gnu::always_inline]] TRIBO_TARGET_AVX512 inline __m512d horner_avx512(const __m512d *lo, const __m512d *hi, __m512i seg,
                                                                      __m512d y) {
  __m512d poly = _mm512_permutex2var_pd(lo[D], seg, hi[D]);
  for (int i = D - 1; i >= 0; --i) poly = _mm512_fmadd_pd(poly, y, _mm512_permutex2var_pd(lo[i], seg, hi[i]));
  return poly;
}

}  // namespace tribo::short_range
