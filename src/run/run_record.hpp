// What run.json says of a run: written at the start ("running"), now and then while it
// runs (for `tribodem plot` on a running run), and at its end, with the resolved scenario.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

struct RunRecord {
  std::string status = "running", message;
  double wall_s = 0, settle_wall_s = 0;
  std::int64_t steps = 0, particles = 0, migrations = 0, ghosts = 0;  // ghosts: on all ranks, at the end
  std::int64_t particle_steps = 0;  // the particles of each step, summed (grains come and go)
  StepTimes times;  // the slowest rank's of each
  int threads = 1;
  std::optional<SettleReport> settling;
  std::string final_csv, final_vtp, final_walls;  // the final state's files, once the run is completed
};

// The resolved scenario as scenario.resolved.toml and a checkpoint hold it.
std::string resolved_text(const Scenario &sc);
// <dir>/run.json, written atomically by the root (elsewhere nothing): the other ranks'
// share of the run is in the root's figures. `sim`: null before the particles are placed.
void write_run_json(const std::filesystem::path &dir, const Simulation *sim, const Scenario &sc, const RunRecord &r);
// the loop's wall time per particle and step (0: none)
double ns_per_particle_step(const RunRecord &r);
// "N ns per particle-step", or why there is no such figure
std::string speed_text(const RunRecord &r);

}  // namespace tribo
