// Settling (docs/model.md, "Settling"): its own step, and a quench that takes each grain's
// velocity and spin down as exp(-t / tau) once the bed has fallen; the run's step from time zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "helpers.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

// A bed of 125 grains of 3 mm in a 20 x 20 mm box, placed on the lattice and let fall.
std::string small_bed(double quench) {
  return "[simulation]\nseed = 5\ngravity = \"9.81 m/s^2\"\n"
         "[[material]]\nname = \"PA\"\ndensity = 1140\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\n"
         "[contact]\nrestitution = 0.8\nfriction = 0.4\nrolling_friction = 0.01\n"
         "[container]\nsize = [\"20 mm\", \"20 mm\", \"80 mm\"]\nopen_top = true\nmaterial = \"PA\"\n"
         "[[species]]\nname = \"S\"\nmaterial = \"PA\"\ncount = 125\nradius = \"1.5 mm\"\n"
         "[placement]\nsettle = \"0.6 s\"\nsettle_quench = " + test::num(quench) + "\n";
}

}  // namespace

// A free grain (no gravity, no contact) quenched from the first check on: v and w fall as
// exp(-(t - t_on) / tau). A factor wrong in the force or the torque, or the quench on
// from the start, moves the ratios by far more than the tolerance.
TEST(Settling, QuenchTakesMotionDownAtItsRate) {
  const double R = 1.5e-3, v0 = 0.01, tau = 2e-3;
  const Scenario sc = parse_scenario(test::base_scenario(2.4e9, 0.35, 1200, R), "free");
  Particles p;
  p.add(0, 0, 0, {0, 0, 0}, {v0, 0, 0}, R, 1200, 0);
  p.w[0] = {0, 0, v0 / R};
  Simulation sim(sc, std::move(p));
  const double run_dt = sim.dt(), settle_dt = 2 * run_dt;
  // rest below 1e-4 m g d: the grain starts at 2.4e-3, within 100 times it, so quenched at once
  const SettleCriteria c{1.0, 1e-4, 1e-3, settle_dt, tau};
  const SettleReport r = sim.settle(c);
  ASSERT_EQ(r.end, SettleReport::End::AtRest);
  const auto every = std::llround(c.window / 10 / settle_dt);
  const double quenched = r.time - static_cast<double>(every) * settle_dt;  // from the first check on
  const double expected = std::exp(-quenched / tau);
  const Particles &q = sim.particles();
  EXPECT_NEAR(q.v[0].x / v0, expected, 1e-3 * expected);
  EXPECT_NEAR(q.w[0].z * R / v0, expected, 1e-3 * expected);
  EXPECT_LT(expected, 0.3);  // (it decayed well past the tolerance)
  // the run's step, and time zero, from then on
  EXPECT_EQ(sim.dt(), run_dt);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.steps_done(), 0);
}

// The quench ends the tail in which a few grains roll on the surface or spin on the floor.
// A small bed's settling time varies much from seed to seed (a grain slowly tipping off
// another can hold it above the threshold either way), so three seeds are summed: with the
// quench each comes to rest, and all three in well under the time they take without it.
TEST(Settling, QuenchBringsABedToRestSooner) {
  auto settle_time = [](double quench, int seed) {
    const Scenario sc = parse_scenario(small_bed(quench), "bed", {fmt::format("simulation.seed={}", seed)});
    Simulation sim(sc);
    const SettleReport r = sim.settle(
        SettleCriteria{sc.settle, sc.settle_rest_energy, sc.settle_window, sim.timestep_report().settle_dt, quench});
    if (quench > 0) {
      EXPECT_EQ(r.end, SettleReport::End::AtRest) << "seed " << seed;
    }
    return r.time;
  };
  double quenched = 0, free = 0;
  for (int seed : {6, 7, 8}) {
    quenched += settle_time(0.002, seed);
    free += settle_time(0.0, seed);
  }
  std::printf("three beds settled in %.4g s with the quench, %.4g s without\n", quenched, free);
  EXPECT_LT(quenched, 0.7 * free);
}
