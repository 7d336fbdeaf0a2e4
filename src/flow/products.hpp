// What the outlets collected, as the figures a separator is judged by. For bin k and
// species s, with m_ks the mass of s in k and M_s the mass of s fed:
//   purity   P_ks = m_ks / sum_s' m_ks'
//   recovery R_ks = m_ks / M_s   (so grains lost, or still in flight, lower it)
// A splitter at x_s on an outlet's bin axis makes two products, below and above it; the
// curves P(x_s) and R(x_s) come from the leaving points.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "flow/departure.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

struct Tally {
  std::int64_t count = 0;
  double mass = 0, charge = 0;  // kg, C
  double first = std::numeric_limits<double>::infinity(), last = -std::numeric_limits<double>::infinity();  // s
  void add(const Departure &d) {
    ++count;
    mass += d.mass;
    charge += d.charge;
    first = std::min(first, d.time);
    last = std::max(last, d.time);
  }
};

// One product: a bin, an outlet's grains outside its bins, or the grains lost.
struct Product {
  std::string outlet, bin;       // bin "" for the rest of an outlet; outlet "lost" for the lost
  std::vector<Tally> species;    // by species index
  double mass() const;
  // P and R of species s (NaN for an empty product, or a species never fed)
  double purity(std::size_t s) const;
  double recovery(std::size_t s, const std::vector<Tally> &fed) const;
};

// The bins in scenario order, then each outlet's rest, then the lost.
std::vector<Product> collect_products(const Scenario &sc, const std::vector<Departure> &departures);

// The masses of each species below and above a splitter at `at` on an outlet's bin axis.
struct SplitPoint {
  double at = 0;
  std::vector<double> below, above;  // kg, by species
};
// `points` splitter positions evenly from the lowest bin's start to the highest bin's end of
// `outlet` (which has bins), the masses of its leaving points on each side.
std::vector<SplitPoint> splitter_curve(const Scenario &sc, const std::vector<Departure> &departures, int outlet,
                                       int points);

// P and R of species s on one side of a splitter
double side_purity(const std::vector<double> &side, std::size_t s);
double side_recovery(const std::vector<double> &side, std::size_t s, const std::vector<Tally> &fed);

}  // namespace tribo
