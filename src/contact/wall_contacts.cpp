#include "contact/wall_contacts.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tribo {

void WallContacts::resize(std::size_t particles, std::size_t walls) {
  particles_ = particles;
  walls_ = walls;
  room_ = std::min<std::size_t>(walls, kMaxPerParticle);
  count_.assign(particles, 0);
  entries_.assign(particles * room_, WallContact{});
  charge_.assign(particles * walls, 0.0);
}

void WallContacts::assign(std::size_t particles, const std::vector<WallSlot> &slots) {
  if (slots.size() != particles * walls_) throw Error("bug: wall contacts for the wrong number of particles");
  resize(particles, walls_);
  for (std::size_t i = 0; i < particles; ++i)
    for (std::size_t w = 0; w < walls_; ++w) {
      const WallSlot &s = slots[i * walls_ + w];
      charge(i, w) = s.charge;
      const bool held = s.h.area != 0 || s.h.area_peak != 0 || norm2(s.h.xi) != 0 || norm2(s.force) != 0;
      if (!held) continue;
      WallContact &c = add(i, static_cast<int>(w));
      c.h = s.h;
      c.force = s.force;
    }
}

std::vector<WallSlot> WallContacts::slots() const {
  std::vector<WallSlot> out(particles_ * walls_);
  for (std::size_t i = 0; i < particles_; ++i) {
    for (std::size_t w = 0; w < walls_; ++w) out[i * walls_ + w].charge = charge_[i * walls_ + w];
    for (int m = 0; m < count_[i]; ++m) {
      const WallContact &c = entries_[i * room_ + static_cast<std::size_t>(m)];
      WallSlot &s = out[i * walls_ + static_cast<std::size_t>(c.wall)];
      s.h = c.h;
      s.force = c.force;
    }
  }
  return out;
}

WallContact &WallContacts::add(std::size_t i, int wall, int element) {
  if (count_[i] >= room_)
    throw Error(fmt::format("a particle touches more than {} walls at once: space the free walls further apart",
                            room_));
  WallContact &c = entries_[i * room_ + count_[i]++];
  c = WallContact{};
  c.wall = wall;
  c.element = element;
  return c;
}

double WallContacts::wall_charge(std::size_t w) const {
  double sum = 0;
  for (std::size_t i = 0; i < particles_; ++i) sum += charge_[i * walls_ + w];
  return sum;
}

}  // namespace tribo
