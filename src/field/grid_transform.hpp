// A 3D real-to-real transform (FFTW, one kind per axis) done as three passes of
// 1D transforms, each pass split between threads by whole planes or rows. Every
// line goes through the same 1D plan whichever thread takes it, so the result is
// the same bits on any thread count (a threaded 3D plan does not promise that).
#pragma once
#include <fftw3.h>

namespace tribo {

class GridTransform {
 public:
  // n[k] points along axis k; data index (c * n[1] + b) * n[0] + a
  GridTransform(const int n[3], const fftw_r2r_kind kind[3], double *data);
  ~GridTransform();
  GridTransform(const GridTransform &) = delete;
  GridTransform &operator=(const GridTransform &) = delete;

  void execute();

 private:
  int n_[3];
  double *data_;
  fftw_plan x_ = nullptr, y_ = nullptr, z_ = nullptr;  // x lines of a plane, y lines of a plane, z lines of a row
};

}  // namespace tribo
