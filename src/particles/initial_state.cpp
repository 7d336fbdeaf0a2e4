#include "particles/initial_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "core/domain.hpp"
#include "walls/motion.hpp"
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
  const Vec3 offset = ContainerMotion(sc.container.vibration).offset(0);  // where the container is at time zero
  std::size_t faces = 0;
  while (faces < walls.size() && walls[faces].container_face) ++faces;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double dist = dot(p.x[i] - (walls[w].point + (walls[w].moves ? offset : Vec3{})), walls[w].normal);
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

// The particles binned in cells of the largest diameter, periodic axes wrapped: every
// pair closer than the sum of its radii lies in one cell or two neighbouring ones.
class Cells {
 public:
  Cells(const Scenario &sc, const Particles &p) : x_(p.x) {
    dom_.lo = sc.container.origin;
    dom_.hi = sc.container.origin + sc.container.size;
    for (int k = 0; k < 2; ++k) dom_.periodic[k] = sc.container.periodic[k];
    for (double r : p.radius) cell_ = std::max(cell_, 2 * r);
    for (std::size_t k = 0; k < 3; ++k)
      if (dom_.periodic[k])
        period_[k] = std::max<std::int64_t>(1, static_cast<std::int64_t>(dom_.length(static_cast<int>(k)) / cell_));
    std::vector<std::pair<Key, std::size_t>> sorted(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      dom_.wrap(x_[i]);
      sorted[i] = {key_of(x_[i]), i};
    }
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t a = 0; a < sorted.size();) {
      std::size_t b = a + 1;
      while (b < sorted.size() && sorted[b].first == sorted[a].first) ++b;
      runs_.emplace(sorted[a].first, std::pair{a, b});
      a = b;
    }
    for (const auto &e : sorted) order_.push_back(e.second);
  }

  // f(j) for every particle in i's cell and the 26 around it (a cell again where a period
  // holds under three)
  template <typename F>
  void near(std::size_t i, F &&f) const {
    const Key c = key_of(x_[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          Key n{c[0] + dx, c[1] + dy, c[2] + dz};
          for (std::size_t k = 0; k < 3; ++k)
            if (period_[k]) n[k] = (n[k] % period_[k] + period_[k]) % period_[k];
          const auto run = runs_.find(n);
          if (run == runs_.end()) continue;
          for (std::size_t r = run->second.first; r < run->second.second; ++r) f(order_[r]);
        }
  }
  double distance(std::size_t i, std::size_t j) const { return norm(dom_.minimum_image(x_[i] - x_[j])); }

 private:
  using Key = std::array<std::int64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key &k) const {
      auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };  // wraps, never overflows
      return static_cast<std::size_t>((u(k[0]) * 73856093u) ^ (u(k[1]) * 19349663u) ^ (u(k[2]) * 83492791u));
    }
  };
  Key key_of(const Vec3 &x) const {
    Key c;
    for (std::size_t k = 0; k < 3; ++k) {
      const int K = static_cast<int>(k);
      const double width = period_[k] ? dom_.length(K) / static_cast<double>(period_[k]) : cell_;
      c[k] = static_cast<std::int64_t>(std::floor(std::clamp((x[K] - dom_.lo[K]) / width, -1e15, 1e15)));
      if (period_[k]) c[k] = std::clamp<std::int64_t>(c[k], 0, period_[k] - 1);
    }
    return c;
  }

  Domain dom_;
  std::vector<Vec3> x_;  // wrapped into the periods
  double cell_ = 0;
  std::array<std::int64_t, 3> period_{};  // cells per period of a periodic axis, else 0
  std::vector<std::size_t> order_;        // the particles cell by cell
  std::unordered_map<Key, std::pair<std::size_t, std::size_t>, KeyHash> runs_;  // each cell's in order_
};

// Pairs overlapping past simulation.max_overlap: the first particle (in the file's order)
// that overlaps an earlier one, with the earliest such one.
void check_overlaps(const Scenario &sc, const Particles &p, const ParticleSource &from) {
  const Cells cells(sc, p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::size_t first = p.size();
    double worst = 0;
    cells.near(i, [&](std::size_t j) {
      if (j >= i || j >= first) return;
      const double ratio = (p.radius[i] + p.radius[j] - cells.distance(i, j)) / std::min(p.radius[i], p.radius[j]);
      if (ratio > sc.max_overlap) { first = j; worst = ratio; }
    });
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
