// How many threads the steps take when the user has not said: all of this process's
// share of the cores, unless fewer are faster. On a host whose other jobs keep a core
// busy, a thread that waits for the descheduled one at every pass loses to a single
// thread many times over. So from time to time the run looks at how busy other
// processes kept its CPUs (CpuLoad): when they leave fewer free than its threads, it
// takes as many threads as are free. Otherwise it times a window of steps on all the
// threads and one on a single thread, and keeps the faster. The wait until the next
// look doubles while the choice holds. The results do not depend on the count (the
// same bits on any), only the time does.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <omp.h>

#include "schedule/cpu_load.hpp"

namespace tribo {

class ThreadChoice {
 public:
  // most: the threads to use when they are faster (1: always one, nothing timed)
  explicit ThreadChoice(int most) : most_(std::max(1, most)) { use(most_); }

  // Before each step: the count for it.
  void before_step() {
    if (most_ == 1) return;
    if (phase_ != Phase::Hold || omp_get_wtime() - since_ < hold_s_) return;
    const std::optional<double> others = load_.others_since_last();
    const double free_cpus = others ? load_.cpus() - *others : most_;
    if (free_cpus < most_ - 0.5)
      decide(std::clamp(static_cast<int>(std::floor(free_cpus + 0.5)), 1, most_));
    else
      start(Phase::Most);
  }

  // After each step: ends a timed window once it has run long enough to be fair.
  void after_step() {
    if (most_ == 1 || phase_ == Phase::Hold) return;
    ++steps_;
    const double elapsed = omp_get_wtime() - since_;
    if (steps_ < kWindowSteps || elapsed < kWindowSeconds) return;
    const double per_step = elapsed / static_cast<double>(steps_);
    if (phase_ == Phase::Most) {
      most_per_step_ = per_step;
      start(Phase::One);
      return;
    }
    decide(per_step < most_per_step_ ? 1 : most_);
  }

  int threads() const { return threads_; }
  int chosen() const { return chosen_; }
  std::int64_t choices() const { return choices_; }  // choices made so far

 private:
  enum class Phase { Most, One, Hold };
  static constexpr std::int64_t kWindowSteps = 20;
  static constexpr double kWindowSeconds = 0.01, kFirstHold = 1.0, kLongestHold = 30.0;

  void decide(int chosen) {
    hold_s_ = chosen == chosen_ ? std::min(kLongestHold, 2 * hold_s_) : kFirstHold;
    chosen_ = chosen;
    ++choices_;
    start(Phase::Hold);
    load_.others_since_last();  // (the next look sees the hold alone)
  }
  void start(Phase phase) {
    phase_ = phase;
    steps_ = 0;
    use(phase == Phase::Most ? most_ : phase == Phase::One ? 1 : chosen_);
    since_ = omp_get_wtime();
  }
  void use(int threads) {
    if (threads != threads_) omp_set_num_threads(threads);
    threads_ = threads;
  }

  int most_;
  CpuLoad load_;
  int threads_ = 0, chosen_ = 0;
  Phase phase_ = Phase::Most;
  std::int64_t steps_ = 0, choices_ = 0;
  double since_ = omp_get_wtime(), hold_s_ = kFirstHold, most_per_step_ = 0;
};

}  // namespace tribo
