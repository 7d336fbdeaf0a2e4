// How many of this process's CPUs other processes kept busy since the last look: the
// busy time of the CPUs it may run on (/proc/stat, the lines of the CPUs in its
// affinity mask) less its own CPU time, over the wall time between two looks.
#pragma once
#include <optional>
#include <vector>

namespace tribo {

class CpuLoad {
 public:
  CpuLoad();
  // CPUs' worth of other processes' work since the last call (or since construction);
  // nothing when /proc/stat cannot be read or too little time has passed to tell.
  std::optional<double> others_since_last();
  int cpus() const { return static_cast<int>(mine_.size()); }

 private:
  struct Sample {
    double busy_s = 0, own_s = 0, wall_s = 0;
    bool ok = false;
  };
  Sample sample() const;

  std::vector<int> mine_;  // the CPUs of the affinity mask
  Sample last_;
};

}  // namespace tribo
