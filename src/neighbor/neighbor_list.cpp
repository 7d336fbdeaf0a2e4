#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/vectors.hpp"

namespace tribo {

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
  // per thread: the largest coordinate, which bounds the rounding
  std::vector<double> largest_of(static_cast<std::size_t>(omp_get_max_threads()), 0.0);
  const int used = for_each_range(static_cast<std::int64_t>(n_owned_), [&](std::int64_t begin, std::int64_t end, int t) {
    double largest = 0;
    for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) {
      const Vec3 &x = p.x_listed[i];
      reference_[i] = ListedPoint{static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)};
      largest = std::max({largest, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
    }
    largest_of[static_cast<std::size_t>(t)] = largest;
  });
  const double largest = *std::max_element(largest_of.begin(), largest_of.begin() + used);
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
  // Cells are laid out slowest along the longer horizontal axis, then up, as the grains are
  // numbered (particles/numbering.cpp), so that the cells the sweep reads for one row and the
  // next lie close in memory.
  const int slow = domain.length(0) >= domain.length(1) ? 0 : 1;
  axis_[0] = slow, axis_[1] = 2, axis_[2] = 1 - slow;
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
    cell_of_[i] = (c[axis_[0]] * nc_[axis_[1]] + c[axis_[1]]) * nc_[axis_[2]] + c[axis_[2]];
    ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  resize_with_room(binned_, n);
  std::vector<std::int64_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    binned_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] =
        BinnedPoint{p.x_listed[i], p.radius[i], p.id[i], static_cast<int>(i)};
  cells_repeat_ = false;
  for (int k = 0; k < 3; ++k) cells_repeat_ = cells_repeat_ || (layout.wrap[k] && nc_[k] < 3);
}

void NeighborList::build(const Particles &p, const Domain &domain, std::size_t n_owned, const CellLayout &layout) {
  const std::size_t n = p.size();
  n_owned_ = n_owned;
  bin(p, domain, layout);

  // the axes from the slowest in the cells' layout to the fastest
  const int a0 = axis_[0], a1 = axis_[1], a2 = axis_[2];
  const int n0 = nc_[a0], n1 = nc_[a1], n2 = nc_[a2];
  const double skin = skin_;
  // Appends to `found` each candidate j with a higher id within the cut-off of particle i, one
  // of the two owned here, from the distinct cells around i's cell (in any order: each row is
  // sorted by id after). Without a branch per candidate: half of them fail the id test, at random.
  const bool repeat = cells_repeat_;
  auto find_near = [&](std::size_t i, std::vector<int> &found) {
    const int c = cell_of_[i];
    const int c2 = c % n2, c1 = (c / n2) % n1, c0 = c / (n2 * n1);
    const std::int64_t id_i = p.id[i];
    const bool owned_i = i < n_owned;
    const Vec3 xi = p.x_listed[i];
    const double ri = p.radius[i];
    // the cells, as runs of consecutive ones (the three along the fastest axis, unless it wraps)
    std::int64_t run_b[27], run_e[27];
    int seen[27];
    int nseen = 0, nrun = 0, last = -2;
    std::int64_t candidates = 0;
    auto wrap = [](int v, int n, bool w) { return w ? (v < 0 ? v + n : (v >= n ? v - n : v)) : v; };
    for (int d0 = -1; d0 <= 1; ++d0) {
      const int q0 = wrap(c0 + d0, n0, layout.wrap[a0]);
      if (q0 < 0 || q0 >= n0) continue;
      for (int d1 = -1; d1 <= 1; ++d1) {
        const int q1 = wrap(c1 + d1, n1, layout.wrap[a1]);
        if (q1 < 0 || q1 >= n1) continue;
        for (int d2 = -1; d2 <= 1; ++d2) {
          const int q2 = wrap(c2 + d2, n2, layout.wrap[a2]);
          if (q2 < 0 || q2 >= n2) continue;
          const int cell = (q0 * n1 + q1) * n2 + q2;
          if (repeat) {
            if (std::find(seen, seen + nseen, cell) != seen + nseen) continue;
            seen[nseen++] = cell;
          }
          const std::int64_t b = cell_start_[static_cast<std::size_t>(cell)], e = cell_start_[static_cast<std::size_t>(cell) + 1];
          if (cell == last + 1 && nrun > 0) run_e[nrun - 1] = e;
          else run_b[nrun] = b, run_e[nrun++] = e;
          last = cell;
          candidates += e - b;
        }
      }
    }
    const std::size_t row = found.size();
    found.resize(row + static_cast<std::size_t>(candidates));
    int *out = found.data() + row;
    std::size_t kept = 0;
    for (int r = 0; r < nrun; ++r)
      for (std::int64_t m = run_b[r]; m < run_e[r]; ++m) {
        const BinnedPoint &q = binned_[static_cast<std::size_t>(m)];
        const Vec3 d = domain.minimum_image(xi - q.x);
        const double cut = ri + q.radius + skin;
        const bool in = (q.id > id_i) & (owned_i | (static_cast<std::size_t>(q.index) < n_owned)) & (norm2(d) < cut * cut);
        out[kept] = q.index;
        kept += in;
      }
    found.resize(row + kept);
  };

  // One sweep finds each row's partners, into its thread's buffer (a thread's rows are
  // consecutive, so its buffer is one run of the list); the rows are copied in after
  // the counts are summed.
  const std::int64_t sn = static_cast<std::int64_t>(n);
  count_.assign(n + 1, 0);
  auto by_id = [&](int a, int b) { return p.id[static_cast<std::size_t>(a)] < p.id[static_cast<std::size_t>(b)]; };
  found_.resize(std::max(found_.size(), static_cast<std::size_t>(omp_get_max_threads())));
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int thread) {
    // grown through a copy of its header on this thread's stack: the headers of all threads'
    // buffers share a cache line, which two threads writing at every row would pass to and fro
    std::vector<int> found = std::move(found_[static_cast<std::size_t>(thread)]);
    found.clear();
    for (std::int64_t i = begin; i < end; ++i) {
      const std::size_t row = found.size();
      find_near(static_cast<std::size_t>(i), found);
      std::sort(found.begin() + static_cast<std::ptrdiff_t>(row), found.end(), by_id);
      count_[static_cast<std::size_t>(i) + 1] = static_cast<std::int64_t>(found.size() - row);
    }
    found_[static_cast<std::size_t>(thread)] = std::move(found);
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
  for_each_range(sn, [&](std::int64_t begin, std::int64_t end, int thread) {
    const std::vector<int> &found = found_[static_cast<std::size_t>(thread)];
    std::copy(found.begin(), found.end(), partner_.begin() + first_[static_cast<std::size_t>(begin)]);
    for (std::int64_t i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const std::int64_t k0 = first_[ui], k1 = first_[ui + 1];
      std::fill(owner_.begin() + k0, owner_.begin() + k1, static_cast<int>(i));
      std::fill(owner_low_.begin() + k0, owner_low_.begin() + k1, static_cast<std::uint8_t>(i & 255));
    }
  });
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
  lowest_source_.resize(n);
  for_each_index(sn, [&](std::int64_t sj) {
    const auto j = static_cast<std::size_t>(sj);
    int lowest = static_cast<int>(j);
    for (auto s = by_partner_first_[j]; s < by_partner_first_[j + 1]; ++s) {
      const auto k = static_cast<std::size_t>(by_partner_[static_cast<std::size_t>(s)]);
      by_partner_particle_[static_cast<std::size_t>(s)] = partner_[k];
      lowest = std::min(lowest, owner_[k]);
    }
    lowest_source_[j] = lowest;
  });
  row_lowest_source_.resize(n);
  row_highest_partner_.resize(n);
  for_each_index(sn, [&](std::int64_t si) {
    const auto i = static_cast<std::size_t>(si);
    int lowest = lowest_source_[i], highest = static_cast<int>(i);
    for (auto k = first_[i]; k < first_[i + 1]; ++k) {
      const int j = partner_[static_cast<std::size_t>(k)];
      lowest = std::min(lowest, lowest_source_[static_cast<std::size_t>(j)]);
      highest = std::max(highest, j);
    }
    row_lowest_source_[i] = lowest;
    row_highest_partner_[i] = highest;
  });
  const std::size_t runs = (n + kRowRun - 1) / kRowRun;
  run_lowest_source_.resize(runs);
  run_highest_partner_.resize(runs);
  for (std::size_t r = 0; r < runs; ++r) {
    int lowest = row_lowest_source_[r * kRowRun], highest = row_highest_partner_[r * kRowRun];
    for (std::size_t i = r * kRowRun + 1; i < std::min(n, (r + 1) * kRowRun); ++i) {
      lowest = std::min(lowest, row_lowest_source_[i]);
      highest = std::max(highest, row_highest_partner_[i]);
    }
    run_lowest_source_[r] = lowest;
    run_highest_partner_[r] = highest;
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
  build(p, domain, p.size(), layout);
}

}  // namespace tribo
