// The 1D FFTW transforms of the mesh, one plan per axis and direction: x lines
// and y lines of a whole plane, z lines of a row block (the nz x nx values of one
// row b, c-major, contiguous). A rank applies them to the planes it owns, and,
// after the transpose, to the row blocks it owns; one process to all of them.
// Every line goes through the same plan whichever rank or thread takes it, so the
// result is the same bits on any rank and thread count (a threaded or MPI 3D plan
// does not promise that).
#pragma once
#include <cstddef>

#include <fftw3.h>

namespace tribo {

class LineTransforms {
 public:
  // n[k] points along axis k; a plane is index b * n[0] + a, a row block c * n[0] + a
  LineTransforms(const int n[3], const fftw_r2r_kind kind[3]);
  ~LineTransforms();
  LineTransforms(const LineTransforms &) = delete;
  LineTransforms &operator=(const LineTransforms &) = delete;

  // x then y lines of `count` consecutive planes starting at `planes`, split
  // between threads; `before(plane)` runs on each plane first, in the same thread
  void planes(double *planes, int count, void (*before)(double *, std::size_t, const void *) = nullptr,
              const void *arg = nullptr) const;
  // the z lines of one row block
  void row(double *block) const;

 private:
  int n_[3];
  fftw_plan x_ = nullptr, y_ = nullptr, z_ = nullptr;
};

}  // namespace tribo
