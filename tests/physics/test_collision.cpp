// docs/model.md section 9, checks 1 and 2: a head-on collision of two equal spheres
// against Hertz theory, and the restitution the calibrated damping gives.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace tribo;

namespace {

struct CollisionResult {
  double max_overlap = 0, contact_time = 0, restitution = 0, energy_ratio = 0;
};

CollisionResult collide(const Scenario &sc, double r, double speed) {
  Simulation sim(sc, test::two_spheres(sc, r, 1e-7, speed));
  CollisionResult out;
  auto overlap = [&] { return 2 * r - norm(sim.particles().x[1] - sim.particles().x[0]); };
  auto ke = [&] { return sim.observe().ke_translational + sim.observe().ke_rotational; };
  const double ke0 = ke();
  double prev = overlap(), t_in = -1, t_out = -1;
  for (int s = 0; s < 2'000'000 && t_out < 0; ++s) {
    sim.step();
    const double d = overlap();
    out.max_overlap = std::max(out.max_overlap, d);
    // zero crossings of the overlap, linearly interpolated
    if (prev <= 0 && d > 0) t_in = sim.time() - sim.dt() * d / (d - prev);
    if (prev > 0 && d <= 0 && t_in >= 0) t_out = sim.time() - sim.dt() * d / (d - prev);
    prev = d;
  }
  out.contact_time = t_out - t_in;
  const auto &p = sim.particles();
  out.restitution = (p.v[1].x - p.v[0].x) / speed;
  out.energy_ratio = ke() / ke0;
  return out;
}

const double kE = 2.4e9, kNu = 0.35, kRho = 1200, kR = 1.5e-3, kV = 1.0;

// Closed forms, written out here from the textbook and not taken from the code under test.
double e_star() { return kE / (2 * (1 - kNu * kNu)); }
double m_star() { return 0.5 * kRho * 4.0 / 3.0 * M_PI * kR * kR * kR; }
double r_star() { return 0.5 * kR; }

}  // namespace

TEST(HertzCollision, PeakOverlapAndContactTime) {
  const double dt = 2.5e-8;  // about 1000 steps per contact
  const Scenario sc = parse_scenario(test::base_scenario(kE, kNu, kRho, kR, "[contact]\nrestitution = 1.0\n"), "t",
                                     {"simulation.dt=" + test::num(dt)});
  const CollisionResult c = collide(sc, kR, kV);
  const double delta_max = std::pow(15 * m_star() * kV * kV / (16 * e_star() * std::sqrt(r_star())), 0.4);
  const double t_c = 2.87 * std::pow(m_star() * m_star() / (r_star() * e_star() * e_star() * kV), 0.2);
  std::printf("Hertz collision: peak overlap / theory = %.5f, contact time / theory = %.5f, e = %.6f\n",
              c.max_overlap / delta_max, c.contact_time / t_c, c.restitution);
  EXPECT_NEAR(delta_max, 8.5272e-6, 1e-9);  // the peers' report gives the same theory
  EXPECT_NEAR(c.max_overlap / delta_max, 1.0, 0.01);
  EXPECT_NEAR(c.contact_time / t_c, 1.0, 0.01);
  EXPECT_NEAR(c.restitution, 1.0, 1e-4);
  EXPECT_NEAR(c.energy_ratio, 1.0, 1e-4);
}

class RestitutionTest : public ::testing::TestWithParam<std::tuple<const char *, double>> {};

TEST_P(RestitutionTest, MeasuredEqualsRequested) {
  const auto [model, e] = GetParam();
  const std::string contact = std::string("[contact]\nmodel = \"") + model + "\"\nrestitution = " + test::num(e) +
                              "\nstiffness = 1.0e5\n";
  const Scenario sc = parse_scenario(test::base_scenario(kE, kNu, kRho, kR, contact), "t", {"simulation.dt=2.5e-8"});
  for (double speed : {0.2, 1.0}) {
    const CollisionResult c = collide(sc, kR, speed);
    std::printf("restitution %s: requested %.2f, measured %.5f at %.1f m/s\n", model, e, c.restitution, speed);
    EXPECT_NEAR(c.restitution / e, 1.0, 0.005) << model << " e = " << e << " v = " << speed;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RestitutionTest,
                         ::testing::Combine(::testing::Values("hertz-mindlin", "linear"),
                                            ::testing::Values(0.1, 0.5, 0.8, 0.95)));

TEST(HertzCollision, NoTensionAtTheEnd) {
  // the damped normal force is clamped at zero: the spheres never pull on each other
  const Scenario sc = parse_scenario(test::base_scenario(kE, kNu, kRho, kR, "[contact]\nrestitution = 0.3\n"), "t",
                                     {"simulation.dt=2.5e-8"});
  Simulation sim(sc, test::two_spheres(sc, kR, 1e-7, kV));
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    EXPECT_LE(sim.particles().f[0].x, 1e-300) << "step " << s;  // sphere 0 is pushed to -x or not at all
  }
}
