// The contact histories of the listed pairs: one per pair of the neighbour list,
// in its order. Carried over at every build by the pair's two ids, so that a
// history survives particles changing places or ranks; one process, where
// nothing migrates, carries them over row by row from the list it replaces.
#pragma once
#include <cstdint>
#include <vector>

#include "laws/contact_geometry.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"

namespace tribo {

// The history of the contact between particles with ids a < b.
struct PairContact {
  std::int64_t a, b;
  ContactHistory h;
};
void sort_contacts(std::vector<PairContact> &c);  // by (a, b), one entry per pair

// A pair holds a history worth keeping: in contact, or just out of it with a tangential spring or a peak area.
inline bool holds_history(const ContactHistory &h) {
  return h.area != 0 || h.area_peak != 0 || h.xi.x != 0 || h.xi.y != 0 || h.xi.z != 0;
}

class PairContacts {
 public:
  // Before the list is built again for the same particles in the same places, all owned (one
  // process): the histories worth keeping, row by row. It saves gathering them by id, sorting
  // them and searching them.
  void keep(const NeighborList &list, const Particles &p);
  // After a build: each pair's history from `contacts` (sorted), or where null from what keep()
  // kept; zero for a new pair.
  void carry_over(const NeighborList &list, const Particles &p, const std::vector<PairContact> *contacts);

  ContactHistory *data() { return history_.data(); }
  const ContactHistory *data() const { return history_.data(); }
  std::size_t size() const { return history_.size(); }
  ContactHistory &operator[](std::size_t k) { return history_[k]; }
  const ContactHistory &operator[](std::size_t k) const { return history_[k]; }

  // The pairs that hold a history, sorted; of those whose lower-id member is among the first
  // n_owned (the rank that computes them), so that each pair is reported by one rank.
  std::vector<PairContact> contacts(const NeighborList &list, const Particles &p, std::size_t n_owned) const;
  // The same, handed to fn(const PairContact &) in list order, without a copy of them all.
  template <typename Fn>
  void for_each_contact(const NeighborList &list, const Particles &p, std::size_t n_owned, Fn &&fn) const {
    for (std::size_t k = 0; k < history_.size(); ++k) {
      if (static_cast<std::size_t>(list.owner()[k]) >= n_owned) continue;
      const ContactHistory &h = history_[k];
      if (!holds_history(h)) continue;
      fn(PairContact{p.id[static_cast<std::size_t>(list.owner()[k])], p.id[static_cast<std::size_t>(list.partner()[k])], h});
    }
  }
  // pairs in contact whose lower-id member is among the first n_owned
  std::int64_t touching(const NeighborList &list, std::size_t n_owned) const;

 private:
  std::vector<ContactHistory> history_;  // per pair of the list
  // keep(): the histories of the list it replaces, row by row
  struct KeptHistory {
    int partner;
    ContactHistory h;
  };
  std::vector<std::int64_t> kept_first_;
  std::vector<KeptHistory> kept_;
};

}  // namespace tribo
