// Where grains leave the run: the scenario's outlets (past a plane, or inside a box) and
// the bins of their leaving points. A grain found past a plane outlet at the end of a step
// left where its centre crossed the plane: the point and time are found back along its
// velocity, so that the landing positions do not depend on the step.
#pragma once
#include <vector>

#include "flow/departure.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

class Outlets {
 public:
  Outlets() = default;
  explicit Outlets(const Scenario &sc) : outlets_(sc.outlets), bins_(sc.bins) {}
  bool empty() const { return outlets_.empty(); }
  // The first outlet that holds a centre at x, else -1.
  int hit(const Vec3 &x) const {
    for (std::size_t k = 0; k < outlets_.size(); ++k)
      if (holds(outlets_[k], x)) return static_cast<int>(k);
    return -1;
  }
  // The record of particle i of p leaving by `outlet` (or Departure::kLost) at the end of a
  // step at time t.
  Departure departure(const Particles &p, std::size_t i, int outlet, double t) const;
  // The bin of `outlet` that holds leaving point x, else Departure::kNoBin.
  int bin_of(int outlet, const Vec3 &x) const;

 private:
  static bool holds(const OutletSpec &o, const Vec3 &x) {
    if (!o.box) return o.below ? x[o.axis] < o.at : x[o.axis] > o.at;
    return x.x >= o.lo.x && x.x <= o.hi.x && x.y >= o.lo.y && x.y <= o.hi.y && x.z >= o.lo.z && x.z <= o.hi.z;
  }
  std::vector<OutletSpec> outlets_;
  std::vector<BinSpec> bins_;
};

}  // namespace tribo
