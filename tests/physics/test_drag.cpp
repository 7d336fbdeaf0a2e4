// The air's drag (docs/model.md, "Air"): Schiller-Naumann C_d(Re), Stokes' law as Re -> 0, a grain
// falling from rest as the same law integrated here on its own (RK4), and a grain held at rest in
// an upflow at its terminal speed, with and without buoyancy.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "fluid/drag.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

constexpr double kRhoAir = 1.2, kMu = 1.8e-5, kG = 9.81, kRho = 1140;

// The law as the test writes it, apart from the code's: the force on the grain along +z when
// the air moves past it at w = u - v (along z).
double drag_along(double r, double w) {
  const double re = kRhoAir * std::abs(w) * 2 * r / kMu;
  if (re == 0) return 0;
  const double cd = re < 1000 ? 24 / re * (1 + 0.15 * std::pow(re, 0.687)) : 0.44;
  return 0.5 * kRhoAir * cd * M_PI * r * r * std::abs(w) * w;
}

double mass_of(double r) { return kRho * 4.0 / 3.0 * M_PI * r * r * r; }

// The speed at which the drag holds the weight (less buoyancy), by bisection.
double terminal_speed(double r, bool buoyancy) {
  const double weight = mass_of(r) * kG * (buoyancy ? 1 - kRhoAir / kRho : 1.0);
  double lo = 0, hi = 100;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (drag_along(r, mid) < weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// One grain of radius r at rest in the middle of a 1 m box, gravity on, in air moving up at w.
Simulation falling_grain(double r, double w, bool buoyancy) {
  const std::string extra = "[air]\ndrag = true\ndensity = " + test::num(kRhoAir) + "\nviscosity = " +
                            test::num(kMu) + "\nvelocity = [0.0, 0.0, " + test::num(w) + "]\nbuoyancy = " +
                            (buoyancy ? "true" : "false") + "\n";
  std::string text = test::base_scenario(2.4e9, 0.35, kRho, r, extra);
  text.replace(text.find("gravity = 0.0"), 13, "gravity = " + test::num(kG));
  const Scenario sc = parse_scenario(text, "air");
  Particles p;
  p.add(0, 0, 0, {0, 0, 0}, {0, 0, 0}, r, kRho, 0);
  return Simulation(sc, std::move(p));
}

}  // namespace

TEST(Drag, SchillerNaumannAndStokes) {
  EXPECT_NEAR(schiller_naumann_cd(1.0), 24 * 1.15, 1e-12);
  EXPECT_NEAR(schiller_naumann_cd(100.0), 0.24 * (1 + 0.15 * std::pow(100.0, 0.687)), 1e-12);
  EXPECT_EQ(schiller_naumann_cd(2000.0), 0.44);
  // Stokes as Re -> 0: 6 pi mu r (u - v), against the motion
  const double r = 1e-4, v = 1e-6;
  const Vec3 f = drag_force(kRhoAir, kMu, {}, r, {v, 0, 0});
  EXPECT_NEAR(f.x / (-6 * M_PI * kMu * r * v), 1.0, 1e-4);
  EXPECT_EQ(f.y, 0.0);
  // the code's law and the test's at Re of about 300
  const double w = 2.0;
  EXPECT_NEAR(drag_force(kRhoAir, kMu, {0, 0, w}, 1e-3, {}).z, drag_along(1e-3, w), 1e-12 * drag_along(1e-3, w));
}

// From rest in still air: v' = -g + D(-v) / m, integrated here by RK4 with 10 times finer steps.
TEST(Drag, AFallingGrainFollowsTheLawIntegratedOnItsOwn) {
  const double r = 0.5e-3, duration = 0.05;
  Simulation sim = falling_grain(r, 0.0, false);
  const auto steps = static_cast<std::int64_t>(std::llround(duration / sim.dt()));
  for (std::int64_t s = 0; s < steps; ++s) sim.step();
  const double m = mass_of(r), h = sim.dt() / 10;
  auto accel = [&](double v) { return -kG + drag_along(r, -v) / m; };
  double v = 0;
  for (std::int64_t k = 0; k < 10 * steps; ++k) {
    const double k1 = accel(v), k2 = accel(v + 0.5 * h * k1), k3 = accel(v + 0.5 * h * k2), k4 = accel(v + h * k3);
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const double vz = sim.particles().v[0].z;
  EXPECT_NEAR(vz / v, 1.0, 1e-6) << "simulated " << vz << " m/s, integrated " << v << " m/s";
  EXPECT_LT(v, -0.9 * kG * duration * 0.5);  // (it has fallen for a while, and the drag shows)
  EXPECT_GT(v, -kG * duration);
}

// In air moving up at the grain's terminal speed the grain stays at rest: a factor wrong in C_d,
// the area or the density, or buoyancy's sign, leaves it a net force that moves it off at once.
// Two sizes: Re of about 190 (Schiller-Naumann) and above 1000 (C_d = 0.44).
TEST(Drag, AGrainInAnUpflowAtItsTerminalSpeedStaysAtRest) {
  for (const double r : {0.5e-3, 2e-3})
    for (const bool buoyancy : {false, true}) {
      const double vt = terminal_speed(r, buoyancy);
      Simulation sim = falling_grain(r, vt, buoyancy);
      const auto steps = static_cast<std::int64_t>(std::llround(0.02 / sim.dt()));
      for (std::int64_t s = 0; s < steps; ++s) sim.step();
      EXPECT_LT(std::abs(sim.particles().v[0].z), 1e-6 * vt)
          << "r " << r << ", buoyancy " << buoyancy << ", terminal speed " << vt << " m/s, Re "
          << kRhoAir * vt * 2 * r / kMu;
    }
}
