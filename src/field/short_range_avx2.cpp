// The short-range sum in AVX2 vectors (short_range_cells.hpp), where the processor runs them and
// AVX-512 is not taken.
#include <cstdint>

#include <immintrin.h>

#include "field/short_range_cells.hpp"

namespace tribo::short_range {
namespace {

// The same sum with AVX2 (no AVX-512): kLanes candidates as two vectors of four, the lanes and
// running sums as the one-lane code has them; the segment and y taken from t's bits by integer
// shifts (a fifth less time than from its exponent and mantissa in floating point), and each lane's
// coefficients read from its segment's row and transposed (a third less time than gathering them,
// or picking them with permutes, at N = 20000). The results are again sum_cells_lanes' bits.
template <int D>
TRIBO_TARGET_AVX2 Vec3 sum_cells_avx2(const Sources &src, const Vec3 &p, const double u[3]) {
  static_assert(kLanes == 8);
  __m256d ax[2], ay[2], az[2];
  for (int h = 0; h < 2; ++h) ax[h] = ay[h] = az[h] = _mm256_setzero_pd();
  Vec3 near{};
  const __m256d px = _mm256_set1_pd(p.x), py = _mm256_set1_pd(p.y), pz = _mm256_set1_pd(p.z);
  const __m256d inv_rc2 = _mm256_set1_pd(src.inv_rc2), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d lowest = _mm256_set1_pd(ErfcKernelFit::kLowest), two = _mm256_set1_pd(2.0), three = _mm256_set1_pd(3.0);
  // t = m 2^o with m in [1, 2), o = E - 1023 from its exponent's bits E: the segment is 4 o + 16 plus
  // the top two bits of m's fraction where o >= -2 (E >= 1021), else 2 o + 12 plus the top one, that is
  // the bits from the 51st (50th) up less 2034 (4076); y = 2 w - 1 for the fraction's bits below those, w,
  // as m' - 1 with m' = 1.w in [1, 2): y = 2 m' - 3 (all exact, as in ErfcKernelFit::segment)
  const __m256i mantissa = _mm256_set1_epi64x(0x000fffffffffffffLL), one_bits = _mm256_set1_epi64x(0x3ff0000000000000LL),
                below_fine = _mm256_set1_epi64x((1021LL << 52) - 1), one_int = _mm256_set1_epi64x(1),
                coarse_shift = _mm256_set1_epi64x(51), coarse_base = _mm256_set1_epi64x(2034),
                fine_extra = _mm256_set1_epi64x(4076 - 2034), fifteen = _mm256_set1_epi64x(15);
  const __m256d lane[2] = {_mm256_set_pd(3, 2, 1, 0), _mm256_set_pd(7, 6, 5, 4)};
  Row rows[kSpan * kSpan];
  const int n = stencil_rows(src, u, rows);
  for (int r = 0; r < n; ++r) {
    const std::int64_t b = rows[r].b, e = rows[r].e;
    int close = 0;
    for (std::int64_t m = b; m < e; m += kLanes) {
      const __m256d left = _mm256_set1_pd(static_cast<double>(e - m));
      for (int h = 0; h < 2; ++h) {
        const std::int64_t at = m + 4 * h;
        const __m256d dx = _mm256_sub_pd(px, _mm256_loadu_pd(src.x + at));
        const __m256d dy = _mm256_sub_pd(py, _mm256_loadu_pd(src.y + at));
        const __m256d dz = _mm256_sub_pd(pz, _mm256_loadu_pd(src.z + at));
        const __m256d r2 = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)));
        const __m256d t = _mm256_mul_pd(r2, inv_rc2);
        // (half the candidates lie past r_c: they stop here)
        const __m256d within = _mm256_and_pd(_mm256_cmp_pd(lane[h], left, _CMP_LT_OQ), _mm256_cmp_pd(t, one, _CMP_LT_OQ));
        if (_mm256_movemask_pd(within) == 0) continue;
        const __m256d above = _mm256_cmp_pd(t, lowest, _CMP_GE_OQ);
        const __m256d in = _mm256_and_pd(within, above);
        close |= _mm256_movemask_pd(_mm256_andnot_pd(above, _mm256_and_pd(within, _mm256_cmp_pd(r2, zero, _CMP_GT_OQ))));
        const __m256i bits = _mm256_castpd_si256(t);
        const __m256i fine = _mm256_cmpgt_epi64(bits, below_fine);  // (all ones where fine)
        const __m256i low = _mm256_sllv_epi64(bits, _mm256_sub_epi64(one_int, fine));  // by 2 where fine, else 1
        const __m256d mant = _mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(low, mantissa), one_bits));
        const __m256d y = _mm256_fmsub_pd(two, mant, three);
        const __m256i top = _mm256_srlv_epi64(bits, _mm256_add_epi64(coarse_shift, fine));  // by 50 where fine, else 51
        // (lanes not summed read segment 0 to 15 as well)
        const __m256i seg = _mm256_and_si256(
            _mm256_sub_epi64(top, _mm256_add_epi64(coarse_base, _mm256_and_si256(fine, fine_extra))), fifteen);
        // each lane's segment's coefficients, four at a time, turned into one vector per coefficient
        alignas(32) std::int64_t lane_seg[4];
        _mm256_store_si256(reinterpret_cast<__m256i *>(lane_seg), seg);
        const double *c0 = src.coef_by_segment + lane_seg[0] * kBySegment, *c1 = src.coef_by_segment + lane_seg[1] * kBySegment,
                     *c2 = src.coef_by_segment + lane_seg[2] * kBySegment, *c3 = src.coef_by_segment + lane_seg[3] * kBySegment;
        __m256d coefficient[(D + 4) / 4 * 4];
        for (int q = 0; q < (D + 4) / 4; ++q) {
          const __m256d l0 = _mm256_loadu_pd(c0 + 4 * q), l1 = _mm256_loadu_pd(c1 + 4 * q), l2 = _mm256_loadu_pd(c2 + 4 * q),
                        l3 = _mm256_loadu_pd(c3 + 4 * q);
          const __m256d t0 = _mm256_unpacklo_pd(l0, l1), t1 = _mm256_unpackhi_pd(l0, l1), t2 = _mm256_unpacklo_pd(l2, l3),
                        t3 = _mm256_unpackhi_pd(l2, l3);
          coefficient[4 * q] = _mm256_permute2f128_pd(t0, t2, 0x20);
          coefficient[4 * q + 1] = _mm256_permute2f128_pd(t1, t3, 0x20);
          coefficient[4 * q + 2] = _mm256_permute2f128_pd(t0, t2, 0x31);
          coefficient[4 * q + 3] = _mm256_permute2f128_pd(t1, t3, 0x31);
        }
        __m256d poly = coefficient[D];
        for (int i = D - 1; i >= 0; --i) poly = _mm256_fmadd_pd(poly, y, coefficient[i]);
        // k = 0 in the lanes not summed: a running sum is never -0 (it starts at +0, and a sum that
        // comes to zero rounds to +0), so adding 0 d leaves it as it is
        const __m256d k = _mm256_and_pd(_mm256_mul_pd(_mm256_loadu_pd(src.q + at), poly), in);
        ax[h] = _mm256_fmadd_pd(k, dx, ax[h]);
        ay[h] = _mm256_fmadd_pd(k, dy, ay[h]);
        az[h] = _mm256_fmadd_pd(k, dz, az[h]);
      }
    }
    if (close) near += close_sum(src, p, b, e);
  }
  alignas(32) double sx[kLanes], sy[kLanes], sz[kLanes];
  for (int h = 0; h < 2; ++h) {
    _mm256_store_pd(sx + 4 * h, ax[h]);
    _mm256_store_pd(sy + 4 * h, ay[h]);
    _mm256_store_pd(sz + 4 * h, az[h]);
  }
  return lane_total(sx, sy, sz, near);
}

}  // namespace

SumCells avx2_sum_cells(int degree) {
  return of_degree(degree, []<int D>() -> SumCells { return &sum_cells_avx2<D>; });
}

}  // namespace tribo::short_range
