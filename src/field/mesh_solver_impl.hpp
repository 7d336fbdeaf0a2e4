// The class behind make_mesh_solver (mesh_solver.hpp), private to the files that define its parts:
//   mesh_solver.cpp     the grid's choice (make_mesh_solver, default_cutoff) and one evaluation's steps
//   mesh_green.cpp      the Green's function, the solve along z, the self-force table
//   mesh_stencils.cpp   the B-spline stencils: the brick they touch, the spread, the gather, the gradient
//   mesh_exchange.cpp   under MPI: the bricks to the slabs' owners and back, the transposes, the grid's gather
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "field/bspline.hpp"
#include "field/field_solver.hpp"
#include "field/grid_transform.hpp"
#include "field/mesh_axis.hpp"
#include "field/mesh_rows.hpp"
#include "field/mesh_solver.hpp"
#include "field/short_range.hpp"

namespace tribo {

class Comm;

// The stencil of a point along one axis: unknown index (-1 where phi = 0) with
// the image sign folded into the weights w and their derivatives dw (per metre).
struct AxisStencil {
  int node[kMaxOrder];
  double w[kMaxOrder], dw[kMaxOrder];
};

class MeshSolver final : public FieldSolver {
 public:
  // comm: the ranks that share the grid (null or one rank: all of it here)
  MeshSolver(const Axis axes[3], MeshParameters par, const PeriodicAxes &periodic, const Comm *comm,
             bool self_table = true);
  ~MeshSolver() override;
  MeshSolver(const MeshSolver &) = delete;
  MeshSolver &operator=(const MeshSolver &) = delete;

  bool grid(GridView &g) const override;
  void gather_grid() override;
  double compute_part(const Particles &all, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                      const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override;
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
                 const std::vector<Vec3> &far, std::vector<Vec3> &e) override;

 private:
  // one evaluation (mesh_solver.cpp)
  void long_range(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                  std::vector<Vec3> &e);
  void open_uniform_mode(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                         std::vector<Vec3> &e);
  Vec3 planes_shift(const std::vector<ConductingPlane> &planes) const;

  // the spectral solve (mesh_green.cpp)
  int kernel_extent(int k) const;
  std::size_t kernel_index(int a, int b, int c) const;
  std::vector<double> kernel_transform() const;
  void solve_rows();
  static constexpr int kSelfSamples = 64;  // cell fractions the self-force table holds
  void tabulate_self_force();
  void correct_self_force(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const;

  // the stencils (mesh_stencils.cpp)
  void find_brick(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets);
  void stencil(int k, double x, AxisStencil &s) const;
  template <int P>
  MeshStencil mesh_stencil(const AxisStencil &sx, const AxisStencil &sy, const AxisStencil &sz, int c0, int c1) const;
  void spread(const Particles &p, const std::vector<std::size_t> &mine);
  void gather(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const;
  template <int P>
  void gather_of_order(const Particles &p, const std::vector<std::size_t> &targets, std::vector<Vec3> &e) const;
  void far_gradient(const Particles &p, const std::vector<std::size_t> &targets);
  template <int P>
  void second_derivatives(int k, double x, double *dd) const;
  template <int P>
  void gather_gradient_of_order(const Particles &p, const std::vector<std::size_t> &targets);

  // the grid between ranks (mesh_exchange.cpp)
  static void integers_to_charges(double *plane, std::size_t n, const void *inv);
  int brick_planes(const int *bk, std::size_t r, int &z0, int &z1) const;
  void bricks_to_slabs();
  void transpose(bool to_rows);
  void potential_to_brick();
  std::size_t brick_size() const {
    return static_cast<std::size_t>(brick_hi_[0] - brick_lo_[0]) * (brick_hi_[1] - brick_lo_[1]) *
           (brick_hi_[2] - brick_lo_[2]);
  }
  std::size_t brick_index(int a, int b, int c) const {
    return (static_cast<std::size_t>(c - brick_lo_[2]) * (brick_hi_[1] - brick_lo_[1]) + (b - brick_lo_[1])) *
               (brick_hi_[0] - brick_lo_[0]) + (a - brick_lo_[0]);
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

}  // namespace tribo
