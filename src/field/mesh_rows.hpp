// The mesh field's inner loops over a point's stencil: its rows of nodes along x, each weighed by
// the point's y and z weights (MeshSolver::spread and gather_of_order).
// - The gather's sums, node by node along x:
//     u[a] = sum over rows of w_y w_z phi[a],   v[a] = ... dw_y w_z phi[a],   t[a] = ... w_y dw_z phi[a]
//   E then follows from u, v and t with the x weights alone. The 3 P sums are independent, so they
//   run side by side in vectors, where each row's own sum along x was a chain of P additions.
// - The spread's additions: node a of each row gets llrint(q w_z w_y scale w_x[a]), in integers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/simd.hpp"

namespace tribo {

// A point's stencil, its nodes off a conducting face only (phi = 0 there).
struct MeshStencil {
  int nz = 0, ny = 0;                // the planes and the rows in them
  std::ptrdiff_t plane[8], row[8];   // from the grid's start: plane c's offset, and row b's within a plane
  double wz[8], dwz[8], wy[8], dwy[8];
  double wx[8];                      // (the spread's; the gather's x weights come after)
  int x[8];                          // each x node's index in a row, -1 on a face
  bool run = false;                  // x[a] = x[0] + a: no wrap, fold or face
};

struct RowSums {
  alignas(32) double u[8], v[8], t[8];  // (the first `order` of each)
};

// The vector code where the processor has AVX2 (the same bits: each lane does the one-lane code's
// operations in its order), or the one-lane code itself.
enum class RowCode { Fastest, OneLaneAtATime };

// order 1 to 8; the sums set here
void weigh_rows(int order, const double *phi, const MeshStencil &s, RowSums &sums, RowCode code = RowCode::Fastest);

// Adds llrint((((q w_z) w_y) scale) w_x) to each node. The vector code converts by adding 1.5 2^52,
// exact where |q| scale < 2^51 (`small`); else the one-lane code runs.
void spread_rows(int order, std::int64_t *grid, const MeshStencil &s, double q, double scale, bool small,
                 RowCode code = RowCode::Fastest);

// The vector code (mesh_rows_avx2.cpp), which the two above call where best_isa() runs it; the
// spread's for a run of x nodes (s.run) and small shares only.
TRIBO_TARGET_AVX2 void weigh_rows_avx2(int order, const double *phi, const MeshStencil &s, RowSums &sums);
TRIBO_TARGET_AVX2 void spread_rows_avx2(int order, std::int64_t *grid, const MeshStencil &s, double q, double scale);

}  // namespace tribo
