#include "schedule/cpu_load.hpp"

#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace tribo {
namespace {

double seconds_of(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

CpuLoad::CpuLoad() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) mine_.push_back(c);
  last_ = sample();
}

// A line "cpuN user nice system idle iowait irq softirq steal ..." in clock ticks: busy is
// all but idle and iowait.
CpuLoad::Sample CpuLoad::sample() const {
  Sample s;
  s.wall_s = seconds_of(CLOCK_MONOTONIC);
  s.own_s = seconds_of(CLOCK_PROCESS_CPUTIME_ID);
  std::ifstream in("/proc/stat");
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  if (!in || tick <= 0 || mine_.empty()) return s;
  std::string line;
  std::size_t found = 0;
  while (std::getline(in, line) && line.compare(0, 3, "cpu") == 0) {
    int cpu = -1;
    if (std::sscanf(line.c_str(), "cpu%d", &cpu) != 1 || !std::binary_search(mine_.begin(), mine_.end(), cpu)) continue;
    std::istringstream fields(line.substr(line.find(' ')));
    double v[8] = {};
    for (double &x : v) fields >> x;
    s.busy_s += (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / tick;
    ++found;
  }
  s.ok = found == mine_.size();
  return s;
}

std::optional<double> CpuLoad::others_since_last() {
  const Sample now = sample();
  const Sample before = last_;
  last_ = now;
  const double wall = now.wall_s - before.wall_s;
  if (!now.ok || !before.ok || wall < 0.2) return std::nullopt;  // (ticks of 10 ms: too coarse below)
  return std::max(0.0, (now.busy_s - before.busy_s - (now.own_s - before.own_s)) / wall);
}

}  // namespace tribo
