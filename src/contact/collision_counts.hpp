// Collisions by pair type: species a with species b (a <= b), then species s with wall w.
// Integer counts, so that their sum over threads and ranks is the same in any order.
#pragma once
#include <cstdint>
#include <vector>

namespace tribo {

struct CollisionCounts {
  int n_species = 0, n_walls = 0;
  std::vector<std::int64_t> started, ended;
  std::vector<std::int64_t> peak_area_sum;  // of ended contacts, in units of kAreaUnit (exact, order-free)
  static constexpr double kAreaUnit = 1e-18;  // m^2
  int pair_type(int a, int b) const { return a <= b ? a * n_species + b : b * n_species + a; }
  int wall_type(int s, int w) const { return n_species * n_species + s * n_walls + w; }
  void resize(int ns, int nw);
  void add(const CollisionCounts &o);
};

}  // namespace tribo
