#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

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

bool NeighborList::needs_rebuild(const Particles &p, std::size_t n_owned) const {
  if (!fits(p)) return true;
  const std::int64_t n = static_cast<std::int64_t>(n_owned);
  // each thread scans its range and stops at the first particle that moved too far
  int moved[256] = {};
  const int used = for_each_range(n, [&](std::int64_t begin, std::int64_t end, int thread) {
    for (std::int64_t i = begin; i < end; ++i)
      if (moved_too_far(static_cast<std::size_t>(i), p.x[static_cast<std::size_t>(i)])) {
        moved[thread & 255] = 1;
        break;
      }
  });
  return std::any_of(moved, moved + std::min(used, 256), [](int m) { return m != 0; });
}

void NeighborList::set_reference(const Particles &p) {
  resize_with_room(reference_, n_owned_);
  double largest = 0;  // the largest coordinate, which bounds the rounding
  for (std::size_t i = 0; i < n_owned_; ++i) {
    const Vec3 &x = p.x_listed[i];
    reference_[i] = ListedPoint{static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)};
    largest = std::max({largest, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
  }
  // rounding to nearest moves each coordinate by at most 2^-24 of it (a relative half ulp), so the
  // point by at most slack = sqrt(3) 2^-24 times the largest: a particle that moved skin/2 from
  // x_listed is at least skin/2 - slack from its reference, which is what the test asks
  const double slack = std::sqrt(3.0) * std::ldexp(largest, -24);
  const double limit = std::max(0.0, 0.5 * skin_ - slack);
  moved_limit2_ = limit * limit;
}

void NeighborList::bin(const Particles &p, const Domain &domain, const CellLayout &layout) {
  const std::size_t n = p.size();
  // where each particle is binned: its position at the build, or its image nearest this rank's region
  auto place = [&](std::size_t i) {
    Vec3 x = p.x_listed[i];
    for (int k = 0; k < 3; ++k)
      if (layout.shift[k]) x[k] -= domain.length(k) * std::round((x[k] - layout.centre[k]) / domain.length(k));
    return x;
  };
  double rmax = 0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, p.radius[i]);
    const Vec3 x = place(i);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], x[k]);
      hi[k] = std::max(hi[k], x[k]);
    }
  }
  cell_size_ = 2 * rmax + skin_;
  // Cells are never smaller than the cut-off; the count is capped so a stray
  // particle far away cannot make the grid huge (the cells just get longer).
  const double max_cells = std::max<double>(64.0, 8.0 * static_cast<double>(n));
  double total = 1;
  for (int k = 0; k < 3; ++k) {
    if (layout.wrap[k]) {
      lo[k] = domain.lo[k];
      nc_[k] = std::max(1, static_cast<int>(std::min(std::floor(domain.length(k) / cell_size_), 1e6)));
    } else {
      const double extent = std::max(hi[k] - lo[k], 0.0) + 1e-12;
      nc_[k] = std::max(1, static_cast<int>(std::min(std::floor(extent / cell_size_), 1e6)) + 1);
    }
    total *= nc_[k];
  }
  while (total > max_cells) {
    const int k = static_cast<int>(std::max_element(nc_, nc_ + 3) - nc_);
    if (layout.wrap[k]) break;
    nc_[k] = std::max(1, nc_[k] / 2);
    total = static_cast<double>(nc_[0]) * nc_[1] * nc_[2];
  }
  cell_lo_ = lo;
  double inv[3];
  for (int k = 0; k < 3; ++k) {
    const double extent = layout.wrap[k] ? domain.length(k) : std::max(hi[k] - lo[k], 0.0) + 1e-12;
    const double width = layout.wrap[k] ? extent / nc_[k] : std::max(cell_size_, extent / nc_[k]);
    inv[k] = 1.0 / width;
  }
  const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = place(i);
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((x[k] - lo[k]) * inv[k]), 0, nc_[k] - 1);
    cell_of_[i] = (c[2] * nc_[1] + c[1]) * nc_[0] + c[0];
    ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_members_.resize(n);
  std::vector<std::int64_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] = static_cast<int>(i);
}

void NeighborList::build(const Particles &p, const Domain &domain, std::size_t n_owned,
                         const std::vector<PairContact> &contacts, const CellLayout &layout) {
  build_rows(p, domain, n_owned, layout, &contacts);
}

void NeighborList::build_keeping(const Particles &p, const Domain &domain, const CellLayout &layout) {
  if (!fits(p) || n_owned_ != p.size())
    throw Error("bug: a list keeps its own histories only for the particles it was built for, all owned");
  // the histories worth keeping, row by row: each row's in its partners' id order
  const std::size_t n = p.size();
  kept_first_.resize(n + 1);
  // sized once and kept: fresh pages cost a fault each, which on a virtual machine can
  // take longer than the whole build
  std::size_t keep = 0;
  for (const ContactHistory &h : history_) keep += holds_history(h);
  kept_.clear();
  if (kept_.capacity() < keep) kept_.reserve(keep + keep / 8);
  for (std::size_t i = 0; i < n; ++i) {
    kept_first_[i] = static_cast<std::int64_t>(kept_.size());
    for (auto k = static_cast<std::size_t>(first_[i]); k < static_cast<std::size_t>(first_[i + 1]); ++k)
      if (holds_history(history_[k])) kept_.push_back({partner_[k], history_[k]});
  }
  kept_first_[n] = static_cast<std::int64_t>(kept_.size());
  build_rows(p, domain, n, layout, nullptr);
}

void NeighborList::build_rows(const Particles &p, const Domain &domain, std::size_t n_owned, const CellLayout &layout,
                              const std::vector<PairContact> *contacts) {
  const std::size_t n = p.size();
  n_owned_ = n_owned;
  bin(p, domain, layout);

  const int nx = nc_[0], ny = nc_[1], nz = nc_[2];
  const double skin = skin_;
  // Visits, in a fixed order, the distinct cells around particle i's cell and
  // calls fn(j) for each candidate j with a higher id within the cut-off, one of
  // the two owned here.
  auto for_each_near = [&](std::size_t i, auto &&fn) {
    const int c = cell_of_[i];
    const int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const std::int64_t id_i = p.id[i];
    const bool owned_i = i < n_owned;
    int seen[27];
    int nseen = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      int z = cz + dz;
      if (layout.wrap[2]) z = (z + nz) % nz; else if (z < 0 || z >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y = cy + dy;
        if (layout.wrap[1]) y = (y + ny) % ny; else if (y < 0 || y >= ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          int x = cx + dx;
          if (layout.wrap[0]) x = (x + nx) % nx; else if (x < 0 || x >= nx) continue;
          const int cell = (z * ny + y) * nx + x;
          if (std::find(seen, seen + nseen, cell) != seen + nseen) continue;
          seen[nseen++] = cell;
          for (std::int64_t m = cell_start_[static_cast<std::size_t>(cell)]; m < cell_start_[static_cast<std::size_t>(cell) + 1]; ++m) {
            const auto j = static_cast<std::size_t>(cell_members_[static_cast<std::size_t>(m)]);
            if (p.id[j] <= id_i || (!owned_i && j >= n_owned)) continue;
            const Vec3 d = domain.minimum_image(p.x_listed[i] - p.x_listed[j]);
            const double cut = p.radius[i] + p.radius[j] + skin;
            if (norm2(d) < cut * cut) fn(static_cast<int>(j));
          }
        }
      }
    }
  };

  // One sweep finds each row's partners, into its thread's buffer (a thread's rows are
  // consecutive, so its buffer is one run of the list); the rows are copied in after
  // the counts are summed.
  const std::int64_t sn = static_cast<std::int64_t>(n);
  count_.assign(n + 1, 0);
  auto by_id = [&](int a, int b) { return p.id[static_cast<std::size_t>(a)] < p.id[static_cast<std::size_t>(b)]; };
  found_.resize(std::max(found_.size(), static_cast<std::size_t>(omp_get_max_threads())));
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int thread) {
    std::vector<int> &found = found_[static_cast<std::size_t>(thread)];
    found.clear();
    for (std::int64_t i = begin; i < end; ++i) {
      const std::size_t row = found.size();
      for_each_near(static_cast<std::size_t>(i), [&](int j) { found.push_back(j); });
      std::sort(found.begin() + static_cast<std::ptrdiff_t>(row), found.end(), by_id);
      count_[static_cast<std::size_t>(i) + 1] = static_cast<std::int64_t>(found.size() - row);
    }
  });
  first_.resize(n + 1);
  first_[0] = 0;
  for (std::size_t i = 0; i < n; ++i) first_[i + 1] = first_[i] + count_[i + 1];
  const std::size_t npairs = static_cast<std::size_t>(first_[n]);
  if (npairs > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error(fmt::format("one process's neighbour list would hold {} pairs, past 2^31: run on more MPI ranks",
                            npairs));
  resize_with_room(partner_, npairs);
  resize_with_room(owner_, npairs);
  resize_with_room(owner_low_, npairs);
  resize_with_room(history_, npairs);  // every entry is set below
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int thread) {
    const std::vector<int> &found = found_[static_cast<std::size_t>(thread)];
    std::copy(found.begin(), found.end(), partner_.begin() + first_[static_cast<std::size_t>(begin)]);
    for (std::int64_t i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const std::int64_t k0 = first_[ui], k1 = first_[ui + 1];
      std::fill(owner_.begin() + k0, owner_.begin() + k1, static_cast<int>(i));
      std::fill(owner_low_.begin() + k0, owner_low_.begin() + k1, static_cast<std::uint8_t>(i & 255));
      std::fill(history_.begin() + k0, history_.begin() + k1, ContactHistory{});
      // the histories of this row's pairs: the rows they come from are sorted by the partner's id too
      if (contacts) {
        const std::int64_t a = p.id[ui];
        auto c = std::lower_bound(contacts->begin(), contacts->end(), a,
                                  [](const PairContact &pc, std::int64_t v) { return pc.a < v; });
        for (std::int64_t k = k0; k < k1 && c != contacts->end() && c->a == a; ++k) {
          const std::int64_t b = p.id[static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)])];
          while (c != contacts->end() && c->a == a && c->b < b) ++c;
          if (c != contacts->end() && c->a == a && c->b == b) history_[static_cast<std::size_t>(k)] = c->h;
        }
      } else {
        const KeptHistory *c = kept_.data() + kept_first_[ui], *c_end = kept_.data() + kept_first_[ui + 1];
        for (std::int64_t k = k0; k < k1 && c != c_end; ++k) {
          const int j = partner_[static_cast<std::size_t>(k)];
          const std::int64_t b = p.id[static_cast<std::size_t>(j)];
          while (c != c_end && p.id[static_cast<std::size_t>(c->partner)] < b) ++c;
          if (c != c_end && c->partner == j) history_[static_cast<std::size_t>(k)] = c->h;
        }
      }
    }
  });
  // A pair that was in contact must still be in the list: the skin guarantees it.
  // transposed index, each row by the owner's id
  by_partner_first_.assign(n + 1, 0);
  for (std::size_t k = 0; k < npairs; ++k) ++by_partner_first_[static_cast<std::size_t>(partner_[k]) + 1];
  for (std::size_t i = 0; i < n; ++i) by_partner_first_[i + 1] += by_partner_first_[i];
  resize_with_room(by_partner_, npairs);
  std::vector<std::int64_t> &fill = count_;
  fill.assign(by_partner_first_.begin(), by_partner_first_.end());
  for (std::size_t k = 0; k < npairs; ++k) by_partner_[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner_[k])]++)] = static_cast<int>(k);
  for_each_index(sn, [&](std::int64_t j) {
    const auto uj = static_cast<std::size_t>(j);
    std::sort(by_partner_.begin() + by_partner_first_[uj], by_partner_.begin() + by_partner_first_[uj + 1],
              [&](int x, int y) {
                return p.id[static_cast<std::size_t>(owner_[static_cast<std::size_t>(x)])] <
                       p.id[static_cast<std::size_t>(owner_[static_cast<std::size_t>(y)])];
              });
  });
  resize_with_room(by_partner_particle_, npairs);
  for (std::size_t s = 0; s < npairs; ++s) by_partner_particle_[s] = partner_[static_cast<std::size_t>(by_partner_[s])];
  lowest_source_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    int lowest = static_cast<int>(j);
    for (auto s = by_partner_first_[j]; s < by_partner_first_[j + 1]; ++s)
      lowest = std::min(lowest, owner_[static_cast<std::size_t>(by_partner_[static_cast<std::size_t>(s)])]);
    lowest_source_[j] = lowest;
  }
  set_reference(p);
  ++builds_;
}

void NeighborList::rebuild(Particles &p, const Domain &domain) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    domain.wrap(p.x[i]);
    p.x_listed[i] = p.x[i];
  }
  CellLayout layout;
  for (int k = 0; k < 3; ++k) layout.wrap[k] = domain.periodic[k];
  if (fits(p) && n_owned_ == p.size()) build_keeping(p, domain, layout);
  else build(p, domain, p.size(), {}, layout);
}

std::vector<PairContact> NeighborList::contacts(const Particles &p, std::size_t n_owned) const {
  std::size_t n = 0;
  for_each_contact(p, n_owned, [&](const PairContact &) { ++n; });
  std::vector<PairContact> out;
  out.reserve(n);
  for_each_contact(p, n_owned, [&](const PairContact &c) { out.push_back(c); });
  sort_contacts(out);
  return out;
}

}  // namespace tribo
