#include "contact/collision_counts.hpp"

#include <cstddef>

namespace tribo {

void CollisionCounts::resize(int ns, int nw) {
  n_species = ns;
  n_walls = nw;
  const std::size_t n = static_cast<std::size_t>(ns * ns + ns * nw);
  // room past the end: each thread has its own counts, and two small blocks of the heap
  // side by side would share a cache line that both threads write
  for (auto *v : {&started, &ended, &peak_area_sum}) v->reserve(n + 16);
  started.assign(n, 0);
  ended.assign(n, 0);
  peak_area_sum.assign(n, 0);
}

void CollisionCounts::add(const CollisionCounts &o) {
  for (std::size_t k = 0; k < started.size(); ++k) {
    started[k] += o.started[k];
    ended[k] += o.ended[k];
    peak_area_sum[k] += o.peak_area_sum[k];
  }
}

}  // namespace tribo
