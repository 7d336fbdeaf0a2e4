// The simulation box as the neighbour search and the pair kernel see it:
// bounds, which directions are periodic, and the minimum-image convention.
#pragma once
#include <cmath>
#include <limits>

#include "core/vec3.hpp"

namespace tribo {

struct Domain {
  Vec3 lo, hi;                 // periodic directions: the period is hi - lo
  bool periodic[3] = {false, false, false};

  double length(int k) const { return hi[k] - lo[k]; }
  // Shortest separation vector under the periodic directions. Positions are
  // wrapped at every neighbour build and drift less than the skin between
  // builds, so |d| < 1.5 L and one shift is enough (no libm call in the pair loop).
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) {
        const double L = length(k);
        if (d[k] > 0.5 * L) d[k] -= L;
        else if (d[k] < -0.5 * L) d[k] += L;
      }
    return d;
  }
  void wrap(Vec3 &x) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) {
        const double L = length(k);
        x[k] -= L * std::floor((x[k] - lo[k]) / L);
        if (x[k] >= hi[k]) x[k] = lo[k];  // round-off at the upper edge
      }
  }
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
};

// minimum_image() as the pair loop wants it: no branch and no test of which
// axes are periodic (a closed axis shifts by 0 past an infinite half-period).
struct MinimumImage {
  double period[3], half[3];
  explicit MinimumImage(const Domain &d) {
    for (int k = 0; k < 3; ++k) {
      period[k] = d.periodic[k] ? d.length(k) : 0.0;
      half[k] = d.periodic[k] ? 0.5 * d.length(k) : std::numeric_limits<double>::infinity();
    }
  }
  Vec3 operator()(Vec3 d) const {
    d.x -= d.x > half[0] ? period[0] : 0.0;
    d.x += d.x < -half[0] ? period[0] : 0.0;
    d.y -= d.y > half[1] ? period[1] : 0.0;
    d.y += d.y < -half[1] ? period[1] : 0.0;
    d.z -= d.z > half[2] ? period[2] : 0.0;
    d.z += d.z < -half[2] ? period[2] : 0.0;
    return d;
  }
};

}  // namespace tribo
