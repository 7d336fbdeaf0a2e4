#include "field/mesh_rows.hpp"

#include <cmath>

#include "core/simd.hpp"
#include "field/bspline.hpp"

namespace tribo {
namespace {

// The one-lane code: the reference the vector code in mesh_rows_avx2.cpp matches bit for bit, and
// what runs without AVX2.
template <int P>
void weigh_lanes(const double *phi, const MeshStencil &s, RowSums &out) {
  for (int a = 0; a < 8; ++a) out.u[a] = out.v[a] = out.t[a] = 0;
  for (int c = 0; c < s.nz; ++c)
    for (int b = 0; b < s.ny; ++b) {
      const double *row = phi + s.plane[c] + s.row[b];
      const double wu = s.wy[b] * s.wz[c], wv = s.dwy[b] * s.wz[c], wt = s.wy[b] * s.dwz[c];
      for (int a = 0; a < P; ++a) {
        const double f = s.x[a] >= 0 ? row[s.x[a]] : 0.0;
        out.u[a] += wu * f;
        out.v[a] += wv * f;
        out.t[a] += wt * f;
      }
    }
}

template <int P>
void spread_lanes(std::int64_t *grid, const MeshStencil &s, double q, double scale) {
  for (int c = 0; c < s.nz; ++c)
    for (int b = 0; b < s.ny; ++b) {
      std::int64_t *row = grid + s.plane[c] + s.row[b];
      const double qzy = q * s.wz[c] * s.wy[b] * scale;
      for (int a = 0; a < P; ++a)
        if (s.x[a] >= 0) row[s.x[a]] += std::llrint(qzy * s.wx[a]);
    }
}

}  // namespace

void weigh_rows(int order, const double *phi, const MeshStencil &s, RowSums &sums, RowCode code) {
  if (code == RowCode::Fastest && best_isa() >= Isa::Avx2Fma) return weigh_rows_avx2(order, phi, s, sums);
  with_order(order, [&]<int P>() { weigh_lanes<P>(phi, s, sums); });
}

void spread_rows(int order, std::int64_t *grid, const MeshStencil &s, double q, double scale, bool small, RowCode code) {
  if (code == RowCode::Fastest && small && s.run && best_isa() >= Isa::Avx2Fma)
    return spread_rows_avx2(order, grid, s, q, scale);
  with_order(order, [&]<int P>() { spread_lanes<P>(grid, s, q, scale); });
}

}  // namespace tribo
