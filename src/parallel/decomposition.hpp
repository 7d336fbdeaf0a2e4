// Which rank owns which part of the box: recursive coordinate bisection of the
// particles (each group of ranks is cut across the longest extent of its
// particles, at the place that gives each side its share of them). The bed of
// a vibrated container sits at the bottom of a tall box, so the cuts follow the
// particles, not the box; balance() is called again as they move.
#pragma once
#include <vector>

#include "core/vec3.hpp"
#include "core/domain.hpp"
#include "parallel/comm.hpp"

namespace tribo {

// A rank's part of space: lo <= x < hi along each axis (infinite where the box is open).
struct Region {
  Vec3 lo, hi;
};

class Decomposition {
 public:
  // One region, everything: a single rank.
  Decomposition();
  // Collective. Cuts space so that each rank of `comm` owns about as many of the
  // particles as the others; x holds this rank's particles' positions.
  void balance(const Comm &comm, const std::vector<Vec3> &x, const Domain &domain);

  int ranks() const { return static_cast<int>(regions_.size()); }
  int owner(const Vec3 &x) const;
  const Region &region(int rank) const { return regions_[static_cast<std::size_t>(rank)]; }
  // Whether a cut runs across periodic axis k (then no rank wraps around it by itself).
  bool cut(int k) const { return cut_[k]; }
  // Distance from x to rank r's region, through the periodic directions.
  double distance(const Vec3 &x, int r, const Domain &domain) const;
  // Particles on the fullest rank over the mean, at the last balance.
  double imbalance() const { return imbalance_; }

 private:
  struct Node {
    int axis = -1;  // -1: a leaf
    double at = 0;  // x[axis] < at goes low
    int low = -1, high = -1, rank = 0;
  };
  std::vector<Node> nodes_;
  std::vector<Region> regions_;
  bool cut_[3] = {false, false, false};
  double imbalance_ = 1;
};

}  // namespace tribo
