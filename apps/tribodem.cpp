// The command line: check, run, schema.
#include <cstdio>
#include <iostream>
#include <new>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "core/error.hpp"
#include "parallel/comm.hpp"
#include "particles/placement.hpp"
#include "run/runner.hpp"
#include "run/simulation.hpp"
#include "scenario/scenario.hpp"
#include "scenario/schema_doc.hpp"

namespace {
// a step: 0 or more (CLI's own range check would print its bound, DBL_MAX, in full)
const CLI::Validator step_number(
    [](std::string &text) {
      std::int64_t v = 0;
      return CLI::detail::lexical_cast(text, v) && v >= 0 ? std::string() : "a step number must be 0 or more, not " + text;
    },
    "STEP>=0");
}  // namespace

int main(int argc, char **argv) {
  // under mpirun or srun every rank runs this program; alone it is one process
  tribo::MpiSession mpi(argc, argv);
  const bool speaks = tribo::Comm::world().root();
  CLI::App app{"tribodem: DEM of granular flows with triboelectric charging"};
  app.set_version_flag("--version", std::string(TRIBODEM_VERSION));
  app.require_subcommand(1);

  std::string scenario_file;
  std::vector<std::string> sets;
  auto *check = app.add_subcommand("check", "Validate a scenario and print its derived quantities and warnings");
  check->add_option("scenario", scenario_file, "Scenario file (TOML)")->required();
  check->add_option("--set", sets, "Override a key: --set simulation.duration=0.5");

  tribo::RunOptions opt;
  std::string out_dir;
  auto *run = app.add_subcommand("run", "Run a scenario into a run folder");
  run->add_option("scenario", scenario_file, "Scenario file (TOML)")->required();
  run->add_option("--out", out_dir, "Run folder (created; it must be empty unless --overwrite)")->required();
  run->add_flag("--overwrite", opt.overwrite,
                "Replace the run in a non-empty run folder: removes only the files tribodem writes there");
  run->add_option("--set", sets, "Override a key: --set simulation.duration=0.5");
  run->add_option("--threads", opt.threads, "OpenMP threads (default: the scenario's, else all cores)")->check(CLI::Range(1, 4096));
  run->add_flag("--quiet,-q", opt.quiet, "No set-up report and no progress line");
  run->add_option("--checkpoint-at-step", opt.checkpoint_at_step,
                  "Stop after this step with a checkpoint, as SIGTERM would (for tests and schedulers)")
      ->check(step_number);

  auto *resume = app.add_subcommand("resume", "Continue a run from its checkpoint (after a signal, a crash or a stop)");
  std::string resume_dir;
  resume->add_option("run", resume_dir, "Run folder")->required();
  resume->add_option("--threads", opt.threads, "OpenMP threads")->check(CLI::Range(1, 4096));
  resume->add_flag("--quiet,-q", opt.quiet, "No progress line");
  resume->add_option("--checkpoint-at-step", opt.checkpoint_at_step,
                     "Stop again after this step (counted from the run's start) with a checkpoint")
      ->check(step_number);

  auto *schema = app.add_subcommand("schema", "Print the scenario reference (docs/scenario.md) as Markdown");

  std::string run_dir;
  auto *plot = app.add_subcommand("plot", "Plot a run folder (charge-to-mass with its fit, histograms, the bed, "
                                          "energies) and write its summary.json");
  plot->add_option("run", run_dir, "Run folder")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    // --help and --version end well; every other command-line error is a usage error
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  double particles = 0;  // the scenario's, for a message on running out of memory
  try {
    if (schema->parsed()) {
      std::fputs(tribo::schema_markdown().c_str(), stdout);
      return 0;
    }
    if (plot->parsed()) {
      // the plots are matplotlib's (Debian's python3-matplotlib), in scripts/plot_run.py
      const std::string script = std::string(TRIBODEM_SOURCE_DIR) + "/scripts/plot_run.py";
      execl("/usr/bin/python3", "python3", script.c_str(), run_dir.c_str(), static_cast<char *>(nullptr));
      std::fprintf(stderr, "error: cannot run /usr/bin/python3 %s (install python3-matplotlib)\n", script.c_str());
      return 2;
    }
    if (resume->parsed()) return tribo::resume_run(resume_dir, opt);
    const tribo::Scenario sc = tribo::load_scenario(scenario_file, sets);
    particles = tribo::expected_particles(sc);
    if (check->parsed()) {
      std::fputs(tribo::describe_setup(sc).c_str(), stdout);
      tribo::Simulation sim(sc);  // places the particles: a bed that does not fit fails here
      std::fputs(sim.field_report(static_cast<std::int64_t>(sim.particles().size())).c_str(), stdout);
      std::printf("particles     %zu\nscenario OK\n", sim.particles().size());  // (a single process)
      return 0;
    }
    opt.out = out_dir;
    return tribo::run_scenario(sc, opt);
  } catch (const tribo::Error &e) {
    // every rank has the same error (Comm::agree): one says it
    if (speaks) std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc &) {
    const std::string need = particles > 0 ? "; " + tribo::memory_need(particles) : std::string();
    std::fprintf(stderr, "error: out of memory: an allocation failed%s (fewer particles, or a higher memory limit)\n",
                 need.c_str());
    tribo::MpiSession::abort(2);
    return 2;
  } catch (const std::exception &e) {
    // one rank alone: the others may be waiting for it, so end them all
    std::fprintf(stderr, "error: %s\n", e.what());
    tribo::MpiSession::abort(3);
    return 3;
  }
}
