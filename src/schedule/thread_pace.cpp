#include "schedule/thread_pace.hpp"

#include <algorithm>
#include <cstddef>

namespace tribo {

void ThreadPace::reset(int threads) {
  rate.assign(static_cast<std::size_t>(threads), 1.0);
  seconds.assign(static_cast<std::size_t>(threads), 0.0);
  done.assign(static_cast<std::size_t>(threads), -1.0);
  cut.resize(static_cast<std::size_t>(threads) + 1);
  for (int t = 0; t <= threads; ++t) cut[static_cast<std::size_t>(t)] = static_cast<double>(t) / threads;
}

// Each thread's pace (its share of the counted work over its time), smoothed over
// about 20 steps, sets its next share.
void ThreadPace::update(int threads) {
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
double ThreadPace::reference(int threads) const {
  double s = 0;
  for (int t = 0; t < threads; ++t) {
    const auto k = static_cast<std::size_t>(t);
    s += seconds[k] > 0 ? (done[k] >= 0 ? done[k] : cut[k + 1] - cut[k]) / seconds[k] : 0.0;
  }
  return s > 0 ? s / threads : 1.0;
}

}  // namespace tribo
