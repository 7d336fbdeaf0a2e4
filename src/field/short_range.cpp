#include "field/short_range.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"

namespace tribo {

ShortRangeField::ShortRangeField(double cutoff, double alpha, const PeriodicAxes &axes)
    : rc_(cutoff), rc2_(cutoff * cutoff), alpha_(alpha), axes_(axes) {
  // cells a little over r_c / 2: the 5 x 5 x 5 cells around a point's hold all within r_c
  for (int k = 0; k < 3; ++k) inv_cell_[k] = 1.0 / (0.5 * rc_ * (1 + 1e-9));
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
  x_.resize(xs.size());
  q_.resize(xs.size());
  for (std::size_t m = 0; m < xs.size(); ++m) {
    const auto slot = static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[m])]++);
    x_[slot] = xs[m];
    q_[slot] = qs[m];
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
  const int cx = cell_coord(0, y.x), cy = cell_coord(1, y.y), cz = cell_coord(2, y.z);
  const int x0 = std::max(0, cx - 2), x1 = std::min(nc_[0] - 1, cx + 2);
  const double lo = table_lo_, inv_step = table_inv_step_;
  const double *table = table_.data();
  double fx = 0, fy = 0, fz = 0;
  for (int z = std::max(0, cz - 2); z <= std::min(nc_[2] - 1, cz + 2); ++z)
    for (int yy = std::max(0, cy - 2); yy <= std::min(nc_[1] - 1, cy + 2); ++yy) {
      const std::size_t row = (static_cast<std::size_t>(z) * nc_[1] + yy) * nc_[0];
      const auto b = start_[row + x0], e = start_[row + x1 + 1];
      for (auto m = b; m < e; ++m) {
        const std::size_t j = static_cast<std::size_t>(m);
        const double dx = y.x - x_[j].x, dy = y.y - x_[j].y, dz = y.z - x_[j].z;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rc2_ || r2 == 0) continue;
        double k;
        if (r2 >= lo) {
          const double t = (r2 - lo) * inv_step;
          const int s = static_cast<int>(t);
          const double f = t - s;
          k = q_[j] * ((1 - f) * table[s] + f * table[s + 1]);
        } else {
          k = q_[j] * kernel(r2);
        }
        fx += k * dx;
        fy += k * dy;
        fz += k * dz;
      }
    }
  return kCoulomb * Vec3{fx, fy, fz};
}

void ShortRangeField::add(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e,
                          const std::vector<std::size_t> *targets) {
  bin(p);
  if (x_.empty()) return;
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
