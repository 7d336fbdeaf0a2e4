#include "run/runner.hpp"

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <optional>
#include <thread>

#include <omp.h>
#include <unistd.h>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/json.hpp"
#include "run/outputs.hpp"
#include "run/progress.hpp"
#include "run/run_folder.hpp"
#include "run/simulation.hpp"

namespace tribo {
namespace {

std::int64_t every_steps(double every, double dt) {
  if (every <= 0) return 0;
  return std::max<std::int64_t>(1, std::llround(every / dt));
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

struct RunRecord {
  std::string status = "running", message;
  double wall_s = 0, settle_wall_s = 0;
  std::int64_t steps = 0, particles = 0, migrations = 0, ghosts = 0;  // ghosts: on all ranks, at the end
  StepTimes times;  // the slowest rank's of each
  int threads = 1;
  std::optional<SettleReport> settling;
  std::string final_csv, final_vtp, final_walls;  // the final state's files, once the run is completed
};

const char *settle_end_name(SettleReport::End e) {
  return e == SettleReport::End::AtRest ? "at rest" : e == SettleReport::End::MaxTime ? "maximum time" : "interrupted";
}

std::string resolved_text(const Scenario &sc);

// the hash of the resolved scenario the run began with: a checkpoint of another run has another
std::string scenario_hash(const Scenario &sc) {
  return fnv1a_text(resolved_text(sc));
}

// on the root only: the other ranks' share of the run is in the root's figures
void write_run_json(const std::filesystem::path &dir, const Simulation *sim, const Scenario &sc, const RunRecord &r) {
  if (!Comm::world().root()) return;
  std::ostringstream resolved;
  resolved << toml::json_formatter{sc.resolved};
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const double n = static_cast<double>(r.particles);
  const double ns = (n > 0 && r.steps > 0) ? r.wall_s * 1e9 / (n * static_cast<double>(r.steps)) : 0.0;
  std::string out = "{\n";
  fmt::format_to(std::back_inserter(out), "  \"program\": \"tribodem\",\n  \"version\": \"{}\",\n", TRIBODEM_VERSION);
  fmt::format_to(std::back_inserter(out), "  \"status\": {},\n  \"message\": {},\n", json_string(r.status), json_string(r.message));
  fmt::format_to(std::back_inserter(out), "  \"scenario_file\": {},\n  \"scenario_fnv1a\": \"{}\",\n",
                 json_string(sc.source_file), scenario_hash(sc));
  fmt::format_to(std::back_inserter(out),
                 "  \"machine\": {{\"hostname\": {}, \"cpu\": {}, \"hardware_threads\": {}}},\n",
                 json_string(host), json_string(cpu_model()), std::thread::hardware_concurrency());
  fmt::format_to(std::back_inserter(out), "  \"threads\": {},\n  \"ranks\": {},\n  \"particles\": {},\n  \"steps\": {},\n",
                 r.threads, Comm::world().size(), static_cast<std::int64_t>(n), r.steps);
  if (sim && Comm::world().parallel())
    fmt::format_to(std::back_inserter(out), "  \"load_imbalance\": {:.4g},\n  \"migrations\": {},\n  \"ghosts\": {},\n",
                   JsonNumber{sim->decomposition().imbalance()}, r.migrations, r.ghosts);
  if (sim) {
    const auto &ts = sim->timestep_report();
    fmt::format_to(std::back_inserter(out),
                   "  \"dt_s\": {:.9g},\n  \"rayleigh_time_s\": {:.9g},\n  \"contact_time_s\": {:.9g},\n"
                   "  \"gamma\": {:.6g},\n  \"simulated_time_s\": {:.9g},\n  \"neighbor_builds\": {},\n"
                   "  \"charging\": {},\n  \"charging_speedup\": {},\n",
                   JsonNumber{sim->dt()}, JsonNumber{ts.rayleigh_time}, JsonNumber{ts.contact_time},
                   JsonNumber{sim->motion().gamma(sc.gravity)}, JsonNumber{sim->time()}, sim->neighbors().builds(),
                   sc.charging.enabled ? "true" : "false", JsonNumber{sc.charging.speedup});
    if (const auto &m = sim->mesh_parameters())
      fmt::format_to(std::back_inserter(out),
                     "  \"mesh\": {{\"cutoff_m\": {:.6g}, \"alpha_per_m\": {:.6g}, \"spacing_m\": {:.6g}, \"nodes\": [{}, {}, {}]}},\n",
                     JsonNumber{m->cutoff}, JsonNumber{m->alpha}, JsonNumber{m->spacing}, m->nodes[0], m->nodes[1], m->nodes[2]);
  }
  if (const auto &st = r.settling)
    fmt::format_to(std::back_inserter(out),
                   "  \"settling\": {{\"ended\": \"{}\", \"time_s\": {:.6g}, \"max_time_s\": {:.6g}, "
                   "\"kinetic_energy_per_grain_J\": {:.6g}, \"kinetic_energy_per_mgd\": {:.6g}, "
                   "\"rest_energy_per_mgd\": {:.6g}, \"rest_threshold_J\": {:.6g}}},\n",
                   settle_end_name(st->end), JsonNumber{st->time}, JsonNumber{sc.settle}, JsonNumber{st->energy},
                   JsonNumber{st->energy_ratio}, JsonNumber{sc.settle_rest_energy}, JsonNumber{st->threshold});
  if (!r.final_csv.empty() && sim)
    fmt::format_to(std::back_inserter(out),
                   "  \"final_state\": {{\"time_s\": {:.9g}, \"particles_csv\": {}, \"particles_vtp\": {}, "
                   "\"walls_vtp\": {}}},\n",
                   JsonNumber{sim->time()}, json_string(r.final_csv), json_string(r.final_vtp), json_string(r.final_walls));
  fmt::format_to(std::back_inserter(out),
                 "  \"settle_wall_time_s\": {:.6g},\n  \"wall_time_s\": {:.6g},\n  \"ns_per_particle_step\": {:.6g},\n",
                 JsonNumber{r.settle_wall_s}, JsonNumber{r.wall_s}, JsonNumber{ns});
  fmt::format_to(std::back_inserter(out),
                 "  \"time_split_s\": {{\"exchange\": {:.6g}, \"rebuild\": {:.6g}, \"field\": {:.6g}}},\n",
                 JsonNumber{r.times.exchange}, JsonNumber{r.times.rebuild}, JsonNumber{r.times.field});
  out += "  \"resolved_scenario\": " + resolved.str() + "\n}\n";
  write_file_atomically(dir / "run.json", out);
}

// "N ns per particle-step", or why there is no such figure
std::string speed_text(const RunRecord &r) {
  if (r.particles <= 0) return "no particles";
  if (r.steps <= 0) return "no steps";
  return fmt::format("{:.4g} ns per particle-step",
                     r.wall_s * 1e9 / (static_cast<double>(r.particles) * static_cast<double>(r.steps)));
}

}  // namespace

std::string describe_setup(const Scenario &sc) {
  const ContainerMotion motion(sc.container.vibration);
  const TimeStepReport ts = choose_time_step(sc, motion);
  std::string out;
  fmt::format_to(std::back_inserter(out), "scenario      {}\n", sc.source_file);
  fmt::format_to(std::back_inserter(out), "Rayleigh time {:.4g} s (smallest radius, mechanical modulus)\n", ts.rayleigh_time);
  fmt::format_to(std::back_inserter(out), "contact time  {:.4g} s (Hertz, at {:.3g} m/s expected impact speed)\n",
                 ts.contact_time, ts.expected_speed);
  fmt::format_to(std::back_inserter(out), "time step     {:.4g} s{} = {:.3f} T_R, t_c/dt = {:.1f}\n", ts.dt,
                 ts.chosen ? " (chosen)" : "", ts.dt / ts.rayleigh_time, ts.contact_time / ts.dt);
  if (motion.moves())
    fmt::format_to(std::back_inserter(out), "vibration     Gamma = {:.3g}, peak speed {:.3g} m/s\n", motion.gamma(sc.gravity),
                   motion.peak_speed());
  const double steps = sc.steps ? static_cast<double>(*sc.steps) : std::ceil(sc.duration / ts.dt);
  fmt::format_to(std::back_inserter(out), "steps         {:.0f} (+ at most {:.0f} settling)\n", steps, std::ceil(sc.settle / ts.dt));
  for (const auto &w : ts.warnings) fmt::format_to(std::back_inserter(out), "warning: {}\n", w);
  return out;
}

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

// SIGINT and SIGTERM ask the loop to stop at the end of the step, after a checkpoint
// (or settling to stop, without one). Installed first thing in run and resume.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard &) = delete;
  SignalGuard &operator=(const SignalGuard &) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

std::string resolved_text(const Scenario &sc) {
  return "# The scenario as run: every key, SI units, defaults filled.\n" + resolved_toml(sc) + "\n";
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

// Collective; the root writes the file.
void write_run_checkpoint(const std::filesystem::path &dir, const Scenario &sc, const Simulation &sim,
                          RunOutputs *out, bool warned_field) {
  // the root streams its payload into the file as the state is gathered
  std::optional<CheckpointFile> file;
  if (sim.comm().root()) file.emplace(dir / "checkpoint.bin");
  ByteWriter elsewhere;
  ByteWriter &w = file ? file->payload() : elsewhere;
  w.string(resolved_text(sc));
  w.value(warned_field);
  sim.save(w);
  on_root(sim.comm(), [&] {
    out->save(w);
    file->finish();
  });
}

// The timed loop, from the simulation's current step to the end, with outputs,
// checkpoints, signals and the progress line. Returns the exit code.
// `out` is the root's; null on the other ranks, which take part in the collective steps only.
int advance(const Scenario &sc, Simulation &sim, RunOutputs *out, RunRecord &rec, const RunOptions &opt,
            bool warned_field, bool fresh) {
  const Comm &comm = sim.comm();
  rec.particles = comm.sum(static_cast<std::int64_t>(sim.owned()));
  const std::int64_t total = sc.steps ? *sc.steps : static_cast<std::int64_t>(std::ceil(sc.duration / sim.dt() - 1e-9));
  const std::int64_t k_series = every_steps(sc.series_every, sim.dt());
  const std::int64_t k_csv = every_steps(sc.particles_csv_every, sim.dt());
  const std::int64_t k_snap = every_steps(sc.snapshot_every, sim.dt());
  struct Due {
    bool series, csv, snap;
    bool any() const { return series || csv || snap; }
  };
  auto due_at = [&](std::int64_t s, bool last) {
    // the final state is always written, whatever the intervals say
    return Due{k_series && (s % k_series == 0 || last), last || (k_csv && s % k_csv == 0),
               last || (k_snap && s % k_snap == 0)};
  };
  auto outputs = [&](std::int64_t s, bool last) {
    const Due due = due_at(s, last);  // (plain names: clang does not capture structured bindings)
    const bool series = due.series, csv = due.csv, snap = due.snap;
    if (!series && !csv && !snap) return;
    const RunState st = sim.gather();
    if (series) sim.check_charge_conservation(st);
    if (snap) sim.prepare_grid_output();
    on_root(comm, [&] {
      if (series) {
        const Observables o = out->series_row(sim, st);
        if (!warned_field && o.max_surface_field > 3e6) {
          warned_field = true;
          std::fprintf(stderr, "\nwarning: at t = %.4g s a grain's surface field is %.3g MV/m, past air breakdown "
                               "(3 MV/m): real grains would discharge there\n", o.time, o.max_surface_field / 1e6);
        }
      }
      if (csv) out->particles_csv(sim, st);
      if (snap) out->snapshot(sim, st);
    });
  };
  if (fresh) {
    outputs(0, total <= 0);
    // a blow-up later still leaves a good state to go back to
    if (sc.checkpoint_every > 0) write_run_checkpoint(opt.out, sc, sim, out, warned_field);
  }
  const std::int64_t first = sim.steps_done() + 1;
  const StepTimes t_start = sim.times();  // (settling is not counted)
  const auto t0 = std::chrono::steady_clock::now();
  auto last_checkpoint = t0;
  Progress progress(opt.progress && !opt.quiet, "run");
  const auto finish = [&](std::int64_t s) {
    rec.steps = s - first + 1;
    rec.migrations = comm.sum(sim.migrations());
    rec.ghosts = comm.sum(static_cast<std::int64_t>(sim.ghosts()));
    rec.times = {comm.max(sim.times().exchange - t_start.exchange), comm.max(sim.times().rebuild - t_start.rebuild),
                 comm.max(sim.times().field - t_start.field)};
    rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.end();
  };
  bool hold = false;  // a checkpoint or a stop waits for a step that leaves the state whole
  for (std::int64_t s = first; s <= total; ++s) {
    // When nothing reads the state after step s, step s + 1's drift is done inside it (Simulation::step).
    const bool follows = s < total && !hold && !due_at(s, false).any() && s != opt.checkpoint_at_step;
    sim.step(follows);
    hold = false;
    outputs(s, s == total);
    if (progress.update(sim, s, total) && s < total) {  // run.json kept current, for `tribodem plot` on a running run
      rec.steps = s - first + 1;
      rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      on_root(comm, [&] { write_run_json(opt.out, &sim, sc, rec); });
    }
    const bool asked = s == opt.checkpoint_at_step;
    const auto now = std::chrono::steady_clock::now();
    const bool due = sc.checkpoint_every > 0 && std::chrono::duration<double>(now - last_checkpoint).count() > sc.checkpoint_every;
    // every rank stops or writes together: one signalled or due is enough
    const bool stop = comm.parallel() ? comm.any(g_signal != 0 || asked) : (g_signal != 0 || asked);
    if ((stop || (comm.parallel() ? comm.any(due) : due)) && s < total) {
      if (sim.ahead()) {  // one step more, then (the signal stays set, the checkpoint stays due)
        hold = true;
        continue;
      }
      write_run_checkpoint(opt.out, sc, sim, out, warned_field);
      last_checkpoint = now;
      if (stop) {
        finish(s);
        const int sig = g_signal ? static_cast<int>(g_signal) : (asked ? 0 : SIGTERM);
        rec.status = "interrupted";
        rec.message = fmt::format("stopped at step {} of {}{}; a checkpoint is written: continue with "
                                  "`tribodem resume {}`",
                                  s, total, sig ? fmt::format(" by signal {}", sig) : std::string(), opt.out.string());
        write_run_json(opt.out, &sim, sc, rec);
        if (!opt.quiet && comm.root()) std::fprintf(stderr, "%s\n", rec.message.c_str());
        return sig ? 128 + sig : 0;
      }
    }
  }
  finish(std::max(total, first - 1));
  rec.status = "completed";
  if (out) {
    rec.final_csv = out->latest_particles_csv();
    rec.final_vtp = out->latest_particles_vtp();
    rec.final_walls = out->latest_walls_vtp();
  }
  write_run_json(opt.out, &sim, sc, rec);
  if (!comm.root()) return 0;
  std::error_code ec;
  std::filesystem::remove(opt.out / "checkpoint.bin", ec);  // a finished run needs none
  std::filesystem::remove(opt.out / "checkpoint.bin.prev", ec);
  if (!opt.quiet)
    std::fprintf(stderr, "done: %lld steps in %.3g s, %s%s; outputs in %s\n", static_cast<long long>(rec.steps),
                 rec.wall_s, speed_text(rec).c_str(),
                 comm.parallel() ? fmt::format(" on {} ranks (load imbalance {:.3f})", comm.size(), sim.decomposition().imbalance()).c_str() : "",
                 opt.out.c_str());
  return 0;
}

int set_threads(const Scenario &sc, const RunOptions &opt) {
  // by default all cores, shared between the ranks on this machine (spinning
  // threads on a core another rank also uses slow both down many times)
  const int cores = std::min(omp_get_num_procs(), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const int share = std::max(1, cores / std::max(1, Comm::world().ranks_here()));
  const int threads = opt.threads > 0 ? opt.threads : (sc.threads > 0 ? sc.threads : share);
  omp_set_num_threads(threads);
  return threads;
}

}  // namespace

namespace {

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

// A signal while settling: no state to continue from before time zero, so the run
// ends with a word in run.json and on stderr. Returns the exit code.
int interrupted_settling(const Scenario &sc, const Simulation &sim, RunRecord &rec, const RunOptions &opt) {
  const int sig = g_signal ? static_cast<int>(g_signal) : SIGTERM;
  rec.status = "interrupted";
  rec.message = fmt::format("stopped by signal {} while settling ({:.4g} s of at most {:.4g} s), before time zero: "
                            "there is no checkpoint to resume from; start again with `tribodem run {} --out {} "
                            "--overwrite`",
                            sig, rec.settling->time, sc.settle, sc.source_file, opt.out.string());
  write_run_json(opt.out, &sim, sc, rec);
  if (Comm::world().root()) std::fprintf(stderr, "%s\n", rec.message.c_str());
  return 128 + sig;
}

}  // namespace

int run_scenario(const Scenario &sc, const RunOptions &opt) {
  SignalGuard signals;  // first: a signal from here on ends the run with a word, never silently
  const Comm &comm = Comm::world();
  RunRecord rec;
  rec.threads = set_threads(sc, opt);
  std::optional<RunFolderLock> lock;  // held to the end of the process's part in the run
  open_run_folder(sc, opt, lock);
  std::unique_ptr<Simulation> sim;
  try {
    write_run_json(opt.out, nullptr, sc, rec);  // "running": a crash leaves that, and the scenario's hash
    sim = std::make_unique<Simulation>(sc);
    rec.particles = comm.sum(static_cast<std::int64_t>(sim->owned()));
    if (!opt.quiet && comm.root()) {
      std::fputs(describe_setup(sc).c_str(), stderr);
      std::fprintf(stderr, "particles     %lld%s\n", static_cast<long long>(rec.particles),
                   comm.parallel() ? fmt::format(" on {} ranks", comm.size()).c_str() : "");
      std::fputs(sim->field_report(rec.particles).c_str(), stderr);
      if (const auto &m = sim->mesh_parameters())
        std::fprintf(stderr, "mesh field    cut-off %.3g mm, grid %d x %d x %d (spacing %.3g mm)\n", m->cutoff * 1e3,
                     m->nodes[0], m->nodes[1], m->nodes[2], m->spacing * 1e3);
    }
    // before settling: an unwritable folder fails at once
    std::optional<RunOutputs> out;
    on_root(comm, [&] { out.emplace(opt.out, *sim, true); });
    const auto t_settle = std::chrono::steady_clock::now();
    if (sc.settle > 0) {
      Progress progress(opt.progress && !opt.quiet, "settling");
      rec.settling = sim->settle(SettleCriteria{sc.settle, sc.settle_rest_energy, sc.settle_window},
                                 [] { return g_signal != 0; }, [&](std::int64_t s, std::int64_t n) {
                                   if (progress.update(*sim, s, n))
                                     on_root(comm, [&] { write_run_json(opt.out, sim.get(), sc, rec); });
                                 });
      progress.end();
      rec.settle_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_settle).count();
      if (rec.settling->end == SettleReport::End::Interrupted) return interrupted_settling(sc, *sim, rec, opt);
      report_settling(sc, *rec.settling, opt);
    }
    return advance(sc, *sim, out ? &*out : nullptr, rec, opt, false, true);
  } catch (const Error &e) {
    rec.status = "failed";
    rec.message = e.what();
    try {
      write_run_json(opt.out, sim.get(), sc, rec);
    } catch (const Error &) {
    }
    throw;
  }
}

int resume_run(const std::filesystem::path &dir, const RunOptions &options) {
  SignalGuard signals;
  const Comm &comm = Comm::world();
  RunOptions opt = options;
  opt.out = dir;
  std::optional<RunFolderLock> lock;
  on_root(comm, [&] {
    if (!std::filesystem::is_directory(dir)) throw Error(fmt::format("no run folder '{}'", dir.string()));
    lock.emplace(dir);
  });
  // the root reads the file and every rank takes its part (on any rank count)
  std::vector<unsigned char> payload;
  on_root(comm, [&] { payload = read_run_checkpoint(dir); });
  comm.broadcast(payload);
  const std::filesystem::path file = dir / "scenario.resolved.toml";
  const Scenario sc = load_scenario(file);
  ByteReader r(payload.data(), payload.size(), fmt::format("checkpoint '{}'", (dir / "checkpoint.bin").string()));
  const std::string checkpoint_text = r.string();
  if (checkpoint_text != resolved_text(sc)) throw scenario_mismatch(dir, checkpoint_text);
  const bool warned = r.value<bool>();
  RunRecord rec;
  rec.threads = set_threads(sc, opt);
  Simulation sim(sc, r);
  std::optional<RunOutputs> out;
  on_root(comm, [&] {
    out.emplace(dir, sim, false);
    out->load(r);
    if (!r.done()) throw Error("the checkpoint has data past its end (damaged file)");
  });
  if (opt.checkpoint_at_step >= 0 && opt.checkpoint_at_step <= sim.steps_done())
    throw Error(fmt::format("--checkpoint-at-step {}: the run in '{}' is at step {} already; give a later step",
                            opt.checkpoint_at_step, dir.string(), sim.steps_done()));
  if (!opt.quiet && comm.root())
    std::fprintf(stderr, "resuming %s at step %lld, t = %.6g s\n", dir.c_str(), static_cast<long long>(sim.steps_done()),
                 sim.time());
  try {
    return advance(sc, sim, out ? &*out : nullptr, rec, opt, warned, false);
  } catch (const Error &e) {
    rec.status = "failed";
    rec.message = e.what();
    try {
      write_run_json(dir, &sim, sc, rec);
    } catch (const Error &) {
    }
    throw;
  }
}

}  // namespace tribo
