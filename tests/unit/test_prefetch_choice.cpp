// The pair pass's choice to prefetch or not, from its own times.
#include <gtest/gtest.h>

#include <vector>

#include "schedule/prefetch_choice.hpp"

using namespace tribo;

namespace {
// One trial: each pass timed `with` or `without` as next() asks; returns the modes asked for.
std::vector<bool> run_trial(PrefetchChoice &c, double with, double without) {
  std::vector<bool> asked;
  for (int k = 0; k < 2 * PrefetchChoice::kTrialPasses; ++k) {
    const bool on = c.next();
    asked.push_back(on);
    c.took(on ? with : without);
  }
  return asked;
}
}  // namespace

// A trial alternates, starting with prefetching, so that both ways see the same stretch of the run.
TEST(PrefetchChoice, ATrialAlternatesBothWays) {
  PrefetchChoice c;
  const std::vector<bool> asked = run_trial(c, 1.0, 2.0);
  for (std::size_t k = 0; k < asked.size(); ++k) EXPECT_EQ(asked[k], k % 2 == 0) << "pass " << k;
  EXPECT_EQ(c.trials(), 1);
}

// The faster way is kept until the next trial, whichever it is.
TEST(PrefetchChoice, TheFasterWayIsKeptUntilTheNextTrial) {
  for (const bool faster_with : {true, false}) {
    PrefetchChoice c;
    run_trial(c, faster_with ? 1.0 : 1.2, faster_with ? 1.2 : 1.0);
    EXPECT_EQ(c.chosen(), faster_with);
    for (std::int64_t k = 0; k < PrefetchChoice::kKeep; ++k) {
      ASSERT_EQ(c.next(), faster_with) << "pass " << k << " after the trial";
      c.took(5.0);  // (times between trials count for nothing)
    }
    EXPECT_EQ(c.chosen(), faster_with);
    // then a new trial, which the other way may win
    run_trial(c, faster_with ? 1.2 : 1.0, faster_with ? 1.0 : 1.2);
    EXPECT_EQ(c.chosen(), !faster_with);
    EXPECT_EQ(c.trials(), 2);
  }
}

// A pass or two that the host stalls does not decide (the median of each way, not the sum).
TEST(PrefetchChoice, AStalledPassDoesNotDecide) {
  PrefetchChoice c;
  for (int k = 0; k < 2 * PrefetchChoice::kTrialPasses; ++k) {
    const bool on = c.next();
    const double t = on ? (k == 0 || k == 2 ? 100.0 : 1.0) : 1.1;
    c.took(t);
  }
  EXPECT_TRUE(c.chosen());
}
