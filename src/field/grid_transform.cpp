#include "field/grid_transform.hpp"

#include <cstddef>
#include <cstdint>

#include <omp.h>

namespace tribo {

LineTransforms::LineTransforms(const int n[3], const fftw_r2r_kind kind[3]) {
  for (int k = 0; k < 3; ++k) n_[k] = n[k];
  const int nx = n[0], ny = n[1], nz = n[2];
  // planned on scratch arrays: FFTW_ESTIMATE leaves them alone and gives the same
  // plans on every run; FFTW_UNALIGNED lets a plan run on any plane or block
  const unsigned flags = FFTW_ESTIMATE | FFTW_UNALIGNED;
  double *plane = fftw_alloc_real(static_cast<std::size_t>(nx) * ny);
  double *block = fftw_alloc_real(static_cast<std::size_t>(nx) * nz);
  x_ = fftw_plan_many_r2r(1, &n_[0], ny, plane, nullptr, 1, nx, plane, nullptr, 1, nx, &kind[0], flags);
  y_ = fftw_plan_many_r2r(1, &n_[1], nx, plane, nullptr, nx, 1, plane, nullptr, nx, 1, &kind[1], flags);
  z_ = fftw_plan_many_r2r(1, &n_[2], nx, block, nullptr, nx, 1, block, nullptr, nx, 1, &kind[2], flags);
  fftw_free(plane);
  fftw_free(block);
}

LineTransforms::~LineTransforms() {
  fftw_destroy_plan(x_);
  fftw_destroy_plan(y_);
  fftw_destroy_plan(z_);
}

void LineTransforms::planes(double *planes, int count, void (*before)(double *, std::size_t, const void *),
                            const void *arg) const {
  const std::size_t size = static_cast<std::size_t>(n_[0]) * n_[1];
  auto one = [&](std::int64_t c) {
    double *plane = planes + static_cast<std::size_t>(c) * size;
    if (before) before(plane, size, arg);
    fftw_execute_r2r(x_, plane, plane);
    fftw_execute_r2r(y_, plane, plane);
  };
  if (omp_get_max_threads() == 1 || count < 2) {
    for (std::int64_t c = 0; c < count; ++c) one(c);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::int64_t c = 0; c < count; ++c) one(c);
}

void LineTransforms::row(double *block) const { fftw_execute_r2r(z_, block, block); }

}  // namespace tribo
