// Grains coming and going (src/flow/): after each step's drift the grains past an outlet are
// found, and at each build the grains lost (out of the container elsewhere); at the neighbour-list build that this brings forward (or that a feeder
// due brings; one that found no room waits for the next build), they leave, with their records gathered on every rank, and the feeders' due
// grains come in on the root, then go to their ranks like any particle that moved.
#include <algorithm>
#include <numeric>
#include <optional>

#include <fmt/format.h>

#include "run/simulation.hpp"

namespace tribo {

namespace {

constexpr int kPlacementTries = 100;  // per grain and step: then it waits for room

}  // namespace

bool Simulation::find_departures() {
  flow_.leaving.clear();
  if (!flow_.outlets.empty())
    for (std::size_t i = 0; i < n_owned_; ++i) {
      const int outlet = flow_.outlets.hit(p_.x[i]);
      if (outlet >= 0) flow_.leaving.emplace_back(i, outlet);
    }
  return !flow_.leaving.empty() || flow_.feed_due(time_, false);
}

void Simulation::find_lost() {
  // at a build: a grain moves less than half the skin between two, so none gets far
  for (std::size_t i = 0; i < n_owned_; ++i)
    if (outside_container(p_.x[i]) && flow_.outlets.hit(p_.x[i]) < 0) flow_.leaving.emplace_back(i, Departure::kLost);
}

bool Simulation::outside_container(const Vec3 &x) const {
  bool outside = !(x.z >= lost_below_ && x.z <= lost_above_);
  for (int k = 0; k < 2; ++k)  // sideways, where no period brings it back
    outside = outside || (!domain_.periodic[k] && !(x[k] >= lost_lo_[k] && x[k] <= lost_hi_[k]));
  return outside;
}

void Simulation::change_population(std::vector<WallSlot> &slots) {
  p_.resize(n_owned_);  // the ghosts go; they come back after the change
  slots = contacts_.wall_slots();
  const std::size_t departed = flow_.departures.size();
  const std::int64_t fed = flow_.fed_count();
  remove_leavers(slots);
  feed(slots);
  n_owned_ = p_.size();
  population_ += (flow_.fed_count() - fed) - static_cast<std::int64_t>(flow_.departures.size() - departed);
}

void Simulation::remove_leavers(std::vector<WallSlot> &slots) {
  const std::size_t nw = walls_.size();
  std::vector<Departure> mine;
  std::vector<double> mine_walls;  // each leaver's part of each wall's account
  std::vector<char> gone(n_owned_, 0);
  for (const auto &[i, outlet] : flow_.leaving) {
    mine.push_back(flow_.outlets.departure(p_, i, outlet, time_));
    for (std::size_t w = 0; w < nw; ++w) mine_walls.push_back(slots[i * nw + w].charge);
    gone[i] = 1;
  }
  flow_.leaving.clear();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n_owned_; ++i) {
    if (gone[i]) continue;
    if (kept != i) {
      p_.for_each_field([&](auto &a) { a[kept] = a[i]; });
      std::copy_n(slots.begin() + static_cast<std::ptrdiff_t>(i * nw), nw, slots.begin() + static_cast<std::ptrdiff_t>(kept * nw));
    }
    ++kept;
  }
  p_.resize(kept);
  slots.resize(kept * nw);
  n_owned_ = kept;
  // every rank's, in id order: the same records and sums on any rank count
  const std::vector<Departure> all = comm_.all_gather(mine);
  const std::vector<double> all_walls = comm_.all_gather(mine_walls);
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[a].id < all[b].id; });
  for (std::size_t k : order) {
    const Departure &d = all[k];
    if (d.outlet == Departure::kLost && !lost_warned_ && comm_.root())
      fmt::print(stderr,
                 "warning: grain {} left the container at t = {:.6g} s through no outlet, at ({:.4g}, {:.4g}, {:.4g}) m: "
                 "it is counted as lost (departures.csv, outlet \"lost\"), and so are any others\n",
                 d.label, time_, d.x.x, d.x.y, d.x.z);
    lost_warned_ = lost_warned_ || d.outlet == Departure::kLost;
    flow_.departures.push_back(d);
    flow_.departed_charge += d.charge + d.charge_to_ground;
    for (std::size_t w = 0; w < nw; ++w) flow_.departed_wall_charge[w] += all_walls[k * nw + w];
  }
}

// The grains of every rank whose centres lie within reach of an inlet: a fed grain must not
// overlap them.
std::vector<Simulation::NearGrain> Simulation::near_inlets() const {
  std::vector<NearGrain> mine;
  for (std::size_t i = 0; i < n_owned_; ++i)
    for (const Feeder &f : flow_.feeders) {
      const FeederSpec &s = f.spec();
      const Vec3 &x = p_.x[i];
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && x[k] >= s.inlet_lo[k] - reach_ && x[k] <= s.inlet_hi[k] + reach_;
      if (near) {
        mine.push_back({x, p_.radius[i]});
        break;
      }
    }
  return comm_.all_gather(mine);
}

bool Simulation::fits(const Vec3 &x, double r, const std::vector<NearGrain> &near) const {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (PlaneAtStep(walls_[w], wall_states_[w]).distance(x) < r) return false;
  for (const NearGrain &g : near)
    if (norm2(domain_.minimum_image(x - g.x)) < (r + g.r) * (r + g.r)) return false;
  return true;
}

void Simulation::feed(std::vector<WallSlot> &slots) {
  if (!flow_.feed_due(time_)) return;
  std::vector<NearGrain> near = near_inlets();
  for (std::size_t k = 0; k < flow_.feeders.size(); ++k) {
    Feeder &f = flow_.feeders[k];
    while (f.due(time_)) {
      const std::int64_t n = f.count();
      Rng rng = f.generator(n);
      const FedGrain g = f.grain(n, rng);
      std::optional<Vec3> at;
      for (int a = 0; a < kPlacementTries && !at; ++a) {
        const Vec3 x = f.position(rng);
        if (fits(x, g.radius, near)) at = x;
      }
      f.set_waiting(!at);
      if (!at) {
        if (!flow_warned_[k] && comm_.root())
          fmt::print(stderr,
                     "warning: feeder '{}' found no room in its inlet for grain {} at t = {:.6g} s: its grains wait (and "
                     "fall behind the rate) until there is room; enlarge the inlet or lower the rate\n",
                     f.spec().name, n, time_);
        flow_warned_[k] = true;
        break;
      }
      near.push_back({*at, g.radius});
      admit(f, g, *at, slots);
    }
  }
}

void Simulation::admit(Feeder &f, const FedGrain &g, const Vec3 &at, std::vector<WallSlot> &slots) {
  const double m = sphere_mass(g.density, g.radius);
  f.inserted(m);
  Tally &t = flow_.fed[static_cast<std::size_t>(g.species)];
  ++t.count;
  t.mass += m;
  t.charge += g.charge;
  t.first = std::min(t.first, time_);
  t.last = std::max(t.last, time_);
  initial_charge_ += g.charge;  // brought in from outside
  const std::int64_t id = flow_.next_id++;
  if (!comm_.root()) return;  // the root holds it first; the build sends it to its rank
  p_.add(id, g.species, g.material, at, g.v, g.radius, g.density, g.charge);
  const std::size_t i = p_.size() - 1;
  p_.w[i] = g.w;
  p_.work_function[i] = g.work_function;
  p_.x_listed[i] = p_.x_field[i] = at;
  p_.charge_field[i] = g.charge;
  slots.resize(slots.size() + walls_.size());
}

}  // namespace tribo
