// Grains entering and leaving a run, as the scenario gives them: feeders that insert grains
// over time through an inlet box, outlets where grains leave the run, and the named bins of
// an outlet's collection plane (src/flow/ does the work).
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/vec3.hpp"

namespace tribo {

struct FeederSpec {
  std::string name;
  std::filesystem::path from;      // a particles CSV (a run's particles/*.csv); empty: `species`
  bool random_order = false;       // from a file: its rows in a seeded random order, else in order
  int species = -1;                // without `from`: grains of this species
  std::optional<double> rate;      // grains/s
  std::optional<double> mass_rate; // kg/s
  std::optional<std::int64_t> count;  // at most this many grains (a file: at most its rows)
  double start = 0;                // s
  double every = 0;                // s: the due grains go in together at start + k every (0: each when due)
  Vec3 inlet_lo, inlet_hi;         // the inlet box, where the grains' centres are placed (m)
  Vec3 velocity;                   // mean velocity of an inserted grain (m/s)
  double velocity_spread = 0;      // m/s, standard deviation of each component
  double charge_to_mass = 0, charge_to_mass_spread = 0;  // C/kg, a species feeder's q/m (normal)
};

// A grain leaves the run once its centre is past a plane (x[axis] below or above `at`) or
// inside a box.
struct OutletSpec {
  std::string name;
  bool box = false;
  int axis = 2;
  bool below = true;
  double at = 0;  // m
  Vec3 lo, hi;    // the box (m)
};

// The part [from, to) along `axis` of an outlet's leaving points: one product.
struct BinSpec {
  std::string name;
  int outlet = 0;
  int axis = 0;
  double from = 0, to = 0;  // m
};

}  // namespace tribo
