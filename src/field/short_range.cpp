#include "field/short_range.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "field/short_range_cells.hpp"

namespace tribo {

namespace {

using namespace short_range;

// The field at p from the cells of the stencil, one lane at a time: the reference for the vector
// code (short_range_avx2.cpp, short_range_avx512.cpp), and what runs without AVX2.
// Candidate m of a row goes into running sum (m - b) mod kLanes, and the sums
// are added in a fixed order.
[[gnu::always_inline]] inline Vec3 sum_cells_lanes(const Sources &src, const Vec3 &p, const double u[3]) {
  double ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {};
  Vec3 near{};
  for_each_candidate(
      src, p, u,
      [&](int l, std::int64_t m, double dx, double dy, double dz, int s, double y) {
        const double k = src.q[m] * ErfcKernelFit::horner(src.coef, src.degree, s, y);
        ax[l] = std::fma(k, dx, ax[l]);
        ay[l] = std::fma(k, dy, ay[l]);
        az[l] = std::fma(k, dz, az[l]);
      },
      [&](std::int64_t b, std::int64_t e) { near += close_sum(src, p, b, e); });
  return lane_total(ax, ay, az, near);
}

TRIBO_TARGET_AVX2 Vec3 sum_cells_fma(const Sources &src, const Vec3 &p, const double u[3]) {
  return sum_cells_lanes(src, p, u);
}
Vec3 sum_cells_plain(const Sources &src, const Vec3 &p, const double u[3]) { return sum_cells_lanes(src, p, u); }

// The vector code the processor runs, at most `path`'s; else the one-lane code, compiled where it
// can be for the processor's fused multiply-adds (std::fma is otherwise a call).
SumCells pick_sum(int degree, ShortRangeField::Sum path) {
  using Sum = ShortRangeField::Sum;
  const Isa limit = path == Sum::Fastest ? Isa::Avx512 : path == Sum::Avx2 ? Isa::Avx2Fma : Isa::Scalar;
  const Isa isa = isa_up_to(limit);
  SumCells vector = nullptr;
  if (isa == Isa::Avx512) vector = avx512_sum_cells(degree);
  if (!vector && isa >= Isa::Avx2Fma) vector = avx2_sum_cells(degree);
  if (vector) return vector;
  return best_isa() >= Isa::Avx2Fma ? &sum_cells_fma : &sum_cells_plain;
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
  // the lower fit padded with zero coefficients up to the other's degree: Horner's steps from a zero
  // give the same bits as the lower degree's
  gradient_degree_ = std::max(fit_.degree, slope_fit_.degree);
  const auto padded = [this](const ErfcKernelFit &f) {
    std::vector<double> c(static_cast<std::size_t>((gradient_degree_ + 1) * ErfcKernelFit::kSegments), 0.0);
    std::copy(f.coef.begin(), f.coef.end(), c.begin());
    return c;
  };
  gradient_coef_ = padded(fit_);
  gradient_slope_coef_ = padded(slope_fit_);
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
