// One DEM run: owns the particles, walls, neighbour list and contact loops,
// and advances them by velocity Verlet. step() reads like the physics.
#pragma once
#include <cstdint>
#include <vector>

#include "contact/contact_forces.hpp"
#include "contact/pair_material.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"
#include "run/timestep.hpp"
#include "scenario/scenario.hpp"
#include "walls/motion.hpp"
#include "walls/wall.hpp"

namespace tribo {

struct Observables {
  double time = 0;
  double ke_translational = 0, ke_rotational = 0;  // J
  double com_height = 0;                           // m
  double top_height = 0;                           // m, highest particle top
  std::int64_t contacts_particle = 0, contacts_wall = 0;
  Vec3 container_offset;
  std::vector<double> wall_normal_force;  // N, pushing on each wall
};

class Simulation {
 public:
  // Places the particles (or loads them from the scenario's CSV).
  explicit Simulation(const Scenario &sc);
  Simulation(const Scenario &sc, Particles particles);

  void step();
  // Lets the bed settle with the container at rest for `duration` (time stays 0).
  void settle(double duration);

  double time() const { return time_; }
  double dt() const { return dt_; }
  std::int64_t steps_done() const { return steps_; }
  const TimeStepReport &timestep_report() const { return timestep_; }
  const Particles &particles() const { return p_; }
  Particles &particles() { return p_; }
  const std::vector<Wall> &walls() const { return walls_; }
  std::vector<Vec3> wall_points() const;
  const ContainerMotion &motion() const { return motion_; }
  const NeighborList &neighbors() const { return list_; }
  const Scenario &scenario() const { return sc_; }
  const PairTable &pair_table() const { return pairs_; }
  Observables observe() const;

 private:
  void init();
  void update_walls();
  void compute_forces();
  void check_particles() const;

  const Scenario &sc_;
  Particles p_;
  PairTable pairs_;
  std::vector<Wall> walls_;
  std::vector<WallState> wall_states_;
  ContainerMotion motion_;
  Domain domain_;
  NeighborList list_;
  ContactForces contacts_;
  TimeStepReport timestep_;
  double dt_ = 0, time_ = 0;
  std::int64_t steps_ = 0;
  bool container_moving_ = true;
  double lost_below_ = 0, lost_above_ = 0;
};

}  // namespace tribo
