// The mesh field's loops over a stencil's rows in AVX2 vectors (mesh_rows.hpp): each lane does the
// one-lane code's operations (mesh_rows.cpp) in its order, so the bits are the same.
#include <cstdint>

#include <immintrin.h>

#include "core/simd.hpp"
#include "field/bspline.hpp"
#include "field/mesh_rows.hpp"

namespace tribo {
namespace {

// The lanes of a stencil's x nodes: 0-3 and 4-7, the last masked to the row's P nodes (a row may
// end the grid), and where the x nodes wrap, fold or meet a face, their indices (faces masked).
struct Lanes {
  __m256i mask[2];
  __m128i index[2];
};
template <int P, bool Run>
TRIBO_TARGET_AVX2 inline Lanes lanes_of(const MeshStencil &s) {
  Lanes l;
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  l.mask[0] = _mm256_cmpgt_epi64(_mm256_set1_epi64x(P), lane);
  l.mask[1] = _mm256_cmpgt_epi64(_mm256_set1_epi64x(P - 4), lane);
  l.index[0] = l.index[1] = _mm_setzero_si128();
  if constexpr (!Run) {
    int x[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
    for (int a = 0; a < P; ++a) x[a] = s.x[a];
    for (int h = 0; h < 2; ++h) {
      l.index[h] = _mm_loadu_si128(reinterpret_cast<const __m128i *>(x + 4 * h));
      l.mask[h] = _mm256_cvtepi32_epi64(_mm_cmpgt_epi32(l.index[h], _mm_set1_epi32(-1)));
    }
  }
  return l;
}

// Multiplications and additions apart, as above (no fused ones).
template <int P, bool Run>
TRIBO_TARGET_AVX2 void weigh_avx2(const double *phi, const MeshStencil &s, RowSums &out) {
  static_assert(P >= 1 && P <= 8);
  const Lanes l = lanes_of<P, Run>(s);
  __m256d u0 = _mm256_setzero_pd(), u1 = u0, v0 = u0, v1 = u0, t0 = u0, t1 = u0;
  const double *first = Run ? phi + s.x[0] : phi;
  for (int c = 0; c < s.nz; ++c) {
    const __m256d wz = _mm256_set1_pd(s.wz[c]), dwz = _mm256_set1_pd(s.dwz[c]);
    const double *plane = first + s.plane[c];
    for (int b = 0; b < s.ny; ++b) {
      const double *row = plane + s.row[b];
      const __m256d wy = _mm256_set1_pd(s.wy[b]);
      const __m256d wu = _mm256_mul_pd(wy, wz), wv = _mm256_mul_pd(_mm256_set1_pd(s.dwy[b]), wz),
                    wt = _mm256_mul_pd(wy, dwz);
      const __m256d p0 = Run ? _mm256_maskload_pd(row, l.mask[0])
                             : _mm256_mask_i32gather_pd(_mm256_setzero_pd(), row, l.index[0], _mm256_castsi256_pd(l.mask[0]), 8);
      u0 = _mm256_add_pd(u0, _mm256_mul_pd(wu, p0));
      v0 = _mm256_add_pd(v0, _mm256_mul_pd(wv, p0));
      t0 = _mm256_add_pd(t0, _mm256_mul_pd(wt, p0));
      if constexpr (P > 4) {
        const __m256d p1 = Run ? _mm256_maskload_pd(row + 4, l.mask[1])
                               : _mm256_mask_i32gather_pd(_mm256_setzero_pd(), row, l.index[1], _mm256_castsi256_pd(l.mask[1]), 8);
        u1 = _mm256_add_pd(u1, _mm256_mul_pd(wu, p1));
        v1 = _mm256_add_pd(v1, _mm256_mul_pd(wv, p1));
        t1 = _mm256_add_pd(t1, _mm256_mul_pd(wt, p1));
      }
    }
  }
  _mm256_store_pd(out.u, u0);
  _mm256_store_pd(out.u + 4, u1);
  _mm256_store_pd(out.v, v0);
  _mm256_store_pd(out.v + 4, v1);
  _mm256_store_pd(out.t, t0);
  _mm256_store_pd(out.t + 4, t1);
}

// llrint as x + 1.5 2^52, whose low bits then hold the rounded x (to nearest, ties to even, as
// llrint in the default rounding), less those of 1.5 2^52: exact for |x| < 2^51. Added to the
// nodes four, two and one at a time, without masked stores (slow on some processors, and a load
// that follows one to the same node waits for it).
TRIBO_TARGET_AVX2 inline __m256i rounded(__m256d x) {
  const __m256d magic = _mm256_set1_pd(0x1.8p52);
  return _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(x, magic)), _mm256_castpd_si256(magic));
}
template <int N>  // the first N (1 to 4) of v added to at[0, N)
TRIBO_TARGET_AVX2 inline void add_to(std::int64_t *at, __m256i v) {
  if constexpr (N == 4) {
    __m256i *p = reinterpret_cast<__m256i *>(at);
    _mm256_storeu_si256(p, _mm256_add_epi64(_mm256_loadu_si256(p), v));
  } else {
    const __m128i lo = _mm256_castsi256_si128(v);
    if constexpr (N >= 2) {
      __m128i *p = reinterpret_cast<__m128i *>(at);
      _mm_storeu_si128(p, _mm_add_epi64(_mm_loadu_si128(p), lo));
    } else {
      at[0] += _mm_cvtsi128_si64(lo);
    }
    if constexpr (N == 3) at[2] += _mm_cvtsi128_si64(_mm256_extracti128_si256(v, 1));
  }
}
template <int P>
TRIBO_TARGET_AVX2 void spread_avx2(std::int64_t *grid, const MeshStencil &s, double q, double scale) {
  static_assert(P >= 1 && P <= 8);
  const __m256d wx0 = _mm256_loadu_pd(s.wx), wx1 = _mm256_loadu_pd(s.wx + 4);
  std::int64_t *first = grid + s.x[0];
  for (int c = 0; c < s.nz; ++c)
    for (int b = 0; b < s.ny; ++b) {
      std::int64_t *row = first + s.plane[c] + s.row[b];
      const __m256d qzy = _mm256_set1_pd(q * s.wz[c] * s.wy[b] * scale);
      add_to<(P < 4 ? P : 4)>(row, rounded(_mm256_mul_pd(qzy, wx0)));
      if constexpr (P > 4) add_to<P - 4>(row + 4, rounded(_mm256_mul_pd(qzy, wx1)));
    }
}

}  // namespace

TRIBO_TARGET_AVX2 void weigh_rows_avx2(int order, const double *phi, const MeshStencil &s, RowSums &sums) {
  with_order(order, [&]<int P>() {
    if (s.run) weigh_avx2<P, true>(phi, s, sums);
    else weigh_avx2<P, false>(phi, s, sums);
  });
}

TRIBO_TARGET_AVX2 void spread_rows_avx2(int order, std::int64_t *grid, const MeshStencil &s, double q, double scale) {
  with_order(order, [&]<int P>() { spread_avx2<P>(grid, s, q, scale); });
}

}  // namespace tribo
