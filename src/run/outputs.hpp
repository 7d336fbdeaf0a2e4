// The files of a run folder, each rewritten atomically when it changes:
// series.csv, species.csv, collisions.csv, particles/*.csv, histograms/*.csv,
// snapshots/*.vtp with particles.pvd and walls.pvd.
#pragma once
#include <filesystem>
#include <string>

#include "io/vtk.hpp"
#include "run/simulation.hpp"

namespace tribo {

class RunOutputs {
 public:
  RunOutputs(std::filesystem::path dir, const Simulation &sim);
  // One row of series.csv and species.csv, and collisions.csv anew; returns the observables.
  Observables series_row(const Simulation &sim);
  void particles_csv(const Simulation &sim);
  void snapshot(const Simulation &sim);
  // What the files hold so far and the counters, for checkpoints.
  void save(ByteWriter &w) const;
  void load(ByteReader &r);

 private:
  void species_rows(const Simulation &sim);
  void collisions(const Simulation &sim);
  void histogram(const Simulation &sim, int index);

  std::filesystem::path dir_;
  std::string series_, species_;
  int csv_count_ = 0, snapshot_count_ = 0;
  PvdCollection particles_pvd_, walls_pvd_, field_pvd_;
};

}  // namespace tribo
