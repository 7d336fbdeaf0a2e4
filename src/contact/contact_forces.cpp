#include "contact/contact_forces.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <thread>
#include <utility>


#include "charging/contact_field.hpp"
#include "contact/laws/hertz_mindlin.hpp"
#include "contact/pair_batch.hpp"
#include "contact/range_steal.hpp"
#include "core/parallel.hpp"
#include "core/vectors.hpp"

namespace tribo {

void CollisionCounts::resize(int ns, int nw) {
  n_species = ns;
  n_walls = nw;
  const std::size_t n = static_cast<std::size_t>(ns * ns + ns * nw);
  // room past the end: each thread has its own counts, and two small blocks of the heap
  // side by side would share a cache line that both threads write
  for (auto *v : {&started, &ended, &peak_area_sum}) v->reserve(n + 16);
  started.assign(n, 0);
  ended.assign(n, 0);
  peak_area_sum.assign(n, 0);
}

void CollisionCounts::add(const CollisionCounts &o) {
  for (std::size_t k = 0; k < started.size(); ++k) {
    started[k] += o.started[k];
    ended[k] += o.ended[k];
    peak_area_sum[k] += o.peak_area_sum[k];
  }
}

namespace {

std::int64_t area_units(double a) { return std::llround(a / CollisionCounts::kAreaUnit); }

}  // namespace

void ContactForces::configure(ContactModel model, const PairTable *pairs, ChargingSetup charging, int n_species) {
  model_ = model;
  pairs_ = pairs;
  charging_ = charging;
  charging_allowed_ = charging.enabled;
  n_species_ = std::max(1, n_species);
}

void ContactForces::resize_walls(std::size_t n_particles, std::size_t n_walls) {
  n_particles_ = n_particles;
  n_walls_ = n_walls;
  wall_slots_.assign(n_particles * n_walls, WallSlot{});
  touched_.assign(n_particles, TouchedWalls{0});
  collisions_.resize(n_species_, static_cast<int>(n_walls));
}

// Which walls each particle touched at the last step, from the slots.
void ContactForces::mark_touched() {
  touched_.assign(n_particles_, TouchedWalls{0});
  for (std::size_t i = 0; i < n_particles_; ++i) {
    unsigned bits = 0;
    for (std::size_t w = 0; w < n_walls_; ++w)
      if (wall_slots_[i * n_walls_ + w].h.area != 0) bits |= 1u << std::min<std::size_t>(w, kTouchBits - 1);
    touched_[i] = TouchedWalls{static_cast<std::uint8_t>(bits)};
  }
}

namespace {

// Particles per block of the pair pass. A block's pairs are sorted into touching
// and not in one branch-free sweep, so that the kernel's loop runs over contacts
// only (a pair near contact is a coin toss for the branch predictor). 256: 4 % faster
// than 64 at N = 20000, on 1 and 2 threads.
constexpr std::int64_t kBlock = 256;
static_assert(256 % kBlock == 0, "a block's pairs find their owner from its low byte (OwnerInBlock)");
static_assert(kBlock == NeighborList::kRowRun, "a whole block's rows are one run of the list's");

// Owned particles from which the pass may prefetch the partners of the next block (about 700 B a
// particle-step: at 10000, 7 MB, past any core's own cache; below that it gains nothing). Whether
// it does is timed (PrefetchChoice): it wins where the state comes from memory and loses a little
// where the state sits in a last-level cache (docs/performance.md has the figures).
constexpr std::int64_t kPrefetchFrom = 10000;

// Asks for the cache lines of [first, last) ahead of their use.
template <typename T>
inline void prefetch_lines(const T *first, const T *last) {
  const char *end = reinterpret_cast<const char *>(last);
  for (const char *c = reinterpret_cast<const char *>(first); c < end; c += 64) __builtin_prefetch(c);
}

// +0 in every component (a share of -0 is written over, as always)
inline bool all_zero_bits(const PartnerShare &s) {
  std::uint64_t any = 0;
  for (const double v : {s.f.x, s.f.y, s.f.z, s.t.x, s.t.y, s.t.z}) any |= std::bit_cast<std::uint64_t>(v);
  return any == 0;
}

// The larger overlap, or at equal overlaps the lower index: the same answer
// whatever order the candidates are seen in.
inline void keep_worst(double ratio, std::int64_t i, double &worst, std::int64_t &worst_i) {
  if (ratio > worst || (ratio == worst && ratio > 0 && i < worst_i)) {
    worst = ratio;
    worst_i = i;
  }
}

}  // namespace

template <typename Law, bool Charging>
void ContactForces::rows(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                         const std::vector<WallState> &ws, double dt, bool fuse, ContactStats &stats) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  // A pair whose partner is not served writes its share at every step (zero out of contact), and pass 2
  // reads only those: the stored shares need no zeroing, not even for a new list.
  if (share_.size() != list.pair_count()) resize_with_room(share_, list.pair_count());
  if (Charging && share_dq_.size() != list.pair_count()) resize_with_room(share_dq_, list.pair_count());
  if (sum_.size() != static_cast<std::size_t>(n)) sum_.assign(static_cast<std::size_t>(n), PartnerShare{});
  if (Charging && sum_dq_.size() != static_cast<std::size_t>(n)) sum_dq_.assign(static_cast<std::size_t>(n), 0.0);
  if constexpr (Charging) own_dq_.resize(static_cast<std::size_t>(n));
  if (touched_.size() != static_cast<std::size_t>(n)) mark_touched();
  const PairTable &table = *pairs_;
  const ChargingLaw law = charging_.law;
  const Vec3 e_uniform = charging_.external_field;
  const Vec3 *e_local = charging_.external_at ? charging_.external_at->data() : nullptr;
  const bool particle_field = charging_.particle_field;
  const Sym3 *field_gradient = charging_.field_gradient ? p.efield_grad.data() : nullptr;
  const auto centre_field = [field_gradient](const Particles &pp, std::size_t k) {
    return CentreField{pp.efield[k], field_gradient ? field_gradient + k : nullptr};
  };
  const std::size_t nw = walls.size();
  const MinimumImage domain_image(domain);
  // raw arrays: the loops below store doubles, and would otherwise reload every vector's start
  const Vec3 *x = p.x.data();
  const double *radius = p.radius.data();
  const std::uint8_t *owner_low = list.owner_low_.data();
  const int *partner = list.partner_.data();
  ContactHistory *history = list.history_.data();
  PartnerShare *share = share_.data(), *sum = sum_.data();
  double *share_dq = Charging ? share_dq_.data() : nullptr, *sum_dq = Charging ? sum_dq_.data() : nullptr;
  // ranges of about equal work (see update_balance)
  if (worth_threads(n)) update_balance(list, nw);
  const std::int64_t *balance = balance_.data();
  auto work = [&](std::int64_t i) { return balance[i]; };
  for (auto &d : deferred_) d.clear();
  // pass 2 for the particles that waited (fused; else run() does it for all, after the MPI exchange):
  // each writes its own particles only, so any thread may take any of them; each takes a share of
  // them, by its pace on them (the thread that wrote most of their shares reads them faster), counted
  // from the end: the first thread takes the last range's last particles, those whose partners across
  // the period its own first block reads at the next step (a range's first block reads what the
  // prefetch of the block before brings to the others), and the last thread its own range's first
  // (with two threads, 0.6 % of a whole period's time and 0.5 % of the first 3000 steps', as the
  // first thread's first block took 20 us against 9.5 for a block with nothing across)
  auto waited = [&](int thread, int threads) {
    if (!fuse) return;
    const double t0 = omp_get_wtime();
    std::int64_t total = 0;
    for (const auto &d : deferred_)
      for (const BlockRange &b : d) total += b.end - b.begin;
    const double *cut = pace_waiting_.cut.data();
    const auto share_begin = static_cast<std::int64_t>(static_cast<double>(total) * cut[thread]);
    const auto share_end = thread + 1 == threads ? total : static_cast<std::int64_t>(static_cast<double>(total) * cut[thread + 1]);
    const std::int64_t from = total - share_end, to = total - share_begin;
    std::int64_t seen = 0;  // particles of the runs before this one
    for (const auto &d : deferred_)
      for (const BlockRange &b : d) {
        const std::int64_t lo = std::max(from, seen), hi = std::min(to, seen + b.end - b.begin);
        if (lo < hi) add_block<Charging>(p, list, b.begin + lo - seen, b.begin + hi - seen, run_sums_[static_cast<std::size_t>(thread)]);
        seen += b.end - b.begin;
      }
    pace_waiting_.seconds[static_cast<std::size_t>(thread)] = omp_get_wtime() - t0;
    if (thread == 0) waiting_ = total;
  };
  const int threads = omp_get_max_threads();
  if (pace_.rate.size() != static_cast<std::size_t>(threads)) pace_.reset(threads);
  if (pace_waiting_.rate.size() != static_cast<std::size_t>(threads)) pace_waiting_.reset(threads);
  if (pace_.pinned.size() == static_cast<std::size_t>(threads) + 1) pace_.cut = pace_.pinned;
  RangeSteal &steal = *steal_;
  steal.reset(threads);
  const int test_take_over = test_take_over_every_;
  // (unfused, under MPI, the sums are not used)
  const bool may_prefetch = fuse && n >= kPrefetchFrom;
  const bool prefetch_pass = may_prefetch && prefetch_choice_.next();
  const double pass_start = may_prefetch ? omp_get_wtime() : 0.0;
  const int used = for_each_weighted_range(n, work, [&](std::int64_t own_begin, std::int64_t own_end, int thread) {
    CollisionCounts &counts = per_thread_[static_cast<std::size_t>(thread)];  // (padded: see resize)
    // copies of what the loops read at every pair: the originals, reached through the capture,
    // could as far as the compiler knows be changed by any double or integer the loops store,
    // and would be loaded again after each (28 instructions a particle-step for the image alone)
    const MinimumImage image = domain_image;
    const bool fused = fuse;
    // this thread's runs, moved out while it works: the threads' vector headers share a cache line,
    // which each push_back would pass between the cores
    std::vector<BlockRange> deferred = std::move(deferred_[static_cast<std::size_t>(thread)]);
    std::vector<std::int64_t> &touching = touching_[static_cast<std::size_t>(thread)];
    double my_worst = 0;
    std::int64_t my_i = -1, my_behind = -1;
    int my_behind_wall = -1;
    Vec3 f_acc[kBlock], t_acc[kBlock];
    double dq_acc[kBlock];
    PairBatch &batch = batches_[static_cast<std::size_t>(thread)];
    // A particle is served here (its shares summed as they come, its forces final at its block's end)
    // when this thread computes every pair it is in: a pair sits in its lower member's row, so only a
    // source below `begin` (another thread's) can be missing. The others wait for pass 2.
    const int *lowest_source = list.lowest_source_.data();
    const int *row_lowest = list.row_lowest_source_.data(), *row_highest = list.row_highest_partner_.data();
    const PairMaterial *uniform = table.n == 1 ? &table.pairs[0] : nullptr;
    const BatchCharging charge_setup{law, e_uniform, e_local != nullptr, particle_field};
    batch.uniform = uniform;
    batch.area_model = law.area;
    const bool prefetch = prefetch_pass;
    // (the end of the step adds q E where there is a field: see Simulation::compute_forces)
    const bool charges_read = Charging || particle_field || e_local || norm2(e_uniform) != 0;
    // the blocks of this thread's range, then of those it takes over from slower threads (see
    // RangeSteal). They end on multiples of kBlock (a range's first may be shorter), so that each lies
    // within one aligned 256: a pair's owner is its block's base plus its low byte (OwnerInBlock).
    const int threads_here = omp_get_num_threads();
    int range = steal.add(own_begin, own_end);
    std::int64_t work_done = 0;  // (counted work: for the pace, on more than one thread)
    // each block's rows' lowest source and highest partner, found as it is claimed, and its highest
    // partner below the range's end (a row of the first slice reaches the last across the period)
    int lowest = 0, highest = 0;
    const int *run_lowest = list.run_lowest_source_.data(), *run_highest = list.run_highest_partner_.data();
    constexpr auto kRun = static_cast<std::int64_t>(NeighborList::kRowRun);
    auto highest_of = [&](std::int64_t b0, std::int64_t b1, std::int64_t range_end) {
      // a whole aligned run of rows, as most blocks are, from the list's figures for it (a row's lowest
      // source is at most its own index, its highest partner at least), unless a row reaches past the end
      if (b0 % kRun == 0 && b1 == b0 + kRun) {
        lowest = run_lowest[b0 / kRun];
        highest = run_highest[b0 / kRun];
        if ((threads_here == 1 && !test_take_over) || highest < range_end) return highest;
      }
      int lo = static_cast<int>(b0), hi = static_cast<int>(b0);
      if (threads_here == 1 && !test_take_over) {  // (no other thread to take anything over)
        for (std::int64_t i = b0; i < b1; ++i) {
          lo = std::min(lo, row_lowest[i]);
          hi = std::max(hi, row_highest[i]);
        }
        lowest = lo, highest = hi;
        return hi;
      }
      int below = static_cast<int>(b0);
      for (std::int64_t i = b0; i < b1; ++i) {
        lo = std::min(lo, row_lowest[i]);
        hi = std::max(hi, row_highest[i]);
        if (row_highest[i] < range_end) {
          below = std::max(below, row_highest[i]);
          continue;
        }
        for (std::int64_t k = list.first_[static_cast<std::size_t>(i)]; k < list.first_[static_cast<std::size_t>(i) + 1]; ++k)
          if (partner[k] < range_end) below = std::max(below, partner[k]);
      }
      lowest = lo, highest = hi;
      return below;
    };
    // (the tests' take-over on one thread: the range it left, to go back to)
    int left_range = -1;
    std::int64_t claims = 0;
    for (RangeSteal::Block blk;;) {
      if (!steal.claim(range, kBlock, highest_of, blk)) {
        if (left_range >= 0) {
          range = std::exchange(left_range, -1);
          continue;
        }
        while ((range = steal.steal(threads_here, kBlock)) == -2) std::this_thread::yield();
        if (range < 0) break;
        continue;
      }
      if (test_take_over && threads_here == 1 && left_range < 0 && ++claims % test_take_over == 0) {
        const int taken = steal.steal(1, kBlock, true);
        if (taken >= 0) left_range = std::exchange(range, taken);
      }
      // the range as it stood at the claim: what lies past `end` is another's now or may become so,
      // but none of this block's partners reach there (RangeSteal)
      const std::int64_t b0 = blk.b0, b1 = blk.b1, begin = blk.begin, end = blk.end;
      if (threads_here > 1) work_done += balance[b1] - balance[b0];
      const std::int64_t k0 = list.first_[static_cast<std::size_t>(b0)], k1 = list.first_[static_cast<std::size_t>(b1)];
      const OwnerInBlock owner_of(b0);
      // Most blocks serve all their particles and all their partners (none has a source below this range,
      // none lies past its end): they skip the test per pair
      const bool block_served = fused && lowest >= begin && highest < end;
      auto served = [=](std::size_t j) {  // j > the owner of a pair in this range, so j >= begin
        // (the first range has no source below it: no need to read)
        return block_served ||
               (fused && static_cast<std::int64_t>(j) < end && (begin == 0 || lowest_source[j] >= begin));
      };
      if (touching.size() < 2 * static_cast<std::size_t>(k1 - k0)) touching.resize(2 * static_cast<std::size_t>(k1 - k0));
      std::int64_t *pending = touching.data(), *ended = pending + (k1 - k0);
      for (std::int64_t m = 0; m < b1 - b0; ++m) {
        f_acc[m] = Vec3{};
        t_acc[m] = Vec3{};
        dq_acc[m] = 0;
      }
      // A large bed streams from memory: the next block's partners (their sums, positions,
      // velocities, spins, radii and masses, a layer's worth of particles ahead) are fetched while
      // this block runs, with the next block's own state that no partner brings in (the rebuild
      // test's reference, the wall flags, the charges where q E is added).
      // 0.91 of the time at N = 200000, 0.84 at 1e6, and 0.97 more for the masses and own state;
      // at 20000 it depends on the host, so whether it is done is timed (PrefetchChoice).
      if (prefetch) {
        const std::int64_t e1 = std::min(end, b1 + kBlock);
        const std::int64_t q1 = list.first_[static_cast<std::size_t>(e1)];
        for (std::int64_t kk = k1; kk < q1; ++kk) {
          const std::size_t j = static_cast<std::size_t>(partner[kk]);
          __builtin_prefetch(&sum[j], 1);
          __builtin_prefetch(&x[j]);
          __builtin_prefetch(&p.v[j]);
          __builtin_prefetch(&p.w[j]);
          __builtin_prefetch(&radius[j]);
          __builtin_prefetch(&p.mass[j]);
          if constexpr (Charging) {
            __builtin_prefetch(&p.charge[j]);
            __builtin_prefetch(&p.work_function[j]);
          }
        }
        prefetch_lines(list.reference() + b1, list.reference() + e1);
        prefetch_lines(touched_.data() + b1, touched_.data() + e1);
        if (charges_read) prefetch_lines(p.charge.data() + b1, p.charge.data() + e1);
      }
      // 1. which of the block's pairs touch, and which stopped touching this step: both listed here,
      // without a branch, and the ended ones seen to after (the sweep stays short, in registers)
      std::int64_t m = 0, n_ended = 0;
      for (std::int64_t kk = k0; kk < k1; ++kk) {
        const std::size_t k = static_cast<std::size_t>(kk);
        const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
        const Vec3 d = image(x[i] - x[j]);
        const double r2 = norm2(d), rsum = radius[i] + radius[j];
        const bool touches = r2 < rsum * rsum;
        pending[m] = kk;
        m += touches;
        ended[n_ended] = kk;
        n_ended += (history[k].area > 0) > touches;  // had an area and does not touch
        // the others give their partners nothing (always, under MPI: the exchange fills some of
        // them; the pass below overwrites the touching)
        if (!served(j)) {
          // written only where it is not zero already: a line left alone stays in the cache of the
          // core that reads it in pass 2, where a store would take it back across
          if (!all_zero_bits(share[k])) share[k] = PartnerShare{};
          if constexpr (Charging)
            if (std::bit_cast<std::uint64_t>(share_dq[k]) != 0) share_dq[k] = 0;
        }
      }
      for (std::int64_t e = 0; e < n_ended; ++e) {  // in list order, as the sums take them
        const std::size_t k = static_cast<std::size_t>(ended[e]);
        const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
        ContactHistory &h = history[k];
        const int type = counts.pair_type(p.species[i], p.species[j]);
        ++counts.ended[static_cast<std::size_t>(type)];
        counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
        if constexpr (Charging) {
          if (law.rule == TransferRule::Reversible) {  // the area shrinks to zero: give back
            const Vec3 d = image(x[i] - x[j]);
            const Vec3 nrm = d * (1.0 / std::sqrt(norm2(d)));
            double e_n = dot(e_uniform, nrm) + kCoulomb * (p.charge[j] / (radius[j] * radius[j]) -
                                                           p.charge[i] / (radius[i] * radius[i]));
            if (particle_field)
              e_n += dot(pair_contact_field(centre_field(p, i), p.charge[i], centre_field(p, j), p.charge[j], d, radius[i]), nrm);
            const double dq_pair = law.exchanged(-h.area, p.work_function[i], p.work_function[j], e_n);
            dq_acc[static_cast<std::int64_t>(i) - b0] += dq_pair;
            if (served(j)) sum_dq[j] += -dq_pair;
            else share_dq[k] = -dq_pair;
          }
        }
        h = ContactHistory{};  // (a pair never in contact keeps its zero history untouched)
      }
      // 2. the contacts, in list order (each particle's sum runs over its partners in id order), in
      // batches: gathered, the law on all of them at once, then applied
      for (std::int64_t c0 = 0; c0 < m; c0 += PairBatch::kSize) {
        batch.n = static_cast<int>(std::min<std::int64_t>(PairBatch::kSize, m - c0));
        for (int q = 0; q < batch.n; ++q) {
          const std::size_t k = static_cast<std::size_t>(pending[c0 + q]);
          const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
          const Vec3 d = image(x[i] - x[j]);
          const Vec3 v = p.v[i] - p.v[j], &wi = p.w[i], &wj = p.w[j], &xi = history[k].xi;
          batch.dx[q] = d.x, batch.dy[q] = d.y, batch.dz[q] = d.z;
          batch.ri[q] = radius[i], batch.rj[q] = radius[j], batch.mi[q] = p.mass[i], batch.mj[q] = p.mass[j];
          batch.vx[q] = v.x, batch.vy[q] = v.y, batch.vz[q] = v.z;
          batch.wix[q] = wi.x, batch.wiy[q] = wi.y, batch.wiz[q] = wi.z;
          batch.wjx[q] = wj.x, batch.wjy[q] = wj.y, batch.wjz[q] = wj.z;
          batch.xix[q] = xi.x, batch.xiy[q] = xi.y, batch.xiz[q] = xi.z;
          if (!uniform) batch.set_material(q, table(p.material[i], p.material[j]));
          if constexpr (Charging) {
            batch.qi[q] = p.charge[i], batch.qj[q] = p.charge[j];
            batch.vi[q] = p.work_function[i], batch.vj[q] = p.work_function[j];
            batch.area_before[q] = history[k].area, batch.area_peak[q] = history[k].area_peak;
            if (e_local) {
              const Vec3 e = 0.5 * (e_local[i] + e_local[j]);
              batch.ex[q] = e.x, batch.ey[q] = e.y, batch.ez[q] = e.z;
            }
            if (particle_field) {
              const double li = radius[i] - 0.5 * (radius[i] + radius[j] - std::sqrt(norm2(d)));
              const Vec3 e = pair_contact_field(centre_field(p, i), p.charge[i], centre_field(p, j), p.charge[j], d, li);
              batch.pex[q] = e.x, batch.pey[q] = e.y, batch.pez[q] = e.z;
            }
          }
        }
        pair_forces<Law>(batch, dt);
        if constexpr (Charging) pair_charges(batch, charge_setup);
        double batch_worst = 0;
        for (int q = 0; q < batch.n; ++q) {
          const std::size_t k = static_cast<std::size_t>(pending[c0 + q]);
          const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
          const std::int64_t local = static_cast<std::int64_t>(i) - b0;
          ContactHistory &h = history[k];
          h.xi = Vec3{batch.xix[q], batch.xiy[q], batch.xiz[q]};
          const Vec3 f{batch.fx[q], batch.fy[q], batch.fz[q]};
          const double area = batch.area[q];
          if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.pair_type(p.species[i], p.species[j]))];
          // (computed whether or not the contact grew: no growth gives no charge, and a resting bed
          // grows and shrinks at random, where a branch mispredicted)
          const double dq_pair = Charging ? batch.dq[q] : 0.0;
          h.area = area;
          h.area_peak = std::max(h.area_peak, area);
          f_acc[local] += f;
          t_acc[local] += Vec3{batch.tix[q], batch.tiy[q], batch.tiz[q]};
          dq_acc[local] += dq_pair;
          const Vec3 t_j{batch.tjx[q], batch.tjy[q], batch.tjz[q]};
          if (served(j)) {
            sum[j].f += -f;
            sum[j].t += t_j;
            if constexpr (Charging) sum_dq[j] += -dq_pair;
          } else {
            share[k] = PartnerShare{-f, t_j};
            if constexpr (Charging) share_dq[k] = -dq_pair;
          }
          batch_worst = std::max(batch_worst, batch.overlap_ratio[q]);
        }
        if (batch_worst >= my_worst)  // (rarely, once a step is under way)
          for (int q = 0; q < batch.n; ++q) {
            const std::size_t i = owner_of(owner_low[static_cast<std::size_t>(pending[c0 + q])]);
            keep_worst(batch.overlap_ratio[q], static_cast<std::int64_t>(i), my_worst, my_i);
          }
      }
      // 3. each particle's walls
      for (std::int64_t ii = b0; ii < b1; ++ii) {
        const std::size_t i = static_cast<std::size_t>(ii);
        const std::int64_t local = ii - b0;
        const Vec3 xi = x[i];
        const double ri = radius[i];
        const double q_i = p.charge[i];
        Vec3 f = f_acc[local], t = t_acc[local];
        double dq = dq_acc[local];
        // a wall the particle is off and was off at the last step has nothing in its slot (no history,
        // no force): the slot is not read, which on a large bed saves the memory traffic of all of them
        const unsigned was = static_cast<unsigned>(touched_[i]);
        unsigned now = 0;
        for (std::size_t w = 0; w < nw; ++w) {
          const Vec3 &nrm = walls[w].normal;
          const double dist = dot(xi - ws[w].point, nrm);
          const unsigned bit = 1u << std::min<std::size_t>(w, kTouchBits - 1);
          if (dist >= ri && !(was & bit)) continue;
          WallSlot &slot = wall_slots_[i * nw + w];
          ContactHistory &h = slot.h;
          const WallElectrical kind = walls[w].electrical;
          if (dist >= ri) {
            if (h.area != 0) {
              const int type = counts.wall_type(p.species[i], static_cast<int>(w));
              ++counts.ended[static_cast<std::size_t>(type)];
              counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
              if constexpr (Charging) {
                if (law.rule == TransferRule::Reversible && kind != WallElectrical::Inert) {
                  const double own = kCoulomb * q_i / (ri * ri) * (kind == WallElectrical::Grounded ? 2.0 : 1.0);
                  const double dqw = law.exchanged(-h.area, p.work_function[i],
                                                   table.work_function[static_cast<std::size_t>(walls[w].material)],
                                                   dot(e_uniform, nrm) - own);
                  dq += dqw;
                  slot.charge -= dqw;
                }
              }
              h = ContactHistory{};
            }
            slot.force = Vec3{};
            continue;
          }
          // the lowest particle behind a wall (ranges taken over come after the thread's own)
          if (dist < 0 && (my_behind < 0 || ii < my_behind) && walls[w].container_face) {
            my_behind = ii;
            my_behind_wall = static_cast<int>(w);
          }
          const double delta = ri - dist;
          ContactGeometry g;
          g.delta = delta;
          g.n = nrm;
          g.v_rel = p.v[i] - ws[w].velocity - dist * cross(p.w[i], nrm);
          g.w_rel = p.w[i];
          g.r_star = ri;
          g.m_star = p.mass[i];
          const PairMaterial &pm = table(p.material[i], walls[w].material);
          const ContactForce cf = Law::force(pm, g, h, dt);
          f += cf.force;
          t += -dist * cross(nrm, cf.tangential) + cf.rolling;
          slot.force = cf.force;
          const double area = pm.area_factor * wall_contact_area(law.area, ri, delta, dist);
          if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.wall_type(p.species[i], static_cast<int>(w)))];
          if constexpr (Charging) {
            const double grow = law.effective_growth(area, h.area, h.area_peak);
            if (grow != 0 && kind != WallElectrical::Inert) {
              // the particle's own charge at the contact point, and its image in a grounded wall
              const double own = kCoulomb * q_i / (dist * dist) * (kind == WallElectrical::Grounded ? 2.0 : 1.0);
              double e_n = dot(e_local ? e_local[i] : e_uniform, nrm) - own;
              if (particle_field)  // the others at the contact point (this wall's image of the particle is in `own`)
                e_n += wall_contact_field_n(centre_field(p, i), q_i, nrm, dist, walls[w].imaged);
              const double dqw = law.exchanged(grow, p.work_function[i],
                                               table.work_function[static_cast<std::size_t>(walls[w].material)], e_n);
              dq += dqw;
              slot.charge -= dqw;
            }
          }
          h.area = area;
          h.area_peak = std::max(h.area_peak, area);
          now |= bit;
          keep_worst(delta / ri, ii, my_worst, my_i);
        }
        if (now != was) touched_[i] = TouchedWalls{static_cast<std::uint8_t>(now)};
        if (served(i)) {
          // every share is in: own + shares, as pass 2 adds them. Nothing reads the particle's
          // charge after this: its pairs with higher rows are its own.
          // (kept in the block's arrays for the hook, which stores them when the state needs them)
          PartnerShare &s = sum[i];
          f_acc[local] = f + s.f;
          t_acc[local] = t + s.t;
          if (!done_) {
            p.f[i] = f_acc[local];
            p.t[i] = t_acc[local];
          }
          s = PartnerShare{};
          if constexpr (Charging) {
            p.charge[i] += dq + sum_dq[i];
            sum_dq[i] = 0;
          }
        } else {
          p.f[i] = f;
          p.t[i] = t;
          if constexpr (Charging) own_dq_[i] = dq;
        }
      }
      // 4. the runs of served particles are final now, while they are in the cache; the others wait
      if (!fused) continue;
      if (block_served) {
        if (done_) (*done_)(b0, b1, f_acc, t_acc);
        continue;
      }
      for (std::int64_t r0 = b0; r0 < b1;) {
        const bool final = served(static_cast<std::size_t>(r0));
        std::int64_t r1 = r0 + 1;
        while (r1 < b1 && served(static_cast<std::size_t>(r1)) == final) ++r1;
        if (!final) deferred.push_back({r0, r1});
        else if (done_) (*done_)(r0, r1, f_acc + (r0 - b0), t_acc + (r0 - b0));
        r0 = r1;
      }
    }
    scratch_[static_cast<std::size_t>(thread)] = {my_worst, my_i, my_behind, my_behind_wall};
    deferred_[static_cast<std::size_t>(thread)] = std::move(deferred);
    if (threads_here > 1) pace_.done[static_cast<std::size_t>(thread)] = static_cast<double>(work_done) / static_cast<double>(balance[n]);
  }, waited, pace_.cut.data(), pace_.seconds.data());
  if (may_prefetch) prefetch_choice_.took(omp_get_wtime() - pass_start);
  if (used > 1) pace_.update(used);
  if (used > 1 && fuse && waiting_ > 0) pace_waiting_.update(used);
  // merged: the largest overlap and the lowest particle that has it, the lowest particle behind a wall
  double worst = 0;
  std::int64_t worst_i = -1, behind = -1;
  int behind_wall = -1;
  for (int th = 0; th < used; ++th) {
    const Scratch &sc = scratch_[static_cast<std::size_t>(th)];
    if (sc.worst_index >= 0) keep_worst(sc.worst, sc.worst_index, worst, worst_i);
    if (sc.behind >= 0 && (behind < 0 || sc.behind < behind)) { behind = sc.behind; behind_wall = sc.behind_wall; }
  }
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_i;
  stats.through_wall_particle = behind;
  stats.through_wall = behind_wall;
}

void ContactForces::Pace::reset(int threads) {
  rate.assign(static_cast<std::size_t>(threads), 1.0);
  seconds.assign(static_cast<std::size_t>(threads), 0.0);
  done.assign(static_cast<std::size_t>(threads), -1.0);
  cut.resize(static_cast<std::size_t>(threads) + 1);
  for (int t = 0; t <= threads; ++t) cut[static_cast<std::size_t>(t)] = static_cast<double>(t) / threads;
}

// Each thread's pace (its share of the counted work over its time), smoothed over
// about 20 steps, sets its next share: a thread whose core runs slower, or whose
// range costs more than counted, gets less.
void ContactForces::Pace::update(int threads) {
  const double scale = reference(threads);
  double total = 0;
  for (int t = 0; t < threads; ++t) {
    const auto k = static_cast<std::size_t>(t);
    const double share = done[k] >= 0 ? done[k] : cut[k + 1] - cut[k];
    if (seconds[k] > 0 && share > 0) rate[k] = 0.95 * rate[k] + 0.05 * share / seconds[k] / scale;
    total += rate[k];
  }
  double sum = 0;
  for (int t = 0; t < threads; ++t) {
    sum += rate[static_cast<std::size_t>(t)];
    cut[static_cast<std::size_t>(t) + 1] = t + 1 == threads ? 1.0 : sum / total;
  }
  // kept from the extremes: a thread stalled once by the system must not lose its whole range
  for (int t = 1; t < threads; ++t) {
    const double even = static_cast<double>(t) / threads;
    cut[static_cast<std::size_t>(t)] = std::clamp(cut[static_cast<std::size_t>(t)], 0.5 * even, even + 0.5 * (1 - even));
  }
}

// a scale for the rates (their ratios are what counts): the mean of share / seconds this step
double ContactForces::Pace::reference(int threads) const {
  double s = 0;
  for (int t = 0; t < threads; ++t) {
    const auto k = static_cast<std::size_t>(t);
    s += seconds[k] > 0 ? (done[k] >= 0 ? done[k] : cut[k + 1] - cut[k]) / seconds[k] : 0.0;
  }
  return s > 0 ? s / threads : 1.0;
}

// The threads' ranges split the cost of the pair pass evenly: each particle weighs a listed pair's
// sweep for each pair of its row, more for each that touches (the law on it), much more for each wall
// it touches (the scalar law), and a little for itself (its kicks). The contacts are counted from the
// histories every 64 steps and at each list build: the cost moves as slowly as the bed does. Where
// the ranges fall changes no result (the same sums in the same order either way).
void ContactForces::update_balance(const NeighborList &list, std::size_t nw) {
  const std::size_t n = list.owned();
  if (balance_builds_ == list.builds() && balance_.size() == n + 1 && ++balance_age_ < 64) return;
  constexpr std::int64_t kListed = 1, kTouching = 4, kWall = 40, kParticle = 3;
  balance_builds_ = list.builds();
  balance_age_ = 0;
  balance_.resize(n + 1);
  balance_[0] = 0;
  const ContactHistory *history = list.history_.data();
  // each particle's weight on the threads (the histories' sweep is most of the cost, and the other
  // threads would wait for it), then their running sum
  for_each_index(static_cast<std::int64_t>(n), [&](std::int64_t ii) {
    const auto i = static_cast<std::size_t>(ii);
    std::int64_t w = kParticle;
    for (auto k = list.first_[i]; k < list.first_[i + 1]; ++k) w += kListed + kTouching * (history[k].area > 0);
    for (std::size_t m = 0; m < nw && i * nw + m < wall_slots_.size(); ++m) w += kWall * (wall_slots_[i * nw + m].h.area > 0);
    balance_[i + 1] = w;
  });
  for (std::size_t i = 0; i < n; ++i) balance_[i + 1] += balance_[i];
}

template <bool Charging>
void ContactForces::add_block(Particles &p, const NeighborList &list, std::int64_t b0, std::int64_t b1, RunSums &sums) {
  Vec3 *f_acc = sums.f.data(), *t_acc = sums.t.data();
  double *dq_acc = sums.dq.data();
  for (std::int64_t m = 0; m < b1 - b0; ++m) {
    f_acc[m] = Vec3{};
    t_acc[m] = Vec3{};
    dq_acc[m] = 0;
  }
  // the block's transposed rows are one contiguous run, each row in its partners' id order; the
  // shares are read where the pair loop wrote them, in list order (scattered reads overlap, while
  // scattered writes would wait on each other)
  const std::int64_t s0 = list.by_partner_first_[static_cast<std::size_t>(b0)];
  const std::int64_t s1 = list.by_partner_first_[static_cast<std::size_t>(b1)];
  for (std::int64_t s = s0; s < s1; ++s) {
    const auto k = static_cast<std::size_t>(list.by_partner_[static_cast<std::size_t>(s)]);
    const std::int64_t local = list.by_partner_particle_[static_cast<std::size_t>(s)] - b0;
    f_acc[local] += share_[k].f;
    t_acc[local] += share_[k].t;
    if constexpr (Charging) dq_acc[local] += share_dq_[k];
  }
  for (std::int64_t jj = b0; jj < b1; ++jj) {
    const std::size_t j = static_cast<std::size_t>(jj);
    p.f[j] += f_acc[jj - b0];
    p.t[j] += t_acc[jj - b0];
    if constexpr (Charging) p.charge[j] += own_dq_[j] + dq_acc[jj - b0];
  }
  if (done_) (*done_)(b0, b1, p.f.data() + b0, p.t.data() + b0);
}

template <bool Charging>
void ContactForces::add_shares(Particles &p, const NeighborList &list) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  for_each_range(n, [&](std::int64_t begin, std::int64_t end, int thread) {
    for (std::int64_t b0 = begin; b0 < end; b0 += kBlock)
      add_block<Charging>(p, list, b0, std::min(end, b0 + kBlock), run_sums_[static_cast<std::size_t>(thread)]);
  });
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
    exchange_shares_(share_, Charging ? &share_dq_ : nullptr);
    add_shares<Charging>(p, list);
  };
  if (charging_.enabled) both_passes.template operator()<true>();
  else both_passes.template operator()<false>();
  return stats;
}

ContactStats ContactForces::compute(Particles &p, NeighborList &list, const Domain &domain,
                                    const std::vector<Wall> &walls, const std::vector<WallState> &wall_states,
                                    double dt, const BlockDone *done) {
  done_ = done;
  if (n_particles_ != list.owned() || n_walls_ != walls.size())
    throw Error("bug: the wall contacts do not match the owned particles");
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  if (per_thread_.size() != threads) per_thread_.resize(threads);
  scratch_.resize(threads);
  touching_.resize(threads);
  batches_.resize(threads);
  run_sums_.resize(threads);
  for (auto &r : run_sums_) {  // (a run lies within one block)
    r.f.resize(kBlock);
    r.t.resize(kBlock);
    r.dq.resize(kBlock);
  }
  deferred_.resize(threads);
  for (auto &d : deferred_) d.reserve(4096);  // (each thread's own, far from the others' in the heap)
  for (auto &c : per_thread_)
    if (c.started.size() != collisions_.started.size()) c.resize(collisions_.n_species, collisions_.n_walls);
  const ContactStats stats = visit_law(model_, [&]<typename Law>(std::type_identity<Law>) {
    return run<Law>(p, list, domain, walls, wall_states, dt);
  });
  done_ = nullptr;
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

double ContactForces::wall_charge(std::size_t w) const {
  double sum = 0;
  for (std::size_t i = 0; i < n_particles_; ++i) sum += wall_slots_[i * n_walls_ + w].charge;
  return sum;
}

void ContactForces::set_wall_slots(std::vector<WallSlot> slots) {
  if (slots.size() != n_particles_ * n_walls_) throw Error("bug: wall contacts for the wrong number of particles");
  wall_slots_ = std::move(slots);
  mark_touched();
}

void ContactForces::set_owned(std::size_t n_owned, std::vector<WallSlot> slots) {
  n_particles_ = n_owned;
  set_wall_slots(std::move(slots));
}

}  // namespace tribo
