// The files of a run folder, each rewritten atomically when it changes:
// series.csv, species.csv, collisions.csv, particles/*.csv, histograms/*.csv,
// snapshots/*.vtp with particles.pvd and walls.pvd. Under MPI only the root
// writes, from the run's state gathered there (Simulation::gather).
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
  Observables series_row(const Simulation &sim, const RunState &st);
  void particles_csv(const Simulation &sim, const RunState &st);
  void snapshot(const Simulation &sim, const RunState &st);
  // What the files hold so far and the counters, for checkpoints.
  void save(ByteWriter &w) const;
  void load(ByteReader &r);

 private:
  void species_rows(const Simulation &sim, const RunState &st);
  void collisions(const Simulation &sim, const RunState &st);
  void histogram(const Simulation &sim, const RunState &st, int index);

  std::filesystem::path dir_;
  std::string series_, species_;
  int csv_count_ = 0, snapshot_count_ = 0;
  PvdCollection particles_pvd_, walls_pvd_, field_pvd_;
};

}  // namespace tribo
