// The field of the granules' own charges (docs/model.md section 5), behind one
// interface that the force loop and the charging law both use: it fills, for
// every particle, the field at its centre from all other charges and from the
// images in conducting planes (its own image included; its own charge not).
#pragma once
#include <memory>
#include <vector>

#include "core/vec3.hpp"
#include "particles/particles.hpp"

namespace tribo {

// A grounded conducting plane: a point on it and its unit normal.
struct ConductingPlane {
  Vec3 point, normal;
};

// The potential a grid solver holds after compute(): node (a, b, c) sits at
// origin + (a, b, c) * spacing; its value at index (c' * n[1] + b') * n[0] + a',
// where a' = a, or n[0] - 1 - a along a reversed axis (and so on).
struct GridView {
  Vec3 origin;
  double spacing[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};
  bool reversed[3] = {false, false, false};  // values stored from the highest node down along this axis
  const double *potential = nullptr;  // V, of the smoothed charges (the long-range part)
};

class FieldSolver {
 public:
  virtual ~FieldSolver() = default;
  // The grid of a mesh solver, for output; none for others.
  virtual bool grid(GridView &) const { return false; }
  // e[i] = field at particle i's centre (V/m), for i in `targets`, from every
  // charge of `all` (x and charge, the same on every rank, in id order) and the
  // images; e is sized like `all`. `mine` are the charges this rank spreads (each
  // charge is spread by one rank). Returns the electrostatic energy (J) of the
  // charges `mine` in their images' field and each other's. Collective under MPI
  // for a distributed solver.
  virtual double compute_part(const Particles &all, const std::vector<std::size_t> &mine,
                              const std::vector<std::size_t> &targets, const std::vector<ConductingPlane> &planes,
                              std::vector<Vec3> &e) = 0;
  // One process: every particle's field, and the whole energy.
  double compute(const Particles &p, const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) {
    std::vector<std::size_t> every(p.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    return compute_part(p, every, every, planes, e);
  }
  // Under MPI, a solver whose field at a point needs only the charges within
  // this distance of it (besides what it shares on its own): the others need not
  // be in `all`. Zero: it needs every charge.
  virtual double reach() const { return 0.0; }
  // The count of charges and the largest |charge| over every rank, when `all`
  // holds only some of them.
  virtual void set_totals(std::size_t count, double largest) { (void)count; (void)largest; }
  // Collective: a distributed solver assembles its grid on the root for grid().
  virtual void gather_grid() {}
  // A solver that splits the field into a smooth far part and a short-range near
  // part: after compute_part, far_part() holds the far part at every particle of
  // `all` (null for a solver that does not split).
  virtual const std::vector<Vec3> *far_part() const { return nullptr; }
  // After compute_part or near_part: the gradient of the field (d E_a / d x_b) at
  // every target, indexed like `all`, for a solver that gives it (else null). The
  // field at a contact point is interpolated with it (charging/contact_field.hpp).
  virtual const std::vector<Sym3> *gradient() const { return nullptr; }
  // Asks for the gradient too (when charging reads the field at contact points).
  virtual void want_gradient(bool) {}
  // e[i] = far[i] + the near part now, for i in `targets` (far indexed like `all`).
  virtual void near_part(const Particles &all, const std::vector<std::size_t> &targets,
                         const std::vector<ConductingPlane> &planes, const std::vector<Vec3> &far, std::vector<Vec3> &e) {
    (void)far;
    std::vector<std::size_t> every(all.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    compute_part(all, every, targets, planes, e);  // no split: the whole field
  }
};

// Exact O(N^2) Coulomb sum in free space plus the images of the given planes
// (charges of sign (-1)^order), as `series` takes them (field/image_order.hpp).
struct ImageSeries;
std::unique_ptr<FieldSolver> make_direct_solver(const ImageSeries &series);

// The image charges of a point charge at x (charge multipliers +1 / -1), in
// reflection order up to `order`, without repeats.
struct Image {
  Vec3 x;
  double sign;
  int order;  // reflections that reach it
};
std::vector<Image> images_of(const Vec3 &x, const std::vector<ConductingPlane> &planes, int order);

}  // namespace tribo
