// One DEM run: owns the particles, walls, neighbour list and contact loops,
// and advances them by velocity Verlet. step() reads like the physics.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "contact/contact_forces.hpp"
#include "contact/pair_material.hpp"
#include "field/electrodes.hpp"
#include "io/binary.hpp"
#include "field/field_solver.hpp"
#include "field/image_order.hpp"
#include "field/mesh_solver.hpp"
#include "field/refresh_criterion.hpp"
#include "flow/flow.hpp"
#include "core/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "parallel/comm.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/exchange.hpp"
#include "particles/particles.hpp"
#include "run/field_state.hpp"
#include "run/timestep.hpp"
#include "scenario/scenario.hpp"
#include "walls/motion.hpp"
#include "walls/wall.hpp"

namespace tribo {

// Where this rank's time went (s), for the scaling model: the rest of a step is
// the contact and integration work.
struct StepTimes {
  double exchange = 0;  // ghost refresh every step, and the agreements between ranks
  double rebuild = 0;   // migration, ghosts and the neighbour list at each build
  double field = 0;     // the granules' field (gathering the charges and solving)
};

struct Observables {
  double time = 0;
  double ke_translational = 0, ke_rotational = 0;  // J
  double com_height = 0;                           // m
  double top_height = 0;                           // m, highest particle top
  std::int64_t contacts_particle = 0, contacts_wall = 0;
  Vec3 container_offset;
  std::vector<double> wall_normal_force;  // N, pushing on each wall
  std::vector<double> wall_charge;        // C, taken by each wall from the particles so far
  double particle_charge = 0;             // C, sum over the particles
  double charge_to_ground = 0;            // C, lost by charge relaxation so far
  double max_surface_field = 0;           // V/m, largest |q| / (4 pi eps0 R^2) + |E at the centre|
  double field_energy = 0;                // J, of the charges in each other's and the images' field
};

// When settling ends: at rest, or at the latest after max_time (s). At rest: the mean over
// the grains of each one's kinetic energy (translational and rotational) in units of its own
// m g d stays below rest_energy at every check (each tenth of the window) for a whole window (s).
struct SettleCriteria {
  double max_time = 0;
  double rest_energy = 0;  // 0: settle for max_time
  double window = 0;
  // settling's own mechanics, none from time zero: its step (0: the run's), and the decay time
  // of the grains' motion once the mean energy is below 100 rest_energy (0: none)
  double dt = 0;
  double quench = 0;
};

struct SettleReport {
  enum class End { AtRest, MaxTime, Interrupted };
  End end = End::MaxTime;
  double time = 0;           // s settled
  double energy_ratio = 0;   // the mean kinetic energy per grain in units of its m g d, at the last check
  double energy = 0;         // J, the mean kinetic energy per grain then
  double threshold = 0;      // J, rest_energy times the grains' mean m g d
};

// The whole run as the outputs see it: every rank's particles gathered on the
// root in id order (elsewhere empty), with their wall contacts and the counts.
struct RunState {
  Particles particles;
  std::vector<WallSlot> wall_slots;  // index i * walls + w
  CollisionCounts collisions;        // summed over the ranks
  std::int64_t contacts_particle = 0;
};

// Under MPI each rank holds the particles in its region (the owned ones, first
// in particles()) and ghost copies of its neighbours' near its edge (after
// them). Every call below that says "collective" must be made on every rank.
// The step is in simulation.cpp; setting up in simulation_setup.cpp, the state as a
// whole (gather, checkpoints) in simulation_state.cpp, the charges' field in
// simulation_field.cpp, settling in settle.cpp, the observables in observe.cpp.
class Simulation {
 public:
  // The scenario is taken by value and kept, read-only: a Simulation stands alone whatever
  // becomes of the caller's (a temporary, or a Python object a binding lets go of), and no
  // one changes it under a run. A shared pointer would save one copy, small beside the
  // particles, at the price of a second owner to keep in step with.
  // Places the particles (or loads them from the scenario's CSV).
  explicit Simulation(Scenario sc);
  Simulation(Scenario sc, Particles particles);
  // Continues from a checkpoint's payload, as written by save(), on any rank count.
  Simulation(Scenario sc, ByteReader &checkpoint);
  // Not copied or moved: the contact loops hold callbacks into this object.
  Simulation(const Simulation &) = delete;
  Simulation &operator=(const Simulation &) = delete;
  // Collective; the root's writer gets the payload.
  void save(ByteWriter &w) const;

  // One step. `next_follows`: the caller promises to call step() again before it
  // reads or changes anything; the next step's first half kick and drift are then
  // done in this step's last pass over each block, while it is in the cache (the
  // same arithmetic, so the same bits). Until that next step the state is between
  // two steps: ahead() is true and gather() and save() refuse.
  void step(bool next_follows = false);
  bool ahead() const { return ahead_; }
  // Lets the bed settle with the container at rest, until at rest or for max_time
  // (time stays 0), no charge exchanged. Collective. `stop` is asked after each step
  // (a signal): then it ends at once, ahead() maybe true, the state fit for no checkpoint.
  // `each_step(s, n)`, if given, after each step s of at most n, on every rank.
  SettleReport settle(const SettleCriteria &c, const std::function<bool()> &stop = {},
                      const std::function<void(std::int64_t, std::int64_t)> &each_step = {});
  void settle(double duration) { settle(SettleCriteria{duration, 0, 0}); }

  double time() const { return time_; }
  double dt() const { return dt_; }
  std::int64_t steps_done() const { return steps_; }
  const TimeStepReport &timestep_report() const { return timestep_; }
  // This rank's particles: the owned ones [0, owned()), then the ghosts.
  const Particles &particles() const { return p_; }
  Particles &particles() { return p_; }
  std::size_t owned() const { return n_owned_; }
  const Decomposition &decomposition() const { return decomp_; }
  const Comm &comm() const { return comm_; }
  // Particles this rank sent to another since the start (not counting the first distribution).
  std::int64_t migrations() const { return migrations_; }
  std::size_t ghosts() const { return p_.size() - n_owned_; }
  const StepTimes &times() const { return times_; }
  // Whole refreshes of the granules' field since the start of this process (not saved).
  std::int64_t field_refreshes() const { return field_refreshes_; }
  const FieldRefresh &field_refresh() const { return refresh_; }
  // Collective: everything gathered on the root.
  RunState gather() const;
  const std::vector<Wall> &walls() const { return walls_; }
  std::vector<Vec3> wall_points() const;
  const ContainerMotion &motion() const { return motion_; }
  const NeighborList &neighbors() const { return list_; }
  const Scenario &scenario() const { return sc_; }
  const PairTable &pair_table() const { return pairs_; }
  Observables observe(const RunState &state) const;  // on the root
  std::vector<double> wall_charges(const RunState &state) const;  // C, taken by each wall so far; on the root
  Observables observe() const { return observe(gather()); }  // collective; on one rank, everything
  const ContactForces &contacts() const { return contacts_; }
  ContactForces &contacts() { return contacts_; }  // (the tests set the schedule's policy through it)
  // the mesh solver's cut-off and grid as chosen (none for other solvers)
  const std::optional<MeshParameters> &mesh_parameters() const { return field_.mesh; }
  // Collective: under MPI the mesh's grid is assembled on the root for field_grid().
  void prepare_grid_output();
  // The field solver's grid, when it has one (the mesh solver, for output).
  bool field_grid(GridView &g) const { return solver_ && solver_->grid(g); }
  // The field solver's choices and their cost for this many particles in all, for the
  // set-up report (lines; empty when there is nothing to say).
  std::string field_report(std::int64_t particles) const;
  // The external field (electrodes, uniform) at x now.
  Vec3 external_field(const Vec3 &x) const { return external_.at(x, time_); }
  double external_potential(const Vec3 &x) const { return external_.potential(x, time_); }
  // Particles, walls and ground together hold the charge they held at the start;
  // throws Error (on every rank) when that drifts past round-off. Collective.
  void check_charge_conservation(const RunState &state) const;
  void check_charge_conservation() const { check_charge_conservation(gather()); }
  double total_charge(const RunState &state) const;  // on the root
  double total_charge() const { return total_charge(gather()); }
  // Between steps (not ahead()), in one process: the owned particles' charges (C) or velocities
  // (m/s), in storage order, as a caller sets them (the Python module). Charges put on this way
  // are brought in from outside: the charge accounts take the change, so conservation still holds.
  // Each value must be finite; the forces of the new state are those of the next step.
  void set_charges(const double *q);
  void set_velocities(const Vec3 *v);
  // The grains fed and departed so far (the same on every rank).
  const Flow &flow() const { return flow_; }
  // particles on all ranks now, and the particles of each step since this process began, summed
  std::int64_t population() const { return population_; }
  std::int64_t particle_steps() const { return particle_steps_; }

 private:
  void init(bool fresh, std::vector<WallSlot> slots, std::vector<PairContact> contacts);
  // histories from `contacts` (by id), or, where null, from the list as it is (one process: nothing migrates)
  void distribute(std::vector<PairContact> *contacts, bool rebalance, std::vector<WallSlot> *slots = nullptr);
  // grains coming and going (simulation_flow.cpp): after the drift, whether any leave by an
  // outlet or a feeder is due; at the build, the lost found, the leavers out and the fed grains in, with their wall slots
  bool find_departures();
  void find_lost();  // at a build
  bool outside_container(const Vec3 &x) const;
  void change_population(std::vector<WallSlot> &slots);
  void remove_leavers(std::vector<WallSlot> &slots);
  void feed(std::vector<WallSlot> &slots);
  struct NearGrain {
    Vec3 x;
    double r;
  };
  std::vector<NearGrain> near_inlets() const;  // collective
  bool fits(const Vec3 &x, double r, const std::vector<NearGrain> &near) const;  // clear of grains and walls
  void admit(Feeder &f, const FedGrain &g, const Vec3 &at, std::vector<WallSlot> &slots);  // with its accounts
  void update_walls();
  // The field when due, then the contact pass; `kick`: then the second half kick.
  // `drift_next` (with `kick`): then the next step's first half kick and drift too.
  void compute_forces(bool kick, bool drift_next = false);
  // the steps of step(), in order
  bool kick_and_drift();  // true: a particle moved far enough for a new list
  void refresh_or_rebuild(bool moved);
  // `first`: the whole field, whatever the criterion says (at the start, after settling)
  void update_field_if_due(bool first = false);
  Vec3 container_offset() const;  // now (zero while settling)
  // the contact forces and charging at the current positions, each run of particles ended by StepEnd
  void contact_pass(bool kick, bool drift_next);
  void check_charges();
  std::optional<Error> particle_problem() const;
  // The settling check's figures now: sets energy_ratio, energy and threshold (m g d from |g|, else 9.81)
  void settle_energy(SettleReport &r, double rest_energy) const;
  // the step, and with it the charges' relaxation per step
  void use_step(double dt);
  double charging_field_scale() const;  // V/m, the floor of the field refresh's error (FieldRefresh)
  void relax_charges();
  std::optional<Error> charge_problem() const;
  bool runaway(std::size_t i) const;  // particle i's charge is past what a grain can hold
  std::optional<Error> contact_problem(const ContactStats &stats) const;
  // The field solver the scenario asks for (none, direct or mesh), with the conducting walls chosen.
  void make_field_solver(double rmax);
  void update_field(bool near_only = false);
  std::vector<ConductingPlane> rest_planes() const;  // the imaged walls, the container at rest
  std::string direct_report(std::int64_t particles) const;  // the direct sum's images and their cost
  void follow_particles_top();

  const Scenario sc_;  // first: the members after it are made from it
  const Comm &comm_ = Comm::world();
  Particles p_;
  std::size_t n_owned_ = 0;
  Decomposition decomp_;
  ParticleExchange exchange_;
  CellLayout layout_;
  double reach_ = 0;                 // ghosts within this of a region (m): the neighbour cut-off
  std::int64_t balanced_at_ = 0;     // step of the last rebalance
  std::int64_t migrations_ = 0;
  StepTimes times_;
  PairTable pairs_;
  std::vector<Wall> walls_;
  std::vector<WallState> wall_states_;
  ContainerMotion motion_;
  Domain domain_;
  NeighborList list_;
  ContactForces contacts_;
  TimeStepReport timestep_;
  double dt_ = 0, time_ = 0;
  double quench_ = 0;  // s, settling's (StepEndSetup::quench)
  std::int64_t steps_ = 0;
  bool container_moving_ = true;
  bool ahead_ = false;               // the next step's drift is done (see step())
  bool moved_far_ = false;           // and in it a particle moved far enough to need a new list
  // the lowest owned particle whose charge ran away in the last step's forces (else StepEnd::kNone)
  std::int64_t runaway_ = std::numeric_limits<std::int64_t>::max();
  double lost_below_ = 0, lost_above_ = 0;
  double lost_lo_[2] = {0, 0}, lost_hi_[2] = {0, 0};  // x and y
  bool relaxing_ = false;
  std::vector<double> relax_factor_;  // per material, exp(-dt / tau)
  double initial_charge_ = 0;
  ExternalField external_;
  std::vector<Vec3> external_at_;  // the external field at each centre, where it varies in space (not saved: derived)
  std::unique_ptr<FieldSolver> solver_;
  bool field_gradient_ = false;  // the solver gives the field's gradient too (charging reads it)
  std::optional<ImageOrderChoice> image_order_;  // the direct sum's, when chosen from the accuracy
  FieldRefresh refresh_;  // when the field is due (its reference state: the particles' x_field, charge_field)
  FieldState field_;  // the mesh's grids, and under MPI the charges gathered for the solver
  std::vector<ConductingPlane> planes_;
  double field_energy_ = 0;
  std::int64_t field_refreshes_ = 0;
  Flow flow_;
  std::int64_t population_ = 0, particle_steps_ = 0;
  std::vector<bool> flow_warned_;  // per feeder: said it found no room (not saved)
  bool lost_warned_ = false;       // said a grain was lost (not saved)
};

}  // namespace tribo
