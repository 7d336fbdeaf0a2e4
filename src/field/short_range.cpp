#include "field/short_range.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <immintrin.h>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"

namespace tribo {

namespace {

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

// The field at p from the cells of the stencil, one lane at a time: the
// reference for the vector code below, and what runs without AVX-512.
// Candidate m of a row goes into running sum (m - b) mod kLanes, and the sums
// are added in a fixed order.
[[gnu::always_inline]] inline Vec3 sum_cells_lanes(const Sources &src, const Vec3 &p, const double u[3]) {
  double ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {};
  Vec3 near{};
  const double *coef = src.coef;
  const int degree = src.degree;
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
      const double k = src.q[m] * ErfcKernelFit::horner(coef, degree, s, y);
      ax[l] = std::fma(k, dx, ax[l]);
      ay[l] = std::fma(k, dy, ay[l]);
      az[l] = std::fma(k, dz, az[l]);
    }
    if (close) near += close_sum(src, p, b, e);
  }
  return lane_total(ax, ay, az, near);
}

__attribute__((target("avx2,fma"))) Vec3 sum_cells_fma(const Sources &src, const Vec3 &p, const double u[3]) {
  return sum_cells_lanes(src, p, u);
}
Vec3 sum_cells_plain(const Sources &src, const Vec3 &p, const double u[3]) { return sum_cells_lanes(src, p, u); }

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
__attribute__((target("avx512f"))) Vec3 sum_cells_avx512(const Sources &src, const Vec3 &p, const double u[3]) {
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

// The same sum with AVX2 (no AVX-512): kLanes candidates as two vectors of four, the lanes and
// running sums as the one-lane code has them; the segment and y taken from t's bits by integer
// shifts (a fifth less time than from its exponent and mantissa in floating point), and each lane's
// coefficients read from its segment's row and transposed (a third less time than gathering them,
// or picking them with permutes, at N = 20000). The results are again sum_cells_lanes' bits.
template <int D>
__attribute__((target("avx2,fma"))) Vec3 sum_cells_avx2(const Sources &src, const Vec3 &p, const double u[3]) {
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

using SumCells = Vec3 (*)(const Sources &, const Vec3 &, const double *);

template <template <int> class Kernel>
SumCells of_degree(int degree) {
  switch (degree) {
    case 5: return &Kernel<5>::sum;
    case 6: return &Kernel<6>::sum;
    case 7: return &Kernel<7>::sum;
    case 8: return &Kernel<8>::sum;
    case 9: return &Kernel<9>::sum;
    case 10: return &Kernel<10>::sum;
    case 11: return &Kernel<11>::sum;
    case 12: return &Kernel<12>::sum;
    default: return nullptr;
  }
}
template <int D>
struct Avx512 {
  static Vec3 sum(const Sources &src, const Vec3 &p, const double u[3]) { return sum_cells_avx512<D>(src, p, u); }
};
template <int D>
struct Avx2 {
  static Vec3 sum(const Sources &src, const Vec3 &p, const double u[3]) { return sum_cells_avx2<D>(src, p, u); }
};

SumCells pick_sum(int degree, ShortRangeField::Sum path) {
  using Sum = ShortRangeField::Sum;
  const bool avx2 = __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2");
  SumCells vector = nullptr;
  if (path == Sum::Fastest && __builtin_cpu_supports("avx512f")) vector = of_degree<Avx512>(degree);
  if (!vector && path != Sum::OneLaneAtATime && avx2) vector = of_degree<Avx2>(degree);
  if (vector) return vector;
  return avx2 ? &sum_cells_fma : &sum_cells_plain;
}

}  // namespace

ShortRangeField::ShortRangeField(double cutoff, double alpha, const PeriodicAxes &axes)
    : rc_(cutoff), rc2_(cutoff * cutoff), alpha_(alpha), axes_(axes) {
  const double w = rc_ / kPerCutoff * (1 + 1e-9);
  for (int k = 0; k < 3; ++k) inv_cell_[k] = 1.0 / w;
  // K as polynomials in r^2 from r_c / 8 (a quarter of the closest approach of two
  // spheres at the default cut-off) to r_c, to a relative error under 1e-6
  fit_ = ErfcKernelFit::fit([this](double t) { return kernel(t * rc2_); }, 1e-6);
  slope_fit_ = ErfcKernelFit::fit([this](double t) { return kernel_slope(t * rc2_); }, 1e-6);
  coef_by_segment_.assign(static_cast<std::size_t>(ErfcKernelFit::kSegments * kBySegment), 0.0);
  for (int sg = 0; sg < ErfcKernelFit::kSegments; ++sg)
    for (int i = 0; i <= fit_.degree; ++i)
      coef_by_segment_[static_cast<std::size_t>(sg * kBySegment + i)] = fit_.coef[static_cast<std::size_t>(i * ErfcKernelFit::kSegments + sg)];
}

// K(r) = [erfc(alpha r)/r + 2 alpha/sqrt(pi) exp(-alpha^2 r^2)] / r^2, so that q K(r) d is the erfc field at d
double ShortRangeField::kernel(double r2) const {
  const double r = std::sqrt(r2);
  return (std::erfc(alpha_ * r) / r + 2 * alpha_ / std::sqrt(std::numbers::pi) * std::exp(-alpha_ * alpha_ * r2)) / r2;
}

// dK/d(r^2) = (dK/dr) / 2r, with K = A / r^2, A = erfc(alpha r)/r + 2 alpha/sqrt(pi) exp(-alpha^2 r^2)
double ShortRangeField::kernel_slope(double r2) const {
  const double r = std::sqrt(r2), g = 2 * alpha_ / std::sqrt(std::numbers::pi) * std::exp(-alpha_ * alpha_ * r2);
  const double a = std::erfc(alpha_ * r) / r + g;
  const double da = -std::erfc(alpha_ * r) / r2 - g / r - 2 * alpha_ * alpha_ * r * g;
  return (da / r2 - 2 * a / (r2 * r)) / (2 * r);
}

void ShortRangeField::bin(const Particles &p) {
  // the charged particles and, across periodic faces, their copies within r_c
  auto &xs = scratch_x_;
  auto &qs = scratch_q_;
  xs.clear();
  qs.clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.charge[i] == 0) continue;
    for (int sy = -1; sy <= 1; ++sy)
      for (int sx = -1; sx <= 1; ++sx) {
        const int s[3] = {sx, sy, 0};
        Vec3 x = p.x[i];
        bool keep = true;
        for (int k = 0; k < 2; ++k) {
          if (s[k] == 0) continue;
          if (!axes_.periodic[k]) { keep = false; break; }
          x[k] += s[k] * axes_.length[k];
          if (x[k] < axes_.lo[k] - rc_ || x[k] > axes_.lo[k] + axes_.length[k] + rc_) { keep = false; break; }
        }
        if (!keep) continue;
        xs.push_back(x);
        qs.push_back(p.charge[i]);
      }
  }
  Vec3 &hi = hi_;
  hi = Vec3{-1e300, -1e300, -1e300};
  lo_ = Vec3{1e300, 1e300, 1e300};
  for (const auto &x : xs)
    for (int k = 0; k < 3; ++k) {
      lo_[k] = std::min(lo_[k], x[k]);
      hi[k] = std::max(hi[k], x[k]);
    }
  if (xs.empty()) lo_ = hi = Vec3{};
  // Cells on one lattice for every rank (cell m spans [m w, (m + 1) w) along each
  // axis), so that a point's sources are visited in the same order whichever
  // other charges a rank holds; only the cells the charges span are kept.
  for (int k = 0; k < 3; ++k) {
    first_cell_[k] = static_cast<std::int64_t>(std::floor(lo_[k] * inv_cell_[k]));
    const std::int64_t last = static_cast<std::int64_t>(std::floor(hi[k] * inv_cell_[k]));
    nc_[k] = static_cast<int>(std::clamp<std::int64_t>(last - first_cell_[k] + 1, 1, 1 << 20));
  }
  const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
  // counting sort by cell: the binned order depends only on the positions
  auto &cell = scratch_cell_;
  cell.resize(xs.size());
  start_.assign(ncell + 1, 0);
  for (std::size_t m = 0; m < xs.size(); ++m) {
    cell[m] = (cell_coord(2, xs[m].z) * nc_[1] + cell_coord(1, xs[m].y)) * nc_[0] + cell_coord(0, xs[m].x);
    ++start_[static_cast<std::size_t>(cell[m]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  auto &fill = scratch_fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  // padded past the end with far-away zero charges, so that the sums can read whole runs of lanes
  const std::size_t padded = xs.size() + kLanes;
  sx_.assign(padded, 1e100);
  sy_.assign(padded, 1e100);
  sz_.assign(padded, 1e100);
  sq_.assign(padded, 0.0);
  for (std::size_t m = 0; m < xs.size(); ++m) {
    const auto slot = static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[m])]++);
    sx_[slot] = xs[m].x;
    sy_[slot] = xs[m].y;
    sz_[slot] = xs[m].z;
    sq_[slot] = qs[m];
  }
}

int ShortRangeField::cell_coord(int k, double x) const {
  const std::int64_t m = static_cast<std::int64_t>(std::floor(x * inv_cell_[k])) - first_cell_[k];
  return static_cast<int>(std::clamp<std::int64_t>(m, 0, nc_[k] - 1));
}

// sum over binned charges j within r_c of y of q_j K(|y - x_j|) (y - x_j); r = 0 (the point's own charge) is skipped
Vec3 ShortRangeField::sum_around(const Vec3 &y) const {
  // a point farther than r_c outside the charges' box has no neighbours
  for (int k = 0; k < 3; ++k)
    if (y[k] < lo_[k] - rc_ || y[k] > hi_[k] + rc_) return {};
  // where the point is in cells from the first kept one (exactly: the first is a whole number), which may
  // lie outside the kept cells (an image point behind a conducting face, a point beyond the charges)
  double u[3];
  for (int k = 0; k < 3; ++k) u[k] = y[k] * inv_cell_[k] - static_cast<double>(first_cell_[k]);
  const auto exact = [](double r2, const void *self) { return static_cast<const ShortRangeField *>(self)->kernel(r2); };
  const Sources src{sx_.data(), sy_.data(), sz_.data(), sq_.data(), start_.data(), {nc_[0], nc_[1], nc_[2]},
                    1 / rc2_,   fit_.coef.data(), coef_by_segment_.data(), fit_.degree, exact, this};
  return kCoulomb * pick_sum(fit_.degree, sum_)(src, y, u);
}

void ShortRangeField::add(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e,
                          const std::vector<std::size_t> *targets) {
  bin(p);
  if (sq_.size() <= kLanes) return;
  const std::size_t count = targets ? targets->size() : p.size();
  // a point near a conducting plane sums its images' sources too: on a bed stored
  // layer by layer, the first particles cost twice the last
  for_each_index_uneven(static_cast<std::int64_t>(count), 256, [&](std::int64_t ii) {
    const std::size_t i = targets ? (*targets)[static_cast<std::size_t>(ii)] : static_cast<std::size_t>(ii);
    Vec3 field = sum_around(p.x[i]);
    // images across any subset of the conducting planes within r_c: with R that
    // reflection and L its linear part, the image R(x_j) acts at x_i along x_i - R(x_j) = L(R(x_i) - x_j)
    for_each_near_reflection(p.x[i], planes, [&](const Vec3 &y, double sign, const Vec3 &flip) {
      const Vec3 s = sum_around(y);
      field += sign * Vec3{flip.x * s.x, flip.y * s.y, flip.z * s.z};
    });
    e[i] += field;
  });
}

}  // namespace tribo
