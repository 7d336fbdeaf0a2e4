// What a pair gives its partner, and where it goes. A pair sits in the row of its
// lower-id member, so the partner's force is the sum of shares that other rows
// computed. A partner is *served* by a thread when that thread computes every pair
// it is in (no source of it lies below the thread's range): its shares then go
// straight into its running sum, and its forces are final at the end of its block.
// The others' shares are stored per pair, in list order, and added in pass 2 over
// the transposed rows, in id order. Either way a partner's shares are summed from
// zero in its partners' id order, then added to its own sum: the same bits whatever
// the thread count (docs/ARCHITECTURE.md, "The step").
#pragma once
#include <bit>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/force_sink.hpp"
#include "particles/particles.hpp"

namespace tribo {

// force and torque (the charge apart, only when charging)
struct PartnerShare {
  Vec3 f, t;
};

// The runs of particles of one block: a run lies within one block.
struct ParticleRun {
  std::int64_t begin, end;
};

// Which partners a block serves, and where their shares go.
struct ShareRoute {
  PartnerShare *share, *sum;    // per pair; per owned particle
  double *share_dq, *sum_dq;    // the same for the charge (null when not charging)
  const int *lowest_source;     // per particle: the lowest owner of a pair it is the partner in
  std::int64_t begin, end;      // the block's range when it was claimed
  bool fused;                   // pass 2 runs in the same pass (else, under MPI, after the exchange)
  bool block_served;            // every particle the block touches is served

  // j > the owner of a pair in this range, so j >= begin (the first range has no source below it)
  bool served(std::size_t j) const {
    return block_served || (fused && static_cast<std::int64_t>(j) < end && (begin == 0 || lowest_source[j] >= begin));
  }
  // A pair not in contact gives nothing: its slot is cleared where it is not zero already (a line
  // left alone stays in the cache of the core that reads it in pass 2, where a store would take it back).
  template <bool Charging>
  void clear_unserved(std::size_t j, std::size_t k) const {
    if (served(j)) return;
    if (!all_zero_bits(share[k])) share[k] = PartnerShare{};
    if constexpr (Charging)
      if (std::bit_cast<std::uint64_t>(share_dq[k]) != 0) share_dq[k] = 0;
  }
  template <bool Charging>
  void give(std::size_t j, std::size_t k, const Vec3 &f, const Vec3 &t, double dq) const {
    if (served(j)) {
      sum[j].f += f;
      sum[j].t += t;
      if constexpr (Charging) sum_dq[j] += dq;
    } else {
      share[k] = PartnerShare{f, t};
      if constexpr (Charging) share_dq[k] = dq;
    }
  }
  void give_charge(std::size_t j, std::size_t k, double dq) const {
    if (served(j)) sum_dq[j] += dq;
    else share_dq[k] = dq;
  }

 private:
  static bool all_zero_bits(const PartnerShare &s) {  // +0 in every component (-0 is written over)
    std::uint64_t any = 0;
    for (const double v : {s.f.x, s.f.y, s.f.z, s.t.x, s.t.y, s.t.z}) any |= std::bit_cast<std::uint64_t>(v);
    return any == 0;
  }
};

// The shares' storage and pass 2.
class PartnerShares {
 public:
  static constexpr std::int64_t kRun = 256;  // the longest run pass 2 adds at once (a block)

  // Sized for this list (the stored shares need no zeroing: a pair whose partner is not served
  // writes its slot at every step, and pass 2 reads only those).
  void prepare(const NeighborList &list, bool charging, int threads);
  ShareRoute route(const NeighborList &list, std::int64_t begin, std::int64_t end, bool fused, bool block_served);

  // Particle i's forces are final, with its own sum (f, t, dq) and its partners' shares so far:
  // into f and t, the charge into p.charge, and its sums back to zero for the next pass.
  template <bool Charging>
  void finish_served(Particles &p, std::size_t i, Vec3 &f, Vec3 &t, double dq) {
    PartnerShare &s = sum_[i];
    f = f + s.f;
    t = t + s.t;
    s = PartnerShare{};
    if constexpr (Charging) {
      p.charge[i] += dq + sum_dq_[i];
      sum_dq_[i] = 0;
    }
  }
  // Particle i waits for pass 2: its own sums are kept until then.
  template <bool Charging>
  void wait(Particles &p, std::size_t i, const Vec3 &f, const Vec3 &t, double dq) {
    p.f[i] = f;
    p.t[i] = t;
    if constexpr (Charging) own_dq_[i] = dq;
  }

  // Pass 2 for the particles of [b0, b1) (within one block), on `thread`; then the sink, if any.
  template <bool Charging>
  void add_run(Particles &p, const NeighborList &list, std::int64_t b0, std::int64_t b1, int thread, ForceSink *sink);
  // Pass 2 for every owned particle (under MPI, after the exchange).
  template <bool Charging>
  void add_all(Particles &p, const NeighborList &list, ForceSink *sink);

  // per pair of the list: what the MPI exchange sends and fills
  std::vector<PartnerShare> &stored() { return share_; }
  std::vector<double> &stored_charge() { return share_dq_; }

 private:
  std::vector<PartnerShare> share_;  // per pair whose partner pass 2 serves (written at every step)
  std::vector<double> share_dq_;     // the same, when charging: the charge the partner takes
  std::vector<PartnerShare> sum_;    // per owned particle, served in pass 1: its partners' shares so far
  std::vector<double> sum_dq_;
  std::vector<double> own_dq_;       // per owned particle: its rows' and walls' charge, until pass 2
  // a run's sums in pass 2, per thread: a run is often a few particles, and zeroing a whole block's
  // arrays at each (12 KB on the stack) took a fifth of pass 2
  struct RunSums {
    std::vector<Vec3> f, t;
    std::vector<double> dq;
  };
  std::vector<RunSums> run_sums_;
};

}  // namespace tribo
