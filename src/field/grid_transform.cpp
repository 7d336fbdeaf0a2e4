#include "field/grid_transform.hpp"

#include <cstddef>
#include <cstdint>

#include <omp.h>

namespace tribo {

GridTransform::GridTransform(const int n[3], const fftw_r2r_kind kind[3], double *data) : data_(data) {
  for (int k = 0; k < 3; ++k) n_[k] = n[k];
  const int nx = n[0], ny = n[1];
  // FFTW_ESTIMATE: the same plans on every run; FFTW_UNALIGNED: the planes and rows start anywhere
  const unsigned flags = FFTW_ESTIMATE | FFTW_UNALIGNED;
  x_ = fftw_plan_many_r2r(1, &n_[0], ny, data, nullptr, 1, nx, data, nullptr, 1, nx, &kind[0], flags);
  y_ = fftw_plan_many_r2r(1, &n_[1], nx, data, nullptr, nx, 1, data, nullptr, nx, 1, &kind[1], flags);
  z_ = fftw_plan_many_r2r(1, &n_[2], nx, data, nullptr, nx * ny, 1, data, nullptr, nx * ny, 1, &kind[2], flags);
}

GridTransform::~GridTransform() {
  fftw_destroy_plan(x_);
  fftw_destroy_plan(y_);
  fftw_destroy_plan(z_);
}

void GridTransform::execute() {
  const std::size_t nx = static_cast<std::size_t>(n_[0]), ny = static_cast<std::size_t>(n_[1]);
  const std::int64_t planes = n_[2], rows = n_[1];
  // enough work for threads whatever the count of planes
  auto each = [](std::int64_t count, auto &&fn) {
    if (omp_get_max_threads() == 1 || count < 2) {
      for (std::int64_t i = 0; i < count; ++i) fn(i);
      return;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < count; ++i) fn(i);
  };
  each(planes, [&](std::int64_t c) {
    double *plane = data_ + static_cast<std::size_t>(c) * nx * ny;
    fftw_execute_r2r(x_, plane, plane);
    fftw_execute_r2r(y_, plane, plane);
  });
  each(rows, [&](std::int64_t b) {
    double *row = data_ + static_cast<std::size_t>(b) * nx;
    fftw_execute_r2r(z_, row, row);
  });
}

}  // namespace tribo
