// The short-range part of the mesh field: erfc(alpha r)/r summed exactly over
// the charges within the cut-off r_c, with their images in the conducting faces
// near the point. The charges are binned in cells of r_c / 3, with copies
// across periodic faces, so every neighbour search scans rows of contiguous
// memory (each row the cells within r_c of the point) and needs no minimum image.
// The cells lie on one lattice for every rank and the charges come in id order,
// so a point's sum does not depend on which faraway charges a rank holds.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "field/erfc_kernel.hpp"
#include "field/field_solver.hpp"
#include "particles/particles.hpp"

namespace tribo {

struct PeriodicAxes {
  bool periodic[3] = {false, false, false};
  double lo[3] = {0, 0, 0}, length[3] = {0, 0, 0};
};

class ShortRangeField {
 public:
  ShortRangeField() = default;
  ShortRangeField(double cutoff, double alpha, const PeriodicAxes &axes);

  // e[i] += the erfc field at particle i from the other charges and the images
  // in the given axis-aligned conducting planes, for i in `targets` (every one
  // when null). A point's sum does not depend on which points are asked for.
  void add(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e,
           const std::vector<std::size_t> *targets = nullptr);

  // g[i] += the gradient of that field (d E_a / d x_b), for the same targets; after add(),
  // whose binning of `p` it reuses (short_range_gradient.cpp).
  void add_gradient(const std::vector<Vec3> &x, const std::vector<ConductingPlane> &planes, std::vector<Sym3> &g,
                    const std::vector<std::size_t> &targets) const;

  // Which code sums the candidates (the same bits from each; for tests): the fastest the processor
  // runs (AVX-512, else AVX2), AVX2 even where AVX-512 runs, or one lane at a time.
  enum class Sum { Fastest, Avx2, OneLaneAtATime };
  void use_sum(Sum path) { sum_ = path; }
  const ErfcKernelFit &kernel_fit() const { return fit_; }

 private:
  void bin(const Particles &p);
  int cell_coord(int k, double x) const;
  Vec3 sum_around(const Vec3 &y) const;
  Sym3 gradient_around(const Vec3 &y) const;
  // fn(y, sign, flip) for each reflection y of x across a subset of the conducting planes
  // within r_c of it (the images' sources seen from x are the charges seen from y), with the
  // image charges' sign and the axes the reflection turns over (flip_k = -1)
  template <typename Fn>
  void for_each_near_reflection(const Vec3 &x, const std::vector<ConductingPlane> &planes, Fn &&fn) const {
    int near[6];
    int nnear = 0;
    for (std::size_t k = 0; k < planes.size() && nnear < 6; ++k)
      if (dot(x - planes[k].point, planes[k].normal) < rc_) near[nnear++] = static_cast<int>(k);
    for (int mask = 1; mask < (1 << nnear); ++mask) {
      Vec3 y = x;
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
      fn(y, sign, flip);
    }
  }
  double kernel(double r2) const;
  double kernel_slope(double r2) const;  // dK / d(r^2)

  double rc_ = 0, rc2_ = 0, alpha_ = 0;
  PeriodicAxes axes_;
  // binned charges (with periodic copies), sorted by cell
  Vec3 lo_, hi_;
  int nc_[3] = {1, 1, 1};
  double inv_cell_[3] = {1, 1, 1};        // 1 / cell width, the same on every rank
  std::int64_t first_cell_[3] = {0, 0, 0};  // lattice index of the first cell kept
  std::vector<std::int64_t> start_;
  std::vector<double> sx_, sy_, sz_, sq_;  // positions and charges, one array each
  ErfcKernelFit fit_;     // the kernel in r^2, as polynomials
  ErfcKernelFit slope_fit_;  // its slope dK / d(r^2), for the gradient
  std::vector<double> coef_by_segment_;  // fit_.coef segment after segment, for the AVX2 sum
  // the gradient's polynomials, K and dK/d(r^2) both of the higher of the two fits' degrees
  int gradient_degree_ = 0;
  std::vector<double> gradient_coef_, gradient_slope_coef_;
  Sum sum_ = Sum::Fastest;
  // reused between calls
  std::vector<Vec3> scratch_x_;
  std::vector<double> scratch_q_;
  std::vector<int> scratch_cell_;
  std::vector<std::int64_t> scratch_fill_;
};

}  // namespace tribo
