// Whether the pair pass prefetches the next block's partners, chosen by timing the pass both ways.
// Prefetching wins where the state streams from memory and loses where it sits in the last-level
// cache, where the loop that asks for the lines is all it adds; which one a bed of a given size
// meets depends on the host and on what else shares its cache (docs/performance.md has the
// measured figures). A guest cannot see how much cache it has,
// so the pass is timed: in a trial, passes alternate with and without, so that both see the same
// bed and the same minutes of the host, and the faster by the median is kept until the next trial.
// Where the lines come from changes no result.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>

namespace tribo {

class PrefetchChoice {
 public:
  static constexpr int kTrialPasses = 16;     // timed each way in a trial
  static constexpr std::int64_t kKeep = 2048; // passes between trials (a trial's 16 slower passes: under 0.1 % of them)

  // Whether the next pass prefetches.
  bool next() const { return in_trial() ? trial_ % 2 == 0 : chosen_; }

  // The pass just done (with or without, as next() said) took `seconds`.
  void took(double seconds) {
    if (!in_trial()) {
      if (++kept_ >= kKeep) trial_ = kept_ = 0;
      return;
    }
    auto &times = trial_ % 2 == 0 ? with_ : without_;
    times[static_cast<std::size_t>(trial_ / 2)] = seconds;
    if (++trial_ < 2 * kTrialPasses) return;
    chosen_ = median(with_) < median(without_);
    ++trials_;
  }

  bool chosen() const { return chosen_; }  // the last trial's choice (before the first: prefetch)
  int trials() const { return trials_; }

 private:
  bool in_trial() const { return trial_ < 2 * kTrialPasses; }
  static double median(std::array<double, kTrialPasses> t) {
    std::nth_element(t.begin(), t.begin() + kTrialPasses / 2, t.end());
    return t[kTrialPasses / 2];
  }
  int trial_ = 0;  // passes into the trial; 2 kTrialPasses when none is under way
  std::int64_t kept_ = 0;
  bool chosen_ = true;
  int trials_ = 0;
  std::array<double, kTrialPasses> with_{}, without_{};
};

}  // namespace tribo
