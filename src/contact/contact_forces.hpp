// The contact loops, with the charging sub-law at each contact. The law
// (Hertz-Mindlin or linear) and whether charge is exchanged are template
// parameters chosen once per step. Two passes over the particles:
//  1. each particle's row of the list (its higher-id partners, in id order) and
//     its walls, summed on the spot. What a pair gives the partner (force,
//     torque, dq) is added to the partner's running sum when this thread owns
//     the partner's whole column (all its lower-id partners), else stored in
//     list order;
//  2. the particles whose shares were stored add them, over their transposed
//     row, in id order.
// A partner's shares are summed from zero in its partners' id order either way
// (rows run in id order), then added to its own sum: the same bits whatever the
// thread count, and dq_j = -dq_i holds by construction.
#pragma once
#include <cstdint>

#include <functional>
#include <memory>

#include <omp.h>
#include <vector>

#include "charging/charging_law.hpp"
#include "contact/laws/contact_geometry.hpp"
#include "contact/pair_batch.hpp"
#include "contact/pair_material.hpp"
#include "contact/prefetch_choice.hpp"
#include "contact/range_steal.hpp"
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

struct ChargingSetup {
  bool enabled = false;
  ChargingLaw law;
  Vec3 external_field;         // V/m, electrodes and uniform field, at every contact this step
  const std::vector<Vec3> *external_at = nullptr;  // or, where it varies in space, at each particle's centre
  bool particle_field = false; // use Particles::efield (the other charges and images) at contacts
  bool field_gradient = false; // and Particles::efield_grad, to take it to the contact point
};

// Collisions by pair type: species a with species b (a <= b), then species s with wall w.
struct CollisionCounts {
  int n_species = 0, n_walls = 0;
  std::vector<std::int64_t> started, ended;
  std::vector<std::int64_t> peak_area_sum;  // of ended contacts, in units of kAreaUnit (exact, order-free)
  static constexpr double kAreaUnit = 1e-18;  // m^2
  int pair_type(int a, int b) const { return a <= b ? a * n_species + b : b * n_species + a; }
  int wall_type(int s, int w) const { return n_species * n_species + s * n_walls + w; }
  void resize(int ns, int nw);
  void add(const CollisionCounts &o);
};

// What a pair gives its partner: force and torque (the charge apart, only when charging).
struct PartnerShare {
  Vec3 f, t;
};

// Under MPI: the shares of the pairs shared with other ranks (dq: null when not charging).
using PartnerShareExchange = std::function<void(std::vector<PartnerShare> &, std::vector<double> *dq)>;

// One particle against one wall: the contact's history, the last force on the
// particle, and the charge the wall has taken from it so far.
struct WallSlot {
  ContactHistory h;
  Vec3 force;
  double charge = 0;
};

class ContactForces {
 public:
  void configure(ContactModel model, const PairTable *pairs, ChargingSetup charging, int n_species);
  void resize_walls(std::size_t n_particles, std::size_t n_walls);
  void set_charging(bool on) { charging_.enabled = on && charging_allowed_; }
  // Fixes the threads' first shares of the work (cumulative, threads + 1 of them from 0 to 1) instead
  // of following their pace: no result may depend on them (the tests check it). A thread that is
  // done still takes over the rest of a slower one's range (RangeSteal).
  void pin_split(std::vector<double> cut) { pace_.pinned = std::move(cut); }
  std::int64_t ranges_taken_over() const { return steal_->steals(); }  // over all passes so far
  // For the tests, on one thread: after every `blocks` blocks it claims, the thread takes over the rest
  // of its range from the lowest particle another thread could take, does it, and goes back to the
  // block it left, as a thread that is done would take it (but at once and in a set order). 0: never.
  void take_over_in_tests(int blocks) { test_take_over_every_ = blocks; }
  // Under MPI: sends the shares of the pairs computed here whose partner is a
  // ghost, and fills those computed by the ghosts' ranks (indexed like the list).
  void set_pair_exchange(PartnerShareExchange fn) { exchange_shares_ = std::move(fn); }
  void set_external_field(Vec3 e, const std::vector<Vec3> *at_particles = nullptr) {
    charging_.external_field = e;
    charging_.external_at = at_particles;
  }

  // Fills p.f and p.t of the owned particles (the list's first ones) with the
  // contact forces and torques (overwriting them) and adds the exchanged charges
  // to their p.charge. A pair whose lower-id member is a ghost is not computed
  // here: its share comes from that member's rank, through `set_pair_exchange`'s
  // function, called between the two passes. `done(b, e)`, when given, is called
  // once for each run [b, e) of owned particles whose forces and charges are
  // final, on the thread that finished them (for work on those particles alone
  // while they are in the cache: the body forces and the half kick).
  // Its f and t hold the run's contact forces and torques (f[k] for particle b + k), which it may
  // change; they are in p.f and p.t only when the run waited for pass 2, and else only if the hook
  // stores them there (a hook that spends them at once, on the kicks, need not: 48 B a particle less
  // to and from memory).
  using BlockDone = std::function<void(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t)>;
  ContactStats compute(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                       const std::vector<WallState> &wall_states, double dt, const BlockDone *done = nullptr);

  // charge wall w took from this rank's particles so far (C), summed in particle order
  double wall_charge(std::size_t w) const;
  // this rank's collisions (of the pairs whose lower-id member it owns, and of its particles with walls)
  const CollisionCounts &collisions() const { return collisions_; }
  void reset_collisions() { collisions_.resize(collisions_.n_species, collisions_.n_walls); }
  void set_collisions(const CollisionCounts &c);  // from a checkpoint (on one rank; zero on the others)
  // The owned particles changed: their wall contacts, particle-major.
  void set_owned(std::size_t n_owned, std::vector<WallSlot> slots);
  void set_wall_slots(std::vector<WallSlot> slots);

  std::size_t walls() const { return n_walls_; }
  // per (particle, wall), index i * walls() + w, for the owned particles
  std::vector<WallSlot> wall_slots_;

 private:
  // per owned particle, a bit per wall it touched at the last step (walls from the 8th on share the
  // last bit); a byte enum, since a char store could alias anything and make the loops reload
  enum class TouchedWalls : std::uint8_t {};
  static constexpr std::size_t kTouchBits = 8;
  std::vector<TouchedWalls> touched_;
  void mark_touched();

  // pass 1: rows and walls; and when `fuse`, pass 2 for the particles it left
  template <typename Law, bool Charging>
  void rows(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
            const std::vector<WallState> &ws, double dt, bool fuse, ContactStats &stats);
  struct BlockRange {
    std::int64_t begin, end;
  };
  template <bool Charging>
  void add_shares(Particles &p, const NeighborList &list);  // pass 2 for all, under MPI
  // a run's sums in pass 2, per thread: a run is often a few particles, and zeroing a whole block's
  // arrays at each (12 KB on the stack) took a fifth of pass 2
  struct RunSums {
    std::vector<Vec3> f, t;
    std::vector<double> dq;
  };
  std::vector<RunSums> run_sums_;
  template <bool Charging>
  void add_block(Particles &p, const NeighborList &list, std::int64_t b0, std::int64_t b1, RunSums &sums);
  template <typename Law>
  ContactStats run(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                   const std::vector<WallState> &ws, double dt);

  ContactModel model_ = ContactModel::HertzMindlin;
  const PairTable *pairs_ = nullptr;
  ChargingSetup charging_;
  bool charging_allowed_ = false;
  std::size_t n_particles_ = 0, n_walls_ = 0;
  int n_species_ = 1;
  // per pair of the list whose partner pass 2 serves: written at every step (zero out of contact, or by
  // the MPI exchange for a pair computed on another rank), so never zeroed
  std::vector<PartnerShare> share_;
  std::vector<double> share_dq_;     // the same, when charging: the charge the partner takes
  // per owned particle, served in pass 1: its partners' shares so far (zero between steps)
  std::vector<PartnerShare> sum_;
  std::vector<double> sum_dq_;
  std::vector<double> own_dq_;       // per owned particle: its rows' and walls' charge, until pass 2
  std::vector<std::vector<BlockRange>> deferred_;  // per thread: the runs of particles that wait for pass 2
  void update_balance(const NeighborList &list, std::size_t n_walls);
  std::vector<std::int64_t> balance_;  // the pass's work over [0, i), for the threads' ranges
  std::int64_t balance_builds_ = -1;   // the list build it was counted on
  int balance_age_ = 0;                // calls since
  // the threads' shares of the counted work, from their measured pace (no result depends on them)
  struct Pace {
    std::vector<double> rate, seconds, cut;
    std::vector<double> done;    // the share each thread did (with the ranges it took over), or -1: its cut's
    std::vector<double> pinned;  // when not empty, the cut
    void reset(int threads);
    void update(int threads);
    double reference(int threads) const;
  } pace_, pace_waiting_;  // the ranges of pass 1; the shares of the particles that wait for pass 2
  std::int64_t waiting_ = 0;  // how many waited at the last step
  const BlockDone *done_ = nullptr;  // during compute()
  PartnerShareExchange exchange_shares_;
  CollisionCounts collisions_;
  std::vector<CollisionCounts> per_thread_;
  struct Scratch {
    double worst;              // largest overlap ratio in this thread's range
    std::int64_t worst_index;  // the particle that has it (its row or its wall)
    std::int64_t behind;       // first particle behind a wall, or -1
    int behind_wall;
  };
  std::vector<Scratch> scratch_;
  std::vector<std::vector<std::int64_t>> touching_;  // per thread: a block's pairs in contact
  std::vector<PairBatch> batches_;                   // per thread
  std::unique_ptr<RangeSteal> steal_ = std::make_unique<RangeSteal>();  // the ranges of pass 1
  PrefetchChoice prefetch_choice_;  // whether pass 1 prefetches (large beds)
  int test_take_over_every_ = 0;
};

}  // namespace tribo
