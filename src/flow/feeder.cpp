#include "flow/feeder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "io/particles_csv.hpp"
#include "particles/placement.hpp"

namespace tribo {

namespace {

constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;

}  // namespace

Feeder::Feeder(const Scenario &sc, std::size_t index) : spec_(sc.feeders[index]) {
  seed_ = sc.seed ^ (kGolden * (index + 1)) ^ 0xfeedfeedfeedULL;
  limit_ = spec_.count.value_or(std::numeric_limits<std::int64_t>::max());
  if (!spec_.from.empty()) read_file(sc, index);
  else take_species(sc);
  for (const auto &m : sc.materials) work_function_spread_.push_back(m.work_function_spread);
}

void Feeder::read_file(const Scenario &sc, std::size_t index) {
  CsvReading how;
  how.key = fmt::format("feeder[{}].from", index);
  how.bed = false;
  how.charge_required = true;
  const Particles p = read_particles_csv(sc, spec_.from, how);
  min_radius_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    FedGrain g;
    g.species = p.species[i];
    g.material = sc.species[static_cast<std::size_t>(g.species)].material;
    const MaterialSpec &m = sc.materials[static_cast<std::size_t>(g.material)];
    g.radius = p.radius[i];
    g.density = m.density;
    g.charge = p.charge[i];
    g.work_function = m.work_function;
    g.w = p.w[i];
    file_.push_back(g);
    min_radius_ = std::min(min_radius_, g.radius);
    max_radius_ = std::max(max_radius_, g.radius);
  }
  limit_ = std::min<std::int64_t>(limit_, static_cast<std::int64_t>(file_.size()));
  order_.resize(file_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) order_[k] = static_cast<std::int64_t>(k);
  if (spec_.random_order) {  // Fisher-Yates
    Rng rng(seed_ ^ 0x5eedULL);
    for (std::size_t k = order_.size(); k > 1; --k) std::swap(order_[k - 1], order_[rng.below(k)]);
  }
}

void Feeder::take_species(const Scenario &sc) {
  const SpeciesSpec &s = sc.species[static_cast<std::size_t>(spec_.species)];
  const MaterialSpec &m = sc.materials[static_cast<std::size_t>(s.material)];
  radius_ = s.radius;
  kind_.species = spec_.species;
  kind_.material = s.material;
  kind_.density = m.density;
  kind_.work_function = m.work_function;
  const bool fixed = s.radius.kind == RadiusDistribution::Kind::Fixed;
  min_radius_ = fixed ? s.radius.mean : s.radius.min;
  max_radius_ = fixed ? s.radius.mean : s.radius.max;
}

bool Feeder::due(double t) const {
  if (exhausted() || t < spec_.start) return false;
  double since = t - spec_.start;
  if (spec_.every > 0) since = std::floor(since / spec_.every) * spec_.every;  // the last batch's time
  if (spec_.rate) return *spec_.rate * since >= static_cast<double>(inserted_ + 1);
  return mass_ < *spec_.mass_rate * since;
}

Rng Feeder::generator(std::int64_t n) const {
  return Rng(seed_ ^ (static_cast<std::uint64_t>(n) * 0xbf58476d1ce4e5b9ULL));
}

FedGrain Feeder::grain(std::int64_t n, Rng &rng) const {
  FedGrain g;
  if (!file_.empty()) {
    g = file_[static_cast<std::size_t>(order_[static_cast<std::size_t>(n)])];
  } else {
    g = kind_;
    g.radius = draw_radius(radius_, rng);
    const double q_over_m = spec_.charge_to_mass + spec_.charge_to_mass_spread * rng.normal();
    g.charge = q_over_m * sphere_mass(g.density, g.radius);
  }
  const double spread = work_function_spread_[static_cast<std::size_t>(g.material)];
  if (spread > 0) g.work_function += spread * rng.normal();
  const double s = spec_.velocity_spread;
  g.v = spec_.velocity;
  if (s > 0) {
    g.v.x += s * rng.normal();
    g.v.y += s * rng.normal();
    g.v.z += s * rng.normal();
  }
  return g;
}

Vec3 Feeder::position(Rng &rng) const {
  Vec3 x;
  for (int k = 0; k < 3; ++k) x[k] = rng.uniform(spec_.inlet_lo[k], spec_.inlet_hi[k]);
  return x;
}

}  // namespace tribo
