#include "particles/initial_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "neighbor/domain.hpp"
#include "walls/wall.hpp"

namespace tribo {
namespace {

SourcePlace row_of(const ParticleSource &from, std::size_t i) {
  return SourcePlace{from.csv.string(), from.rows[i], 0};
}

// A centre closer to a wall than the overlap the run allows: the first step would stop
// as unstable. Placed grains meet this only by a free wall through the bed.
void check_walls(const Scenario &sc, const Particles &p, const ParticleSource &from) {
  const std::vector<Wall> walls = make_walls(sc);
  std::size_t faces = 0;
  while (faces < walls.size() && walls[faces].container_face) ++faces;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double dist = dot(p.x[i] - walls[w].point, walls[w].normal);
      if (dist >= p.radius[i] * (1 - sc.max_overlap)) continue;
      const Vec3 &x = p.x[i];
      const std::string where = dist < 0 ? "behind" : fmt::format("{:.3g} % of its radius into", 100 * (1 - dist / p.radius[i]));
      if (!from.csv.empty()) {
        const std::string what = walls[w].container_face ? fmt::format("face {} of the container", walls[w].name)
                                                         : fmt::format("wall '{}'", walls[w].name);
        throw Error(fmt::format("particle {} (centre ({:.4g}, {:.4g}, {:.4g}) m, radius {:.3g} m) starts {} {}: it "
                                "lies outside the container (limit simulation.max_overlap = {:.3g} %)",
                                p.label[i], x.x, x.y, x.z, p.radius[i], where, what, 100 * sc.max_overlap),
                    row_of(from, i));
      }
      const std::string key = w >= faces ? fmt::format("wall[{}].point", w - faces) : std::string("container.size");
      throw Error(fmt::format("wall '{}' cuts through the bed: particle {}, placed at ({:.4g}, {:.4g}, {:.4g}) m, "
                              "starts {} it. The particles fill the container from the floor up; move the wall "
                              "clear of them or turn its normal towards them",
                              walls[w].name, p.label[i], x.x, x.y, x.z, where),
                  sc.place_of(key), key);
    }
}

// Pairs overlapping past simulation.max_overlap, by cells of the largest diameter: the
// first particle (in the file's order) that overlaps an earlier one, with the earliest one.
void check_overlaps(const Scenario &sc, const Particles &p, const ParticleSource &from) {
  Domain dom;
  dom.lo = sc.container.origin;
  dom.hi = sc.container.origin + sc.container.size;
  for (int k = 0; k < 2; ++k) dom.periodic[k] = sc.container.periodic[k];
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const double cell = 2 * rmax;
  using Key = std::array<std::int64_t, 3>;
  std::array<std::int64_t, 3> cells{};  // periodic axes: cells per period (wrapped), else unused
  for (int k = 0; k < 3; ++k)
    cells[static_cast<std::size_t>(k)] = dom.periodic[k] ? std::max<std::int64_t>(1, static_cast<std::int64_t>(dom.length(k) / cell)) : 0;
  auto key_of = [&](Vec3 x) {
    dom.wrap(x);
    Key c;
    for (int k = 0; k < 3; ++k) {
      const auto K = static_cast<std::size_t>(k);
      const double at = (x[k] - dom.lo[k]) / (cells[K] ? dom.length(k) / static_cast<double>(cells[K]) : cell);
      c[K] = static_cast<std::int64_t>(std::floor(std::clamp(at, -1e15, 1e15)));
      if (cells[K]) c[K] = std::min(c[K], cells[K] - 1);
    }
    return c;
  };
  std::vector<std::pair<Key, std::size_t>> sorted(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) sorted[i] = {key_of(p.x[i]), i};
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Key c = key_of(p.x[i]);
    std::size_t first = p.size();  // the earliest particle that i overlaps too much
    double worst = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          Key n{c[0] + dx, c[1] + dy, c[2] + dz};
          for (std::size_t k = 0; k < 3; ++k)
            if (cells[k]) n[k] = (n[k] % cells[k] + cells[k]) % cells[k];
          auto it = std::lower_bound(sorted.begin(), sorted.end(), std::pair<Key, std::size_t>{n, 0});
          for (; it != sorted.end() && it->first == n; ++it) {
            const std::size_t j = it->second;
            if (j >= i || j >= first) continue;
            const double d = norm(dom.minimum_image(p.x[i] - p.x[j]));
            const double ratio = (p.radius[i] + p.radius[j] - d) / std::min(p.radius[i], p.radius[j]);
            if (ratio > sc.max_overlap) { first = j; worst = ratio; }
          }
        }
    if (first == p.size()) continue;
    throw Error(fmt::format("particles {} (this row) and {} (row {}) overlap by {:.3g} % of the smaller radius "
                            "(limit simulation.max_overlap = {:.3g} %)",
                            p.label[i], p.label[first], from.rows[first], 100 * worst, 100 * sc.max_overlap),
                row_of(from, i));
  }
}

void check_charges(const Scenario &sc, const Particles &p, const ParticleSource &from) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double field = std::fabs(p.charge[i]) * kCoulomb / (p.radius[i] * p.radius[i]);
    if (field <= kRunawayField) continue;
    const std::string msg = fmt::format("particle {} starts with {:.3g} C, a surface field of {:.3g} V/m on its radius of "
                                        "{:.3g} m, past the 1e9 V/m of any charge a grain holds (air breaks down at 3e6 V/m)",
                                        p.label[i], p.charge[i], field, p.radius[i]);
    if (!from.csv.empty()) throw Error(msg, row_of(from, i));
    // the mean charge, or the spread that drew this one
    const auto s = static_cast<std::size_t>(p.species[i]);
    const auto &sp = sc.species[s];
    const bool mean = std::fabs(sp.initial_charge) * kCoulomb > kRunawayField * p.radius[i] * p.radius[i];
    const std::string key = fmt::format("species[{}].{}", s, mean ? "initial_charge" : "initial_charge_std");
    throw Error(msg, sc.place_of(key), key);
  }
}

}  // namespace

void check_initial_state(const Scenario &sc, const Particles &p, const ParticleSource &from) {
  check_charges(sc, p, from);
  check_walls(sc, p, from);
  if (!from.csv.empty()) check_overlaps(sc, p, from);
}

}  // namespace tribo
