#include "contact/pair_contacts.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/vectors.hpp"

namespace tribo {

void sort_contacts(std::vector<PairContact> &c) {
  auto less = [](const PairContact &x, const PairContact &y) { return x.a < y.a || (x.a == y.a && x.b < y.b); };
  if (!std::is_sorted(c.begin(), c.end(), less)) std::sort(c.begin(), c.end(), less);
  // both ranks of a pair across a boundary hold the same history: keep one
  c.erase(std::unique(c.begin(), c.end(), [](const PairContact &x, const PairContact &y) { return x.a == y.a && x.b == y.b; }),
          c.end());
}

void PairContacts::keep(const NeighborList &list, const Particles &p) {
  if (!list.fits(p) || list.owned() != p.size() || history_.size() != list.pair_count())
    throw Error("bug: histories are kept row by row only for the particles the list was built for, all owned");
  const std::size_t n = p.size();
  const std::int64_t sn = static_cast<std::int64_t>(n);
  // counted row by row, then copied (each row to its place, so the threads need not agree)
  kept_first_.resize(n + 1);
  kept_first_[0] = 0;
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t i = begin; i < end; ++i) {
      std::int64_t keep = 0;
      for (std::int64_t k = list.first()[static_cast<std::size_t>(i)]; k < list.first()[static_cast<std::size_t>(i) + 1]; ++k)
        keep += holds_history(history_[static_cast<std::size_t>(k)]);
      kept_first_[static_cast<std::size_t>(i) + 1] = keep;
    }
  });
  for (std::size_t i = 0; i < n; ++i) kept_first_[i + 1] += kept_first_[i];
  // sized with room and kept: fresh pages cost a fault each, which on a virtual machine can
  // take longer than the whole build
  resize_with_room(kept_, static_cast<std::size_t>(kept_first_[n]));
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t i = begin; i < end; ++i) {
      KeptHistory *out = kept_.data() + kept_first_[static_cast<std::size_t>(i)];
      for (std::int64_t k = list.first()[static_cast<std::size_t>(i)]; k < list.first()[static_cast<std::size_t>(i) + 1]; ++k) {
        const ContactHistory &h = history_[static_cast<std::size_t>(k)];
        if (holds_history(h)) *out++ = KeptHistory{list.partner()[static_cast<std::size_t>(k)], h};
      }
    }
  });
}

void PairContacts::carry_over(const NeighborList &list, const Particles &p, const std::vector<PairContact> *contacts) {
  if (!contacts && kept_first_.size() != p.size() + 1) throw Error("bug: histories carried over with none kept");
  resize_with_room(history_, list.pair_count());  // every entry is set below
  // each row's histories: the rows they come from are sorted by the partner's id too
  for_each_range(static_cast<std::int64_t>(p.size()), [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const std::int64_t k0 = list.first()[ui], k1 = list.first()[ui + 1];
      std::fill(history_.begin() + k0, history_.begin() + k1, ContactHistory{});
      if (contacts) {
        const std::int64_t a = p.id[ui];
        auto c = std::lower_bound(contacts->begin(), contacts->end(), a,
                                  [](const PairContact &pc, std::int64_t v) { return pc.a < v; });
        for (std::int64_t k = k0; k < k1 && c != contacts->end() && c->a == a; ++k) {
          const std::int64_t b = p.id[static_cast<std::size_t>(list.partner()[static_cast<std::size_t>(k)])];
          while (c != contacts->end() && c->a == a && c->b < b) ++c;
          if (c != contacts->end() && c->a == a && c->b == b) history_[static_cast<std::size_t>(k)] = c->h;
        }
      } else {
        const KeptHistory *c = kept_.data() + kept_first_[ui], *c_end = kept_.data() + kept_first_[ui + 1];
        for (std::int64_t k = k0; k < k1 && c != c_end; ++k) {
          const int j = list.partner()[static_cast<std::size_t>(k)];
          const std::int64_t b = p.id[static_cast<std::size_t>(j)];
          while (c != c_end && p.id[static_cast<std::size_t>(c->partner)] < b) ++c;
          if (c != c_end && c->partner == j) history_[static_cast<std::size_t>(k)] = c->h;
        }
      }
    }
  });
  // A pair that was in contact must still be in the list: the skin guarantees it.
  if (!contacts) kept_first_.clear();
}

std::vector<PairContact> PairContacts::contacts(const NeighborList &list, const Particles &p, std::size_t n_owned) const {
  std::size_t n = 0;
  for_each_contact(list, p, n_owned, [&](const PairContact &) { ++n; });
  std::vector<PairContact> out;
  out.reserve(n);
  for_each_contact(list, p, n_owned, [&](const PairContact &c) { out.push_back(c); });
  sort_contacts(out);
  return out;
}

std::int64_t PairContacts::touching(const NeighborList &list, std::size_t n_owned) const {
  std::int64_t in_contact = 0;
  for (std::size_t k = 0; k < history_.size(); ++k)
    in_contact += history_[k].area > 0 && static_cast<std::size_t>(list.owner()[k]) < n_owned;
  return in_contact;
}

}  // namespace tribo
