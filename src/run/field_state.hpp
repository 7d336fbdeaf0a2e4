// What the field solver needs besides itself and the particles: the mesh's grid in use and
// the one kept beside it, and under MPI the charges gathered for the solver in id order, as
// one process holds them, with the field it gives there.
#pragma once
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "field/field_solver.hpp"
#include "field/mesh_solver.hpp"
#include "core/domain.hpp"
#include "parallel/comm.hpp"
#include "parallel/decomposition.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

class FieldState {
 public:
  // The mesh's cut-off and grid in use, when field.solver = "mesh" (else none).
  std::optional<MeshParameters> mesh;

  // The mesh for a bed whose top now asks for the grid of `cover` (mesh_cover): `solver`
  // becomes that grid's solver, and the one before is kept for a top that comes back.
  void cover(double cover, std::unique_ptr<FieldSolver> &solver, const Scenario &sc, const Comm &comm, bool gradient);

  // Under MPI, the charges `solver` needs from every rank, in id order: every charge or, for a
  // solver with a reach (the mesh), those within it of this rank's particles, which hold their
  // ghosts within `ghost_reach` of the region and move up to `skin` before the next build.
  void gather(FieldSolver &solver, const Particles &p, std::size_t n_owned, const Comm &comm,
              const Decomposition &decomp, const Domain &domain, double ghost_reach, double skin);
  // After gather(): the near part of the field (added to each particle's far part as it is),
  // and its gradient, at this rank's particles, ghosts included.
  void near_part(FieldSolver &solver, const std::vector<ConductingPlane> &planes, Particles &p);
  // After gather(): the whole field, its far part and its gradient at this rank's particles;
  // returns the energy of every charge, summed over the ranks in rank order. Collective.
  double compute(FieldSolver &solver, const std::vector<ConductingPlane> &planes, Particles &p, const Comm &comm);

 private:
  void copy_gradient(const FieldSolver &solver, Particles &p) const;  // the solver's, at this rank's particles

  std::unique_ptr<FieldSolver> spare_mesh_;  // the mesh of the cover before (a bed's top goes back and forth)
  MeshParameters spare_parameters_;
  Particles all_;                            // the gathered charges: id, x and charge
  std::vector<Vec3> all_field_, far_all_;    // the field at them, whole and far part
  std::vector<std::size_t> owned_, local_;   // where this rank's owned particles, and all of its particles, are in all_
};

}  // namespace tribo
