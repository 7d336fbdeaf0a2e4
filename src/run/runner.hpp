// The command line's runs: a new one, or one resumed from its checkpoint, made and
// driven to its end by a Run (run.hpp), and the set-up report of `tribodem check`.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

#include "scenario/scenario.hpp"

namespace tribo {

struct RunOptions {
  std::filesystem::path out;
  int threads = 0;       // 0: the scenario's choice
  bool quiet = false;
  bool progress = true;  // the progress lines on stderr (run.json is kept current either way)
  std::int64_t checkpoint_at_step = -1;  // stop after this step with a checkpoint, as a signal would
  bool overwrite = false;  // run: replace the run in a non-empty folder (only tribodem's files are removed)
};

// Prints the derived quantities (Rayleigh time, contact time, Gamma, counts) and warnings.
std::string describe_setup(const Scenario &sc);
// Returns the process exit code; on failure what was written stays and run.json says why.
// The folder must be empty unless opt.overwrite; run and resume lock it (<dir>/.lock).
int run_scenario(const Scenario &sc, const RunOptions &opt);
// Continues the run in `dir` from its checkpoint; the same files as an uninterrupted run.
int resume_run(const std::filesystem::path &dir, const RunOptions &opt);

}  // namespace tribo
