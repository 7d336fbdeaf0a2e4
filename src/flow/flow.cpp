#include "flow/flow.hpp"

#include <algorithm>
#include <cmath>

namespace tribo {

Flow::Flow(const Scenario &sc) : on(sc.open_flow()), outlets(sc) {
  for (std::size_t k = 0; k < sc.feeders.size(); ++k) feeders.emplace_back(sc, k);
  fed.resize(sc.species.size());
}

std::int64_t Flow::fed_count() const {
  std::int64_t n = 0;
  for (const Feeder &f : feeders) n += f.count();
  return n;
}

std::int64_t Flow::lost_count() const {
  return std::count_if(departures.begin(), departures.end(), [](const Departure &d) { return d.outlet == Departure::kLost; });
}

double Flow::min_fed_radius() const {
  double r = 0;
  for (const Feeder &f : feeders) r = r == 0 ? f.min_radius() : std::min(r, f.min_radius());
  return r;
}

double Flow::max_fed_radius() const {
  double r = 0;
  for (const Feeder &f : feeders) r = std::max(r, f.max_radius());
  return r;
}

void Flow::save(ByteWriter &w) const {
  w.value<std::uint64_t>(feeders.size());
  for (const Feeder &f : feeders) {
    w.value(f.count());
    w.value(f.mass());
    w.value(f.waiting());
  }
  w.vector(departures);
  w.vector(fed);
  w.value(next_id);
  w.value(departed_charge);
  w.vector(departed_wall_charge);
}

void Flow::load(ByteReader &r, std::size_t walls) {
  const auto n = r.value<std::uint64_t>();
  if (n != feeders.size()) throw Error("the checkpoint's feeders are not the scenario's (damaged file)");
  for (Feeder &f : feeders) {
    const auto count = r.value<std::int64_t>();
    const auto mass = r.value<double>();
    const auto waiting = r.value<bool>();
    if (count < 0 || !std::isfinite(mass) || mass < 0) throw Error("the checkpoint's feeders are inconsistent (damaged file)");
    f.set_state(count, mass, waiting);
  }
  r.vector(departures);
  const std::size_t species = fed.size();
  r.vector(fed);
  next_id = r.value<std::int64_t>();
  departed_charge = r.value<double>();
  r.vector(departed_wall_charge);
  bool ok = fed.size() == species && departed_wall_charge.size() == (on ? walls : 0) && std::isfinite(departed_charge);
  for (const Departure &d : departures)
    ok = ok && d.species >= 0 && static_cast<std::size_t>(d.species) < species && d.outlet >= Departure::kLost &&
         std::isfinite(d.mass + d.charge + d.time);
  if (!ok) throw Error("the checkpoint's departures are inconsistent (damaged file)");
}

}  // namespace tribo
