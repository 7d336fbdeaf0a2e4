// A run that goes unstable stops with a message that says what happened, where,
// and what to change.
#include <gtest/gtest.h>

#include "helpers.hpp"

using namespace tribo;

namespace {

std::string error_of_run(const Scenario &sc, Particles p, int steps) {
  try {
    Simulation sim(sc, std::move(p));
    for (int s = 0; s < steps; ++s) sim.step();
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Instability, RunawayOverlapNamesTheParticleAndTheFix) {
  // 30 m/s with a step that resolves a contact in a few steps only: the spheres sink into each other
  const Scenario sc = parse_scenario(test::base_scenario(), "t", {"simulation.dt=1e-6", "simulation.max_overlap=0.05"});
  const std::string e = error_of_run(sc, test::two_spheres(sc, 1.5e-3, 1e-6, 60.0), 100);
  EXPECT_NE(e.find("unstable at t ="), std::string::npos) << e;
  EXPECT_NE(e.find("overlaps by"), std::string::npos) << e;
  EXPECT_NE(e.find("halve simulation.dt"), std::string::npos) << e;
}

TEST(Instability, ParticleThroughAWall) {
  const Scenario sc = parse_scenario(test::base_scenario(), "t",
                                     {"simulation.dt=1e-6", "simulation.max_overlap=0.9", "container.origin=[-0.5,-0.5,0.0]"});
  Particles p;
  p.add(7, 0, 0, {0, 0, 2e-3}, {0, 0, -2000.0}, 1.5e-3, 1200, 0);  // 2 mm per step
  const std::string e = error_of_run(sc, std::move(p), 10);
  EXPECT_NE(e.find("particle 7"), std::string::npos) << e;
  EXPECT_TRUE(e.find("passed through wall 'z-'") != std::string::npos || e.find("overlaps by") != std::string::npos) << e;
}

TEST(Instability, NonFiniteValuesAreCaughtWithinAStep) {
  const Scenario sc = parse_scenario(test::base_scenario(), "t", {"simulation.dt=1e-6"});
  Particles p;
  p.add(3, 0, 0, {0, 0, 0}, {0.1, 0, 0}, 1.5e-3, 1200, 0);
  p.add(4, 0, 0, {0.01, 0, 0}, {0, 0, 0}, 1.5e-3, 1200, 0);
  Simulation sim(sc, std::move(p));
  for (int s = 0; s < 10; ++s) sim.step();
  sim.particles().v[1].y = std::nan("");  // something went wrong in the last step
  std::string e;
  try {
    sim.step();
  } catch (const Error &err) {
    e = err.what();
  }
  EXPECT_NE(e.find("particle 4 has a non-finite"), std::string::npos) << e;
}

TEST(Instability, RunawayChargeIsCaught) {
  // a speed-up so large that one collision would give a grain more charge than it can hold
  std::string text = test::base_scenario() + "[charging]\nenabled = true\nspeedup = 1e9\n";
  text.replace(text.find("name = \"M\""), 10, "name = \"M\"\nwork_function = \"4.0 eV\"");
  text += "[[material]]\nname = \"N\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\nwork_function = \"5.5 eV\"\n";
  const Scenario sc = parse_scenario(text, "t", {"simulation.dt=2e-8"});
  Particles p;
  p.add(0, 0, 0, {-1.5e-3 - 1e-7, 0, 0}, {0.5, 0, 0}, 1.5e-3, 1200, 0);
  p.add(1, 0, 1, {1.5e-3 + 1e-7, 0, 0}, {-0.5, 0, 0}, 1.5e-3, 1200, 0);
  const std::string e = error_of_run(sc, std::move(p), 2000);
  EXPECT_NE(e.find("runaway charge"), std::string::npos) << e;
  EXPECT_NE(e.find("particle 0 holds"), std::string::npos) << "both run away at once: the lower one is named\n" << e;
  EXPECT_NE(e.find("Lower charging.speedup"), std::string::npos) << e;
}
