// The gradient of the short-range (erfc) field, for the field at contact points
// (charging/contact_field.hpp): d E_a / d y_b = sum q [K(r^2) delta_ab + 2 K'(r^2) d_a d_b],
// d = y - x_j, over the binned charges within r_c, one lane at a time. It runs
// at each whole refresh of a charged run, beside the vector sum of the field.
#include <algorithm>
#include <cmath>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "field/short_range.hpp"

namespace tribo {

// (inlined into each of the two builds below)
__attribute__((always_inline)) inline Sym3 ShortRangeField::gradient_sum(const Vec3 &y) const {
  Sym3 g;
  for (int k = 0; k < 3; ++k)
    if (y[k] < lo_[k] - rc_ || y[k] > hi_[k] + rc_) return g;
  int c[3];
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<int>(std::floor(y[k] * inv_cell_[k] - static_cast<double>(first_cell_[k])));
  // the cells within r_c of y: r_c is 3 cells (a little less), so 3 on each side of y's cell
  const int reach = 3;
  for (int z = std::max(0, c[2] - reach); z <= std::min(nc_[2] - 1, c[2] + reach); ++z)
    for (int yy = std::max(0, c[1] - reach); yy <= std::min(nc_[1] - 1, c[1] + reach); ++yy) {
      const std::size_t row = (static_cast<std::size_t>(z) * nc_[1] + yy) * nc_[0];
      const int x0 = std::max(0, c[0] - reach), x1 = std::min(nc_[0] - 1, c[0] + reach);
      if (x0 > x1) continue;
      for (std::int64_t m = start_[row + x0]; m < start_[row + x1 + 1]; ++m) {
        const Vec3 d{y.x - sx_[m], y.y - sy_[m], y.z - sz_[m]};
        const double r2 = norm2(d), t = r2 / rc2_;
        if (r2 == 0 || t >= 1) continue;
        double kv, ks;
        if (t < ErfcKernelFit::kLowest) {
          kv = kernel(r2);
          ks = kernel_slope(r2);
        } else {
          double u;
          const int s = ErfcKernelFit::segment(t, u);
          kv = fit_.value(s, u);
          ks = slope_fit_.value(s, u);
        }
        const double a = sq_[m] * kv, b = 2 * sq_[m] * ks;
        g += Sym3{a + b * d.x * d.x, a + b * d.y * d.y, a + b * d.z * d.z, b * d.x * d.y, b * d.x * d.z, b * d.y * d.z};
      }
    }
  return g;
}

TRIBO_TARGET_AVX2 Sym3 ShortRangeField::gradient_fma(const Vec3 &y) const { return gradient_sum(y); }
Sym3 ShortRangeField::gradient_plain(const Vec3 &y) const { return gradient_sum(y); }

Sym3 ShortRangeField::gradient_around(const Vec3 &y) const {
  static const bool fma = best_isa() >= Isa::Avx2Fma;
  return fma ? gradient_fma(y) : gradient_plain(y);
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
