// A whole run into a run folder: set-up report, settling, the timed loop with
// its outputs (series.csv, particles/*.csv, ParaView snapshots, run.json) and
// the progress line.
#pragma once
#include <filesystem>
#include <string>

#include "scenario/scenario.hpp"

namespace tribo {

struct RunOptions {
  std::filesystem::path out;
  int threads = 0;       // 0: the scenario's choice
  bool quiet = false;
  bool progress = true;  // only shown on a terminal anyway
};

// Prints the derived quantities (Rayleigh time, contact time, Gamma, counts) and warnings.
std::string describe_setup(const Scenario &sc);
// Returns the process exit code; on failure what was written stays and run.json says why.
int run_scenario(const Scenario &sc, const RunOptions &opt);

}  // namespace tribo
