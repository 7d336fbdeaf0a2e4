// SIGINT and SIGTERM ask a run to stop at the end of a step, after a checkpoint (or
// settling to stop, without one), instead of ending the process.
#pragma once
#include <csignal>

namespace tribo {

// Installs the handlers for as long as it lives, and puts the ones before back after.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals &) = delete;
  StopSignals &operator=(const StopSignals &) = delete;
  // The signal caught since the last StopSignals was made, or 0.
  static int caught();

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace tribo
