// The mesh field's gather, its inner sums: the rows along x of a point's stencil, each weighed
// by its y and z weights, summed node by node along x (MeshSolver::gather_of_order):
//   u[a] = sum over rows of w_y w_z phi[a],   v[a] = ... dw_y w_z phi[a],   t[a] = ... w_y dw_z phi[a]
// E then follows from u, v and t with the x weights alone. The 3 P sums are independent, so
// they run side by side in vectors, where each row's own sum along x was a chain of P additions.
#pragma once

#include <cstddef>

namespace tribo {

// A point's stencil on the grid `phi`, its nodes off a conducting face only (phi = 0 there).
struct GatherStencil {
  const double *phi = nullptr;
  int nz = 0, ny = 0;                        // the planes and the rows in them
  std::ptrdiff_t plane[8], row[8];  // from phi: plane c's offset, and row b's within a plane
  double wz[8], dwz[8], wy[8], dwy[8];
  int x[8];      // each x node's index in a row, -1 on a face
  bool run = false;   // x[a] = x[0] + a: no wrap, fold or face
};

struct RowSums {
  alignas(32) double u[8], v[8], t[8];  // (the first `order` of each)
};

// The vector code where the processor has AVX2 (the same bits: each lane adds its products in
// the rows' order, as the one-lane code does), or the one-lane code itself.
enum class WeighCode { Fastest, OneLaneAtATime };

// order 1 to 8; the sums set here
void weigh_rows(int order, const GatherStencil &s, RowSums &sums, WeighCode code = WeighCode::Fastest);

}  // namespace tribo
