// Each thread's share of a pass, from its measured pace: a thread whose core runs slower, or
// whose range costs more than counted, gets less. No result depends on the shares (every sum
// is the same wherever a range ends); only the time does.
#pragma once
#include <vector>

namespace tribo {

struct ThreadPace {
  std::vector<double> rate, seconds, cut;
  std::vector<double> done;    // the share each thread did (with the ranges it took over), or -1: its cut's
  std::vector<double> pinned;  // when not empty, the cut (the tests' SchedulePolicy)

  // Even shares, for a new thread count.
  void reset(int threads);
  // The pass just done: the rates, smoothed over about 20 passes, set the next cut.
  void update(int threads);

 private:
  double reference(int threads) const;
};

}  // namespace tribo
