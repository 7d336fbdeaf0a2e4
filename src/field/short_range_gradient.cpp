// The gradient of the short-range (erfc) field, for the field at contact points
// (charging/contact_field.hpp): d E_a / d y_b = sum q [K(r^2) delta_ab + 2 K'(r^2) d_a d_b],
// d = y - x_j, over the binned charges within r_c of the same stencil as the field's sum. It runs
// at each whole refresh of a charged run. The one-lane code here is the reference for the
// AVX-512 code (short_range_gradient_avx512.cpp): the same operations, so the same bits.
#include <algorithm>
#include <cmath>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "field/short_range.hpp"
#include "field/short_range_cells.hpp"

namespace tribo {

namespace {

using namespace short_range;

// Candidate m of a row goes into running sums (m - b) mod kLanes, added in a fixed order.
[[gnu::always_inline]] inline Sym3 gradient_cells_lanes(const Sources &src, const Vec3 &p, const double u[3]) {
  double g[6][kLanes] = {};
  Sym3 near{};
  for_each_candidate(
      src, p, u,
      [&](int l, std::int64_t m, double dx, double dy, double dz, int s, double y) {
        const double a = src.q[m] * ErfcKernelFit::horner(src.coef, src.degree, s, y);
        const double c = 2 * src.q[m] * ErfcKernelFit::horner(src.slope_coef, src.degree, s, y);
        const double cx = c * dx, cy = c * dy;
        g[0][l] += a + cx * dx;
        g[1][l] += a + cy * dy;
        g[2][l] += a + c * dz * dz;
        g[3][l] += cx * dy;
        g[4][l] += cx * dz;
        g[5][l] += cy * dz;
      },
      [&](std::int64_t b, std::int64_t e) { near += close_gradient(src, p, b, e); });
  return gradient_lane_total(g, near);
}

TRIBO_TARGET_AVX2 Sym3 gradient_cells_fma(const Sources &src, const Vec3 &p, const double u[3]) {
  return gradient_cells_lanes(src, p, u);
}
Sym3 gradient_cells_plain(const Sources &src, const Vec3 &p, const double u[3]) { return gradient_cells_lanes(src, p, u); }

// The vector code where the processor runs it, else the one-lane code (compiled for the
// processor's fused multiply-adds where it has them: std::fma is otherwise a call).
GradientCells pick_gradient(int degree, ShortRangeField::Sum path) {
  if (path == ShortRangeField::Sum::Fastest && best_isa() >= Isa::Avx512)
    if (const GradientCells vector = avx512_gradient_cells(degree)) return vector;
  return best_isa() >= Isa::Avx2Fma ? &gradient_cells_fma : &gradient_cells_plain;
}

}  // namespace

Sym3 ShortRangeField::gradient_around(const Vec3 &y) const {
  for (int k = 0; k < 3; ++k)
    if (y[k] < lo_[k] - rc_ || y[k] > hi_[k] + rc_) return {};
  double u[3];
  for (int k = 0; k < 3; ++k) u[k] = y[k] * inv_cell_[k] - static_cast<double>(first_cell_[k]);
  const auto exact = [](double r2, const void *self) { return static_cast<const ShortRangeField *>(self)->kernel(r2); };
  const auto slope = [](double r2, const void *self) {
    return static_cast<const ShortRangeField *>(self)->kernel_slope(r2);
  };
  Sources src{sx_.data(), sy_.data(), sz_.data(), sq_.data(), start_.data(), {nc_[0], nc_[1], nc_[2]},
              1 / rc2_,   gradient_coef_.data(), nullptr, gradient_degree_, exact, this};
  src.slope_coef = gradient_slope_coef_.data();
  src.kernel_slope = slope;
  return pick_gradient(gradient_degree_, sum_)(src, y, u);
}

void ShortRangeField::add_gradient(const std::vector<Vec3> &x, const std::vector<ConductingPlane> &planes,
                                   std::vector<Sym3> &g, const std::vector<std::size_t> &targets) const {
  if (sq_.size() <= 8) return;  // (bin() pads with 8 zero charges: no charge at all)
  for_each_index_uneven(static_cast<std::int64_t>(targets.size()), 256, [&](std::int64_t ii) {
    const std::size_t i = targets[static_cast<std::size_t>(ii)];
    Sym3 grad = gradient_around(x[i]);
    // the images across the conducting planes within r_c (as in add()): with L the reflection's
    // linear part, an image's gradient at x is L G(R x) L, each entry times flip_a flip_b
    for_each_near_reflection(x[i], planes, [&](const Vec3 &y, double sign, const Vec3 &flip) {
      const Sym3 s = gradient_around(y);
      grad += Sym3{sign * s.xx, sign * s.yy, sign * s.zz, sign * flip.x * flip.y * s.xy, sign * flip.x * flip.z * s.xz,
                   sign * flip.y * flip.z * s.yz};
    });
    g[i] += Sym3{kCoulomb * grad.xx, kCoulomb * grad.yy, kCoulomb * grad.zz, kCoulomb * grad.xy, kCoulomb * grad.xz,
                 kCoulomb * grad.yz};
  });
}

}  // namespace tribo
