// The particles CSV: id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge (SI).
// Written at output times; read back as initial conditions (placement.from_csv).
#pragma once
#include <filesystem>
#include <string>

#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

std::string particles_csv(const Particles &p, const Scenario &sc);
Particles read_particles_csv(const Scenario &sc, const std::filesystem::path &file);

}  // namespace tribo
