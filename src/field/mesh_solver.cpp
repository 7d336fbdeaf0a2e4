#include "field/mesh_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fftw3.h>
#include <fmt/format.h>
#include <omp.h>

#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "field/bspline.hpp"
#include "field/electrodes.hpp"
#include "field/grid_transform.hpp"
#include "field/mesh_axis.hpp"
#include "field/short_range.hpp"

namespace tribo {
namespace {

class MeshSolver final : public FieldSolver {
 public:
  MeshSolver(const Axis axes[3], MeshParameters par, const PeriodicAxes &periodic, bool self_table = true)
      : par_(par), short_(par.cutoff, par.alpha, periodic) {
    for (int k = 0; k < 3; ++k) axis_[k] = axes[k];
    const std::size_t total = static_cast<std::size_t>(axis_[0].n) * axis_[1].n * axis_[2].n;
    grid_ = fftw_alloc_real(total);
    green_.resize(total);
    // Green's function of the Gaussian-screened charge, divided by the B-spline
    // assignment's spectrum twice (spread and gather) and by the node volume (Q to rho)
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
    for (int c = 0; c < axis_[2].n; ++c)
      for (int b = 0; b < axis_[1].n; ++b)
        for (int a = 0; a < axis_[0].n; ++a) {
          const double kk = k2[0][a] + k2[1][b] + k2[2][c];
          const double dd = d[0][a] * d[1][b] * d[2][c];
          green_[index(a, b, c)] =
              kk > 0 ? std::exp(-kk * screen) / (kVacuumPermittivity * kk * dd * dd * norm * h3) : 0.0;  // no zero mode
        }
    const int n[3] = {axis_[0].n, axis_[1].n, axis_[2].n};
    const fftw_r2r_kind fw[3] = {axis_[0].forward(), axis_[1].forward(), axis_[2].forward()};
    const fftw_r2r_kind bw[3] = {axis_[0].inverse(), axis_[1].inverse(), axis_[2].inverse()};
    forward_ = std::make_unique<GridTransform>(n, fw, grid_);
    inverse_ = std::make_unique<GridTransform>(n, bw, grid_);
    if (self_table) tabulate_self_force();
  }
  ~MeshSolver() override {
    forward_.reset();
    inverse_.reset();
    fftw_free(grid_);
  }
  MeshSolver(const MeshSolver &) = delete;
  MeshSolver &operator=(const MeshSolver &) = delete;

  bool grid(GridView &g) const override {
    for (int k = 0; k < 3; ++k) {
      // unknown j is lattice node m = j + 1 on a Dirichlet axis, m = j on a periodic one
      const double first = axis_[k].kind == AxisKind::Periodic ? 0.0 : 1.0;
      const double step = axis_[k].reversed ? -axis_[k].h : axis_[k].h;
      g.origin[k] = axis_[k].lo + shift_[k] + first * step;
      g.spacing[k] = axis_[k].h;
      g.n[k] = axis_[k].n;
      g.reversed[k] = axis_[k].reversed;
      if (g.reversed[k]) g.origin[k] += (axis_[k].n - 1) * step;  // the lowest node
    }
    g.potential = grid_;
    return true;
  }

  double compute(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override {
    // the grid moves with the container: take its shift from the conducting planes' positions
    shift_ = Vec3{};
    if (!planes.empty()) shift_ = planes_shift(planes);
    long_range(p, e);
    correct_self_force(p, e);
    short_.add(p, planes, e);
    return 0.0;
  }

 private:
  // the smooth part: spread, solve, gather
  void long_range(const Particles &p, std::vector<Vec3> &e) {
    e.assign(p.size(), Vec3{});
    spread(p);
    forward_->execute();
    const auto total = static_cast<std::int64_t>(green_.size());
    for_each_index(total, [&](std::int64_t k) { grid_[k] *= green_[static_cast<std::size_t>(k)]; });
    inverse_->execute();
    gather(p, e);
  }

  // A charge gathering from the grid what it spread feels a spurious force of
  // its own, periodic in its position within a mesh cell (the aliasing of the
  // B-splines; Ballenegger, Cerda and Holm 2011). Tabulated along each axis for
  // a unit charge on a small periodic lattice of the same spacing, where the
  // images cancel by symmetry, and subtracted.
  static constexpr int kSelfSamples = 64;
  void tabulate_self_force() {
    Axis cube[3];
    for (int k = 0; k < 3; ++k) {
      cube[k].kind = AxisKind::Periodic;
      cube[k].n = 16;
      cube[k].h = axis_[k].h;
      cube[k].lo = 0;
      cube[k].length = 16 * axis_[k].h;
    }
    PeriodicAxes none;
    MeshSolver lattice(cube, par_, none, false);
    Particles one;
    one.add(0, 0, 0, {}, {}, 1e-3, 1000, 1.0);
    std::vector<Vec3> e;
    for (int k = 0; k < 3; ++k) {
      self_[k].resize(kSelfSamples + 1);
      for (int s = 0; s < kSelfSamples; ++s) {
        Vec3 x{8 * cube[0].h, 8 * cube[1].h, 8 * cube[2].h};
        x[k] += cube[k].h * s / kSelfSamples;
        one.x[0] = x;
        lattice.long_range(one, e);
        self_[k][static_cast<std::size_t>(s)] = e[0][k];
      }
      self_[k][kSelfSamples] = self_[k][0];
    }
  }
  void correct_self_force(const Particles &p, std::vector<Vec3> &e) const {
    for_each_index(static_cast<std::int64_t>(p.size()), [&](std::int64_t ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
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

  std::size_t index(int a, int b, int c) const {
    return (static_cast<std::size_t>(c) * axis_[1].n + b) * axis_[0].n + a;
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
    const Axis &ax = axis_[k];
    const double u = (ax.reversed ? ax.lo + shift_[k] - x : x - ax.lo - shift_[k]) / ax.h;
    const int start = bspline_weights(par_.order, u, s.w, s.dw);
    const double du_dx = (ax.reversed ? -1.0 : 1.0) / ax.h;
    for (int j = 0; j < par_.order; ++j) {
      double sign;
      s.node[j] = ax.map(start + j, sign);
      s.w[j] *= sign;
      s.dw[j] *= sign * du_dx;
    }
  }

  // Spreading in parallel without a race or a thread-dependent sum: each thread
  // owns a slab of z planes and adds, in particle order, the part of every
  // stencil that falls in it; so each node's sum runs in particle order always.
  void spread(const Particles &p) {
    std::fill(grid_, grid_ + green_.size(), 0.0);
    const int nz = axis_[2].n, order = par_.order;
    auto slab = [&](int c0, int c1) {
      AxisStencil sx, sy, sz;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double q = p.charge[i];
        if (q == 0) continue;
        stencil(2, p.x[i].z, sz);
        bool mine = false;
        for (int c = 0; c < order; ++c) mine = mine || (sz.node[c] >= c0 && sz.node[c] < c1);
        if (!mine) continue;
        stencil(0, p.x[i].x, sx);
        stencil(1, p.x[i].y, sy);
        for (int c = 0; c < order; ++c) {
          if (sz.node[c] < c0 || sz.node[c] >= c1) continue;
          for (int b = 0; b < order; ++b) {
            if (sy.node[b] < 0) continue;
            const double qzy = q * sz.w[c] * sy.w[b];
            double *row = grid_ + index(0, sy.node[b], sz.node[c]);
            for (int a = 0; a < order; ++a)
              if (sx.node[a] >= 0) row[sx.node[a]] += qzy * sx.w[a];
          }
        }
      }
    };
    const int threads = worth_threads(static_cast<std::int64_t>(p.size())) ? std::min(omp_get_max_threads(), nz) : 1;
    if (threads == 1) {
      slab(0, nz);
      return;
    }
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      slab(nz * t / nt, nz * (t + 1) / nt);
    }
  }

  // E = -grad of the potential interpolated from the nodes with the same weights
  void gather(const Particles &p, std::vector<Vec3> &e) const {
    const int order = par_.order;
    for_each_index(static_cast<std::int64_t>(p.size()), [&](std::int64_t ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      AxisStencil sx, sy, sz;
      stencil(0, p.x[i].x, sx);
      stencil(1, p.x[i].y, sy);
      stencil(2, p.x[i].z, sz);
      double ex = 0, ey = 0, ez = 0;
      for (int c = 0; c < order; ++c) {
        if (sz.node[c] < 0) continue;
        for (int b = 0; b < order; ++b) {
          if (sy.node[b] < 0) continue;
          const double *row = grid_ + index(0, sy.node[b], sz.node[c]);
          double s = 0, sd = 0;  // the row's interpolated potential and its x derivative
          for (int a = 0; a < order; ++a)
            if (sx.node[a] >= 0) {
              s += row[sx.node[a]] * sx.w[a];
              sd += row[sx.node[a]] * sx.dw[a];
            }
          ex -= sd * sy.w[b] * sz.w[c];
          ey -= s * sy.dw[b] * sz.w[c];
          ez -= s * sy.w[b] * sz.dw[c];
        }
      }
      e[i] = Vec3{ex, ey, ez};
    });
  }

  MeshParameters par_;
  Axis axis_[3];
  double *grid_ = nullptr;
  std::vector<double> green_;
  std::unique_ptr<GridTransform> forward_, inverse_;
  Vec3 shift_;
  ShortRangeField short_;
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

std::unique_ptr<FieldSolver> make_mesh_solver(const Scenario &sc, double max_radius, MeshParameters *chosen) {
  const auto &c = sc.container;
  MeshParameters par;
  const double acc = sc.field_accuracy;
  par.cutoff = sc.field_cutoff > 0 ? sc.field_cutoff : 8 * max_radius;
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
  // between two conducting faces a gap g apart as exp(-pi r / g), and the image in the
  // padded face of a charge at the box's edge is twice the padding away
  double gap = 0;
  for (int k = 0; k < 3; ++k)
    if (!(k < 2 && c.periodic[k]) && conducting(k, 0) && conducting(k, 1)) gap = std::max(gap, c.size[k]);
  const double extent = std::max({c.size.x, c.size.y, c.size.z});
  par.padding = sc.field_padding.value_or(gap > 0 ? gap * std::log(1 / acc) / (2 * std::numbers::pi) : extent);

  Axis axes[3];
  for (int k = 0; k < 3; ++k) {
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
      ax.n = smooth_at_least(std::max(4, static_cast<int>(std::ceil(len / par.spacing)))) - 1;
    }
    ax.lo = lo;
    ax.length = len;
    ax.h = ax.kind == AxisKind::DirichletBoth ? len / (ax.n + 1) : len / ax.n;
    par.nodes[k] = ax.n;
  }
  const double nodes = static_cast<double>(par.nodes[0]) * par.nodes[1] * par.nodes[2];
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
  return std::make_unique<MeshSolver>(axes, par, periodic);
}

}  // namespace tribo
