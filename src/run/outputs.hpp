// The files of a run folder: series.csv and species.csv grow by appending a row
// at a time; collisions.csv, particles/*.csv, histograms/*.csv, snapshots/*.vtp
// with particles.pvd and walls.pvd are each rewritten atomically when they change.
// Under MPI only the root writes, from the run's state gathered there (Simulation::gather).
#pragma once
#include <filesystem>
#include <string>

#include "io/append_file.hpp"
#include "io/vtk.hpp"
#include "run/flow_outputs.hpp"
#include "run/simulation.hpp"

namespace tribo {

class RunOutputs {
 public:
  // `fresh`: series.csv and species.csv are begun anew; else load() takes them up.
  RunOutputs(std::filesystem::path dir, const Simulation &sim, bool fresh);
  // One row of series.csv and species.csv, and collisions.csv anew; returns the observables.
  Observables series_row(const Simulation &sim, const RunState &st);
  void particles_csv(const Simulation &sim, const RunState &st);
  // departures.csv, bins.csv and splitter.csv brought up to date (feeders or outlets)
  void flow(const Simulation &sim) { flow_.update(sim); }
  void snapshot(const Simulation &sim, const RunState &st);
  // How long the appended files are (put on disk first) and the counters, for
  // checkpoints; load() cuts the files back to those lengths.
  void save(ByteWriter &w);
  void load(ByteReader &r);
  // The run-folder paths of the latest particles CSV and snapshots ("" before the first).
  std::string latest_particles_csv() const;
  std::string latest_particles_vtp() const;
  std::string latest_walls_vtp() const;

 private:
  void species_rows(const Simulation &sim, const RunState &st);
  void collisions(const Simulation &sim, const RunState &st);
  void histogram(const Simulation &sim, const RunState &st, int index);

  std::filesystem::path dir_;
  AppendFile series_, species_;
  int csv_count_ = 0, snapshot_count_ = 0;
  PvdCollection particles_pvd_, walls_pvd_, field_pvd_;
  FlowOutputs flow_;  // departures.csv, bins.csv, splitter.csv (feeders or outlets)
};

}  // namespace tribo
