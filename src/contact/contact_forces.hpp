// The contact loops: particle pairs from the neighbour list, then walls.
// The law (Hertz-Mindlin or linear) is a template parameter, chosen once per
// step outside the loops. Pair results are written per pair and gathered per
// particle in list order, which keeps the sums independent of thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "contact/laws/contact_geometry.hpp"
#include "contact/pair_material.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"
#include "walls/wall.hpp"

namespace tribo {

// Where each wall is and moves at this step.
struct WallState {
  Vec3 point, velocity;
};

struct ContactStats {
  double max_overlap_ratio = 0;  // delta / min(R_i, R_j), largest this step
  std::int64_t worst_particle = -1;
  std::int64_t through_wall_particle = -1;  // a centre behind a wall (index), or -1
  int through_wall = -1;
};

class ContactForces {
 public:
  void configure(ContactModel model, const PairTable *pairs) { model_ = model; pairs_ = pairs; }
  void resize_walls(std::size_t n_particles, std::size_t n_walls);

  // Fills p.f and p.t with the contact forces and torques (overwriting them).
  ContactStats compute(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                       const std::vector<WallState> &wall_states, double dt);

  std::int64_t contacts_with_walls() const;
  Vec3 wall_force(std::size_t w) const;    // force on wall w (N), summed in particle order

  // per (wall, particle) history and last force on the particle, index w * n + i
  std::vector<ContactHistory> wall_history_;
  std::vector<Vec3> wall_force_;

 private:
  template <typename Law>
  void pairs(Particles &p, NeighborList &list, const Domain &domain, double dt, ContactStats &stats);
  template <typename Law>
  void particles_and_walls(Particles &p, const NeighborList &list, const std::vector<Wall> &walls,
                           const std::vector<WallState> &ws, double dt, ContactStats &stats);

  ContactModel model_ = ContactModel::HertzMindlin;
  const PairTable *pairs_ = nullptr;
  std::size_t n_particles_ = 0, n_walls_ = 0;
  struct PairResult {
    Vec3 f, ti, tj;
  };
  std::vector<PairResult> result_;
};

}  // namespace tribo
