// The files of a run folder, each rewritten atomically when it changes.
#pragma once
#include <filesystem>
#include <string>

#include "io/vtk.hpp"
#include "run/simulation.hpp"

namespace tribo {

class RunOutputs {
 public:
  RunOutputs(std::filesystem::path dir, const Simulation &sim);
  void series_row(const Simulation &sim);
  void particles_csv(const Simulation &sim);
  void snapshot(const Simulation &sim);

 private:
  std::filesystem::path dir_;
  std::string series_;
  int csv_count_ = 0, snapshot_count_ = 0;
  PvdCollection particles_pvd_, walls_pvd_;
};

}  // namespace tribo
