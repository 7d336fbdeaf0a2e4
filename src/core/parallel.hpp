// Loops over particles or pairs, on OpenMP threads when there is enough work.
// A parallel region costs system calls even when it runs on one thread
// (libgomp), so small loops and one-thread runs do not open one at all.
// Each thread gets one contiguous static range; what a loop writes depends only
// on the index, never on the thread, so results do not depend on the count.
#pragma once
#include <algorithm>
#include <cstdint>

#include <omp.h>

namespace tribo {

inline constexpr std::int64_t kParallelMin = 256;

inline bool worth_threads(std::int64_t n) { return n > kParallelMin && omp_get_max_threads() > 1; }

// fn(i) for i in [0, n).
template <typename Fn>
void for_each_index(std::int64_t n, Fn &&fn) {
  if (!worth_threads(n)) {
    for (std::int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) fn(i);
}

// fn(i) for i in [0, n) where the work per index varies along the range (the
// threads take chunks of `chunk` indices as they come free).
template <typename Fn>
void for_each_index_uneven(std::int64_t n, std::int64_t chunk, Fn &&fn) {
  if (!worth_threads(n)) {
    for (std::int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
#pragma omp parallel for schedule(dynamic, chunk)
  for (std::int64_t i = 0; i < n; ++i) fn(i);
}

// fn(begin, end, thread) once per thread over contiguous ranges covering [0, n);
// returns the number of threads used (per-thread results are indexed 0 .. that - 1).
template <typename Fn>
int for_each_range(std::int64_t n, Fn &&fn) {
  if (!worth_threads(n)) {
    fn(std::int64_t{0}, n, 0);
    return 1;
  }
  int used = 1;
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::int64_t chunk = (n + nt - 1) / nt;
    const std::int64_t b = std::min(n, chunk * t), e = std::min(n, b + chunk);
    fn(b, e, t);
    if (t == 0) used = nt;
  }
  return used;
}

// The same over ranges of about equal work: weight(i), non-decreasing, is the work
// of [0, i). Thread t takes the work from cut[t] to cut[t + 1] (fractions of the
// whole, cut[0] = 0 and cut[threads] = 1; null: equal shares), and its time on it
// goes to seconds[t] when given. Then, once every thread is done with its range,
// then(thread, threads) on each thread (in the same parallel region: one fork and
// join, not two).
template <typename Weight, typename Fn, typename Then>
int for_each_weighted_range(std::int64_t n, Weight &&weight, Fn &&fn, Then &&then, const double *cut = nullptr,
                            double *seconds = nullptr) {
  if (!worth_threads(n)) {
    fn(std::int64_t{0}, n, 0);
    then(0, 1);
    return 1;
  }
  int used = 1;
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const double total = static_cast<double>(weight(n));
    // the first index whose weight reaches the share of the threads before
    auto start = [&](int k) {
      if (k == 0) return std::int64_t{0};
      if (k == nt) return n;
      const double target = total * (cut ? cut[k] : static_cast<double>(k) / nt);
      std::int64_t lo = 0, hi = n;
      while (lo < hi) {
        const std::int64_t mid = lo + (hi - lo) / 2;
        if (static_cast<double>(weight(mid)) < target) lo = mid + 1;
        else hi = mid;
      }
      return lo;
    };
    const double t0 = seconds ? omp_get_wtime() : 0.0;
    fn(start(t), start(t + 1), t);
    if (seconds) seconds[t] = omp_get_wtime() - t0;
    if (t == 0) used = nt;
#pragma omp barrier
    then(t, nt);
  }
  return used;
}

}  // namespace tribo
