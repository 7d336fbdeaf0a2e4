#include "field/mesh_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "field/electrodes.hpp"
#include "field/mesh_solver_impl.hpp"
#include "parallel/comm.hpp"

namespace tribo {

bool MeshSolver::grid(GridView &g) const {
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

double MeshSolver::compute_part(const Particles &all, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                                const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) {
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

void MeshSolver::near_part(const Particles &all, const std::vector<std::size_t> &targets, const std::vector<ConductingPlane> &planes,
                           const std::vector<Vec3> &far, std::vector<Vec3> &e) {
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

// The smooth part: spread, solve, gather. Each rank spreads its own charges
// onto its brick (the nodes its particles' stencils touch), as integers in
// units of 2^-61 of the largest possible node charge, so that the sum at a node
// is exact in any order (rank, thread or particle); the bricks go to the slab
// owners, which transform their planes, transpose to rows, solve along z and
// transpose back; the bricks' potential comes back for the gather.
void MeshSolver::long_range(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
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
void MeshSolver::open_uniform_mode(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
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

Vec3 MeshSolver::planes_shift(const std::vector<ConductingPlane> &planes) const {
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

namespace {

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
