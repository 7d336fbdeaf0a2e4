// The short-range field's gradient in AVX-512 vectors (short_range_cells.hpp), where the processor
// runs them: gradient_cells_lanes (short_range_gradient.cpp) kLanes candidates to a vector, the
// segment and y, and K and dK/d(r^2) picked from registers by it (short_range_avx512.hpp). Each operation is the one-lane code's, so the bits are the same.
#include <immintrin.h>

#include "field/short_range_avx512.hpp"
#include "field/short_range_cells.hpp"

namespace tribo::short_range {
namespace {

#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (see short_range_avx512.hpp)
#endif
template <int D>
TRIBO_TARGET_AVX512 Sym3 gradient_cells_avx512(const Sources &src, const Vec3 &p, const double u[3]) {
  static_assert(kLanes == 8);
  __m512d klo[D + 1], khi[D + 1], slo[D + 1], shi[D + 1];
  load_coefficients<D>(src.coef, klo, khi);
  load_coefficients<D>(src.slope_coef, slo, shi);
  __m512d g[6];
  for (auto &v : g) v = _mm512_setzero_pd();
  Sym3 near{};
  const __m512d px = _mm512_set1_pd(p.x), py = _mm512_set1_pd(p.y), pz = _mm512_set1_pd(p.z);
  const __m512d inv_rc2 = _mm512_set1_pd(src.inv_rc2), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lowest = _mm512_set1_pd(ErfcKernelFit::kLowest), two = _mm512_set1_pd(2.0);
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
      if (!in) continue;
      __m512d y;
      const __m512i seg = segment_avx512(t, y);
      const __m512d kv = horner_avx512<D>(klo, khi, seg, y), ks = horner_avx512<D>(slo, shi, seg, y);
      const __m512d q = _mm512_loadu_pd(src.q + m);
      const __m512d a = _mm512_mul_pd(q, kv), c = _mm512_mul_pd(_mm512_mul_pd(two, q), ks);
      const __m512d cx = _mm512_mul_pd(c, dx), cy = _mm512_mul_pd(c, dy);
      g[0] = _mm512_mask_add_pd(g[0], in, g[0], _mm512_add_pd(a, _mm512_mul_pd(cx, dx)));
      g[1] = _mm512_mask_add_pd(g[1], in, g[1], _mm512_add_pd(a, _mm512_mul_pd(cy, dy)));
      g[2] = _mm512_mask_add_pd(g[2], in, g[2], _mm512_add_pd(a, _mm512_mul_pd(_mm512_mul_pd(c, dz), dz)));
      g[3] = _mm512_mask_add_pd(g[3], in, g[3], _mm512_mul_pd(cx, dy));
      g[4] = _mm512_mask_add_pd(g[4], in, g[4], _mm512_mul_pd(cx, dz));
      g[5] = _mm512_mask_add_pd(g[5], in, g[5], _mm512_mul_pd(cy, dz));
    }
    if (close) near += close_gradient(src, p, b, e);
  }
  alignas(64) double lanes[6][kLanes];
  for (int k = 0; k < 6; ++k) _mm512_store_pd(lanes[k], g[k]);
  return gradient_lane_total(lanes, near);
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace

GradientCells avx512_gradient_cells(int degree) {
  switch (degree) {
    case 5: return &gradient_cells_avx512<5>;
    case 6: return &gradient_cells_avx512<6>;
    case 7: return &gradient_cells_avx512<7>;
    case 8: return &gradient_cells_avx512<8>;
    case 9: return &gradient_cells_avx512<9>;
    case 10: return &gradient_cells_avx512<10>;
    case 11: return &gradient_cells_avx512<11>;
    case 12: return &gradient_cells_avx512<12>;
    default: return nullptr;
  }
}

}  // namespace tribo::short_range
