// The grains coming and going in one run: its feeders and outlets, every grain that left so
// far, and the accounts that keep the books balanced as grains come and go: the mass and
// charge fed per species, and the charge carried out (the grains' own, and their parts of the
// walls' and the ground's accounts). Every rank holds the same copy.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "flow/departure.hpp"
#include "flow/feeder.hpp"
#include "flow/outlets.hpp"
#include "flow/products.hpp"
#include "io/binary.hpp"

namespace tribo {

struct Flow {
  Flow() = default;
  explicit Flow(const Scenario &sc);
  bool on = false;  // feeders or outlets
  std::vector<Feeder> feeders;
  Outlets outlets;
  std::vector<Departure> departures;  // in the order they left: by step, then id
  std::vector<Tally> fed;             // per species
  std::int64_t next_id = 0;           // of the next grain fed (its label too)
  double departed_charge = 0;         // C
  std::vector<double> departed_wall_charge;  // C, per wall
  // this step's leavers on this rank: (owned particle, outlet or Departure::kLost)
  std::vector<std::pair<std::size_t, int>> leaving;

  // a feeder has a grain due (`waiting` too: one whose last grain found no room)
  bool feed_due(double t, bool waiting = true) const {
    for (const Feeder &f : feeders)
      if (f.due(t) && (waiting || !f.waiting())) return true;
    return false;
  }
  std::int64_t fed_count() const;
  std::int64_t lost_count() const;
  // the radii the feeders bring (m): 0 and 0 for none
  double min_fed_radius() const;
  double max_fed_radius() const;

  void save(ByteWriter &w) const;
  void load(ByteReader &r, std::size_t walls);  // Error for a damaged checkpoint
};

}  // namespace tribo
