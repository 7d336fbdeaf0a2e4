// What the files of Simulation share (simulation*.cpp, observe.cpp); not for other code.
#pragma once
#include <chrono>
#include <vector>

#include "contact/contact_forces.hpp"
#include "particles/particles.hpp"

namespace tribo {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Puts the particles in id order (and their wall slots, `walls` per particle, with them).
void sort_by_id(Particles &p, std::vector<WallSlot> *slots = nullptr, std::size_t walls = 0);

}  // namespace tribo
