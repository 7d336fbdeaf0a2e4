#include "field/mesh_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fftw3.h>
#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "core/constants.hpp"
#include "core/parallel.hpp"

namespace tribo {
namespace {

enum class AxisKind { Periodic, DirichletBoth, DirichletLow };

struct Axis {
  AxisKind kind = AxisKind::DirichletBoth;
  double lo = 0;      // coordinate of the low face at rest (m): the lattice index m = 0 sits there
  double length = 0;  // periodic: period; Dirichlet: distance between the faces (Neumann end for DirichletLow)
  int n = 0;          // unknowns
  double h = 0;
  // Lattice index m (node at lo + m h) to unknown index and sign; -1 for a node where phi = 0.
  int map(int m, double &sign) const {
    sign = 1;
    switch (kind) {
      case AxisKind::Periodic: return ((m % n) + n) % n;
      case AxisKind::DirichletBoth: {
        const int period = 2 * (n + 1);
        m = ((m % period) + period) % period;
        if (m == 0 || m == n + 1) return -1;
        if (m > n + 1) { m = period - m; sign = -1; }
        return m - 1;
      }
      case AxisKind::DirichletLow: {
        const int period = 4 * n;  // odd about 0, even about n
        m = ((m % period) + period) % period;
        if (m > 2 * n) { m = period - m; sign = -sign; }
        if (m == 0 || m == 2 * n) return -1;
        if (m > n) m = 2 * n - m;
        return m - 1;
      }
    }
    return -1;
  }
  // Wavenumber of spectral index k.
  double wavenumber(int k) const {
    switch (kind) {
      case AxisKind::Periodic: {
        const int f = k <= n / 2 ? k : n - k;
        return 2 * std::numbers::pi * f / (n * h);
      }
      case AxisKind::DirichletBoth: return std::numbers::pi * (k + 1) / ((n + 1) * h);
      case AxisKind::DirichletLow: return std::numbers::pi * (k + 0.5) / (n * h);
    }
    return 0;
  }
  // FFTW normalisation of forward then inverse.
  double norm() const { return kind == AxisKind::Periodic ? n : 2.0 * (kind == AxisKind::DirichletBoth ? n + 1 : n); }
  fftw_r2r_kind forward() const {
    return kind == AxisKind::Periodic ? FFTW_R2HC : kind == AxisKind::DirichletBoth ? FFTW_RODFT00 : FFTW_RODFT01;
  }
  fftw_r2r_kind inverse() const {
    return kind == AxisKind::Periodic ? FFTW_HC2R : kind == AxisKind::DirichletBoth ? FFTW_RODFT00 : FFTW_RODFT10;
  }
};

class MeshSolver final : public FieldSolver {
 public:
  MeshSolver(const Axis axes[3], MeshParameters par) : par_(par) {
    for (int k = 0; k < 3; ++k) axis_[k] = axes[k];
    const std::size_t total = static_cast<std::size_t>(axis_[0].n) * axis_[1].n * axis_[2].n;
    grid_ = fftw_alloc_real(total);
    green_.resize(total);
    const double norm = axis_[0].norm() * axis_[1].norm() * axis_[2].norm();
    for (int a = 0; a < axis_[0].n; ++a)
      for (int b = 0; b < axis_[1].n; ++b)
        for (int c = 0; c < axis_[2].n; ++c) {
          const double k2 = std::pow(axis_[0].wavenumber(a), 2) + std::pow(axis_[1].wavenumber(b), 2) +
                            std::pow(axis_[2].wavenumber(c), 2);
          green_[index(a, b, c)] = k2 > 0 ? 1.0 / (kVacuumPermittivity * k2 * norm) : 0.0;  // no zero mode
        }
    // FFTW_ESTIMATE: the same plan, and so the same round-off, on every run
    forward_ = fftw_plan_r2r_3d(axis_[2].n, axis_[1].n, axis_[0].n, grid_, grid_, axis_[2].forward(),
                                axis_[1].forward(), axis_[0].forward(), FFTW_ESTIMATE);
    inverse_ = fftw_plan_r2r_3d(axis_[2].n, axis_[1].n, axis_[0].n, grid_, grid_, axis_[2].inverse(),
                                axis_[1].inverse(), axis_[0].inverse(), FFTW_ESTIMATE);
  }
  ~MeshSolver() override {
    fftw_destroy_plan(forward_);
    fftw_destroy_plan(inverse_);
    fftw_free(grid_);
  }
  MeshSolver(const MeshSolver &) = delete;
  MeshSolver &operator=(const MeshSolver &) = delete;

  bool grid(GridView &g) const override {
    for (int k = 0; k < 3; ++k) {
      // unknown j is lattice node m = j + 1 on a Dirichlet axis, m = j on a periodic one
      const double first = axis_[k].kind == AxisKind::Periodic ? 0.0 : 1.0;
      g.origin[k] = axis_[k].lo + shift_[k] + first * axis_[k].h;
      g.spacing[k] = axis_[k].h;
      g.n[k] = axis_[k].n;
    }
    g.potential = grid_;
    return true;
  }

  double compute(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override {
    e.assign(p.size(), Vec3{});
    // the grid moves with the container: take its shift from the conducting planes' positions
    shift_ = Vec3{};
    if (!planes.empty()) shift_ = planes_shift(planes);
    spread(p);
    fftw_execute(forward_);
    const std::size_t total = green_.size();
    for (std::size_t k = 0; k < total; ++k) grid_[k] *= green_[k];
    fftw_execute(inverse_);
    gather(p, e);
    short_range(p, planes, e);
    return 0.0;
  }

 private:
  std::size_t index(int a, int b, int c) const {
    return (static_cast<std::size_t>(c) * axis_[1].n + b) * axis_[0].n + a;
  }

  Vec3 planes_shift(const std::vector<ConductingPlane> &planes) const {
    // a conducting face's offset from its rest position along its normal
    Vec3 s;
    for (const auto &pl : planes)
      for (int k = 0; k < 3; ++k)
        if (std::fabs(pl.normal[k]) > 0.5 && axis_[k].kind != AxisKind::Periodic) {
          // the faces sit at lo (normal +) or at lo + length (normal -)
          const double rest = pl.normal[k] > 0 ? axis_[k].lo : axis_[k].lo + axis_[k].length;
          s[k] = pl.point[k] - rest;
        }
    return s;
  }

  // 1D Gaussian weights of one particle along one axis: lattice start index and 2w weights.
  void weights(int k, double x, int &start, double *w, double *dw) const {
    const Axis &ax = axis_[k];
    const double u = (x - ax.lo - shift_[k]) / ax.h;
    const int base = static_cast<int>(std::floor(u));
    const int width = par_.stencil;
    start = base - width + 1;
    const double s2 = 1.0 / (4 * par_.alpha * par_.alpha);
    const double c = 1.0 / std::sqrt(2 * std::numbers::pi * s2);
    for (int m = 0; m < 2 * width; ++m) {
      const double d = (start + m - u) * ax.h;  // node minus particle
      w[m] = c * std::exp(-d * d / (2 * s2));
      dw[m] = w[m] * d / s2;
    }
  }

  // fn(node, sign, w, dw_x, dw_y, dw_z) for every grid node in the Gaussian stencil of a point:
  // w the Gaussian weight, dw its derivatives along each axis (node minus point over s^2),
  // sign -1 where the node is an odd image across a Dirichlet face.
  template <typename Fn>
  void for_each_node(const Vec3 &x, Fn &&fn) const {
    const int width = 2 * par_.stencil;
    double wx[64], wy[64], wz[64], dwx[64], dwy[64], dwz[64];
    int sx, sy, sz;
    weights(0, x.x, sx, wx, dwx);
    weights(1, x.y, sy, wy, dwy);
    weights(2, x.z, sz, wz, dwz);
    for (int c = 0; c < width; ++c) {
      double sgn_c;
      const int jc = axis_[2].map(sz + c, sgn_c);
      if (jc < 0) continue;
      for (int b = 0; b < width; ++b) {
        double sgn_b;
        const int jb = axis_[1].map(sy + b, sgn_b);
        if (jb < 0) continue;
        for (int a = 0; a < width; ++a) {
          double sgn_a;
          const int ja = axis_[0].map(sx + a, sgn_a);
          if (ja < 0) continue;
          fn(index(ja, jb, jc), sgn_a * sgn_b * sgn_c, wx[a] * wy[b] * wz[c], dwx[a] * wy[b] * wz[c],
             wx[a] * dwy[b] * wz[c], wx[a] * wy[b] * dwz[c]);
        }
      }
    }
  }

  void spread(const Particles &p) {
    std::fill(grid_, grid_ + green_.size(), 0.0);
    // serial: every run adds the same numbers in the same order
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double q = p.charge[i];
      if (q == 0) continue;
      for_each_node(p.x[i], [&](std::size_t node, double sign, double w, double, double, double) {
        grid_[node] += q * sign * w;
      });
    }
  }

  void gather(const Particles &p, std::vector<Vec3> &e) const {
    const double h3 = axis_[0].h * axis_[1].h * axis_[2].h;
    for_each_index(static_cast<std::int64_t>(p.size()), [&](std::int64_t ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      Vec3 field;
      // E = -grad_X of the gathered potential; d/dX of g(x_n - X) is g (x_n - X) / s^2
      for_each_node(p.x[i], [&](std::size_t node, double sign, double, double dx, double dy, double dz) {
        const double phi = grid_[node] * sign;
        field.x -= phi * dx;
        field.y -= phi * dy;
        field.z -= phi * dz;
      });
      e[i] = h3 * field;
    });
  }

  // The erfc part: each particle sums its neighbours within r_c, and the images of
  // its neighbours in the conducting faces within r_c of it (reflections across
  // any set of the nearby faces, one per axis).
  void short_range(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) {
    const double rc = par_.cutoff, rc2 = rc * rc, alpha = par_.alpha;
    const double two_alpha_over_sqrt_pi = 2 * alpha / std::sqrt(std::numbers::pi);
    bin(p);
    auto term = [&](const Vec3 &d, double q) {
      const double r2 = norm2(d);
      if (r2 >= rc2 || r2 == 0) return Vec3{};
      const double r = std::sqrt(r2);
      const double mag = kCoulomb * q * (std::erfc(alpha * r) / r2 + two_alpha_over_sqrt_pi * std::exp(-alpha * alpha * r2) / r);
      return (mag / r) * d;
    };
    for_each_index(static_cast<std::int64_t>(p.size()), [&](std::int64_t ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      Vec3 field;
      // reflections across any subset of the conducting planes within r_c of the particle
      int near[6];
      int nnear = 0;
      for (std::size_t k = 0; k < planes.size() && nnear < 6; ++k)
        if (dot(p.x[i] - planes[k].point, planes[k].normal) < rc) near[nnear++] = static_cast<int>(k);
      for (int mask = 0; mask < (1 << nnear); ++mask) {
        // the reflection R of the chosen planes; neighbours j of R(X_i) give images R(X_j) near X_i
        Vec3 y = p.x[i];
        double sign = 1;
        for (int b = 0; b < nnear; ++b)
          if (mask & (1 << b)) {
            const auto &pl = planes[static_cast<std::size_t>(near[b])];
            y = y - 2 * dot(y - pl.point, pl.normal) * pl.normal;
            sign = -sign;
          }
        for_each_near(y, [&](std::size_t j) {
          if (mask == 0 && j == i) return;
          if (p.charge[j] == 0) return;
          Vec3 img = p.x[j];
          for (int b = nnear - 1; b >= 0; --b)
            if (mask & (1 << b)) {
              const auto &pl = planes[static_cast<std::size_t>(near[b])];
              img = img - 2 * dot(img - pl.point, pl.normal) * pl.normal;
            }
          field += term(minimum_image(p.x[i] - img), sign * p.charge[j]);
        });
      }
      e[i] += field;
    });
  }

  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k)
      if (axis_[k].kind == AxisKind::Periodic) {
        const double L = axis_[k].length;
        d[k] -= L * std::round(d[k] / L);
      }
    return d;
  }

  // cells of size >= r_c over the particles' bounding box
  void bin(const Particles &p) {
    lo_ = Vec3{1e300, 1e300, 1e300};
    Vec3 hi{-1e300, -1e300, -1e300};
    for (const auto &x : p.x)
      for (int k = 0; k < 3; ++k) {
        lo_[k] = std::min(lo_[k], x[k]);
        hi[k] = std::max(hi[k], x[k]);
      }
    for (int k = 0; k < 3; ++k) {
      if (axis_[k].kind == AxisKind::Periodic) {
        lo_[k] = axis_[k].lo;
        nc_[k] = std::max(1, static_cast<int>(axis_[k].length / par_.cutoff));
        cell_[k] = axis_[k].length / nc_[k];
      } else {
        nc_[k] = std::max(1, static_cast<int>((hi[k] - lo_[k]) / par_.cutoff) + 1);
        cell_[k] = std::max(par_.cutoff, (hi[k] - lo_[k]) / nc_[k] + 1e-12);
      }
    }
    const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
    start_.assign(ncell + 1, 0);
    cell_of_.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      cell_of_[i] = cell_index(p.x[i]);
      ++start_[static_cast<std::size_t>(cell_of_[i]) + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    members_.resize(p.size());
    std::vector<std::int64_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i) members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] = static_cast<int>(i);
  }
  int cell_coord(int k, double x) const {
    int c = static_cast<int>(std::floor((x - lo_[k]) / cell_[k]));
    if (axis_[k].kind == AxisKind::Periodic) return ((c % nc_[k]) + nc_[k]) % nc_[k];
    return std::clamp(c, 0, nc_[k] - 1);
  }
  int cell_index(const Vec3 &x) const {
    return (cell_coord(2, x.z) * nc_[1] + cell_coord(1, x.y)) * nc_[0] + cell_coord(0, x.x);
  }
  template <typename Fn>
  void for_each_near(const Vec3 &y, Fn &&fn) const {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      // a point outside the bounding box by more than r_c has no neighbours
      if (axis_[k].kind != AxisKind::Periodic && (y[k] < lo_[k] - par_.cutoff || y[k] > lo_[k] + nc_[k] * cell_[k] + par_.cutoff))
        return;
      c[k] = static_cast<int>(std::floor((y[k] - lo_[k]) / cell_[k]));
    }
    int seen[27], nseen = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int cc[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool ok = true;
          for (int k = 0; k < 3; ++k) {
            if (axis_[k].kind == AxisKind::Periodic) cc[k] = ((cc[k] % nc_[k]) + nc_[k]) % nc_[k];
            else if (cc[k] < 0 || cc[k] >= nc_[k]) ok = false;
          }
          if (!ok) continue;
          const int cell = (cc[2] * nc_[1] + cc[1]) * nc_[0] + cc[0];
          if (std::find(seen, seen + nseen, cell) != seen + nseen) continue;
          seen[nseen++] = cell;
          for (auto m = start_[static_cast<std::size_t>(cell)]; m < start_[static_cast<std::size_t>(cell) + 1]; ++m)
            fn(static_cast<std::size_t>(members_[static_cast<std::size_t>(m)]));
        }
  }

  MeshParameters par_;
  Axis axis_[3];
  double *grid_ = nullptr;
  std::vector<double> green_;
  fftw_plan forward_ = nullptr, inverse_ = nullptr;
  Vec3 shift_;
  // short-range cells
  Vec3 lo_;
  int nc_[3] = {1, 1, 1};
  double cell_[3] = {1, 1, 1};
  std::vector<std::int64_t> start_;
  std::vector<int> cell_of_, members_;
};

}  // namespace

std::unique_ptr<FieldSolver> make_mesh_solver(const Scenario &sc, double max_radius, MeshParameters *chosen) {
  const auto &c = sc.container;
  MeshParameters par;
  const double acc = sc.field_accuracy;
  par.cutoff = sc.field_cutoff > 0 ? sc.field_cutoff : 8 * max_radius;
  const double xi = std::sqrt(-std::log(acc));  // erfc(xi) ~ exp(-xi^2) = accuracy
  par.alpha = xi / par.cutoff;
  const double s = 1.0 / (2 * par.alpha);
  par.spacing = sc.grid_spacing * s;  // fine enough to sample the spread Gaussians
  // the stencil reaches where the Gaussian has fallen to the accuracy
  par.stencil = static_cast<int>(std::ceil(std::sqrt(-2 * std::log(acc)) * s / par.spacing)) + 1;
  if (par.stencil > 30) par.stencil = 30;

  // which faces conduct (grounded walls, electrodes); an open top does not
  auto conducting = [&](int k, int side) {
    if (k == 2 && side == 1 && c.open_top) return false;
    for (const auto &e : sc.electrodes)
      if (e.axis == k && e.side == side) return true;
    return (k < 2 ? c.side_electrical : c.electrical) == WallElectrical::Grounded;
  };
  // open faces move out by a padding over which the field of the confined charges decays
  double gap = 0;
  for (int k = 0; k < 3; ++k)
    if (!(k < 2 && c.periodic[k]) && conducting(k, 0) && conducting(k, 1)) gap = std::max(gap, c.size[k]);
  const double extent = std::max({c.size.x, c.size.y, c.size.z});
  par.padding = sc.field_padding.value_or(gap > 0 ? gap * std::log(1 / acc) / std::numbers::pi : extent);

  Axis axes[3];
  for (int k = 0; k < 3; ++k) {
    Axis &ax = axes[k];
    double lo = c.origin[k], len = c.size[k];
    if (k < 2 && c.periodic[k]) {
      ax.kind = AxisKind::Periodic;
      ax.n = std::max(4, static_cast<int>(std::ceil(len / par.spacing)));
    } else if (conducting(k, 0) && conducting(k, 1)) {
      ax.kind = AxisKind::DirichletBoth;
      ax.n = std::max(3, static_cast<int>(std::ceil(len / par.spacing)) - 1);
    } else if (conducting(k, 0)) {
      ax.kind = AxisKind::DirichletLow;
      len += par.padding;
      ax.n = std::max(3, static_cast<int>(std::ceil(len / par.spacing)));
    } else if (conducting(k, 1)) {
      throw Error(fmt::format("field.solver = \"mesh\": a conducting {}+ face with a non-conducting {}- face is not "
                              "handled in this version; make the {}- face conducting or insulating both",
                              "xyz"[k], "xyz"[k], "xyz"[k]),
                  sc.place_of("field.solver"), "field.solver");
    } else {
      ax.kind = AxisKind::DirichletBoth;
      lo -= par.padding;
      len += 2 * par.padding;
      ax.n = std::max(3, static_cast<int>(std::ceil(len / par.spacing)) - 1);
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
  return std::make_unique<MeshSolver>(axes, par);
}

}  // namespace tribo
