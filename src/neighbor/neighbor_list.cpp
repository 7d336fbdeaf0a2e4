#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace tribo {

bool NeighborList::needs_rebuild(const Particles &p) const {
  if (x_at_build_.size() != p.size()) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  // each thread scans its range and stops at the first particle that moved too far
  int moved[256] = {};
  const int used = for_each_range(n, [&](std::int64_t begin, std::int64_t end, int thread) {
    for (std::int64_t i = begin; i < end; ++i)
      // written so that a non-finite position also asks for a rebuild, where it is caught
      if (!(norm2(p.x[static_cast<std::size_t>(i)] - x_at_build_[static_cast<std::size_t>(i)]) <= limit2)) {
        moved[thread & 255] = 1;
        break;
      }
  });
  return std::any_of(moved, moved + std::min(used, 256), [](int m) { return m != 0; });
}

void NeighborList::bin(const Particles &p, const Domain &domain) {
  const std::size_t n = p.size();
  double rmax = 0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, p.radius[i]);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p.x[i][k]);
      hi[k] = std::max(hi[k], p.x[i][k]);
    }
  }
  cell_size_ = 2 * rmax + skin_;
  // Cells are never smaller than the cut-off; the count is capped so a stray
  // particle far away cannot make the grid huge (the cells just get longer).
  const double max_cells = std::max<double>(64.0, 8.0 * static_cast<double>(n));
  double total = 1;
  for (int k = 0; k < 3; ++k) {
    double extent;
    if (domain.periodic[k]) {
      lo[k] = domain.lo[k];
      extent = domain.length(k);
      nc_[k] = std::max(1, static_cast<int>(std::min(std::floor(extent / cell_size_), 1e6)));
    } else {
      extent = std::max(hi[k] - lo[k], 0.0) + 1e-12;
      nc_[k] = std::max(1, static_cast<int>(std::min(std::floor(extent / cell_size_), 1e6)) + 1);
    }
    total *= nc_[k];
  }
  while (total > max_cells) {
    const int k = static_cast<int>(std::max_element(nc_, nc_ + 3) - nc_);
    if (domain.periodic[k]) break;
    nc_[k] = std::max(1, nc_[k] / 2);
    total = static_cast<double>(nc_[0]) * nc_[1] * nc_[2];
  }
  cell_lo_ = lo;
  double inv[3];
  for (int k = 0; k < 3; ++k) {
    const double extent = domain.periodic[k] ? domain.length(k) : std::max(hi[k] - lo[k], 0.0) + 1e-12;
    const double width = domain.periodic[k] ? extent / nc_[k] : std::max(cell_size_, extent / nc_[k]);
    inv[k] = 1.0 / width;
  }
  const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((p.x[i][k] - lo[k]) * inv[k]), 0, nc_[k] - 1);
    cell_of_[i] = (c[2] * nc_[1] + c[1]) * nc_[0] + c[0];
    ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_members_.resize(n);
  std::vector<std::int64_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] = static_cast<int>(i);
}

void NeighborList::build(Particles &p, const Domain &domain) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) domain.wrap(p.x[i]);
  bin(p, domain);

  // keep the old list to carry the history over
  old_first_.swap(first_);
  old_partner_.swap(partner_);
  old_history_.swap(history_);
  const bool have_old = old_first_.size() == n + 1;

  count_.assign(n + 1, 0);
  const int nx = nc_[0], ny = nc_[1], nz = nc_[2];
  const double skin = skin_;
  // Visits, in a fixed order, the distinct cells around particle i's cell and
  // calls fn(j) for each candidate j > i within the cut-off.
  auto for_each_near = [&](std::size_t i, auto &&fn) {
    const int c = cell_of_[i];
    const int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    int seen[27];
    int nseen = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      int z = cz + dz;
      if (domain.periodic[2]) z = (z + nz) % nz; else if (z < 0 || z >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y = cy + dy;
        if (domain.periodic[1]) y = (y + ny) % ny; else if (y < 0 || y >= ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          int x = cx + dx;
          if (domain.periodic[0]) x = (x + nx) % nx; else if (x < 0 || x >= nx) continue;
          const int cell = (z * ny + y) * nx + x;
          if (std::find(seen, seen + nseen, cell) != seen + nseen) continue;
          seen[nseen++] = cell;
          for (std::int64_t m = cell_start_[static_cast<std::size_t>(cell)]; m < cell_start_[static_cast<std::size_t>(cell) + 1]; ++m) {
            const int j = cell_members_[static_cast<std::size_t>(m)];
            if (static_cast<std::size_t>(j) <= i) continue;
            const Vec3 d = domain.minimum_image(p.x[i] - p.x[static_cast<std::size_t>(j)]);
            const double cut = p.radius[i] + p.radius[static_cast<std::size_t>(j)] + skin;
            if (norm2(d) < cut * cut) fn(j);
          }
        }
      }
    }
  };

  const std::int64_t sn = static_cast<std::int64_t>(n);
  for_each_index(sn, [&](std::int64_t i) {
    std::int64_t cnt = 0;
    for_each_near(static_cast<std::size_t>(i), [&](int) { ++cnt; });
    count_[static_cast<std::size_t>(i) + 1] = cnt;
  });
  first_.resize(n + 1);
  first_[0] = 0;
  for (std::size_t i = 0; i < n; ++i) first_[i + 1] = first_[i] + count_[i + 1];
  const std::size_t npairs = static_cast<std::size_t>(first_[n]);
  partner_.resize(npairs);
  owner_.resize(npairs);
  history_.assign(npairs, ContactHistory{});
  for_each_index(sn, [&](std::int64_t i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    std::int64_t k = first_[ui];
    for_each_near(ui, [&](int j) {
      partner_[static_cast<std::size_t>(k)] = j;
      owner_[static_cast<std::size_t>(k)] = static_cast<int>(i);
      if (have_old)
        for (std::int64_t o = old_first_[ui]; o < old_first_[ui + 1]; ++o)
          if (old_partner_[static_cast<std::size_t>(o)] == j) {
            history_[static_cast<std::size_t>(k)] = old_history_[static_cast<std::size_t>(o)];
            break;
          }
      ++k;
    });
  });
  // A pair that was in contact must still be in the list: the skin guarantees it.
  // transposed index
  by_partner_first_.assign(n + 1, 0);
  for (std::size_t k = 0; k < npairs; ++k) ++by_partner_first_[static_cast<std::size_t>(partner_[k]) + 1];
  for (std::size_t i = 0; i < n; ++i) by_partner_first_[i + 1] += by_partner_first_[i];
  by_partner_.resize(npairs);
  std::vector<std::int64_t> &fill = count_;
  fill.assign(by_partner_first_.begin(), by_partner_first_.end());
  for (std::size_t k = 0; k < npairs; ++k) by_partner_[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner_[k])]++)] = static_cast<std::int64_t>(k);

  x_at_build_ = p.x;
  ++builds_;
}

}  // namespace tribo

namespace tribo {

void NeighborList::save(ByteWriter &w) const {
  w.value(skin_);
  w.value(builds_);
  w.vector(x_at_build_);
  w.vector(first_);
  w.vector(owner_);
  w.vector(partner_);
  w.vector(history_);
  w.vector(by_partner_first_);
  w.vector(by_partner_);
}

void NeighborList::load(ByteReader &r) {
  skin_ = r.value<double>();
  builds_ = r.value<std::int64_t>();
  r.vector(x_at_build_);
  r.vector(first_);
  r.vector(owner_);
  r.vector(partner_);
  r.vector(history_);
  r.vector(by_partner_first_);
  r.vector(by_partner_);
  // a damaged checkpoint must not index out of range
  const std::size_t n = x_at_build_.size(), m = partner_.size();
  bool ok = first_.size() == n + 1 && by_partner_first_.size() == n + 1 && owner_.size() == m &&
            history_.size() == m && by_partner_.size() == m && first_[0] == 0 && by_partner_first_[0] == 0 &&
            static_cast<std::size_t>(first_[n]) == m && static_cast<std::size_t>(by_partner_first_[n]) == m;
  for (std::size_t k = 0; ok && k < m; ++k)
    ok = owner_[k] >= 0 && static_cast<std::size_t>(owner_[k]) < n && partner_[k] >= 0 &&
         static_cast<std::size_t>(partner_[k]) < n && by_partner_[k] >= 0 && static_cast<std::size_t>(by_partner_[k]) < m;
  for (std::size_t i = 0; ok && i < n; ++i)
    ok = first_[i] <= first_[i + 1] && by_partner_first_[i] <= by_partner_first_[i + 1] && first_[i + 1] <= static_cast<std::int64_t>(m) &&
         by_partner_first_[i + 1] <= static_cast<std::int64_t>(m);
  for (std::size_t k = 0; ok && k < m; ++k) ok = history_[k].plausible();
  for (std::size_t i = 0; ok && i < n; ++i)
    ok = std::isfinite(x_at_build_[i].x) && std::isfinite(x_at_build_[i].y) && std::isfinite(x_at_build_[i].z);
  if (!ok) throw Error("the checkpoint's neighbour list is inconsistent (damaged file)");
}

}  // namespace tribo
