// The mesh's spectral solve: the Green's function of the screened charge on this rank's row
// blocks, the z lines' transforms and the product, and the self-force table that the
// B-splines' aliasing makes necessary.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <fftw3.h>
#include <omp.h>

#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "field/mesh_solver_impl.hpp"
#include "parallel/comm.hpp"

namespace tribo {

MeshSolver::MeshSolver(const Axis axes[3], MeshParameters par, const PeriodicAxes &periodic, const Comm *comm,
                       bool self_table)
    : par_(par), short_(par.cutoff, par.alpha, periodic), comm_(comm && comm->parallel() ? comm : nullptr) {
  for (int k = 0; k < 3; ++k) axis_[k] = axes[k];
  const int nx = axis_[0].n, ny = axis_[1].n, nz = axis_[2].n;
  // rank r owns planes c in [c_first_[r], c_first_[r + 1]) and, transposed, rows b in [b_first_[r], ...)
  const int ranks = comm_ ? comm_->size() : 1;
  rank_ = comm_ ? comm_->rank() : 0;
  for (int r = 0; r <= ranks; ++r) {
    c_first_.push_back(static_cast<int>(static_cast<std::int64_t>(nz) * r / ranks));
    b_first_.push_back(static_cast<int>(static_cast<std::int64_t>(ny) * r / ranks));
  }
  c0_ = c_first_[static_cast<std::size_t>(rank_)];
  c1_ = c_first_[static_cast<std::size_t>(rank_) + 1];
  b0_ = b_first_[static_cast<std::size_t>(rank_)];
  b1_ = b_first_[static_cast<std::size_t>(rank_) + 1];
  plane_ = static_cast<std::size_t>(nx) * ny;
  block_ = static_cast<std::size_t>(nx) * nz;
  // the slab's memory holds the integer charges while they are spread, then the doubles
  slab_ = static_cast<double *>(fftw_malloc(std::max<std::size_t>(1, static_cast<std::size_t>(c1_ - c0_) * plane_) * 8));
  if (comm_) rows_.resize(static_cast<std::size_t>(b1_ - b0_) * block_);
  // Green's function of the Gaussian-screened charge, divided by the B-spline
  // assignment's spectrum twice (spread and gather) and by the node volume (Q to rho),
  // for this rank's rows, each row block c-major
  const double norm = axis_[0].norm() * axis_[1].norm() * axis_[2].norm();
  const double h3 = axis_[0].h * axis_[1].h * axis_[2].h;
  const double screen = 1.0 / (4 * par_.alpha * par_.alpha);
  std::vector<double> k2[3], d[3];
  for (int ax = 0; ax < 3; ++ax)
    for (int m = 0; m < axis_[ax].n; ++m) {
      const double kk = axis_[ax].wavenumber(m);
      k2[ax].push_back(kk * kk);
      d[ax].push_back(bspline_spectrum(par_.order, kk * axis_[ax].h));
    }
  green_.resize(static_cast<std::size_t>(b1_ - b0_) * block_);
  const std::vector<double> sampled = par_.free_space ? kernel_transform() : std::vector<double>{};
  for (int b = b0_; b < b1_; ++b)
    for (int c = 0; c < nz; ++c)
      for (int a = 0; a < nx; ++a) {
        const double kk = k2[0][a] + k2[1][b] + k2[2][c];
        const double dd = d[0][a] * d[1][b] * d[2][c];
        double &g = green_[static_cast<std::size_t>(b - b0_) * block_ + static_cast<std::size_t>(c) * nx + a];
        if (par_.free_space)  // the lattice sum of the kernel itself, zero mode included
          g = sampled[kernel_index(a, b, c)] / (dd * dd * norm);
        else
          g = kk > 0 ? std::exp(-kk * screen) / (kVacuumPermittivity * kk * dd * dd * norm * h3) : 0.0;  // no zero mode
      }
  const int n[3] = {nx, ny, nz};
  const fftw_r2r_kind fw[3] = {axis_[0].forward(), axis_[1].forward(), axis_[2].forward()};
  const fftw_r2r_kind bw[3] = {axis_[0].inverse(), axis_[1].inverse(), axis_[2].inverse()};
  forward_ = std::make_unique<LineTransforms>(n, fw);
  inverse_ = std::make_unique<LineTransforms>(n, bw);
  if (self_table) tabulate_self_force();
}

MeshSolver::~MeshSolver() {
  forward_.reset();
  inverse_.reset();
  fftw_free(slab_);
}

// Free space: the screened kernel erf(alpha r) / (4 pi eps0 r), sampled on the lattice and
// transformed. It is even along every axis, so its transform is a cosine one (REDFT00) over
// the half lattice: along a free axis of n nodes, offsets 0 .. n/2 and frequencies 0 .. n/2;
// along an axis of n unknowns between a conducting face and its virtual twin (DST-I, the
// face's images held as odd ones), offsets 0 .. n + 1 and frequencies 1 .. n of its modes.
int MeshSolver::kernel_extent(int k) const { return axis_[k].kind == AxisKind::Free ? axis_[k].n / 2 + 1 : axis_[k].n + 2; }

std::size_t MeshSolver::kernel_index(int a, int b, int c) const {
  const int idx[3] = {a, b, c};
  int f[3];
  for (int k = 0; k < 3; ++k) f[k] = axis_[k].kind == AxisKind::Free ? axis_[k].frequency(idx[k]) : idx[k] + 1;
  return (static_cast<std::size_t>(f[2]) * kernel_extent(1) + f[1]) * kernel_extent(0) + f[0];
}

std::vector<double> MeshSolver::kernel_transform() const {
  const int ex = kernel_extent(0), ey = kernel_extent(1), ez = kernel_extent(2);
  std::vector<double> g(static_cast<std::size_t>(ex) * ey * ez);
  // planned for any alignment (FFTW picks its codelets by it): every rank gets the same bits
  fftw_plan plan = fftw_plan_r2r_3d(ez, ey, ex, g.data(), g.data(), FFTW_REDFT00, FFTW_REDFT00, FFTW_REDFT00,
                                    FFTW_ESTIMATE | FFTW_UNALIGNED);
  const double alpha = par_.alpha, k0 = 1 / (4 * std::numbers::pi * kVacuumPermittivity);
  for_each_index(ez, [&](std::int64_t c) {
    for (int b = 0; b < ey; ++b)
      for (int a = 0; a < ex; ++a) {
        const double dx = a * axis_[0].h, dy = b * axis_[1].h, dz = static_cast<double>(c) * axis_[2].h;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        g[(static_cast<std::size_t>(c) * ey + b) * ex + a] =
            k0 * (r > 0 ? std::erf(alpha * r) / r : 2 * alpha / std::sqrt(std::numbers::pi));
      }
  });
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  return g;
}

// Along z: each row block forward, times the Green's function, back. Alone, a
// row block is copied out of the planes; under MPI the planes are transposed
// to this rank's rows and back.
void MeshSolver::solve_rows() {
  const int nx = axis_[0].n, ny = axis_[1].n, nz = axis_[2].n;
  auto solve = [&](double *block, int b) {
    forward_->row(block);
    const double *g = green_.data() + static_cast<std::size_t>(b - b0_) * block_;
    for (std::size_t k = 0; k < block_; ++k) block[k] *= g[k];
    inverse_->row(block);
  };
  if (!comm_) {
    const int threads = worth_threads(static_cast<std::int64_t>(plane_) * nz / 64) ? std::min(omp_get_max_threads(), ny) : 1;
#pragma omp parallel num_threads(threads)
    {
      std::vector<double> block(block_);
#pragma omp for schedule(static)
      for (int b = 0; b < ny; ++b) {
        for (int c = 0; c < nz; ++c)
          std::memcpy(block.data() + static_cast<std::size_t>(c) * nx, slab_ + static_cast<std::size_t>(c) * plane_ + static_cast<std::size_t>(b) * nx, nx * 8);
        solve(block.data(), b);
        for (int c = 0; c < nz; ++c)
          std::memcpy(slab_ + static_cast<std::size_t>(c) * plane_ + static_cast<std::size_t>(b) * nx, block.data() + static_cast<std::size_t>(c) * nx, nx * 8);
      }
    }
    return;
  }
  transpose(true);
  for_each_index(b1_ - b0_, [&](std::int64_t bb) {
    solve(rows_.data() + static_cast<std::size_t>(bb) * block_, b0_ + static_cast<int>(bb));
  });
  transpose(false);
}

// A charge gathering from the grid what it spread feels a spurious force of
// its own, periodic in its position within a mesh cell (the aliasing of the
// B-splines; Ballenegger, Cerda and Holm 2011). Tabulated along each axis for
// a unit charge on a small periodic lattice of the same spacing, where the
// images cancel by symmetry, and subtracted.
void MeshSolver::tabulate_self_force() {
  // the same kind of solver as this one: periodic, or free (twice the 16 nodes the charge reaches)
  Axis cube[3];
  for (int k = 0; k < 3; ++k) {
    cube[k].kind = par_.free_space ? AxisKind::Free : AxisKind::Periodic;
    cube[k].n = par_.free_space ? 32 : 16;
    cube[k].support = 16;
    cube[k].h = axis_[k].h;
    cube[k].lo = 0;
    cube[k].length = cube[k].n * axis_[k].h;
  }
  PeriodicAxes none;
  MeshSolver lattice(cube, par_, none, nullptr, false);
  Particles one;
  one.add(0, 0, 0, {}, {}, 1e-3, 1000, 1.0);
  const std::vector<std::size_t> only{0};
  std::vector<Vec3> e(1);
  for (int k = 0; k < 3; ++k) {
    self_[k].resize(kSelfSamples + 1);
    for (int s = 0; s < kSelfSamples; ++s) {
      Vec3 x{8 * cube[0].h, 8 * cube[1].h, 8 * cube[2].h};
      x[k] += cube[k].h * s / kSelfSamples;
      one.x[0] = x;
      e[0] = Vec3{};
      lattice.long_range(one, only, only, e);
      self_[k][static_cast<std::size_t>(s)] = e[0][k];
    }
    self_[k][kSelfSamples] = self_[k][0];
  }
}

void MeshSolver::correct_self_force(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
  for_each_index(static_cast<std::int64_t>(targets.size()), [&](std::int64_t ii) {
    const std::size_t i = targets[static_cast<std::size_t>(ii)];
    if (p.charge[i] == 0) return;
    for (int k = 0; k < 3; ++k) {
      const double u = (p.x[i][k] - axis_[k].lo - shift_[k]) / axis_[k].h;
      const double t = (u - std::floor(u)) * kSelfSamples;
      const int s = std::min(static_cast<int>(t), kSelfSamples - 1);
      const double f = t - s;
      const auto &tab = self_[k];
      e[i][k] -= p.charge[i] * ((1 - f) * tab[static_cast<std::size_t>(s)] + f * tab[static_cast<std::size_t>(s) + 1]);
    }
  });
}

}  // namespace tribo
