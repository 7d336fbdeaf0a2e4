// A grain that left the run: where (an outlet, or lost), when, and what it carried.
#pragma once
#include <cstdint>

#include "core/vec3.hpp"

namespace tribo {

struct Departure {
  static constexpr int kLost = -1;  // `outlet` of a grain that left anywhere else
  static constexpr int kNoBin = -1;
  double time = 0;           // s: when its centre crossed the outlet's plane (else the step's time)
  std::int64_t id = 0, label = 0;
  int species = 0;
  int outlet = kLost;
  int bin = kNoBin;          // the bin of its outlet that holds the leaving point
  double radius = 0, mass = 0, charge = 0;  // m, kg, C
  double charge_to_ground = 0;              // C, it sent to ground by relaxation
  Vec3 x, v;                 // the leaving point (on a plane outlet's plane) and the velocity (m, m/s)
};

}  // namespace tribo
