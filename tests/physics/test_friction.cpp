// docs/model.md section 9, check 3: a sphere sliding on a plane with friction mu
// starts rolling after t = 2 v0 / (7 mu g) at 5/7 v0.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace tribo;

namespace {

// A sphere resting on the floor at its Hertz equilibrium overlap (m g = 4/3 E* sqrt(R) delta^3/2),
// moving along x at v0 and spinning about y at w0.
Particles resting_sphere(double R, double rho, double E, double nu, double g, double v0, double w0) {
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double e_star = E / (2 * (1 - nu * nu));
  const double delta = std::pow(m * g / (4.0 / 3.0 * e_star * std::sqrt(R)), 2.0 / 3.0);
  Particles p;
  p.add(0, 0, 0, {-0.4, 0, R - delta}, {v0, 0, 0}, R, rho, 0);
  p.w[0] = {0, w0, 0};
  return p;
}

}  // namespace

TEST(Friction, SlidingTurnsIntoRolling) {
  const double R = 1.5e-3, rho = 1200, E = 2.4e9, nu = 0.35, g = 9.81, mu = 0.3, v0 = 1.0;
  const Scenario sc = parse_scenario(
      test::base_scenario(E, nu, rho, R, "[contact]\nrestitution = 0.5\nfriction = 0.3\n"), "t",
      {"simulation.dt=2e-7", "simulation.gravity=9.81", "container.origin=[-0.5,-0.5,0.0]"});
  Simulation sim(sc, resting_sphere(R, rho, E, nu, g, v0, 0.0));
  const double t_roll = 2 * v0 / (7 * mu * g);
  double t_stick = -1;
  while (sim.time() < 1.5 * t_roll) {
    sim.step();
    const auto &q = sim.particles();
    const double slip = q.v[0].x - q.w[0].y * R;  // contact point speed (w_y > 0 rolls towards +x)
    if (t_stick < 0 && slip < 1e-4 * v0) t_stick = sim.time();
  }
  std::printf("sliding to rolling: t / (2 v0 / 7 mu g) = %.5f, v / (5/7 v0) = %.5f\n", t_stick / t_roll,
              sim.particles().v[0].x / (5.0 / 7.0 * v0));
  EXPECT_NEAR(t_stick / t_roll, 1.0, 0.01);
  EXPECT_NEAR(sim.particles().v[0].x / (5.0 / 7.0 * v0), 1.0, 0.005);
  EXPECT_NEAR(sim.particles().w[0].y * R / (5.0 / 7.0 * v0), 1.0, 0.005);
}

TEST(Friction, RollingResistanceStopsARollingSphere) {
  // A constant torque mu_r R |F_n| decelerates a rolling sphere: (m + I/R^2) dv/dt = -mu_r m g
  const double R = 1.5e-3, rho = 1200, E = 2.4e9, nu = 0.35, g = 9.81, mur = 0.05, v0 = 0.1;
  const Scenario sc = parse_scenario(
      test::base_scenario(E, nu, rho, R, "[contact]\nrestitution = 0.5\nrolling_friction = 0.05\n"), "t",
      {"simulation.dt=2e-7", "simulation.gravity=9.81", "container.origin=[-0.5,-0.5,0.0]"});
  Simulation sim(sc, resting_sphere(R, rho, E, nu, g, v0, v0 / R));
  const double t = 0.05;
  while (sim.time() < t) sim.step();
  const double decel = mur * g / (1 + 0.4);  // the torque acts at R* = R
  EXPECT_NEAR(sim.particles().v[0].x / (v0 - decel * t), 1.0, 0.01);
}
