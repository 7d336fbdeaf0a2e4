// The contact pass: every pair of the neighbour list and every particle's walls,
// with the charging law at each contact. The law (Hertz-Mindlin or linear) and
// whether charge is exchanged are template parameters chosen once per step. The
// physics is in the kernels (pair_kernel.hpp, wall_kernel.hpp); how the blocks are
// shared between threads, and where a pair's share for its partner goes, is the
// schedule's (src/schedule/). Two passes over the particles:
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

#include <vector>

#include "charging/charging_law.hpp"
#include "contact/collision_counts.hpp"
#include "contact/contact_step.hpp"
#include "laws/contact_geometry.hpp"
#include "contact/pair_batch.hpp"
#include "contact/pair_contacts.hpp"
#include "contact/pair_material.hpp"
#include "contact/wall_contacts.hpp"
#include "core/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/force_sink.hpp"
#include "particles/particles.hpp"
#include "schedule/block_schedule.hpp"
#include "schedule/partner_shares.hpp"
#include "walls/wall.hpp"

namespace tribo {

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

// Under MPI: the shares of the pairs shared with other ranks (dq: null when not charging).
using PartnerShareExchange = std::function<void(std::vector<PartnerShare> &, std::vector<double> *dq)>;

class ContactForces {
 public:
  void configure(ContactModel model, const PairTable *pairs, ChargingSetup charging, int n_species);
  void resize_walls(std::size_t n_particles, std::size_t n_walls);
  void set_charging(bool on) { charging_.enabled = on && charging_allowed_; }
  // The tests' choices for the threads' shares of the work (no result may depend on them).
  void set_schedule_policy(SchedulePolicy p) { schedule_.set_policy(std::move(p)); }
  std::int64_t ranges_taken_over() const { return schedule_.ranges_taken_over(); }  // over all passes so far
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
  // function, called between the two passes. `sink`, when given, takes each run of
  // owned particles whose forces and charges are final, on the thread that
  // finished them (ForceSink: the forces are then in p.f only if it stores them).
  ContactStats compute(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                       const std::vector<WallState> &wall_states, double dt, ForceSink *sink = nullptr);

  // charge wall w took from this rank's particles so far (C), summed in particle order
  double wall_charge(std::size_t w) const { return walls_.wall_charge(w); }
  // this rank's collisions (of the pairs whose lower-id member it owns, and of its particles with walls)
  const CollisionCounts &collisions() const { return collisions_; }
  void reset_collisions() { collisions_.resize(collisions_.n_species, collisions_.n_walls); }
  void set_collisions(const CollisionCounts &c);  // from a checkpoint (on one rank; zero on the others)
  // The owned particles changed: their wall contacts, particle-major.
  void set_owned(std::size_t n_owned, const std::vector<WallSlot> &slots) { walls_.assign(n_owned, slots); }
  void set_wall_slots(const std::vector<WallSlot> &slots) { walls_.assign(walls_.particles(), slots); }
  // per (particle, wall), index i * walls() + w, for the owned particles
  std::vector<WallSlot> wall_slots() const { return walls_.slots(); }
  std::size_t walls() const { return walls_.walls(); }
  // the listed pairs' contact histories (indexed like the list's pairs)
  PairContacts &pair_contacts() { return pair_contacts_; }
  const PairContacts &pair_contacts() const { return pair_contacts_; }

 private:
  template <typename Law>
  ContactStats run(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                   const std::vector<WallState> &ws, double dt);
  // pass 1: rows and walls; and when `fuse`, pass 2 for the particles it left
  template <typename Law, bool Charging>
  void rows(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
            const std::vector<WallState> &ws, double dt, bool fuse, ContactStats &stats);
  // each particle's weight in the pass, for the threads' ranges
  void update_work(const NeighborList &list);

  ContactModel model_ = ContactModel::HertzMindlin;
  const PairTable *pairs_ = nullptr;
  ChargingSetup charging_;
  bool charging_allowed_ = false;
  int n_species_ = 1;
  WallContacts walls_;
  PairContacts pair_contacts_;
  PartnerShares shares_;
  BlockSchedule schedule_;
  ForceSink *sink_ = nullptr;  // during compute()
  PartnerShareExchange exchange_shares_;
  CollisionCounts collisions_;
  // per thread
  std::vector<CollisionCounts> per_thread_;
  std::vector<ContactTally> tallies_;
  std::vector<std::vector<std::int64_t>> touching_;  // a block's pairs in contact
  std::vector<PairBatch> batches_;
  std::vector<PlaneAtStep> planes_;  // the walls where they stand this step
};

}  // namespace tribo
