#include "field/short_range.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"

namespace tribo {

namespace {

// The binned charges as one point's sum reads them.
struct Sources {
  const double *x, *y, *z, *q;  // by cell, then padded with kLanes far-away zero charges
  const std::int64_t *start;
  int nc[3];
  double table_lo, inv_step, rc2;
  const double *table;  // the kernel at table_lo + k / inv_step, k = 0 .. kTable
  int table_last;       // the last interval's index
  const int *reach_x;   // the stencil: per (dz, dy) offset, how many cells either side along x (-1: none)
};

constexpr int kLanes = 8;
// Cells of r_c / 3: the cells that can hold a charge within r_c of a point are
// about 8.5 r_c^3, against 15.6 r_c^3 for the 5 x 5 x 5 cells of r_c / 2.
constexpr int kPerCutoff = 3;
constexpr int kSpan = 2 * kPerCutoff + 1;

// The field at p (in cell c) from the cells of the stencil. Candidates go kLanes
// at a time into kLanes running sums, without branches (half of them lie past
// r_c, at random); the sums are added in a fixed order, so the bits do not depend
// on the vector width this is compiled for. The rare charges closer than the
// table's start (r_c / 8) are added apart, with the kernel itself.
__attribute__((target_clones("avx512f", "avx2", "default"))) Vec3 sum_cells(const Sources &src, const Vec3 &p,
                                                                            const int c[3],
                                                                            double (*kernel)(double, const void *),
                                                                            const void *kernel_arg) {
  double ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {};
  Vec3 near{};
  const double lo = src.table_lo, inv_step = src.inv_step, rc2 = src.rc2, last = src.table_last;
  const double px = p.x, py = p.y, pz = p.z;
  const double *table = src.table;
  for (int dz = -kPerCutoff; dz <= kPerCutoff; ++dz)
    for (int dy = -kPerCutoff; dy <= kPerCutoff; ++dy) {
      const int z = c[2] + dz, yy = c[1] + dy;
      const int reach = src.reach_x[(dz + kPerCutoff) * kSpan + dy + kPerCutoff];
      if (reach < 0 || z < 0 || z >= src.nc[2] || yy < 0 || yy >= src.nc[1]) continue;
      const int x0 = std::max(0, c[0] - reach), x1 = std::min(src.nc[0] - 1, c[0] + reach);
      if (x0 > x1) continue;
      const std::size_t row = (static_cast<std::size_t>(z) * src.nc[1] + yy) * src.nc[0];
      const std::int64_t b = src.start[row + x0], e = src.start[row + x1 + 1];
      double close[kLanes] = {};
      for (std::int64_t m = b; m < e; m += kLanes) {
        const double *xr = src.x + m, *yr = src.y + m, *zr = src.z + m, *qr = src.q + m;
        const double left = static_cast<double>(e - m);
        for (int l = 0; l < kLanes; ++l) {
          const double dx = px - xr[l], dy = py - yr[l], dz = pz - zr[l];
          const double r2 = dx * dx + dy * dy + dz * dz;
          // masks as factors of 0 or 1 and every load made (on a clamped index): GCC
          // vectorises this, with gathers from the table, only in that form
          const double valid = static_cast<double>(l) < left ? 1.0 : 0.0;
          const double below = r2 < lo ? 1.0 : 0.0;
          const double on_table = valid * (r2 < rc2 ? 1.0 : 0.0) * (1.0 - below);
          close[l] += valid * below * (r2 > 0 ? 1.0 : 0.0);
          const double t = std::min(std::max((r2 - lo) * inv_step, 0.0), last);
          const int s = static_cast<int>(t);
          const double f = t - s;
          const double k = (on_table * qr[l]) * ((1 - f) * table[s] + f * table[s + 1]);
          ax[l] += k * dx;
          ay[l] += k * dy;
          az[l] += k * dz;
        }
      }
      double any_close = 0;
      for (int l = 0; l < kLanes; ++l) any_close += close[l];
      for (std::int64_t m = b; any_close > 0 && m < e; ++m) {
        const Vec3 d{px - src.x[m], py - src.y[m], pz - src.z[m]};
        const double r2 = norm2(d);
        if (r2 >= lo || r2 == 0) continue;
        near += (src.q[m] * kernel(r2, kernel_arg)) * d;
      }
    }
  Vec3 sum{};
  for (int l = 0; l < kLanes; ++l) sum += Vec3{ax[l], ay[l], az[l]};
  return sum + near;
}

}  // namespace

ShortRangeField::ShortRangeField(double cutoff, double alpha, const PeriodicAxes &axes)
    : rc_(cutoff), rc2_(cutoff * cutoff), alpha_(alpha), axes_(axes) {
  const double w = rc_ / kPerCutoff * (1 + 1e-9);
  for (int k = 0; k < 3; ++k) inv_cell_[k] = 1.0 / w;
  // a charge in the cell dx, dy, dz away is at least (|d| - 1) w away along each axis
  auto gap = [w](int d) { return std::max(0, std::abs(d) - 1) * w; };
  static_assert(std::tuple_size_v<decltype(reach_x_)> == kSpan * kSpan);
  for (int dz = -kPerCutoff; dz <= kPerCutoff; ++dz)
    for (int dy = -kPerCutoff; dy <= kPerCutoff; ++dy) {
      const double left = rc2_ - gap(dy) * gap(dy) - gap(dz) * gap(dz);
      reach_x_[static_cast<std::size_t>((dz + kPerCutoff) * kSpan + dy + kPerCutoff)] =
          left < 0 ? -1 : std::min(kPerCutoff, 1 + static_cast<int>(std::sqrt(left) / w));
    }
  // K(r) tabulated in r^2 from r_c / 8 (a quarter of the closest approach of two
  // spheres at the default cut-off) to r_c, linear between samples: the relative
  // error, about (dr^2 / r^2)^2 / 2, stays under 1e-5 there
  table_lo_ = rc2_ / 64;
  table_step_ = (rc2_ - table_lo_) / (kTable - 1);
  table_inv_step_ = 1.0 / table_step_;
  table_.resize(kTable + 1);
  for (int k = 0; k <= kTable; ++k) table_[static_cast<std::size_t>(k)] = kernel(table_lo_ + k * table_step_);
}

// K(r) = [erfc(alpha r)/r + 2 alpha/sqrt(pi) exp(-alpha^2 r^2)] / r^2, so that q K(r) d is the erfc field at d
double ShortRangeField::kernel(double r2) const {
  const double r = std::sqrt(r2);
  return (std::erfc(alpha_ * r) / r + 2 * alpha_ / std::sqrt(std::numbers::pi) * std::exp(-alpha_ * alpha_ * r2)) / r2;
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

// The lattice cell of a point, which may lie outside the kept cells (an image
// point behind a conducting face, a point beyond the charges): its stencil is
// then centred where the point is, and scans only the kept cells within reach.
int ShortRangeField::stencil_centre(int k, double x) const {
  const std::int64_t m = static_cast<std::int64_t>(std::floor(x * inv_cell_[k])) - first_cell_[k];
  return static_cast<int>(std::clamp<std::int64_t>(m, -kPerCutoff - 1, nc_[k] + kPerCutoff));
}

// sum over binned charges j within r_c of y of q_j K(|y - x_j|) (y - x_j); r = 0 (the point's own charge) is skipped
Vec3 ShortRangeField::sum_around(const Vec3 &y) const {
  // a point farther than r_c outside the charges' box has no neighbours
  for (int k = 0; k < 3; ++k)
    if (y[k] < lo_[k] - rc_ || y[k] > hi_[k] + rc_) return {};
  const int c[3] = {stencil_centre(0, y.x), stencil_centre(1, y.y), stencil_centre(2, y.z)};
  const Sources src{sx_.data(),   sy_.data(),      sz_.data(), sq_.data(),    start_.data(), {nc_[0], nc_[1], nc_[2]},
                    table_lo_,    table_inv_step_, rc2_,       table_.data(), kTable - 1,    reach_x_.data()};
  const auto exact = [](double r2, const void *self) { return static_cast<const ShortRangeField *>(self)->kernel(r2); };
  return kCoulomb * sum_cells(src, y, c, exact, this);
}

void ShortRangeField::add(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e,
                          const std::vector<std::size_t> *targets) {
  bin(p);
  if (sq_.size() <= kLanes) return;
  const std::size_t count = targets ? targets->size() : p.size();
  for_each_index(static_cast<std::int64_t>(count), [&](std::int64_t ii) {
    const std::size_t i = targets ? (*targets)[static_cast<std::size_t>(ii)] : static_cast<std::size_t>(ii);
    Vec3 field = sum_around(p.x[i]);
    // images across any subset of the conducting planes within r_c: with R that
    // reflection and L its linear part, the image R(x_j) acts at x_i along x_i - R(x_j) = L(R(x_i) - x_j)
    int near[6];
    int nnear = 0;
    for (std::size_t k = 0; k < planes.size() && nnear < 6; ++k)
      if (dot(p.x[i] - planes[k].point, planes[k].normal) < rc_) near[nnear++] = static_cast<int>(k);
    for (int mask = 1; mask < (1 << nnear); ++mask) {
      Vec3 y = p.x[i];
      double sign = 1;
      Vec3 flip{1, 1, 1};
      for (int b = 0; b < nnear; ++b)
        if (mask & (1 << b)) {
          const auto &pl = planes[static_cast<std::size_t>(near[b])];
          y = y - 2 * dot(y - pl.point, pl.normal) * pl.normal;
          sign = -sign;
          for (int k = 0; k < 3; ++k)
            if (std::fabs(pl.normal[k]) > 0.5) flip[k] = -flip[k];
        }
      const Vec3 s = sum_around(y);
      field += sign * Vec3{flip.x * s.x, flip.y * s.y, flip.z * s.z};
    }
    e[i] += field;
  });
}

}  // namespace tribo
