// The particles CSV: time_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge (SI).
// Written at output times; read back as initial conditions (placement.from_csv),
// which ignores the time and any other column it does not know.
#pragma once
#include <filesystem>
#include <string>

#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

std::string particles_csv(const Particles &p, const Scenario &sc, double time = 0.0);
// How a particles CSV is read: for a bed (placement.from_csv), its particles checked as they
// stand at time zero; for a feeder, its grains alone, each with its charge.
struct CsvReading {
  std::string key = "placement.from_csv";  // the scenario key that names the file, for messages
  bool bed = true;                         // check the particles' initial state (inside, no overlap)
  bool charge_required = false;
};
Particles read_particles_csv(const Scenario &sc, const std::filesystem::path &file, const CsvReading &how = {});

}  // namespace tribo
