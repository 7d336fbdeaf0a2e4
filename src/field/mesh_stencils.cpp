// The mesh's B-spline stencils: a point's nodes and weights along each axis (the images in the
// conducting faces folded in), the brick of nodes a rank's stencils touch, the spread of the
// charges onto it in integers, and the gather of the field and its gradient from the potential.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <omp.h>

#include "charging/charging_law.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "field/mesh_solver_impl.hpp"

namespace tribo {
namespace {

// x's coordinate along axis `ax` on its lattice of nodes (node m at m), the grid moved by `shift`
double axis_coordinate(const Axis &ax, double shift, double x) {
  return (ax.reversed ? ax.lo + shift - x : x - ax.lo - shift) / ax.h;
}

// fn(j, unknown, sign) for the `count` nodes from lattice index `start` on: one remainder,
// then the next nodes in turn
template <typename Fn>
void for_each_node(const Axis &ax, int start, int count, Fn &&fn) {
  const int period = ax.period();
  int m = ((start % period) + period) % period;
  for (int j = 0; j < count; ++j, m = m + 1 == period ? 0 : m + 1) {
    double sign;
    const int node = ax.map_in_period(m, sign);
    fn(j, node, sign);
  }
}

// The stencil of a point at x along axis `ax`, the grid moved by `shift`.
// (compiled also for AVX2: 0.7 of the instructions; the same bits)
template <int P>
TRIBO_VECTOR_CLONES_AVX2 void axis_stencil(const Axis &ax, double shift, double x, AxisStencil &s) {
  const int start = bspline_weights_of_order<P>(axis_coordinate(ax, shift, x), s.w, s.dw);
  const double du_dx = (ax.reversed ? -1.0 : 1.0) / ax.h;
  // (most stencils lie within one period, off the faces)
  if (const int first = ax.plain_run(start, P); first >= 0) {
    for (int j = 0; j < P; ++j) {
      s.node[j] = first + j;
      s.dw[j] *= du_dx;
    }
    return;
  }
  for_each_node(ax, start, P, [&](int j, int node, double sign) {
    s.node[j] = node;
    s.w[j] *= sign;
    s.dw[j] *= sign * du_dx;
  });
}

// The stencil's nodes are node[0], node[0] + 1, ...: no wrap, fold or face among them (each
// step to the next node adds at most one, so a rise of P - 1 in P - 1 steps is all ones).
template <int P>
bool contiguous(const AxisStencil &s) {
  return s.node[0] >= 0 && s.node[P - 1] - s.node[0] == P - 1;
}

}  // namespace

// this rank's brick: the unknowns of its charges' and targets' stencils (all of the grid alone)
void MeshSolver::find_brick(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets) {
  for (int k = 0; k < 3; ++k) {
    brick_lo_[k] = 0;
    brick_hi_[k] = axis_[k].n;
  }
  if (!comm_) return;
  int lo[3] = {axis_[0].n, axis_[1].n, axis_[2].n}, hi[3] = {0, 0, 0};
  AxisStencil s;
  auto cover = [&](std::size_t i) {
    for (int k = 0; k < 3; ++k) {
      stencil(k, p.x[i][k], s);
      for (int j = 0; j < par_.order; ++j)
        if (s.node[j] >= 0) {
          lo[k] = std::min(lo[k], s.node[j]);
          hi[k] = std::max(hi[k], s.node[j] + 1);
        }
    }
  };
  for (std::size_t i : mine) cover(i);
  for (std::size_t i : targets) cover(i);
  for (int k = 0; k < 3; ++k) {
    brick_lo_[k] = std::min(lo[k], hi[k]);
    brick_hi_[k] = hi[k];
  }
}

void MeshSolver::stencil(int k, double x, AxisStencil &s) const {
  with_order(par_.order, [&]<int P>() { axis_stencil<P>(axis_[k], shift_[k], x, s); });
}

// A point's stencil as mesh_rows takes it: the planes in [c0, c1) and the rows off a face, their
// offsets in the brick, and the x nodes from the brick's first.
template <int P>
MeshStencil MeshSolver::mesh_stencil(const AxisStencil &sx, const AxisStencil &sy, const AxisStencil &sz, int c0, int c1) const {
  MeshStencil m;
  const std::ptrdiff_t nx = brick_hi_[0] - brick_lo_[0], ny = brick_hi_[1] - brick_lo_[1];
  for (int c = 0; c < P; ++c)
    if (sz.node[c] >= c0 && sz.node[c] < c1 && sz.node[c] >= 0) {
      m.plane[m.nz] = (sz.node[c] - brick_lo_[2]) * ny * nx;
      m.wz[m.nz] = sz.w[c];
      m.dwz[m.nz++] = sz.dw[c];
    }
  for (int b = 0; b < P; ++b)
    if (sy.node[b] >= 0) {
      m.row[m.ny] = (sy.node[b] - brick_lo_[1]) * nx;
      m.wy[m.ny] = sy.w[b];
      m.dwy[m.ny++] = sy.dw[b];
    }
  for (int a = 0; a < 8; ++a) {
    m.x[a] = a < P && sx.node[a] >= 0 ? sx.node[a] - brick_lo_[0] : -1;
    m.wx[a] = a < P ? sx.w[a] : 0.0;
  }
  m.run = contiguous<P>(sx);
  return m;
}

// Spreading this rank's charges onto its brick, in integers. Threads own slabs
// of the brick's z planes, so no two write a node at once.
void MeshSolver::spread(const Particles &p, const std::vector<std::size_t> &mine) {
  const bool alone = comm_ == nullptr;
  std::int64_t *acc;
  if (alone) {
    acc = reinterpret_cast<std::int64_t *>(slab_);  // the brick is the slab: spread in place
  } else {
    brick_acc_.assign(brick_size(), 0);
    acc = brick_acc_.data();
  }
  if (alone) std::fill(acc, acc + static_cast<std::size_t>(c1_ - c0_) * plane_, std::int64_t{0});
  const int z0 = brick_lo_[2], z1 = brick_hi_[2];
  const double scale = scale_;
  const bool small = small_shares_;
  auto slab = [&](int c0, int c1) {
    with_order(par_.order, [&]<int P>() {
      AxisStencil sx, sy, sz;
      for (std::size_t i : mine) {
        const double q = p.charge[i];
        if (q == 0) continue;
        axis_stencil<P>(axis_[2], shift_[2], p.x[i].z, sz);
        bool touches = false;
        for (int c = 0; c < P; ++c) touches = touches || (sz.node[c] >= c0 && sz.node[c] < c1);
        if (!touches) continue;
        axis_stencil<P>(axis_[0], shift_[0], p.x[i].x, sx);
        axis_stencil<P>(axis_[1], shift_[1], p.x[i].y, sy);
        spread_rows(P, acc, mesh_stencil<P>(sx, sy, sz, c0, c1), q, scale, small);
      }
    });
  };
  const int nzb = z1 - z0;
  const int threads = worth_threads(static_cast<std::int64_t>(mine.size())) ? std::max(1, std::min(omp_get_max_threads(), nzb)) : 1;
  if (threads == 1) {
    slab(z0, z1);
  } else {
    // Slabs of about equal work, the stencils' rows in them: a bed fills the lowest planes of a
    // grid that reaches far above it. Each node's sum is of integers, so the cuts do not change it.
    std::vector<std::int64_t> &below = plane_count_;  // the stencils' planes below plane z0 + c
    below.assign(static_cast<std::size_t>(nzb) + 1, 0);
    for (std::size_t i : mine) {
      if (p.charge[i] == 0) continue;
      const int start = bspline_first_node(par_.order, axis_coordinate(axis_[2], shift_[2], p.x[i].z));
      for_each_node(axis_[2], start, par_.order, [&](int, int c, double) {
        if (c >= z0 && c < z1) ++below[static_cast<std::size_t>(c - z0) + 1];
      });
    }
    for (int c = 0; c < nzb; ++c) below[static_cast<std::size_t>(c) + 1] += below[static_cast<std::size_t>(c)];
    auto cut = [&](int t, int nt) {
      if (t == 0) return z0;
      if (t == nt) return z1;
      const std::int64_t target = below[static_cast<std::size_t>(nzb)] * t / nt;
      return z0 + static_cast<int>(std::lower_bound(below.begin(), below.end(), target) - below.begin());
    };
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      slab(cut(t, nt), cut(t + 1, nt));
    }
  }
  if (!alone) bricks_to_slabs();
}

// in place: the spread integers to charges (C), times `inv` = 1 / scale
void MeshSolver::integers_to_charges(double *plane, std::size_t n, const void *inv) {
  const double f = *static_cast<const double *>(inv);
  for (std::size_t k = 0; k < n; ++k) {
    std::int64_t v;
    std::memcpy(&v, plane + k, sizeof v);
    const double d = static_cast<double>(v) * f;
    std::memcpy(plane + k, &d, sizeof d);
  }
}

// E = -grad of the potential interpolated from the nodes with the same weights
void MeshSolver::gather(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
  with_order(par_.order, [&]<int P>() { gather_of_order<P>(p, targets, e); });
}

template <int P>
void MeshSolver::gather_of_order(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
  const double *phi = comm_ ? brick_phi_.data() : slab_;
  // (a stencil skips the nodes on a conducting face: near one, a point costs less)
  for_each_index_uneven(static_cast<std::int64_t>(targets.size()), 256, [&](std::int64_t ii) {
    const std::size_t i = targets[static_cast<std::size_t>(ii)];
    AxisStencil sx, sy, sz;
    axis_stencil<P>(axis_[0], shift_[0], p.x[i].x, sx);
    axis_stencil<P>(axis_[1], shift_[1], p.x[i].y, sy);
    axis_stencil<P>(axis_[2], shift_[2], p.x[i].z, sz);
    // the rows' potentials weighed along y and z, node by node along x (weigh_rows), then along x
    RowSums sums;
    weigh_rows(P, phi, mesh_stencil<P>(sx, sy, sz, brick_lo_[2], brick_hi_[2]), sums);
    double ex = 0, ey = 0, ez = 0;
    for (int a = 0; a < P; ++a) {
      ex -= sx.dw[a] * sums.u[a];
      ey -= sx.w[a] * sums.v[a];
      ez -= sx.w[a] * sums.t[a];
    }
    e[i] = Vec3{ex, ey, ez};
  });
}

// The smooth part's gradient at the targets (into far_grad_): the potential against the
// weights' second derivatives, less that of the point's own smeared charge, whose field
// vanishes at its centre but whose gradient there is k q 4 alpha^3 / (3 sqrt(pi)) times the
// identity (the grid's aliasing of it, which the field's self-force table takes out, is left).
void MeshSolver::far_gradient(const Particles &p, const std::vector<std::size_t> &targets) {
  far_grad_.assign(p.size(), Sym3{});
  with_order(par_.order, [&]<int P>() { gather_gradient_of_order<P>(p, targets); });
  const double own = kCoulomb * 4 * std::pow(par_.alpha, 3) / (3 * std::sqrt(std::numbers::pi));
  for (std::size_t i : targets) {
    const double q = p.charge[i] * own;
    far_grad_[i] -= Sym3{q, q, q, 0, 0, 0};
  }
}

// along axis k at x: the weights' second derivatives per metre^2, with the image signs folded in
template <int P>
void MeshSolver::second_derivatives(int k, double x, double *dd) const {
  const Axis &ax = axis_[k];
  const double u = axis_coordinate(ax, shift_[k], x);
  bspline_second_derivatives_of_order<P>(u, dd);
  const double scale = 1.0 / (ax.h * ax.h);
  for (int j = 0; j < P; ++j) dd[j] *= scale;
  const int start = bspline_first_node(P, u);
  if (ax.plain_run(start, P) >= 0) return;
  for_each_node(ax, start, P, [&](int j, int, double sign) { dd[j] *= sign; });
}

template <int P>
void MeshSolver::gather_gradient_of_order(const Particles &p, const std::vector<std::size_t> &targets) {
  const double *phi = comm_ ? brick_phi_.data() : slab_;
  const std::ptrdiff_t nx = brick_hi_[0] - brick_lo_[0], ny = brick_hi_[1] - brick_lo_[1];
  for_each_index_uneven(static_cast<std::int64_t>(targets.size()), 256, [&](std::int64_t ii) {
    const std::size_t i = targets[static_cast<std::size_t>(ii)];
    AxisStencil s[3];
    double dd[3][kMaxOrder];
    for (int k = 0; k < 3; ++k) {
      axis_stencil<P>(axis_[k], shift_[k], p.x[i][k], s[k]);
      second_derivatives<P>(k, p.x[i][k], dd[k]);
    }
    const AxisStencil &sx = s[0], &sy = s[1], &sz = s[2];
    // E = -grad phi: d E_a / d x_b = -sum phi d^2 W / dx_a dx_b, W the product of the three axes'
    // weights: each row's sums along x first (phi times W_x, W_x' and W_x''), then the y and z factors
    Sym3 g;
    for (int c = 0; c < P; ++c) {
      const int nz = sz.node[c];
      if (nz < 0 || nz < brick_lo_[2] || nz >= brick_hi_[2]) continue;
      for (int b = 0; b < P; ++b) {
        if (sy.node[b] < 0) continue;
        const double *row = phi + ((nz - brick_lo_[2]) * ny + (sy.node[b] - brick_lo_[1])) * nx;
        double w = 0, dw = 0, ddw = 0;
        for (int a = 0; a < P; ++a) {
          if (sx.node[a] < 0) continue;
          const double f = row[sx.node[a] - brick_lo_[0]];
          w += f * sx.w[a];
          dw += f * sx.dw[a];
          ddw += f * dd[0][a];
        }
        g.xx -= ddw * sy.w[b] * sz.w[c];
        g.yy -= w * dd[1][b] * sz.w[c];
        g.zz -= w * sy.w[b] * dd[2][c];
        g.xy -= dw * sy.dw[b] * sz.w[c];
        g.xz -= dw * sy.w[b] * sz.dw[c];
        g.yz -= w * sy.dw[b] * sz.dw[c];
      }
    }
    far_grad_[i] = g;
  });
}

}  // namespace tribo
