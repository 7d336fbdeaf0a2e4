// How the pair pass's blocks are shared between the threads. Each thread takes a
// range of about equal counted work (its share from its measured pace, ThreadPace),
// claims the range's blocks in order, and when done takes over the far end of a
// slower thread's (RangeSteal). The runs of particles a block could not finish
// (their partners' shares wait for pass 2) are shared out again once every thread
// is done, in the same parallel region. Whether the pass prefetches is timed
// (PrefetchChoice). None of this changes a result: the sums are the same wherever a
// range ends (schedule/partner_shares.hpp); only the time does.
#pragma once
#include <cstdint>

#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include <omp.h>

#include "core/parallel.hpp"
#include "neighbor/neighbor_list.hpp"
#include "schedule/partner_shares.hpp"
#include "schedule/prefetch_choice.hpp"
#include "schedule/range_steal.hpp"
#include "schedule/thread_pace.hpp"

namespace tribo {

// The tests' choices, taken instead of the schedule's own (no result may depend on them).
struct SchedulePolicy {
  // the threads' first shares of the work (cumulative, threads + 1 of them from 0 to 1) instead
  // of their pace; a thread that is done still takes over the rest of a slower one's range
  std::vector<double> pinned_cut;
  // on one thread: after every `take_over_every` blocks it claims, the thread takes over the rest
  // of its range from the lowest particle another thread could take, does it, and goes back to the
  // block it left, as a thread that is done would (but at once and in a set order). 0: never.
  int take_over_every = 0;
};

// A block as its thread claimed it.
struct ClaimedBlock {
  std::int64_t b0, b1;      // its particles
  std::int64_t begin, end;  // its range as it stood at the claim
  int lowest, highest;      // its rows' lowest source and highest partner
};

class BlockSchedule {
 public:
  static constexpr std::int64_t kBlock = 256;
  static_assert(kBlock == NeighborList::kRowRun, "a whole block's rows are one run of the list's");
  static_assert(kBlock == PartnerShares::kRun, "pass 2's runs lie within one block");

  void set_policy(SchedulePolicy p) {
    pace_.pinned = std::move(p.pinned_cut);
    take_over_every_ = p.take_over_every;
  }
  std::int64_t ranges_taken_over() const { return steal_->steals(); }  // over all passes so far

  // The work of particles [0, i) for the ranges: weight(i) is particle i's. Counted again at each
  // list build and every 64 passes (the cost moves as slowly as the bed does).
  template <typename Weight>
  void update_work(const NeighborList &list, Weight &&weight);

  // Pass 1 over the list's owned particles: on each thread, worker = make_worker(thread), then
  // worker.block(ClaimedBlock, deferred runs) for each block it claims. With
  // `fuse`, then pass 2 for the deferred runs: add_run(b0, b1, thread), each thread a share.
  // `may_prefetch`: the pass may prefetch, as PrefetchChoice times it (prefetching() says).
  template <typename MakeWorker, typename AddRun>
  void run(const NeighborList &list, bool fuse, bool may_prefetch, MakeWorker &&make_worker, AddRun &&add_run);
  bool prefetching() const { return prefetch_pass_; }
  int threads_used() const { return used_; }

 private:
  template <typename Worker>
  void claim_blocks(const NeighborList &list, std::int64_t own_begin, std::int64_t own_end, int thread,
                    std::vector<ParticleRun> &deferred, Worker &worker);
  template <typename AddRun>
  void share_waiting(int thread, int threads, AddRun &add_run);

  std::vector<std::int64_t> work_;  // the pass's work over [0, i)
  std::int64_t work_builds_ = -1;   // the list build it was counted on
  int work_age_ = 0;                // passes since
  ThreadPace pace_, pace_waiting_;  // the ranges of pass 1; the shares of the runs that wait for pass 2
  std::int64_t waiting_ = 0;        // how many particles waited at the last pass
  std::vector<std::vector<ParticleRun>> deferred_;  // per thread
  std::unique_ptr<RangeSteal> steal_ = std::make_unique<RangeSteal>();
  PrefetchChoice prefetch_choice_;
  bool prefetch_pass_ = false;
  int take_over_every_ = 0;
  int used_ = 1;
};

template <typename Weight>
void BlockSchedule::update_work(const NeighborList &list, Weight &&weight) {
  const std::size_t n = list.owned();
  if (work_builds_ == list.builds() && work_.size() == n + 1 && ++work_age_ < 64) return;
  work_builds_ = list.builds();
  work_age_ = 0;
  work_.resize(n + 1);
  work_[0] = 0;
  // each particle's weight on the threads (the histories' sweep is most of the cost, and the other
  // threads would wait for it), then their running sum
  for_each_index(static_cast<std::int64_t>(n),
                 [&](std::int64_t i) { work_[static_cast<std::size_t>(i) + 1] = weight(static_cast<std::size_t>(i)); });
  for (std::size_t i = 0; i < n; ++i) work_[i + 1] += work_[i];
}

template <typename MakeWorker, typename AddRun>
void BlockSchedule::run(const NeighborList &list, bool fuse, bool may_prefetch, MakeWorker &&make_worker,
                        AddRun &&add_run) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  const int threads = omp_get_max_threads();
  if (deferred_.size() != static_cast<std::size_t>(threads)) {
    deferred_.resize(static_cast<std::size_t>(threads));
    for (auto &d : deferred_) d.reserve(4096);  // (each thread's own, far from the others' in the heap)
  }
  for (auto &d : deferred_) d.clear();
  if (pace_.rate.size() != static_cast<std::size_t>(threads)) pace_.reset(threads);
  if (pace_waiting_.rate.size() != static_cast<std::size_t>(threads)) pace_waiting_.reset(threads);
  if (pace_.pinned.size() == static_cast<std::size_t>(threads) + 1) pace_.cut = pace_.pinned;
  steal_->reset(threads);
  prefetch_pass_ = may_prefetch && prefetch_choice_.next();
  const double pass_start = may_prefetch ? omp_get_wtime() : 0.0;
  const std::int64_t *work = work_.data();
  auto waited = [&](int thread, int nt) {
    if (fuse) share_waiting(thread, nt, add_run);
  };
  used_ = for_each_weighted_range(
      n, [work](std::int64_t i) { return work[i]; },
      [&](std::int64_t own_begin, std::int64_t own_end, int thread) {
        // this thread's runs, moved out while it works: the threads' vector headers share a cache
        // line, which each push_back would pass between the cores
        std::vector<ParticleRun> deferred = std::move(deferred_[static_cast<std::size_t>(thread)]);
        auto worker = make_worker(thread);
        claim_blocks(list, own_begin, own_end, thread, deferred, worker);
        deferred_[static_cast<std::size_t>(thread)] = std::move(deferred);
      },
      waited, pace_.cut.data(), pace_.seconds.data());
  if (may_prefetch) prefetch_choice_.took(omp_get_wtime() - pass_start);
  if (used_ > 1) pace_.update(used_);
  if (used_ > 1 && fuse && waiting_ > 0) pace_waiting_.update(used_);
}

// The blocks of this thread's range, then of those it takes over from slower threads (see
// RangeSteal). They end on multiples of kBlock (a range's first may be shorter), so that each lies
// within one aligned 256: a pair's owner is its block's base plus its low byte (OwnerInBlock).
template <typename Worker>
void BlockSchedule::claim_blocks(const NeighborList &list, std::int64_t own_begin, std::int64_t own_end, int thread,
                                 std::vector<ParticleRun> &deferred, Worker &worker) {
  RangeSteal &steal = *steal_;
  const std::int64_t *work = work_.data();
  const int threads_here = omp_get_num_threads();
  const int test_take_over = take_over_every_;
  const int *partner = list.partner().data();
  const int *row_lowest = list.row_lowest_source().data(), *row_highest = list.row_highest_partner().data();
  const int *run_lowest = list.run_lowest_source().data(), *run_highest = list.run_highest_partner().data();
  constexpr auto kRun = static_cast<std::int64_t>(NeighborList::kRowRun);
  // each block's rows' lowest source and highest partner, found as it is claimed, and its highest
  // partner below the range's end (a row of the first slice reaches the last across the period)
  int lowest = 0, highest = 0;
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
      for (std::int64_t k = list.first()[static_cast<std::size_t>(i)]; k < list.first()[static_cast<std::size_t>(i) + 1]; ++k)
        if (partner[k] < range_end) below = std::max(below, partner[k]);
    }
    lowest = lo, highest = hi;
    return below;
  };
  int range = steal.add(own_begin, own_end);
  std::int64_t work_done = 0;  // (counted work: for the pace, on more than one thread)
  int left_range = -1;         // (the tests' take-over on one thread: the range it left, to go back to)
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
    if (threads_here > 1) work_done += work[blk.b1] - work[blk.b0];
    worker.block(ClaimedBlock{blk.b0, blk.b1, blk.begin, blk.end, lowest, highest}, deferred);
  }
  if (threads_here > 1)
    pace_.done[static_cast<std::size_t>(thread)] = static_cast<double>(work_done) / static_cast<double>(work[list.owned()]);
}

// Pass 2 for the runs that waited: each writes its own particles only, so any thread may take any
// of them; each takes a share of them, by its pace on them (the thread that wrote most of their
// shares reads them faster), counted from the end: the first thread takes the last range's last
// particles, those whose partners across the period its own first block reads at the next step (a
// range's first block reads what the prefetch of the block before brings to the others), and the
// last thread its own range's first.
template <typename AddRun>
void BlockSchedule::share_waiting(int thread, int threads, AddRun &add_run) {
  const double t0 = omp_get_wtime();
  std::int64_t total = 0;
  for (const auto &d : deferred_)
    for (const ParticleRun &b : d) total += b.end - b.begin;
  const double *cut = pace_waiting_.cut.data();
  const auto share_begin = static_cast<std::int64_t>(static_cast<double>(total) * cut[thread]);
  const auto share_end =
      thread + 1 == threads ? total : static_cast<std::int64_t>(static_cast<double>(total) * cut[thread + 1]);
  const std::int64_t from = total - share_end, to = total - share_begin;
  std::int64_t seen = 0;  // particles of the runs before this one
  for (const auto &d : deferred_)
    for (const ParticleRun &b : d) {
      const std::int64_t lo = std::max(from, seen), hi = std::min(to, seen + b.end - b.begin);
      if (lo < hi) add_run(b.begin + lo - seen, b.begin + hi - seen, thread);
      seen += b.end - b.begin;
    }
  pace_waiting_.seconds[static_cast<std::size_t>(thread)] = omp_get_wtime() - t0;
  if (thread == 0) waiting_ = total;
}

}  // namespace tribo
