// The owned particles' contacts with the walls. Each particle has a short list of
// the walls (and, for a wall made of elements, the elements) it touched at the last
// step, with each contact's history and last force, so that a wall with many
// elements costs only those near the particle. The charge each wall has taken from
// each particle so far is kept per particle and wall (a wall is one account
// however many elements it has), so that no floating-point sum depends on the
// threads. A checkpoint holds the dense form, one WallSlot per particle and wall.
#pragma once
#include <cstdint>
#include <vector>

#include "laws/contact_geometry.hpp"
#include "core/vec3.hpp"

namespace tribo {

// One particle against one wall, as a checkpoint and the outputs see it.
struct WallSlot {
  ContactHistory h;
  Vec3 force;
  double charge = 0;
};

// One contact in a particle's short list.
struct WallContact {
  std::int32_t wall = 0;
  std::int32_t element = 0;  // within the wall (0 for a plane)
  ContactHistory h;
  Vec3 force;
};

class WallContacts {
 public:
  // at most this many contacts at once per particle (a sphere in a box's corner touches three
  // planes), and no more than there are walls
  static constexpr int kMaxPerParticle = 6;

  void resize(std::size_t particles, std::size_t walls);
  // From particle-major slots, as a checkpoint holds them (index i * walls + w).
  void assign(std::size_t particles, const std::vector<WallSlot> &slots);
  std::vector<WallSlot> slots() const;

  std::size_t particles() const { return particles_; }
  std::size_t walls() const { return walls_; }
  // particle i's contacts at the last step
  int count(std::size_t i) const { return count_[i]; }
  const std::uint8_t *counts() const { return count_.data(); }  // (for the prefetch)
  // particle i's contact with (wall, element), or null
  WallContact *find(std::size_t i, int wall, int element = 0) {
    WallContact *c = entries_.data() + i * room_;
    for (int m = 0; m < count_[i]; ++m)
      if (c[m].wall == wall && c[m].element == element) return c + m;
    return nullptr;
  }
  // a new contact (a zero history); throws an Error past kMaxPerParticle
  WallContact &add(std::size_t i, int wall, int element = 0);
  void remove(std::size_t i, WallContact *c) {
    WallContact *first = entries_.data() + i * room_;
    *c = first[--count_[i]];
  }
  double &charge(std::size_t i, std::size_t w) { return charge_[i * walls_ + w]; }
  // the charge wall w took from these particles so far (C), summed in particle order
  double wall_charge(std::size_t w) const;

 private:
  std::size_t particles_ = 0, walls_ = 0;
  std::size_t room_ = 0;              // contacts a particle may have at once
  std::vector<std::uint8_t> count_;   // per particle
  std::vector<WallContact> entries_;  // room_ per particle, the first count_[i] in use
  std::vector<double> charge_;        // per particle and wall
};

}  // namespace tribo
