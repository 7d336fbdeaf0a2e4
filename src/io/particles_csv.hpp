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
Particles read_particles_csv(const Scenario &sc, const std::filesystem::path &file);

}  // namespace tribo
