// Particles between ranks. At each neighbour-list build the particles that
// left this rank's region go to their new owners with their whole state (every
// per-particle array, wall contacts, the histories of their contacts); then
// each rank receives ghosts, copies of the other ranks' particles within reach
// of its region, appended after its own. Between builds the ghosts' moving
// state (position, velocities, charge) is refreshed from their owners every step.
#pragma once
#include <cstddef>
#include <vector>

#include "contact/contact_forces.hpp"
#include "contact/pair_contacts.hpp"
#include "core/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "parallel/comm.hpp"
#include "parallel/decomposition.hpp"
#include "particles/particles.hpp"

namespace tribo {

// Point-to-point messages kept between steps (their buffers are reused).
struct Messages {
  std::vector<int> to, from;
  std::vector<std::vector<unsigned char>> sends, recvs;
};

class ParticleExchange {
 public:
  // Drops the ghosts (all but the first n_owned), then sends each owned particle
  // whose x_listed lies in another rank's region there, with its `walls` wall
  // slots (particle-major) and the contacts it is in. Arrivals are appended in
  // rank order.
  void migrate(const Comm &comm, const Decomposition &d, Particles &p, std::size_t n_owned, std::vector<WallSlot> &slots,
               std::size_t walls, std::vector<PairContact> &contacts);
  // Appends the ghosts: every other rank's particles within `reach` of this
  // rank's region (at x_listed).
  void make_ghosts(const Comm &comm, const Decomposition &d, const Domain &domain, Particles &p, double reach);
  // Refreshes the ghosts' x, v, w and charge from their owners (messages only
  // between the ranks whose regions touch).
  void update_ghosts(const Comm &comm, Particles &p);
  std::size_t owned() const { return n_owned_; }
  std::size_t ghosts() const { return n_ghosts_; }
  std::size_t sent() const { return sent_; }  // particles the last migrate() sent away
  // After a list build: the pairs this rank shares with each other one (one member
  // owned here, the other a ghost from there), in (lower id, higher id) order, the
  // same order on both sides.
  void index_shared_pairs(const NeighborList &list, const Particles &p);
  // Each shared pair is computed by the rank that owns its lower-id member: sends
  // the partners' shares, and fills in the ones computed by the other ranks.
  void exchange_pair_shares(const Comm &comm, std::vector<PartnerShare> &shares, std::vector<double> *dq);

 private:
  std::size_t n_owned_ = 0, n_ghosts_ = 0, sent_ = 0;
  std::vector<std::vector<std::size_t>> send_;  // per rank, the owned particles it holds as ghosts
  std::vector<std::size_t> recv_count_;         // per rank, how many ghosts came from it
  Messages ghost_messages_, pair_messages_;
  // shared pairs, by rank: computed here (their shares sent), computed there (received)
  std::vector<std::vector<std::size_t>> pairs_out_, pairs_in_;
};

// Copies particles `which` of `p` into a byte buffer, every per-particle array, and back.
void pack_particles(const Particles &p, const std::vector<std::size_t> &which, std::vector<unsigned char> &out);
// Appends the particles in `in` from byte `at` on; returns the byte after them.
std::size_t unpack_particles(const std::vector<unsigned char> &in, std::size_t at, Particles &p);

}  // namespace tribo
