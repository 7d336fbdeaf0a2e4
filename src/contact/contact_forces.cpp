#include "contact/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "laws/registry.hpp"
#include "contact/pair_kernel.hpp"
#include "contact/wall_kernel.hpp"
#include "core/parallel.hpp"

namespace tribo {

namespace {

// Owned particles from which the pass may prefetch the partners of the next block (about 700 B a
// particle-step: at 10000, 7 MB, past any core's own cache; below that it gains nothing). Whether
// it does is timed (PrefetchChoice): it wins where the state comes from memory and loses a little
// where the state sits in a last-level cache (docs/performance.md has the figures).
constexpr std::int64_t kPrefetchFrom = 10000;
constexpr std::int64_t kBlock = BlockSchedule::kBlock;

// Asks for the cache lines of [first, last) ahead of their use.
template <typename T>
inline void prefetch_lines(const T *first, const T *last) {
  const char *end = reinterpret_cast<const char *>(last);
  for (const char *c = reinterpret_cast<const char *>(first); c < end; c += 64) __builtin_prefetch(c);
}

// A large bed streams from memory: the next block's partners (their sums, positions, velocities,
// spins, radii and masses, a layer's worth of particles ahead) are fetched while this block runs,
// with the next block's own state that no partner brings in (the rebuild test's reference, the wall
// flags, the charges where q E is added). 0.91 of the time at N = 200000, 0.84 at 1e6, and 0.97
// more for the masses and own state; at 20000 it depends on the host (PrefetchChoice).
template <bool Charging>
void prefetch_next_block(const Particles &p, const NeighborList &list, const WallContacts &walls,
                         const ShareRoute &route, const ClaimedBlock &blk, bool charges_read) {
  const std::int64_t e1 = std::min(blk.end, blk.b1 + kBlock);
  const std::int64_t q0 = list.first()[static_cast<std::size_t>(blk.b1)], q1 = list.first()[static_cast<std::size_t>(e1)];
  for (std::int64_t kk = q0; kk < q1; ++kk) {
    const std::size_t j = static_cast<std::size_t>(list.partner()[static_cast<std::size_t>(kk)]);
    __builtin_prefetch(&route.sum[j], 1);
    __builtin_prefetch(&p.x[j]);
    __builtin_prefetch(&p.v[j]);
    __builtin_prefetch(&p.w[j]);
    __builtin_prefetch(&p.radius[j]);
    __builtin_prefetch(&p.mass[j]);
    if constexpr (Charging) {
      __builtin_prefetch(&p.charge[j]);
      __builtin_prefetch(&p.work_function[j]);
    }
  }
  prefetch_lines(list.reference() + blk.b1, list.reference() + e1);
  prefetch_lines(walls.counts() + blk.b1, walls.counts() + e1);
  if (charges_read) prefetch_lines(p.charge.data() + blk.b1, p.charge.data() + e1);
}

}  // namespace

void ContactForces::configure(ContactModel model, const PairTable *pairs, ChargingSetup charging, int n_species) {
  model_ = model;
  pairs_ = pairs;
  charging_ = charging;
  charging_allowed_ = charging.enabled;
  n_species_ = std::max(1, n_species);
}

void ContactForces::resize_walls(std::size_t n_particles, std::size_t n_walls) {
  walls_.resize(n_particles, n_walls);
  collisions_.resize(n_species_, static_cast<int>(n_walls));
}

// The threads' ranges split the cost of the pair pass evenly: each particle weighs a listed pair's
// sweep for each pair of its row, more for each that touches (the law on it), much more for each wall
// it touches (the scalar law), and a little for itself (its kicks). Where the ranges fall changes no
// result (the same sums in the same order either way).
void ContactForces::update_work(const NeighborList &list) {
  constexpr std::int64_t kListed = 1, kTouching = 4, kWall = 40, kParticle = 3;
  const ContactHistory *history = pair_contacts_.data();
  schedule_.update_work(list, [&](std::size_t i) {
    std::int64_t w = kParticle;
    for (auto k = list.first()[i]; k < list.first()[i + 1]; ++k) w += kListed + kTouching * (history[k].area > 0);
    return w + kWall * walls_.count(i);
  });
}

// One thread's blocks: the pair and wall kernels on each, then its particles finished (or left to
// wait for pass 2) as the schedule's route says.
template <typename Law, bool Charging>
class ContactWorker {
 public:
  ContactWorker(const ContactStep &s, const std::vector<Wall> &walls, const std::vector<PlaneAtStep> &planes,
                WallContacts &wall_contacts, PartnerShares &shares, PairBatch &batch, std::vector<std::int64_t> &touching,
                CollisionCounts &counts, ContactTally &tally, ForceSink *sink, bool fuse, bool prefetch, bool charges_read)
      : s_(s), pairs_(s, batch), walls_(s, walls, planes, wall_contacts), wall_contacts_(wall_contacts),
        shares_(shares), touching_(touching), counts_(counts), tally_(tally), sink_(sink), fuse_(fuse),
        prefetch_(prefetch), charges_read_(charges_read) {}

  TRIBO_KERNEL void block(const ClaimedBlock &blk, std::vector<ParticleRun> &deferred) {
    // Most blocks serve all their particles and all their partners (none has a source below this range,
    // none lies past its end): they skip the test per pair
    const bool block_served = fuse_ && blk.lowest >= blk.begin && blk.highest < blk.end;
    const ShareRoute route = shares_.route(*s_.list, blk.begin, blk.end, fuse_, block_served);
    own_.clear(blk.b1 - blk.b0);
    if (prefetch_) prefetch_next_block<Charging>(*s_.p, *s_.list, wall_contacts_, route, blk, charges_read_);
    pairs_.block(blk, route, own_, touching_, counts_, tally_);
    for (std::int64_t ii = blk.b0; ii < blk.b1; ++ii) finish_particle(ii, blk.b0, route);
    // the runs of served particles are final now, while they are in the cache; the others wait
    if (!fuse_) return;
    if (block_served) {
      if (sink_) sink_->finished(blk.b0, blk.b1, own_.f, own_.t, false);
      return;
    }
    for (std::int64_t r0 = blk.b0; r0 < blk.b1;) {
      const bool final = route.served(static_cast<std::size_t>(r0));
      std::int64_t r1 = r0 + 1;
      while (r1 < blk.b1 && route.served(static_cast<std::size_t>(r1)) == final) ++r1;
      if (!final) deferred.push_back({r0, r1});
      else if (sink_) sink_->finished(r0, r1, own_.f + (r0 - blk.b0), own_.t + (r0 - blk.b0), false);
      r0 = r1;
    }
  }

 private:
  // The particle's walls, then its sums: final when it is served (own + shares, as pass 2 adds
  // them; nothing reads its charge after this, its pairs with higher rows being its own), else
  // kept for pass 2. A final particle's forces stay in the block's arrays for the sink, which
  // stores them when the state needs them.
  TRIBO_KERNEL void finish_particle(std::int64_t ii, std::int64_t b0, const ShareRoute &shared_route) {
    const ShareRoute route = shared_route;
    const std::size_t i = static_cast<std::size_t>(ii);
    const std::int64_t local = ii - b0;
    Vec3 f = own_.f[local], t = own_.t[local];
    double dq = own_.dq[local];
    walls_.particle(ii, f, t, dq, counts_, tally_);
    Particles &p = *s_.p;
    if (route.served(i)) {
      shares_.finish_served<Charging>(p, i, f, t, dq);
      own_.f[local] = f;
      own_.t[local] = t;
      if (!sink_) {
        p.f[i] = f;
        p.t[i] = t;
      }
    } else {
      shares_.wait<Charging>(p, i, f, t, dq);
    }
  }

  const ContactStep &s_;
  PairKernel<Law, Charging> pairs_;
  WallKernel<Law, Charging> walls_;
  WallContacts &wall_contacts_;
  PartnerShares &shares_;
  std::vector<std::int64_t> &touching_;
  CollisionCounts &counts_;
  ContactTally &tally_;
  ForceSink *sink_;
  bool fuse_, prefetch_, charges_read_;
  BlockSums own_;
};

template <typename Law, bool Charging>
void ContactForces::rows(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                         const std::vector<WallState> &ws, double dt, bool fuse, ContactStats &stats) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  const int threads = omp_get_max_threads();
  shares_.prepare(list, Charging, threads);
  planes_.clear();
  for (std::size_t w = 0; w < walls.size(); ++w) planes_.emplace_back(walls[w], ws[w]);
  ContactFieldSources fields{charging_.external_field,
                             charging_.external_at ? charging_.external_at->data() : nullptr,
                             charging_.particle_field ? p.efield.data() : nullptr,
                             charging_.particle_field && charging_.field_gradient ? p.efield_grad.data() : nullptr,
                             p.charge.data()};
  const ContactStep step{&p, &list, pair_contacts_.data(), MinimumImage(domain), pairs_, charging_.law, fields, dt};
  if (worth_threads(n)) update_work(list);
  // (the end of the step adds q E where there is a field: see the run's StepEnd)
  const bool charges_read = Charging || fields.efield || fields.e_local || norm2(fields.e_uniform) != 0;
  // (unfused, under MPI, the sums are not used)
  const bool may_prefetch = fuse && n >= kPrefetchFrom;
  for (auto &t : tallies_) t = ContactTally{};
  schedule_.run(
      list, fuse, may_prefetch,
      [&](int thread) {
        const auto t = static_cast<std::size_t>(thread);
        return ContactWorker<Law, Charging>(step, walls, planes_, walls_, shares_, batches_[t], touching_[t],
                                            per_thread_[t], tallies_[t], sink_, fuse, schedule_.prefetching(),
                                            charges_read);
      },
      [&](std::int64_t b0, std::int64_t b1, int thread) { shares_.add_run<Charging>(p, list, b0, b1, thread, sink_); });
  // merged: the largest overlap and the lowest particle that has it, the lowest particle behind a wall
  ContactTally all;
  for (int th = 0; th < schedule_.threads_used(); ++th) {
    const ContactTally &t = tallies_[static_cast<std::size_t>(th)];
    if (t.worst_index >= 0) all.keep_worst(t.worst, t.worst_index);
    if (t.behind >= 0 && (all.behind < 0 || t.behind < all.behind)) {
      all.behind = t.behind;
      all.behind_wall = t.behind_wall;
    }
  }
  stats.max_overlap_ratio = all.worst;
  stats.worst_particle = all.worst_index;
  stats.through_wall_particle = all.behind;
  stats.through_wall = all.behind_wall;
}

template <typename Law>
ContactStats ContactForces::run(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                                const std::vector<WallState> &ws, double dt) {
  ContactStats stats;
  // Under MPI the shares of pairs computed on other ranks come after pass 1: no block may take its own early.
  const bool fuse = !exchange_shares_;
  auto both_passes = [&]<bool Charging>() {
    rows<Law, Charging>(p, list, domain, walls, ws, dt, fuse, stats);
    if (fuse) return;  // (pass 2 done in rows())
    exchange_shares_(shares_.stored(), Charging ? &shares_.stored_charge() : nullptr);
    shares_.add_all<Charging>(p, list, sink_);
  };
  if (charging_.enabled) both_passes.template operator()<true>();
  else both_passes.template operator()<false>();
  return stats;
}

ContactStats ContactForces::compute(Particles &p, NeighborList &list, const Domain &domain,
                                    const std::vector<Wall> &walls, const std::vector<WallState> &wall_states,
                                    double dt, ForceSink *sink) {
  sink_ = sink;
  if (walls_.particles() != list.owned() || walls_.walls() != walls.size() || pair_contacts_.size() != list.pair_count())
    throw Error("bug: the wall contacts do not match the owned particles");
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  if (per_thread_.size() != threads) per_thread_.resize(threads);
  tallies_.resize(threads);
  touching_.resize(threads);
  batches_.resize(threads);
  for (auto &c : per_thread_)
    if (c.started.size() != collisions_.started.size()) c.resize(collisions_.n_species, collisions_.n_walls);
  const ContactStats stats = visit_law(model_, [&]<typename Law>(std::type_identity<Law>) {
    return run<Law>(p, list, domain, walls, wall_states, dt);
  });
  sink_ = nullptr;
  // integer counts: the sum is the same in any order
  for (auto &c : per_thread_) {
    collisions_.add(c);
    c.resize(collisions_.n_species, collisions_.n_walls);
  }
  return stats;
}

void ContactForces::set_collisions(const CollisionCounts &c) {
  if (c.started.size() != collisions_.started.size() || c.ended.size() != collisions_.started.size() ||
      c.peak_area_sum.size() != collisions_.started.size())
    throw Error("the checkpoint's collision counts do not match its species and walls (damaged file)");
  for (std::size_t k = 0; k < c.started.size(); ++k)
    if (c.started[k] < 0 || c.ended[k] < 0 || c.peak_area_sum[k] < 0)
      throw Error("the checkpoint's collision counts hold impossible values (damaged file)");
  collisions_.started = c.started;
  collisions_.ended = c.ended;
  collisions_.peak_area_sum = c.peak_area_sum;
}

}  // namespace tribo
