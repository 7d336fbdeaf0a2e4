// One run into a run folder, as `tribodem run` and `tribodem resume` make it: the set-up
// report, settling, the steps with their outputs (series.csv, particles/*.csv, ParaView
// snapshots), checkpoints, signals and run.json. An object that owns the Simulation, so that
// a caller (the command line, a Python module) holds it and drives it a stretch at a time:
//
//   Run run(scenario, options);           // or Run::resume(folder, options)
//   if (run.settle())
//     while (run.advance(1000)) look_at(run.simulation());
//   return run.finish();
//
// Every call is collective under MPI. One that throws Error leaves run.json saying why
// ("failed"); the files written until then stay.
#pragma once
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "run/outputs.hpp"
#include "run/progress.hpp"
#include "run/run_folder.hpp"
#include "run/run_record.hpp"
#include "run/runner.hpp"
#include "run/simulation.hpp"
#include "run/stop_signals.hpp"
#include "schedule/thread_choice.hpp"

namespace tribo {

class Run {
 public:
  // A new run into opt.out: the folder made, locked and empty (or emptied, with opt.overwrite),
  // scenario.resolved.toml and run.json written, the particles placed (the simulation keeps
  // its own copy of `sc`), the set-up reported and the outputs begun.
  Run(const Scenario &sc, RunOptions opt);
  // Continues the run in `dir` from its checkpoint: the same files as an uninterrupted run.
  static std::unique_ptr<Run> resume(const std::filesystem::path &dir, RunOptions opt);
  Run(const Run &) = delete;
  Run &operator=(const Run &) = delete;

  // Lets the bed settle for at most placement.settle (nothing for a resumed run, or when done
  // already). False when a signal stopped it: the run is then over, with no checkpoint.
  bool settle();
  // At most `steps` more steps, not past the end, with the outputs and checkpoints due
  // (settling first, when settle() was not called). True while steps are left; false at
  // the end, or when the run stopped (a signal, opt.checkpoint_at_step; with a checkpoint
  // to resume from after settling) and is over.
  bool advance(std::int64_t steps);
  // The same, until the simulated time reaches t (s).
  bool advance_to(double t) { return !over() && advance(steps_to(t)); }
  // The steps from now until the simulated time reaches t (s): 0 when it has.
  std::int64_t steps_to(double t) const;
  // The steps left, then the end: run.json "completed", the checkpoint removed, the summary
  // line. Returns the exit code, of the stop when the run stopped before its end.
  int finish();

  bool over() const { return exit_code_.has_value(); }
  int exit_code() const { return exit_code_.value(); }  // once over
  std::int64_t total_steps() const { return total_; }
  const std::filesystem::path &folder() const { return opt_.out; }
  const Simulation &simulation() const { return *sim_; }
  // Between calls, to set charges or velocities (Simulation::set_charges, set_velocities).
  Simulation &simulation() { return *sim_; }
  // A checkpoint now (settling first, and step 0's outputs when not written yet), to resume
  // from with Run::resume; the run goes on. Collective.
  void checkpoint();
  const Scenario &scenario() const { return sim_->scenario(); }

 private:
  struct Resumed {};
  Run(Resumed, const std::filesystem::path &dir, RunOptions opt);
  struct Due {
    bool series, csv, snap;
    bool any() const { return series || csv || snap; }
  };
  using Clock = std::chrono::steady_clock;

  // What a call does, with run.json made to say "failed" and why when it throws Error.
  template <typename Fn>
  auto recording_failure(const Scenario &sc, Fn &&fn);
  void use_threads() const;  // the run's thread count, for the calling thread
  void begin();  // the timed loop's start: step 0's outputs and first checkpoint (a fresh run)
  void step_once(std::int64_t s, std::int64_t until);  // step s, its outputs, signals and checkpoints
  Due due_at(std::int64_t s, bool last) const;
  void write_outputs(std::int64_t s, bool last);
  void write_checkpoint();  // collective; the root writes the file
  void record_loop(std::int64_t s);  // the loop's figures after step s, into rec_
  void stop(std::int64_t s, bool asked);
  void complete();
  void interrupted_settling();

  StopSignals signals_;  // first: a signal from here on ends the run with a word, never silently
  RunOptions opt_;
  RunRecord rec_;
  std::optional<RunFolderLock> lock_;  // the root's, for as long as the run lives
  std::unique_ptr<Simulation> sim_;
  std::optional<ThreadChoice> thread_choice_;  // with the default count only
  std::optional<RunOutputs> out_;      // the root's
  bool fresh_ = true;                  // from time zero, not from a checkpoint
  std::int64_t particle_steps_at_start_ = 0;  // Simulation::particle_steps() at the timed loop's start
  bool settled_ = false;
  bool warned_field_ = false;          // the warning of a field past air breakdown is given
  std::optional<int> exit_code_;       // once the run is over

  // the timed loop, from the first call that steps
  bool begun_ = false;
  std::int64_t total_ = 0, first_ = 1, next_ = 1;  // the last step; the first and the next of this process
  std::int64_t k_series_ = 0, k_csv_ = 0, k_snap_ = 0;  // output intervals in steps (0: none)
  StepTimes t_start_;                  // the simulation's before the loop (settling is not counted)
  Clock::time_point t0_, last_checkpoint_;
  std::optional<Progress> progress_;
  bool hold_ = false;                  // a checkpoint or a stop waits for a step that leaves the state whole
};

}  // namespace tribo
