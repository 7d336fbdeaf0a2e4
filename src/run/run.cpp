#include "run/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include <omp.h>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"

namespace tribo {
namespace {

std::int64_t every_steps(double every, double dt) {
  if (every <= 0) return 0;
  return std::max<std::int64_t>(1, std::llround(every / dt));
}

// What only the root does (writing files), made collective: when it fails there,
// every rank throws the same Error instead of waiting for the root forever.
template <typename Fn>
void on_root(const Comm &comm, Fn &&fn) {
  std::optional<Error> problem;
  if (comm.root()) {
    try {
      fn();
    } catch (const Error &e) {
      problem = e;
    }
  }
  if (comm.parallel()) comm.agree(problem ? &*problem : nullptr);
  else if (problem) throw *problem;
}

// The user's count, or by default (then chosen as the run goes, ThreadChoice) all cores,
// shared between the ranks on this machine (spinning threads on a core another rank
// also uses slow both down many times).
int set_threads(const Scenario &sc, const RunOptions &opt, std::optional<ThreadChoice> &choice) {
  const int cores = std::min(omp_get_num_procs(), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const int share = std::max(1, cores / std::max(1, Comm::world().ranks_here()));
  const int threads = opt.threads > 0 ? opt.threads : (sc.threads > 0 ? sc.threads : share);
  omp_set_num_threads(threads);
  if (opt.threads <= 0 && sc.threads <= 0 && threads > 1) choice.emplace(threads);
  return threads;
}

// The folder made, locked and empty (or emptied, with --overwrite), on the root.
void open_run_folder(const Scenario &sc, const RunOptions &opt, std::optional<RunFolderLock> &lock) {
  on_root(Comm::world(), [&] {
    std::error_code ec;
    std::filesystem::create_directories(opt.out, ec);
    if (ec || !std::filesystem::is_directory(opt.out))
      throw Error(fmt::format("cannot create the run folder '{}': {}", opt.out.string(), ec ? ec.message() : "not a folder"));
    lock.emplace(opt.out);
    prepare_run_folder(opt.out, opt.overwrite);
    write_file_atomically(opt.out / "scenario.resolved.toml", resolved_text(sc));
  });
}

void report_settling(const Scenario &sc, const SettleReport &st, const RunOptions &opt) {
  if (opt.quiet || !Comm::world().root()) return;
  const std::string energy = fmt::format("kinetic energy {:.3g} J per grain, {:.3g} m g d", st.energy, st.energy_ratio);
  if (st.end == SettleReport::End::AtRest)
    std::fprintf(stderr, "settled       at rest after %.4g s (%s, below %.3g m g d = %.3g J for %.3g s)\n", st.time,
                 energy.c_str(), sc.settle_rest_energy, st.threshold, sc.settle_window);
  else if (st.end == SettleReport::End::MaxTime)
    std::fprintf(stderr, "settling      stopped at the maximum %.4g s, %s (%s)\n", sc.settle,
                 sc.settle_rest_energy > 0 ? "still moving" : "as asked (settle_rest_energy = 0)", energy.c_str());
}

std::int64_t steps_of(const Scenario &sc, double dt) {
  return sc.steps ? *sc.steps : static_cast<std::int64_t>(std::ceil(sc.duration / dt - 1e-9));
}

}  // namespace

template <typename Fn>
auto Run::recording_failure(const Scenario &sc, Fn &&fn) {
  try {
    return fn();
  } catch (const Error &e) {
    rec_.status = "failed";
    rec_.message = e.what();
    try {
      write_run_json(opt_.out, sim_.get(), sc, rec_);
    } catch (const Error &) {
    }
    throw;
  }
}

Run::Run(const Scenario &sc, RunOptions opt) : opt_(std::move(opt)) {
  const Comm &comm = Comm::world();
  rec_.threads = set_threads(sc, opt_, thread_choice_);
  open_run_folder(sc, opt_, lock_);
  recording_failure(sc, [&] {
    write_run_json(opt_.out, nullptr, sc, rec_);  // "running": a crash leaves that, and the scenario's hash
    sim_ = std::make_unique<Simulation>(sc);
    rec_.particles = comm.sum(static_cast<std::int64_t>(sim_->owned()));
    if (!opt_.quiet && comm.root()) {
      std::fputs(describe_setup(sc).c_str(), stderr);
      std::fprintf(stderr, "particles     %lld%s\n", static_cast<long long>(rec_.particles),
                   comm.parallel() ? fmt::format(" on {} ranks", comm.size()).c_str() : "");
      std::fputs(sim_->field_report(rec_.particles).c_str(), stderr);
      if (const auto &m = sim_->mesh_parameters())
        std::fprintf(stderr, "mesh field    cut-off %.3g mm, grid %d x %d x %d (spacing %.3g mm)\n", m->cutoff * 1e3,
                     m->nodes[0], m->nodes[1], m->nodes[2], m->spacing * 1e3);
    }
    // before settling: an unwritable folder fails at once
    on_root(comm, [&] { out_.emplace(opt_.out, *sim_, true); });
  });
  total_ = steps_of(scenario(), sim_->dt());
}

std::unique_ptr<Run> Run::resume(const std::filesystem::path &dir, RunOptions opt) {
  return std::unique_ptr<Run>(new Run(Resumed{}, dir, std::move(opt)));
}

Run::Run(Resumed, const std::filesystem::path &dir, RunOptions opt) : opt_(std::move(opt)), fresh_(false) {
  const Comm &comm = Comm::world();
  opt_.out = dir;
  on_root(comm, [&] {
    if (!std::filesystem::is_directory(dir)) throw Error(fmt::format("no run folder '{}'", dir.string()));
    lock_.emplace(dir);
  });
  // the root reads the file and every rank takes its part (on any rank count)
  std::vector<unsigned char> payload;
  on_root(comm, [&] { payload = read_run_checkpoint(dir); });
  comm.broadcast(payload);
  Scenario sc = load_scenario(dir / "scenario.resolved.toml");
  ByteReader r(payload.data(), payload.size(), fmt::format("checkpoint '{}'", (dir / "checkpoint.bin").string()));
  const std::string checkpoint_text = r.string();
  if (checkpoint_text != resolved_text(sc)) throw scenario_mismatch(dir, checkpoint_text);
  warned_field_ = r.value<bool>();
  rec_.threads = set_threads(sc, opt_, thread_choice_);
  sim_ = std::make_unique<Simulation>(std::move(sc), r);
  on_root(comm, [&] {
    out_.emplace(dir, *sim_, false);
    out_->load(r);
    if (!r.done()) throw Error("the checkpoint has data past its end (damaged file)");
  });
  if (opt_.checkpoint_at_step >= 0 && opt_.checkpoint_at_step <= sim_->steps_done())
    throw Error(fmt::format("--checkpoint-at-step {}: the run in '{}' is at step {} already; give a later step",
                            opt_.checkpoint_at_step, dir.string(), sim_->steps_done()));
  if (!opt_.quiet && comm.root())
    std::fprintf(stderr, "resuming %s at step %lld, t = %.6g s\n", dir.c_str(), static_cast<long long>(sim_->steps_done()),
                 sim_->time());
  settled_ = true;  // before time zero, in the run that wrote the checkpoint
  total_ = steps_of(scenario(), sim_->dt());
}

bool Run::settle() {
  use_threads();
  if (over() || settled_) return !over();
  settled_ = true;
  const Scenario &sc = scenario();
  if (sc.settle <= 0) return true;
  return recording_failure(sc, [&] {
    const Comm &comm = sim_->comm();
    const auto t_settle = Clock::now();
    Progress progress(opt_.progress && !opt_.quiet, "settling");
    rec_.settling = sim_->settle(SettleCriteria{sc.settle, sc.settle_rest_energy, sc.settle_window,
                                                  sim_->timestep_report().settle_dt, sc.settle_quench},
                                 [] { return StopSignals::caught() != 0; }, [&](std::int64_t s, std::int64_t n) {
                                   if (thread_choice_) {
                                     thread_choice_->after_step();
                                     thread_choice_->before_step();
                                   }
                                   if (progress.update(*sim_, s, n))
                                     on_root(comm, [&] { write_run_json(opt_.out, sim_.get(), sc, rec_); });
                                 });
    progress.end();
    rec_.settle_wall_s = std::chrono::duration<double>(Clock::now() - t_settle).count();
    if (rec_.settling->end == SettleReport::End::Interrupted) {
      interrupted_settling();
      return false;
    }
    report_settling(sc, *rec_.settling, opt_);
    return true;
  });
}

// A signal while settling: no state to continue from before time zero, so the run
// ends with a word in run.json and on stderr.
void Run::interrupted_settling() {
  const Scenario &sc = scenario();
  const int sig = StopSignals::caught() ? StopSignals::caught() : SIGTERM;
  rec_.status = "interrupted";
  rec_.message = fmt::format("stopped by signal {} while settling ({:.4g} s of at most {:.4g} s), before time zero: "
                             "there is no checkpoint to resume from; start again with `tribodem run {} --out {} "
                             "--overwrite`",
                             sig, rec_.settling->time, sc.settle, sc.source_file, opt_.out.string());
  write_run_json(opt_.out, sim_.get(), sc, rec_);
  if (Comm::world().root()) std::fprintf(stderr, "%s\n", rec_.message.c_str());
  exit_code_ = 128 + sig;
}

// The thread count is the calling thread's (OpenMP's nthreads-var): set again on each call, so
// that a run made in one thread and driven from another (a Python thread) keeps its count.
void Run::use_threads() const { omp_set_num_threads(thread_choice_ ? thread_choice_->threads() : rec_.threads); }

bool Run::advance(std::int64_t steps) {
  if (!settle()) return false;  // (settles first when not asked to before; sets the threads)
  return recording_failure(scenario(), [&] {
    if (!begun_) begin();
    const std::int64_t until = std::min(total_, next_ - 1 + std::max<std::int64_t>(0, steps));
    while (next_ <= until && !over()) {
      step_once(next_, until);
      ++next_;
    }
    return !over() && next_ <= total_;
  });
}

std::int64_t Run::steps_to(double t) const {
  const double steps = std::ceil((t - sim_->time()) / sim_->dt() - 1e-9);
  return steps > 0 ? static_cast<std::int64_t>(std::min(steps, 9e18)) : 0;
}

int Run::finish() {
  if (!over()) {
    while (advance(total_)) {
    }
    if (!over()) recording_failure(scenario(), [&] { complete(); });
  }
  return exit_code();
}

void Run::checkpoint() {
  if (over()) throw Error(fmt::format("the run in '{}' is over: no checkpoint to write", opt_.out.string()));
  if (!settle()) return;
  recording_failure(scenario(), [&] {
    if (!begun_) begin();
    write_checkpoint();
    last_checkpoint_ = Clock::now();
  });
}

void Run::begin() {
  begun_ = true;
  const Scenario &sc = scenario();
  rec_.particles = sim_->comm().sum(static_cast<std::int64_t>(sim_->owned()));
  k_series_ = every_steps(sc.series_every, sim_->dt());
  k_csv_ = every_steps(sc.particles_csv_every, sim_->dt());
  k_snap_ = every_steps(sc.snapshot_every, sim_->dt());
  if (fresh_) {
    write_outputs(0, total_ <= 0);
    // a blow-up later still leaves a good state to go back to
    if (sc.checkpoint_every > 0) write_checkpoint();
  }
  first_ = next_ = sim_->steps_done() + 1;
  particle_steps_at_start_ = sim_->particle_steps();
  t_start_ = sim_->times();
  t0_ = last_checkpoint_ = Clock::now();
  progress_.emplace(opt_.progress && !opt_.quiet, "run");
}

Run::Due Run::due_at(std::int64_t s, bool last) const {
  // the final state is always written, whatever the intervals say
  return Due{k_series_ && (s % k_series_ == 0 || last), last || (k_csv_ && s % k_csv_ == 0),
             last || (k_snap_ && s % k_snap_ == 0)};
}

void Run::write_outputs(std::int64_t s, bool last) {
  const Due due = due_at(s, last);
  if (!due.any()) return;
  const RunState st = sim_->gather();
  if (due.series) sim_->check_charge_conservation(st);
  if (due.snap) sim_->prepare_grid_output();
  on_root(sim_->comm(), [&] {
    if (due.series) {
      const Observables o = out_->series_row(*sim_, st);
      if (!warned_field_ && o.max_surface_field > 3e6) {
        warned_field_ = true;
        std::fprintf(stderr, "\nwarning: at t = %.4g s a grain's surface field is %.3g MV/m, past air breakdown "
                             "(3 MV/m): real grains would discharge there\n", o.time, o.max_surface_field / 1e6);
      }
    }
    if (due.series || last) out_->flow(*sim_);
    if (due.csv) out_->particles_csv(*sim_, st);
    if (due.snap) out_->snapshot(*sim_, st);
  });
}

void Run::write_checkpoint() {
  // the root streams its payload into the file as the state is gathered
  std::optional<CheckpointFile> file;
  if (sim_->comm().root()) file.emplace(opt_.out / "checkpoint.bin");
  ByteWriter elsewhere;
  ByteWriter &w = file ? file->payload() : elsewhere;
  w.string(resolved_text(scenario()));
  w.value(warned_field_);
  sim_->save(w);
  on_root(sim_->comm(), [&] {
    out_->save(w);
    file->finish();
  });
}

void Run::step_once(std::int64_t s, std::int64_t until) {
  const Comm &comm = sim_->comm();
  const Scenario &sc = scenario();
  // When nothing reads the state after step s, step s + 1's drift is done inside it (Simulation::step).
  const bool follows = s < until && !hold_ && !due_at(s, false).any() && s != opt_.checkpoint_at_step;
  if (thread_choice_) thread_choice_->before_step();
  sim_->step(follows);
  if (thread_choice_) thread_choice_->after_step();
  hold_ = false;
  write_outputs(s, s == total_);
  if (progress_->update(*sim_, s, total_) && s < total_) {  // run.json kept current, for `tribodem plot` on a running run
    rec_.steps = s - first_ + 1;
    rec_.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    on_root(comm, [&] { write_run_json(opt_.out, sim_.get(), sc, rec_); });
  }
  const bool asked = s == opt_.checkpoint_at_step;
  const auto now = Clock::now();
  const bool due = sc.checkpoint_every > 0 && std::chrono::duration<double>(now - last_checkpoint_).count() > sc.checkpoint_every;
  // every rank stops or writes together: one signalled or due is enough
  const bool signalled = StopSignals::caught() != 0;
  const bool stopping = comm.parallel() ? comm.any(signalled || asked) : (signalled || asked);
  if ((stopping || (comm.parallel() ? comm.any(due) : due)) && s < total_) {
    if (sim_->ahead()) {  // one step more, then (the signal stays set, the checkpoint stays due)
      hold_ = true;
      return;
    }
    write_checkpoint();
    last_checkpoint_ = now;
    if (stopping) stop(s, asked);
  }
}

void Run::record_loop(std::int64_t s) {
  const Comm &comm = sim_->comm();
  rec_.steps = s - first_ + 1;
  rec_.particle_steps = sim_->particle_steps() - particle_steps_at_start_;
  rec_.particles = sim_->population();
  rec_.migrations = comm.sum(sim_->migrations());
  rec_.ghosts = comm.sum(static_cast<std::int64_t>(sim_->ghosts()));
  const StepTimes &t = sim_->times();
  rec_.times = {comm.max(t.exchange - t_start_.exchange), comm.max(t.rebuild - t_start_.rebuild),
                comm.max(t.field - t_start_.field)};
  rec_.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  progress_->end();
}

// Stopped after step s, with a checkpoint, by a signal or as asked (--checkpoint-at-step).
void Run::stop(std::int64_t s, bool asked) {
  record_loop(s);
  const int sig = StopSignals::caught() ? StopSignals::caught() : (asked ? 0 : SIGTERM);
  rec_.status = "interrupted";
  rec_.message = fmt::format("stopped at step {} of {}{}; a checkpoint is written: continue with "
                             "`tribodem resume {}`",
                             s, total_, sig ? fmt::format(" by signal {}", sig) : std::string(), opt_.out.string());
  write_run_json(opt_.out, sim_.get(), scenario(), rec_);
  if (!opt_.quiet && sim_->comm().root()) std::fprintf(stderr, "%s\n", rec_.message.c_str());
  exit_code_ = sig ? 128 + sig : 0;
}

void Run::complete() {
  if (!begun_) begin();
  const Comm &comm = sim_->comm();
  record_loop(std::max(total_, first_ - 1));
  rec_.status = "completed";
  if (out_) {
    rec_.final_csv = out_->latest_particles_csv();
    rec_.final_vtp = out_->latest_particles_vtp();
    rec_.final_walls = out_->latest_walls_vtp();
  }
  write_run_json(opt_.out, sim_.get(), scenario(), rec_);
  exit_code_ = 0;
  if (!comm.root()) return;
  std::error_code ec;
  std::filesystem::remove(opt_.out / "checkpoint.bin", ec);  // a finished run needs none
  std::filesystem::remove(opt_.out / "checkpoint.bin.prev", ec);
  if (!opt_.quiet && thread_choice_ && thread_choice_->choices() > 0)
    std::fprintf(stderr, "threads       %d of %d at the last of %lld choices (fewer when other jobs keep the CPUs busy or one is faster)\n",
                 thread_choice_->chosen(), rec_.threads, static_cast<long long>(thread_choice_->choices()));
  if (!opt_.quiet)
    std::fprintf(stderr, "done: %lld steps in %.3g s, %s%s; outputs in %s\n", static_cast<long long>(rec_.steps),
                 rec_.wall_s, speed_text(rec_).c_str(),
                 comm.parallel() ? fmt::format(" on {} ranks (load imbalance {:.3f})", comm.size(), sim_->decomposition().imbalance()).c_str() : "",
                 opt_.out.c_str());
}

}  // namespace tribo
