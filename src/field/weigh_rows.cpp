#include "field/weigh_rows.hpp"

#include <immintrin.h>

namespace tribo {
namespace {

template <int P>
void weigh_lanes(const GatherStencil &s, RowSums &out) {
  for (int a = 0; a < 8; ++a) out.u[a] = out.v[a] = out.t[a] = 0;
  for (int c = 0; c < s.nz; ++c)
    for (int b = 0; b < s.ny; ++b) {
      const double *row = s.phi + s.plane[c] + s.row[b];
      const double wu = s.wy[b] * s.wz[c], wv = s.dwy[b] * s.wz[c], wt = s.wy[b] * s.dwz[c];
      for (int a = 0; a < P; ++a) {
        const double phi = s.x[a] >= 0 ? row[s.x[a]] : 0.0;
        out.u[a] += wu * phi;
        out.v[a] += wv * phi;
        out.t[a] += wt * phi;
      }
    }
}

// Nodes 0-3 in one vector, 4-7 in the other, the loads masked to the row's P potentials (a row
// may end the grid); where the x nodes wrap, fold or meet a face, gathered (0 on the face).
// Multiplications and additions apart, as above (no fused ones).
template <int P, bool Run>
__attribute__((target("avx2"))) void weigh_avx2(const GatherStencil &s, RowSums &out) {
  static_assert(P >= 1 && P <= 8);
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  __m256i lo_mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(P), lane);
  __m256i hi_mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(P - 4), lane);
  __m128i lo_index = _mm_setzero_si128(), hi_index = lo_index;
  if constexpr (!Run) {
    int x[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
    for (int a = 0; a < P; ++a) x[a] = s.x[a];
    lo_index = _mm_loadu_si128(reinterpret_cast<const __m128i *>(x));
    hi_index = _mm_loadu_si128(reinterpret_cast<const __m128i *>(x + 4));
    lo_mask = _mm256_cvtepi32_epi64(_mm_cmpgt_epi32(lo_index, _mm_set1_epi32(-1)));
    hi_mask = _mm256_cvtepi32_epi64(_mm_cmpgt_epi32(hi_index, _mm_set1_epi32(-1)));
  }
  __m256d u0 = _mm256_setzero_pd(), u1 = u0, v0 = u0, v1 = u0, t0 = u0, t1 = u0;
  const double *first = Run ? s.phi + s.x[0] : s.phi;
  for (int c = 0; c < s.nz; ++c) {
    const __m256d wz = _mm256_set1_pd(s.wz[c]), dwz = _mm256_set1_pd(s.dwz[c]);
    const double *plane = first + s.plane[c];
    for (int b = 0; b < s.ny; ++b) {
      const double *row = plane + s.row[b];
      const __m256d wy = _mm256_set1_pd(s.wy[b]);
      const __m256d wu = _mm256_mul_pd(wy, wz), wv = _mm256_mul_pd(_mm256_set1_pd(s.dwy[b]), wz),
                    wt = _mm256_mul_pd(wy, dwz);
      const __m256d p0 = Run ? _mm256_maskload_pd(row, lo_mask)
                             : _mm256_mask_i32gather_pd(_mm256_setzero_pd(), row, lo_index, _mm256_castsi256_pd(lo_mask), 8);
      u0 = _mm256_add_pd(u0, _mm256_mul_pd(wu, p0));
      v0 = _mm256_add_pd(v0, _mm256_mul_pd(wv, p0));
      t0 = _mm256_add_pd(t0, _mm256_mul_pd(wt, p0));
      if constexpr (P > 4) {
        const __m256d p1 = Run ? _mm256_maskload_pd(row + 4, hi_mask)
                               : _mm256_mask_i32gather_pd(_mm256_setzero_pd(), row, hi_index, _mm256_castsi256_pd(hi_mask), 8);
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

template <int P>
void weigh_of_order(const GatherStencil &s, RowSums &out, bool vector) {
  if (!vector) weigh_lanes<P>(s, out);
  else if (s.run) weigh_avx2<P, true>(s, out);
  else weigh_avx2<P, false>(s, out);
}

}  // namespace

void weigh_rows(int order, const GatherStencil &s, RowSums &sums, WeighCode code) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  const bool vector = avx2 && code == WeighCode::Fastest;
  switch (order) {
    case 1: return weigh_of_order<1>(s, sums, vector);
    case 2: return weigh_of_order<2>(s, sums, vector);
    case 3: return weigh_of_order<3>(s, sums, vector);
    case 4: return weigh_of_order<4>(s, sums, vector);
    case 5: return weigh_of_order<5>(s, sums, vector);
    case 6: return weigh_of_order<6>(s, sums, vector);
    case 7: return weigh_of_order<7>(s, sums, vector);
    default: return weigh_of_order<8>(s, sums, vector);
  }
}

}  // namespace tribo
