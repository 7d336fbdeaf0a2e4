// A sphere on a vertically vibrating plate stays on it below Gamma = 1 and is
// thrown off above: the plate's motion enters the contact law through the
// wall velocity, and the container moves as A sin(2 pi f t).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace tribo;

namespace {

// Largest gap between the sphere and the plate over three periods.
double largest_gap(double gamma) {
  const double R = 1.5e-3, rho = 1200, E = 2.4e9, nu = 0.35, g = 9.81, A = 1e-3;
  const double f = std::sqrt(gamma * g / A) / (2 * M_PI);
  const std::string extra = "[contact]\nrestitution = 0.5\n[[container.vibration]]\namplitude = 1e-3\nfrequency = " +
                            test::num(f) + "\n";
  const Scenario sc = parse_scenario(test::base_scenario(E, nu, rho, R, extra), "t",
                                     {"simulation.dt=1e-6", "simulation.gravity=9.81", "container.origin=[-0.5,-0.5,0.0]"});
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double delta = std::pow(m * g / (4.0 / 3.0 * E / (2 * (1 - nu * nu)) * std::sqrt(R)), 2.0 / 3.0);
  Particles p;
  // the plate starts at full speed A 2 pi f (sin motion): so does the sphere, resting on it
  p.add(0, 0, 0, {0, 0, R - delta}, {0, 0, A * 2 * M_PI * f}, R, rho, 0);
  Simulation sim(sc, std::move(p));
  EXPECT_NEAR(sim.motion().gamma(g), gamma, 1e-9);
  std::size_t floor = 0;
  while (sim.walls()[floor].name != "z-") ++floor;
  double gap = -1;
  while (sim.time() < 3 / f) {
    sim.step();
    const double plate = sim.wall_points()[floor].z;
    EXPECT_NEAR(plate, A * std::sin(2 * M_PI * f * sim.time()), 1e-12);
    gap = std::max(gap, sim.particles().x[0].z - R - plate);
  }
  return gap;
}

}  // namespace

TEST(Vibration, StaysBelowGammaOne) { EXPECT_LT(largest_gap(0.8), 1e-7); }

TEST(Vibration, LeavesAboveGammaOne) { EXPECT_GT(largest_gap(2.0), 1e-4); }
