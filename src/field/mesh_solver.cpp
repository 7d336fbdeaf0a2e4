#include "field/mesh_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <fftw3.h>
#include <fmt/format.h>
#include <omp.h>

#include "charging/charging_law.hpp"
#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "core/simd.hpp"
#include "field/bspline.hpp"
#include "field/electrodes.hpp"
#include "field/grid_transform.hpp"
#include "field/mesh_axis.hpp"
#include "field/short_range.hpp"
#include "field/mesh_rows.hpp"
#include "parallel/comm.hpp"

namespace tribo {
namespace {

class MeshSolver final : public FieldSolver {
 public:
  // comm: the ranks that share the grid (null or one rank: all of it here)
  MeshSolver(const Axis axes[3], MeshParameters par, const PeriodicAxes &periodic, const Comm *comm,
             bool self_table = true)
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
  // Free space: the screened kernel erf(alpha r) / (4 pi eps0 r), sampled on the lattice and
  // transformed. It is even along every axis, so its transform is a cosine one (REDFT00) over
  // the half lattice: along a free axis of n nodes, offsets 0 .. n/2 and frequencies 0 .. n/2;
  // along an axis of n unknowns between a conducting face and its virtual twin (DST-I, the
  // face's images held as odd ones), offsets 0 .. n + 1 and frequencies 1 .. n of its modes.
  int kernel_extent(int k) const { return axis_[k].kind == AxisKind::Free ? axis_[k].n / 2 + 1 : axis_[k].n + 2; }
  std::size_t kernel_index(int a, int b, int c) const {
    const int idx[3] = {a, b, c};
    int f[3];
    for (int k = 0; k < 3; ++k) f[k] = axis_[k].kind == AxisKind::Free ? axis_[k].frequency(idx[k]) : idx[k] + 1;
    return (static_cast<std::size_t>(f[2]) * kernel_extent(1) + f[1]) * kernel_extent(0) + f[0];
  }
  std::vector<double> kernel_transform() const {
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

  ~MeshSolver() override {
    forward_.reset();
    inverse_.reset();
    fftw_free(slab_);
  }
  MeshSolver(const MeshSolver &) = delete;
  MeshSolver &operator=(const MeshSolver &) = delete;

  bool grid(GridView &g) const override {
    if (comm_ && full_.empty()) return false;  // under MPI: on the root, after gather_grid()
    for (int k = 0; k < 3; ++k) {
      // unknown j is lattice node m = j + 1 on a Dirichlet axis, m = j on a periodic or free one
      const double first = axis_[k].fourier() ? 0.0 : 1.0;
      const double step = axis_[k].reversed ? -axis_[k].h : axis_[k].h;
      g.origin[k] = axis_[k].lo + shift_[k] + first * step;
      g.spacing[k] = axis_[k].h;
      g.n[k] = axis_[k].support;  // in free space, not the empty half beyond the charges
      g.reversed[k] = axis_[k].reversed;
      if (g.reversed[k]) g.origin[k] += (g.n[k] - 1) * step;  // the lowest node
    }
    const double *all = comm_ ? full_.data() : slab_;
    g.potential = all;
    if (g.n[0] == axis_[0].n && g.n[1] == axis_[1].n && g.n[2] == axis_[2].n && uniform_ == 0) return true;
    cropped_.resize(static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2]);
    for (int c = 0; c < g.n[2]; ++c)
      for (int b = 0; b < g.n[1]; ++b)
        std::copy_n(all + (static_cast<std::size_t>(c) * axis_[1].n + b) * axis_[0].n, g.n[0],
                    cropped_.begin() + static_cast<std::ptrdiff_t>((static_cast<std::size_t>(c) * g.n[1] + b) * g.n[0]));
    if (uniform_ != 0) {  // the open uniform mode's potential, zero midway between the padded faces (z only)
      const Axis &ax = axis_[2];
      const double middle = ax.lo + shift_[2] + 0.5 * ax.length;
      for (int c = 0; c < g.n[2]; ++c) {
        const double dphi = -uniform_ * (g.origin[2] + c * g.spacing[2] - middle);
        double *plane = cropped_.data() + static_cast<std::size_t>(c) * g.n[1] * g.n[0];
        for (std::size_t m = 0; m < static_cast<std::size_t>(g.n[1]) * g.n[0]; ++m) plane[m] += dphi;
      }
    }
    g.potential = cropped_.data();
    return true;
  }

  void gather_grid() override {
    if (!comm_) return;
    // the slabs are consecutive planes in rank order: gathered, they are the grid
    std::vector<double> mine(slab_, slab_ + static_cast<std::size_t>(c1_ - c0_) * plane_);
    full_ = comm_->gather(mine);
  }

  double compute_part(const Particles &all, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                      const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override {
    // the grid moves with the container: take its shift from the conducting planes' positions
    shift_ = Vec3{};
    if (!planes.empty()) shift_ = planes_shift(planes);
    e.assign(all.size(), Vec3{});
    long_range(all, mine, targets, e);
    correct_self_force(all, targets, e);
    open_uniform_mode(all, mine, targets, e);
    far_ = e;
    short_.add(all, planes, e, &targets);
    if (gradient_) {
      far_gradient(all, targets);
      grad_ = far_grad_;
      short_.add_gradient(all.x, planes, grad_, targets);
    }
    return 0.0;
  }

  const std::vector<Vec3> *far_part() const override { return &far_; }
  const std::vector<Sym3> *gradient() const override { return gradient_ ? &grad_ : nullptr; }
  void want_gradient(bool on) override { gradient_ = on; }

  // the erfc part's sources: the charges within r_c of a point, and of its images
  // in the faces within r_c (up to 3 r_c away); the smooth part is shared on the grid
  double reach() const override { return 3 * par_.cutoff; }
  void set_totals(std::size_t count, double largest) override {
    total_count_ = count;
    total_largest_ = largest;
  }

  void near_part(const Particles &all, const std::vector<std::size_t> &targets, const std::vector<ConductingPlane> &planes,
                 const std::vector<Vec3> &far, std::vector<Vec3> &e) override {
    e.assign(all.size(), Vec3{});
    for (std::size_t i : targets) e[i] = far[i];
    short_.add(all, planes, e, &targets);
    if (gradient_) {
      // the smooth part's gradient as at the last whole refresh, like its field
      grad_.assign(all.size(), Sym3{});
      if (far_grad_.size() == all.size())
        for (std::size_t i : targets) grad_[i] = far_grad_[i];
      short_.add_gradient(all.x, planes, grad_, targets);
    }
  }

 private:
  // The smooth part: spread, solve, gather. Each rank spreads its own charges
  // onto its brick (the nodes its particles' stencils touch), as integers in
  // units of 2^-61 of the largest possible node charge, so that the sum at a node
  // is exact in any order (rank, thread or particle); the bricks go to the slab
  // owners, which transform their planes, transpose to rows, solve along z and
  // transpose back; the bricks' potential comes back for the gather.
  void long_range(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                  std::vector<Vec3> &e) {
    double qmax = 0;
    std::size_t count = p.size();
    for (std::size_t i = 0; i < p.size(); ++i) qmax = std::max(qmax, std::fabs(p.charge[i]));
    if (total_count_ > 0) {  // `p` holds some of the charges: the bound must be every rank's
      qmax = total_largest_;
      count = total_count_;
    }
    scale_ = qmax > 0 ? std::ldexp(1.0, 61) / (qmax * static_cast<double>(std::max<std::size_t>(1, count))) : 1.0;
    small_shares_ = count > 1024;  // every node's share of a charge is then under 2^51 units
    find_brick(p, mine, targets);
    spread(p, mine);
    // each plane's integers become charges just before its transforms, while in cache
    const double inv = 1.0 / scale_;
    forward_->planes(slab_, c1_ - c0_, &integers_to_charges, &inv);
    solve_rows();
    inverse_->planes(slab_, c1_ - c0_);
    potential_to_brick();
    gather(p, targets, e);
  }

  // The uniform mode along an axis padded at both ends, between two other periodic axes: the
  // charges form sheets, and between the padded grounded faces (a and b, L apart) a sheet's
  // field splits by where it sits, (b - z) / L of it below; open faces split it in halves
  // (Gauss). The two differ by a uniform field, sum q (c - z) / (eps0 A L) with c the middle
  // and A the periodic cell, added at every target. The sum is of integers, exact in any
  // order, so every rank and thread count gives the same bits. (The grid a snapshot writes
  // gets the matching potential: see grid().)
  void open_uniform_mode(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                         std::vector<Vec3> &e) {
    uniform_ = 0;
    const int k = par_.open_axis;
    if (k < 0) return;
    const Axis &ax = axis_[k];
    const double middle = ax.lo + shift_[k] + 0.5 * ax.length;
    const double units = scale_ / ax.length;  // |q (c - z)| <= qmax L / 2 inside the padded faces: 2^60 / count
    std::int64_t sum = 0;
    const double half = 0.5 * ax.length;  // (a charge past a padded face counts as on it)
    for (std::size_t i : mine) sum += std::llround(p.charge[i] * std::clamp(middle - p.x[i][k], -half, half) * units);
    if (comm_) sum = comm_->sum(sum);
    const double area = axis_[(k + 1) % 3].length * axis_[(k + 2) % 3].length;
    uniform_ = static_cast<double>(sum) / units / (kVacuumPermittivity * area * ax.length);
    for (std::size_t i : targets) e[i][k] += uniform_;
  }

  // this rank's brick: the unknowns of its charges' and targets' stencils (all of the grid alone)
  void find_brick(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets) {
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
  std::size_t brick_size() const {
    return static_cast<std::size_t>(brick_hi_[0] - brick_lo_[0]) * (brick_hi_[1] - brick_lo_[1]) *
           (brick_hi_[2] - brick_lo_[2]);
  }
  std::size_t brick_index(int a, int b, int c) const {
    return (static_cast<std::size_t>(c - brick_lo_[2]) * (brick_hi_[1] - brick_lo_[1]) + (b - brick_lo_[1])) *
               (brick_hi_[0] - brick_lo_[0]) + (a - brick_lo_[0]);
  }

  // A charge gathering from the grid what it spread feels a spurious force of
  // its own, periodic in its position within a mesh cell (the aliasing of the
  // B-splines; Ballenegger, Cerda and Holm 2011). Tabulated along each axis for
  // a unit charge on a small periodic lattice of the same spacing, where the
  // images cancel by symmetry, and subtracted.
  static constexpr int kSelfSamples = 64;
  void tabulate_self_force() {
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
  void correct_self_force(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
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

  Vec3 planes_shift(const std::vector<ConductingPlane> &planes) const {
    // a conducting face's offset from its rest position along its normal
    Vec3 s;
    for (const auto &pl : planes)
      for (int k = 0; k < 3; ++k)
        if (std::fabs(pl.normal[k]) > 0.5 && axis_[k].kind != AxisKind::Periodic) {
          // the faces sit at lo (normal +, or normal - on a reversed axis) or at lo + length (normal -)
          const bool at_lo = axis_[k].reversed ? pl.normal[k] < 0 : pl.normal[k] > 0;
          const double rest = at_lo ? axis_[k].lo : axis_[k].lo + axis_[k].length;
          s[k] = pl.point[k] - rest;
        }
    return s;
  }

  // The stencil of a point along axis k: unknown index (-1 where phi = 0) with
  // the image sign folded into the weights w and their derivatives dw (per metre).
  struct AxisStencil {
    int node[kMaxOrder];
    double w[kMaxOrder], dw[kMaxOrder];
  };
  void stencil(int k, double x, AxisStencil &s) const {
    with_order(par_.order, [&]<int P>() { stencil_of_order<P>(k, x, s); });
  }
  // (compiled also for wider vectors: 0.7 of the instructions with AVX2; the same bits)
  template <int P>
  TRIBO_VECTOR_CLONES void stencil_of_order(int k, double x, AxisStencil &s) const {
    const Axis &ax = axis_[k];
    const int start = bspline_weights_of_order<P>(lattice_coordinate(k, x), s.w, s.dw);
    const double du_dx = (ax.reversed ? -1.0 : 1.0) / ax.h;
    // (most stencils lie within one period, off the faces)
    if (const int first = ax.plain_run(start, P); first >= 0) {
      for (int j = 0; j < P; ++j) {
        s.node[j] = first + j;
        s.dw[j] *= du_dx;
      }
      return;
    }
    for_each_node(k, start, P, [&](int j, int node, double sign) {
      s.node[j] = node;
      s.w[j] *= sign;
      s.dw[j] *= sign * du_dx;
    });
  }
  // x's coordinate along axis k on the lattice of nodes (node m at m)
  double lattice_coordinate(int k, double x) const {
    const Axis &ax = axis_[k];
    return (ax.reversed ? ax.lo + shift_[k] - x : x - ax.lo - shift_[k]) / ax.h;
  }
  // fn(j, unknown, sign) for the `count` nodes from lattice index `start` on: one remainder,
  // then the next nodes in turn
  template <typename Fn>
  void for_each_node(int k, int start, int count, Fn &&fn) const {
    const Axis &ax = axis_[k];
    const int period = ax.period();
    int m = ((start % period) + period) % period;
    for (int j = 0; j < count; ++j, m = m + 1 == period ? 0 : m + 1) {
      double sign;
      const int node = ax.map_in_period(m, sign);
      fn(j, node, sign);
    }
  }

  // The stencil's nodes are node[0], node[0] + 1, ...: no wrap, fold or face among them (each
  // step to the next node adds at most one, so a rise of P - 1 in P - 1 steps is all ones).
  template <int P>
  static bool contiguous(const AxisStencil &s) {
    return s.node[0] >= 0 && s.node[P - 1] - s.node[0] == P - 1;
  }

  // A point's stencil as mesh_rows takes it: the planes in [c0, c1) and the rows off a face, their
  // offsets in the brick, and the x nodes from the brick's first.
  template <int P>
  MeshStencil mesh_stencil(const AxisStencil &sx, const AxisStencil &sy, const AxisStencil &sz, int c0, int c1) const {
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
  void spread(const Particles &p, const std::vector<std::size_t> &mine) {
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
          stencil_of_order<P>(2, p.x[i].z, sz);
          bool touches = false;
          for (int c = 0; c < P; ++c) touches = touches || (sz.node[c] >= c0 && sz.node[c] < c1);
          if (!touches) continue;
          stencil_of_order<P>(0, p.x[i].x, sx);
          stencil_of_order<P>(1, p.x[i].y, sy);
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
        const int start = bspline_first_node(par_.order, lattice_coordinate(2, p.x[i].z));
        for_each_node(2, start, par_.order, [&](int, int c, double) {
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
  static void integers_to_charges(double *plane, std::size_t n, const void *inv) {
    const double f = *static_cast<const double *>(inv);
    for (std::size_t k = 0; k < n; ++k) {
      std::int64_t v;
      std::memcpy(&v, plane + k, sizeof v);
      const double d = static_cast<double>(v) * f;
      std::memcpy(plane + k, &d, sizeof d);
    }
  }

  // Under MPI: the part of brick `bk` (a0, a1, b0, b1, c0, c1) in rank r's planes
  int brick_planes(const int *bk, std::size_t r, int &z0, int &z1) const {
    z0 = std::max(bk[4], c_first_[r]);
    z1 = std::min(bk[5], c_first_[r + 1]);
    return (z1 > z0 && bk[1] > bk[0] && bk[3] > bk[2]) ? (z1 - z0) * (bk[3] - bk[2]) : 0;  // lines of the piece
  }

  // Under MPI: each rank's brick goes in pieces to the owners of its planes, which add them up.
  void bricks_to_slabs() {
    const auto ranks = static_cast<std::size_t>(comm_->size());
    const int me[6] = {brick_lo_[0], brick_hi_[0], brick_lo_[1], brick_hi_[1], brick_lo_[2], brick_hi_[2]};
    bricks_ = comm_->all_gather(std::vector<int>(me, me + 6));  // everyone's, so that both sides know the sizes
    std::vector<std::size_t> sent(ranks), got(ranks);
    std::size_t total_sent = 0, total_got = 0;
    for (std::size_t r = 0; r < ranks; ++r) {
      int z0, z1;
      sent[r] = static_cast<std::size_t>(brick_planes(me, r, z0, z1)) * static_cast<std::size_t>(me[1] - me[0]) * 8;
      const int *bk = bricks_.data() + 6 * r;
      got[r] = static_cast<std::size_t>(brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) *
               static_cast<std::size_t>(bk[1] - bk[0]) * 8;
      total_sent += sent[r];
      total_got += got[r];
    }
    std::vector<std::int64_t> out(total_sent / 8), in(total_got / 8);
    std::int64_t *o = out.data();
    const std::size_t width = static_cast<std::size_t>(me[1] - me[0]);
    for (std::size_t r = 0; r < ranks; ++r) {
      int z0, z1;
      if (!brick_planes(me, r, z0, z1)) continue;
      for (int c = z0; c < z1; ++c)
        for (int b = me[2]; b < me[3]; ++b, o += width) std::memcpy(o, brick_acc_.data() + brick_index(me[0], b, c), width * 8);
    }
    comm_->all_to_all(out.data(), sent, in.data(), got);
    auto *acc = reinterpret_cast<std::int64_t *>(slab_);
    std::fill(acc, acc + static_cast<std::size_t>(c1_ - c0_) * plane_, std::int64_t{0});
    const std::size_t nx = static_cast<std::size_t>(axis_[0].n);
    const std::int64_t *from = in.data();
    for (std::size_t r = 0; r < ranks; ++r) {  // integers: the order of the sums does not matter
      const int *bk = bricks_.data() + 6 * r;
      int z0, z1;
      if (!brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) continue;
      for (int c = z0; c < z1; ++c)
        for (int b = bk[2]; b < bk[3]; ++b) {
          std::int64_t *row = acc + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx;
          for (int a = bk[0]; a < bk[1]; ++a) row[a] += *from++;
        }
    }
  }

  // Along z: each row block forward, times the Green's function, back. Alone, a
  // row block is copied out of the planes; under MPI the planes are transposed
  // to this rank's rows and back.
  void solve_rows() {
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

  // planes [c0, c1) x all rows  <->  all planes x rows [b0, b1), through one
  // buffer each way (rank by rank, plane by plane, row by row)
  void transpose(bool to_rows) {
    const auto ranks = static_cast<std::size_t>(comm_->size());
    const std::size_t nx = static_cast<std::size_t>(axis_[0].n), line = nx * 8;
    std::vector<std::size_t> sent(ranks), got(ranks);
    for (std::size_t r = 0; r < ranks; ++r) {
      const std::size_t their_planes = static_cast<std::size_t>(c_first_[r + 1] - c_first_[r]);
      const std::size_t their_rows = static_cast<std::size_t>(b_first_[r + 1] - b_first_[r]);
      const std::size_t my_planes = static_cast<std::size_t>(c1_ - c0_), my_rows = static_cast<std::size_t>(b1_ - b0_);
      sent[r] = (to_rows ? my_planes * their_rows : my_rows * their_planes) * line;
      got[r] = (to_rows ? their_planes * my_rows : their_rows * my_planes) * line;
    }
    std::size_t total_sent = 0, total_got = 0;
    for (std::size_t r = 0; r < ranks; ++r) {
      total_sent += sent[r];
      total_got += got[r];
    }
    send_buf_.resize(total_sent / 8);
    recv_buf_.resize(total_got / 8);
    double *out = send_buf_.data();
    for (std::size_t r = 0; r < ranks; ++r) {
      if (to_rows) {  // my planes, r's rows
        for (int c = c0_; c < c1_; ++c)
          for (int b = b_first_[r]; b < b_first_[r + 1]; ++b, out += nx)
            std::memcpy(out, slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx, line);
      } else {  // my rows, r's planes
        for (int c = c_first_[r]; c < c_first_[r + 1]; ++c)
          for (int b = b0_; b < b1_; ++b, out += nx)
            std::memcpy(out, rows_.data() + static_cast<std::size_t>(b - b0_) * block_ + static_cast<std::size_t>(c) * nx, line);
      }
    }
    comm_->all_to_all(send_buf_.data(), sent, recv_buf_.data(), got);
    const double *in = recv_buf_.data();
    for (std::size_t r = 0; r < ranks; ++r) {
      if (to_rows) {
        for (int c = c_first_[r]; c < c_first_[r + 1]; ++c)
          for (int b = b0_; b < b1_; ++b, in += nx)
            std::memcpy(rows_.data() + static_cast<std::size_t>(b - b0_) * block_ + static_cast<std::size_t>(c) * nx, in, line);
      } else {
        for (int c = c0_; c < c1_; ++c)
          for (int b = b_first_[r]; b < b_first_[r + 1]; ++b, in += nx)
            std::memcpy(slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx, in, line);
      }
    }
  }

  // Under MPI: the potential on this rank's brick, from the owners of its planes
  // (the bricks' exchange backwards).
  void potential_to_brick() {
    if (!comm_) return;
    const auto ranks = static_cast<std::size_t>(comm_->size());
    const int *me = bricks_.data() + 6 * rank_;
    std::vector<std::size_t> sent(ranks), got(ranks);
    std::size_t total_sent = 0, total_got = 0;
    for (std::size_t r = 0; r < ranks; ++r) {
      int z0, z1;
      const int *bk = bricks_.data() + 6 * r;
      sent[r] = static_cast<std::size_t>(brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) *
                static_cast<std::size_t>(bk[1] - bk[0]) * 8;
      got[r] = static_cast<std::size_t>(brick_planes(me, r, z0, z1)) * static_cast<std::size_t>(me[1] - me[0]) * 8;
      total_sent += sent[r];
      total_got += got[r];
    }
    std::vector<double> out(total_sent / 8);
    brick_phi_.assign(brick_size(), 0.0);
    std::vector<double> in(total_got / 8);
    const std::size_t nx = static_cast<std::size_t>(axis_[0].n);
    double *o = out.data();
    for (std::size_t r = 0; r < ranks; ++r) {
      const int *bk = bricks_.data() + 6 * r;
      int z0, z1;
      if (!brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) continue;
      const std::size_t width = static_cast<std::size_t>(bk[1] - bk[0]);
      for (int c = z0; c < z1; ++c)
        for (int b = bk[2]; b < bk[3]; ++b, o += width)
          std::memcpy(o, slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx + bk[0], width * 8);
    }
    comm_->all_to_all(out.data(), sent, in.data(), got);
    const double *from = in.data();
    const std::size_t width = static_cast<std::size_t>(me[1] - me[0]);
    for (std::size_t r = 0; r < ranks; ++r) {
      int z0, z1;
      if (!brick_planes(me, r, z0, z1)) continue;
      for (int c = z0; c < z1; ++c)
        for (int b = me[2]; b < me[3]; ++b, from += width)
          std::memcpy(brick_phi_.data() + brick_index(me[0], b, c), from, width * 8);
    }
  }


  // E = -grad of the potential interpolated from the nodes with the same weights
  void gather(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
    with_order(par_.order, [&]<int P>() { gather_of_order<P>(p, targets, e); });
  }
  template <int P>
  void gather_of_order(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const {
    const double *phi = comm_ ? brick_phi_.data() : slab_;
    // (a stencil skips the nodes on a conducting face: near one, a point costs less)
    for_each_index_uneven(static_cast<std::int64_t>(targets.size()), 256, [&](std::int64_t ii) {
      const std::size_t i = targets[static_cast<std::size_t>(ii)];
      AxisStencil sx, sy, sz;
      stencil_of_order<P>(0, p.x[i].x, sx);
      stencil_of_order<P>(1, p.x[i].y, sy);
      stencil_of_order<P>(2, p.x[i].z, sz);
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
  void far_gradient(const Particles &p, const std::vector<std::size_t> &targets) {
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
  void second_derivatives(int k, double x, double *dd) const {
    const Axis &ax = axis_[k];
    const double u = lattice_coordinate(k, x);
    bspline_second_derivatives_of_order<P>(u, dd);
    const double scale = 1.0 / (ax.h * ax.h);
    for (int j = 0; j < P; ++j) dd[j] *= scale;
    const int start = bspline_first_node(P, u);
    if (ax.plain_run(start, P) >= 0) return;
    for_each_node(k, start, P, [&](int j, int, double sign) { dd[j] *= sign; });
  }
  template <int P>
  void gather_gradient_of_order(const Particles &p, const std::vector<std::size_t> &targets) {
    const double *phi = comm_ ? brick_phi_.data() : slab_;
    const std::ptrdiff_t nx = brick_hi_[0] - brick_lo_[0], ny = brick_hi_[1] - brick_lo_[1];
    for_each_index_uneven(static_cast<std::int64_t>(targets.size()), 256, [&](std::int64_t ii) {
      const std::size_t i = targets[static_cast<std::size_t>(ii)];
      AxisStencil s[3];
      double dd[3][kMaxOrder];
      for (int k = 0; k < 3; ++k) {
        stencil_of_order<P>(k, p.x[i][k], s[k]);
        second_derivatives<P>(k, p.x[i][k], dd[k]);
      }
      const AxisStencil &sx = s[0], &sy = s[1], &sz = s[2];
      Sym3 g;
      for (int c = 0; c < P; ++c) {
        const int nz = sz.node[c];
        if (nz < 0 || nz < brick_lo_[2] || nz >= brick_hi_[2]) continue;
        for (int b = 0; b < P; ++b) {
          if (sy.node[b] < 0) continue;
          const double *row = phi + ((nz - brick_lo_[2]) * ny + (sy.node[b] - brick_lo_[1])) * nx;
          for (int a = 0; a < P; ++a) {
            if (sx.node[a] < 0) continue;
            const double f = row[sx.node[a] - brick_lo_[0]];
            // E = -grad phi: d E_a / d x_b = -sum phi d^2 W / dx_a dx_b
            g.xx -= f * dd[0][a] * sy.w[b] * sz.w[c];
            g.yy -= f * sx.w[a] * dd[1][b] * sz.w[c];
            g.zz -= f * sx.w[a] * sy.w[b] * dd[2][c];
            g.xy -= f * sx.dw[a] * sy.dw[b] * sz.w[c];
            g.xz -= f * sx.dw[a] * sy.w[b] * sz.dw[c];
            g.yz -= f * sx.w[a] * sy.dw[b] * sz.dw[c];
          }
        }
      }
      far_grad_[i] = g;
    });
  }

  MeshParameters par_;
  Axis axis_[3];
  ShortRangeField short_;
  const Comm *comm_ = nullptr;  // null: one process holds the whole grid
  int rank_ = 0, c0_ = 0, c1_ = 0, b0_ = 0, b1_ = 0;
  std::vector<int> c_first_, b_first_;
  std::size_t plane_ = 0, block_ = 0;  // nodes of a plane (nx ny) and of a row block (nx nz)
  double *slab_ = nullptr;             // this rank's planes: alone, the whole grid
  std::vector<std::int64_t> plane_count_;  // spread(): the stencils' planes per plane, to cut the threads' slabs
  std::vector<double> rows_;           // under MPI: this rank's row blocks
  std::vector<double> send_buf_, recv_buf_;  // under MPI: the transposes' messages
  std::vector<double> green_;          // for this rank's row blocks
  mutable std::vector<double> cropped_;  // free space: the grid without its empty half, for output
  std::unique_ptr<LineTransforms> forward_, inverse_;
  double scale_ = 1;                   // integer units per coulomb while spreading
  bool small_shares_ = false;          // every share of a charge under 2^51 units (spread_rows)
  double uniform_ = 0;                 // open_uniform_mode(): the uniform field added along par_.open_axis
  int brick_lo_[3] = {0, 0, 0}, brick_hi_[3] = {0, 0, 0};
  std::vector<std::int64_t> brick_acc_;
  std::vector<double> brick_phi_;
  std::vector<int> bricks_;            // under MPI: every rank's brick (a0, a1, b0, b1, c0, c1)
  std::vector<double> full_;           // under MPI, on the root: the gathered grid
  std::vector<Vec3> far_;              // the smooth part (with the self-force correction) of the last compute
  bool gradient_ = false;              // the field's gradient is asked for (want_gradient)
  std::vector<Sym3> far_grad_, grad_;  // the smooth part's gradient at the last compute, and the whole one
  std::size_t total_count_ = 0;        // under MPI: every rank's count of charges and largest |charge|
  double total_largest_ = 0;
  Vec3 shift_;
  std::vector<double> self_[3];  // self field of a unit charge along each axis at kSelfSamples + 1 cell fractions
};

// The smallest m' >= m whose prime factors are 2, 3, 5 and 7: FFTW's fast sizes
// (the transform length of a DST-I of n unknowns is n + 1).
int smooth_at_least(int m) {
  for (;; ++m) {
    int r = m;
    for (int f : {2, 3, 5, 7})
      while (r % f == 0) r /= f;
    if (r == 1) return m;
  }
}

}  // namespace

namespace {

// The grid of a cut-off: the splitting, the spacing and the axes that give field.accuracy.
MeshParameters grid_for(const Scenario &sc, double cutoff, Axis axes[3], double cover = 0) {
  const auto &c = sc.container;
  MeshParameters par;
  const double acc = sc.field_accuracy;
  par.cutoff = cutoff;
  const double xi = std::sqrt(-std::log(acc));  // erfc(xi) ~ exp(-xi^2) = accuracy
  par.alpha = xi / par.cutoff;
  par.order = sc.field_order;
  // the B-splines' aliasing error falls as (h alpha)^order: spacings calibrated
  // on bench_mesh_accuracy to give an rms field error of about 3e-4 at accuracy 1e-4
  par.spacing = sc.grid_spacing * (0.5 + 0.05 * (par.order - 5)) * std::pow(acc / 1e-4, 1.0 / par.order) / par.alpha;

  // which faces conduct (grounded walls, electrodes): the same faces that fix the electrodes' potential
  const BoxFaces faces = box_faces(sc);
  auto conducting = [&](int k, int side) { return faces.face[k][side] == FaceCondition::Grounded; };
  // open faces move out by a padding over which the field of the confined charges decays:
  // between two conducting faces a gap g apart as exp(-pi r / g), periodic in x and y (their
  // uniform mode aside, which the padded face's own condition holds) as exp(-2 pi r / L) with
  // L the longer period; the image in the padded face of a charge at the box's edge is twice
  // the padding away
  double gap = 0;
  for (int k = 0; k < 3; ++k)
    if (!(k < 2 && c.periodic[k]) && conducting(k, 0) && conducting(k, 1)) gap = std::max(gap, c.size[k]);
  const double extent = std::max({c.size.x, c.size.y, c.size.z});
  double decay = 0;  // the slowest confined mode's decay length
  if (gap > 0) decay = gap / std::numbers::pi;
  else if (c.periodic[0] && c.periodic[1]) decay = std::max(c.size.x, c.size.y) / (2 * std::numbers::pi);
  par.padding = sc.field_padding.value_or(decay > 0 ? decay * std::log(1 / acc) / 2 : extent);

  // Free space, where no axis is periodic or between two conducting faces: each open axis is
  // an FFT over twice the charges' reach, and an axis with one conducting face a DST-I over
  // twice its reach from that face (the charges' odd images fill the other half). The cyclic
  // sums are then the free-space ones, exactly. An explicit field.padding keeps the padding.
  bool free_space = !sc.field_padding.has_value();
  for (int k = 0; k < 3; ++k)
    if ((k < 2 && c.periodic[k]) || (conducting(k, 0) && conducting(k, 1))) free_space = false;
  par.free_space = free_space;
  const int margin = par.order + 1;  // nodes a stencil reaches past a charge
  for (int k = 0; free_space && k < 3; ++k) {
    Axis &ax = axes[k];
    ax.h = par.spacing;
    if (!conducting(k, 0) && !conducting(k, 1)) {
      ax.kind = AxisKind::Free;
      ax.lo = c.origin[k] - margin * ax.h;
      ax.support = static_cast<int>(std::ceil(c.size[k] / ax.h)) + 2 * margin;
      ax.n = 2 * smooth_at_least(ax.support);
    } else {
      // from the conducting face across the box, with room above an open top for grains thrown up
      ax.kind = AxisKind::DirichletBoth;
      ax.reversed = conducting(k, 1);
      ax.lo = ax.reversed ? c.origin[k] + c.size[k] : c.origin[k];
      ax.support = static_cast<int>(std::ceil(1.1 * c.size[k] / ax.h)) + margin;
      ax.n = smooth_at_least(2 * (ax.support + 1)) - 1;
    }
    ax.length = ax.kind == AxisKind::Free ? ax.n * ax.h : (ax.n + 1) * ax.h;
    par.nodes[k] = ax.n;
  }
  if (free_space) par.padding = 0;
  for (int k = 0; !free_space && k < 3; ++k) {
    Axis &ax = axes[k];
    double lo = c.origin[k], len = c.size[k];
    if (k < 2 && c.periodic[k]) {
      ax.kind = AxisKind::Periodic;
      ax.n = smooth_at_least(std::max(4, static_cast<int>(std::ceil(len / par.spacing))));
    } else if (conducting(k, 0) && conducting(k, 1)) {
      ax.kind = AxisKind::DirichletBoth;
      ax.n = smooth_at_least(std::max(4, static_cast<int>(std::ceil(len / par.spacing)))) - 1;
    } else if (conducting(k, 0)) {
      ax.kind = AxisKind::DirichletLow;
      if (k == 2) {  // up from the floor: to the cover where one is given (the particles' top), else the box's
        par.top_follows = true;
        par.cover = cover > 0 ? std::min(cover, len) : len;
        len = par.cover;
      }
      len += par.padding;
      ax.n = smooth_at_least(std::max(3, static_cast<int>(std::ceil(len / par.spacing))));
    } else if (conducting(k, 1)) {
      // the same, mirrored: the lattice runs down from the conducting high face
      ax.kind = AxisKind::DirichletLow;
      ax.reversed = true;
      lo += len;
      len += par.padding;
      ax.n = smooth_at_least(std::max(3, static_cast<int>(std::ceil(len / par.spacing))));
    } else {
      ax.kind = AxisKind::DirichletBoth;
      lo -= par.padding;
      len += 2 * par.padding;
      if (k == 2 && c.periodic[0] && c.periodic[1]) par.open_axis = 2;
      ax.n = smooth_at_least(std::max(4, static_cast<int>(std::ceil(len / par.spacing)))) - 1;
    }
    ax.lo = lo;
    ax.length = len;
    ax.h = ax.kind == AxisKind::DirichletBoth ? len / (ax.n + 1) : len / ax.n;
    ax.support = ax.n;
    par.nodes[k] = ax.n;
  }
  return par;
}

double node_count(const MeshParameters &par) {
  return static_cast<double>(par.nodes[0]) * par.nodes[1] * par.nodes[2];
}

}  // namespace

// The cost model behind the default cut-off, measured on the charged vibrated bed
// (N = 20000, 3 mm, grounded floor; 7.5, 9, 10.5 and 12 mm fitted to within 2 %):
// 19 ns for each grid node (the transforms, the copies and the Green's function),
// per evaluation, and for each short-range candidate (counted as 8.5 r_c^3 rho of them
// a charge, rho the charges' number density) 0.95 ns: it was 1.9 with the kernel
// read from a table, and the polynomials' sum takes half the time of the table's,
// against the transforms in one profile. Under gravity the charges are taken to
// settle into a bed of packing 0.6 on the floor (no thicker than its own height
// across the stencil), else to spread through the box.
double default_cutoff(const Scenario &sc, double max_radius, std::size_t count, double particle_volume) {
  const auto &c = sc.container;
  const double n = static_cast<double>(std::max<std::size_t>(count, 1));
  const double box = c.size.x * c.size.y * c.size.z;
  const double mean_volume = particle_volume / n;
  double density = n / box, height = c.size.z;
  if (sc.gravity > 0 && mean_volume > 0) {
    density = std::max(density, 0.6 / mean_volume);
    height = std::min(c.size.z, n / (density * c.size.x * c.size.y));
  }
  double best = 8 * max_radius, best_cost = 1e300;
  for (int halves = 10; halves <= 32; ++halves) {  // 5 to 16 radii
    const double rc = 0.5 * halves * max_radius;
    bool fits = true;
    for (int k = 0; k < 2; ++k) fits = fits && !(c.periodic[k] && c.size[k] < 2 * rc);
    if (!fits) continue;
    Axis axes[3];
    const double nodes = node_count(grid_for(sc, rc, axes));
    if (nodes > 2e8) continue;
    const double candidates = 8.5 * density * rc * rc * rc * std::min(1.0, height / (2 * rc));
    const double cost = 0.95e-9 * n * candidates + 19e-9 * nodes;
    if (cost < best_cost) {
      best_cost = cost;
      best = rc;
    }
  }
  return best;
}

double mesh_cover(double top, double height) {
  const double step = height / 16;
  const int level = std::clamp(static_cast<int>(std::ceil(top / step)), 1, 16);
  return level == 16 ? height : level * step;
}

std::unique_ptr<FieldSolver> make_mesh_solver(const Scenario &sc, double max_radius, MeshParameters *chosen,
                                              const Comm *comm, std::size_t count, double particle_volume, double cover,
                                              double cutoff) {
  const auto &c = sc.container;
  Axis axes[3];
  if (!(cutoff > 0)) cutoff = sc.field_cutoff > 0 ? sc.field_cutoff : default_cutoff(sc, max_radius, count, particle_volume);
  MeshParameters par = grid_for(sc, cutoff, axes, cover);
  const double nodes = node_count(par);
  if (nodes > 2e8)
    throw Error(fmt::format("field.solver = \"mesh\" would need {:.3g} grid nodes; raise field.cutoff", nodes),
                sc.place_of("field.solver"), "field.solver");
  if (chosen) *chosen = par;
  PeriodicAxes periodic;
  for (int k = 0; k < 2; ++k) {
    periodic.periodic[k] = c.periodic[k];
    periodic.lo[k] = c.origin[k];
    periodic.length[k] = c.size[k];
    if (c.periodic[k] && c.size[k] < 2 * par.cutoff)
      throw Error(fmt::format("field.solver = \"mesh\": the periodic length along {} ({:.4g} m) is under twice the "
                              "short-range cut-off ({:.4g} m); lower field.cutoff or widen the box",
                              "xyz"[k], c.size[k], par.cutoff),
                  sc.place_of("field.cutoff"), "field.cutoff");
  }
  return std::make_unique<MeshSolver>(axes, par, periodic, comm);
}

}  // namespace tribo
