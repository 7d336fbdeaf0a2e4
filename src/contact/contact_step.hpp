// What the contact kernels (pair_kernel.hpp, wall_kernel.hpp) read and write at a step:
// the state they read, a block's own sums, and what a thread finds over its blocks.
#pragma once
#include <cmath>
#include <cstdint>

#include "charging/charging_law.hpp"
#include "charging/contact_field.hpp"
#include "contact/collision_counts.hpp"
#include "laws/contact_geometry.hpp"
#include "contact/pair_material.hpp"
#include "core/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"
#include "schedule/block_schedule.hpp"

namespace tribo {

// A block's own sums: particle b0 + m at m.
struct BlockSums {
  Vec3 f[BlockSchedule::kBlock], t[BlockSchedule::kBlock];
  double dq[BlockSchedule::kBlock];
  void clear(std::int64_t n) {
    for (std::int64_t m = 0; m < n; ++m) {
      f[m] = Vec3{};
      t[m] = Vec3{};
      dq[m] = 0;
    }
  }
};

// What a thread finds over its blocks: the largest overlap ratio and the particle that has it
// (the lower index at equal overlaps: the same answer in any order), the first particle behind a wall.
struct ContactTally {
  double worst = 0;
  std::int64_t worst_index = -1;
  std::int64_t behind = -1;
  int behind_wall = -1;
  void keep_worst(double ratio, std::int64_t i) {
    if (ratio > worst || (ratio == worst && ratio > 0 && i < worst_index)) {
      worst = ratio;
      worst_index = i;
    }
  }
};

// What the kernels read at this step, for the particles and pairs of this rank.
struct ContactStep {
  Particles *p;
  const NeighborList *list;
  ContactHistory *history;   // per pair of the list
  MinimumImage image;
  const PairTable *table;
  ChargingLaw law;
  ContactFieldSources fields;  // fields.efield null: the particles' field is not used
  double dt;
};

inline std::int64_t area_units(double a) { return std::llround(a / CollisionCounts::kAreaUnit); }

}  // namespace tribo
