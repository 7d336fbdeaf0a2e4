// The progress of settling and of the run on stderr. On a terminal: a line
// rewritten in place (\r) twice a second; otherwise (a log file, a batch job) a
// plain line every tenth of the way or every minute, whichever comes first. Each
// says the simulated time, the ETA and every species' charge-to-mass ratio.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

#include "run/simulation.hpp"

namespace tribo {

class Progress {
 public:
  // `shown`: not --quiet (the same on every rank); the root decides whether stderr is a terminal.
  Progress(bool shown, const char *stage);
  // After each step `done` of `total`, on every rank (collective now and then).
  // Returns true, on every rank, when a record is due (a plain line's pace, terminal
  // or not): the caller rewrites run.json then.
  bool update(const Simulation &sim, std::int64_t done, std::int64_t total);
  // Ends a line rewritten in place.
  void end();

 private:
  using Clock = std::chrono::steady_clock;
  bool shown_, tty_ = false, open_line_ = false;
  const char *stage_;
  Clock::time_point t0_, last_line_, last_record_;
  std::int64_t first_done_ = -1;
};

// "PA -1.23 nC/g, PC 0.456 nC/g": each species' total charge over its total mass (collective).
std::string charge_to_mass_text(const Simulation &sim);

}  // namespace tribo
