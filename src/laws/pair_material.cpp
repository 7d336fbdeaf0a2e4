#include "laws/pair_material.hpp"

#include <cmath>

namespace tribo {

void PairMaterial::set_damping(double damping_alpha) {
  alpha = damping_alpha;
  damping_n = alpha * std::sqrt(4.0 / 3.0 * e_star);
  damping_t = alpha * std::sqrt(8.0 * g_star);
}

}  // namespace tribo
