// A feeder: grains entering the run through an inlet box. By time t after its start it has
// inserted floor(rate (t - start)) grains, or, with a mass rate, grains while the mass fed is
// below mass_rate (t - start); at most `count`, and each grain of a file once. With `every`,
// t counts only at start + k every: the grains due go in together then. Grain n draws
// everything it needs (its size and charge for a species feeder, its velocity, its work
// function's spread, then the positions it tries) from a generator of its own seeded by the
// scenario's seed, the feeder and n: so a run and its restart, on any rank count, feed the
// same grains to the same places, and a feeder keeps no generator state.
#pragma once
#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

// One grain as it enters, all but its position.
struct FedGrain {
  int species = 0, material = 0;
  double radius = 0, density = 0, charge = 0, work_function = 0;  // m, kg/m^3, C, V
  Vec3 v, w;
};

class Feeder {
 public:
  // Reads a file feeder's particles CSV (every row must carry its charge).
  Feeder(const Scenario &sc, std::size_t index);
  const FeederSpec &spec() const { return spec_; }
  // The next grain (number inserted()) is due at time t.
  bool due(double t) const;
  // All grains it will ever insert are in (a file's rows, or count).
  bool exhausted() const { return inserted_ >= limit_; }
  // Grain n's generator, and from it the grain; then position() for each place it tries.
  Rng generator(std::int64_t n) const;
  FedGrain grain(std::int64_t n, Rng &rng) const;
  Vec3 position(Rng &rng) const;
  // a grain of this mass went in
  void inserted(double mass) {
    ++inserted_;
    mass_ += mass;
  }
  std::int64_t count() const { return inserted_; }
  double mass() const { return mass_; }
  void set_state(std::int64_t count, double mass, bool waiting) {
    inserted_ = count;
    mass_ = mass;
    waiting_ = waiting;
  }
  // Its last grain found no room: it tries again at the next neighbour-list build that comes
  // anyway (grains moved), rather than bringing one forward every step.
  bool waiting() const { return waiting_; }
  void set_waiting(bool w) { waiting_ = w; }
  // the radii it brings (m)
  double min_radius() const { return min_radius_; }
  double max_radius() const { return max_radius_; }

 private:
  void read_file(const Scenario &sc, std::size_t index);  // a file feeder's grains
  void take_species(const Scenario &sc);                  // a species feeder's kind
  FeederSpec spec_;
  std::uint64_t seed_ = 0;
  std::vector<FedGrain> file_;        // a file feeder's grains, in the file's rows
  std::vector<std::int64_t> order_;   // the order it feeds them in
  // a species feeder's kind
  RadiusDistribution radius_;
  FedGrain kind_;
  std::vector<double> work_function_spread_;  // V, per material
  std::int64_t limit_ = 0;
  std::int64_t inserted_ = 0;
  double mass_ = 0;  // kg fed
  bool waiting_ = false;
  double min_radius_ = 0, max_radius_ = 0;
};

}  // namespace tribo
