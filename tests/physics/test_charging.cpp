// docs/model.md section 9, checks 4 to 6: the charge one collision exchanges, the
// saturation of repeated collisions, conservation; plus the field term, the
// transfer rules, the softened-modulus correction and the wall accounts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <omp.h>

#include "helpers.hpp"

using namespace tribo;

namespace {

const double kEps0 = 8.8541878128e-12, kCut = 5e-7, kR = 1.5e-3;
const double kVpa = 4.3, kVpc = 4.8;  // work functions, volts

// PA and PC spheres in a big inert box, no gravity; `extra` adds keys.
std::string pa_pc(const std::string &extra, const std::string &pa_mech = "", const std::string &box = "") {
  return "[simulation]\ngravity = 0.0\ndt = 2.5e-8\n"
         "[[material]]\nname = \"PA\"\ndensity = 1140\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\n"
         "work_function = \"4.3 eV\"\n" + pa_mech +
         "[[material]]\nname = \"PC\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.37\n"
         "work_function = \"4.8 eV\"\n" + (pa_mech.empty() ? "" : "mechanical_youngs_modulus = 2.4e7\n") +
         "[[material]]\nname = \"Al\"\ndensity = 2700\nyoungs_modulus = 70e9\npoisson_ratio = 0.33\n"
         "work_function = \"4.2 eV\"\n"
         "[contact]\nrestitution = 1.0\nfriction = 0.0\n"
         "[container]\nmaterial = \"Al\"\nelectrical = \"inert\"\n" +
         (box.empty() ? "size = [1.0, 1.0, 1.0]\norigin = [-0.5, -0.5, -0.5]\n" : box) +
         "[[species]]\nname = \"PA\"\nmaterial = \"PA\"\ncount = 0\nradius = 1.5e-3\n"
         "[[species]]\nname = \"PC\"\nmaterial = \"PC\"\ncount = 0\nradius = 1.5e-3\n"
         "[charging]\nenabled = true\n" + extra;
}

// Sphere 0 is PA at -x, sphere 1 PC at +x, approaching at `speed`.
Particles pa_and_pc(const Scenario &sc, double gap, double speed) {
  Particles p;
  p.add(0, 0, 0, {-(kR + 0.5 * gap), 0, 0}, {0.5 * speed, 0, 0}, kR, sc.materials[0].density, 0);
  p.add(1, 1, 1, {kR + 0.5 * gap, 0, 0}, {-0.5 * speed, 0, 0}, kR, sc.materials[1].density, 0);
  return p;
}

// Runs one head-on collision to separation and returns the charge of the PA sphere.
double one_collision(const Scenario &sc, double speed = 1.0) {
  Simulation sim(sc, pa_and_pc(sc, 1e-7, speed));
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    const double gap = norm(sim.particles().x[1] - sim.particles().x[0]) - 2 * kR;
    if (gap < 0) touched = true;
    if (touched && gap > 0) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_EQ(sim.particles().charge[0], -sim.particles().charge[1]);  // exchanged, not made
  return sim.particles().charge[0];
}

// Hertz peak contact area of the PA-PC collision at real moduli: pi R* delta_max (textbook, not the code).
double a_max(double speed = 1.0) {
  const double e_star = 1.0 / ((1 - 0.39 * 0.39) / 2.7e9 + (1 - 0.37 * 0.37) / 2.4e9);
  const double v = 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double m_star = 1.0 / (1.0 / (1140 * v) + 1.0 / (1200 * v));
  const double r_star = kR / 2;
  const double delta = std::pow(15 * m_star * speed * speed / (16 * e_star * std::sqrt(r_star)), 0.4);
  return M_PI * r_star * delta;
}

}  // namespace

TEST(Charging, OneCollisionExchangesTheClosedFormCharge) {
  const Scenario sc = parse_scenario(pa_pc(""), "t");
  const double q = one_collision(sc);
  const double expected = a_max() * kEps0 * (kVpc - kVpa) / kCut;  // PA has the lower work function: positive
  std::printf("one PA-PC collision: q_PA / (A_max eps0 dV / delta_c) = %.5f\n", q / expected);
  EXPECT_GT(q, 0);
  EXPECT_NEAR(q / expected, 1.0, 0.01);
}

TEST(Charging, TransferRules) {
  const double growing = one_collision(parse_scenario(pa_pc(""), "t"));
  const double new_area = one_collision(parse_scenario(pa_pc("transfer = \"new-area\"\n"), "t"));
  const double reversible = one_collision(parse_scenario(pa_pc("transfer = \"reversible\"\n"), "t"));
  EXPECT_NEAR(new_area / growing, 1.0, 1e-3);  // one collision: the area only grows, then shrinks
  // reversible gives back what it took, except what the field change (the charges' own term) keeps
  EXPECT_LT(std::fabs(reversible), 0.01 * growing);
}

TEST(Charging, UniformFieldAlongNormalShiftsTheExchange) {
  // n points from j (PC, +x) to i (PA, -x): E = -E0 x gives E.n = +E0, and delta_c E0 = 0.2 V
  const double e0 = 0.2 / kCut;
  const double without = one_collision(parse_scenario(pa_pc(""), "t"));
  const double with = one_collision(parse_scenario(pa_pc(""), "t", {"field.uniform=[" + test::num(-e0) + ", 0, 0]"}));
  // dq_i = -dA eps0/delta_c (V_i - V_j - delta_c E.n) = dA eps0/delta_c (0.5 + 0.2)
  std::printf("uniform field along n: exchange ratio %.5f (law: 1.4)\n", with / without);
  EXPECT_NEAR(with / without, 0.7 / 0.5, 0.005);
  const double against = one_collision(parse_scenario(pa_pc(""), "t", {"field.uniform=[" + test::num(e0) + ", 0, 0]"}));
  EXPECT_NEAR(against / without, 0.3 / 0.5, 0.005);
}

TEST(Charging, SoftenedModulusIsCorrected) {
  const std::string soft = "mechanical_youngs_modulus = 2.7e7\n";  // both materials softened 100 times
  const double real = one_collision(parse_scenario(pa_pc(""), "t"));
  const double corrected = one_collision(parse_scenario(pa_pc("", soft), "t", {"simulation.dt=1e-7"}));
  const double uncorrected =
      one_collision(parse_scenario(pa_pc("area_correction = \"none\"\n", soft), "t", {"simulation.dt=1e-7"}));
  std::printf("softened modulus (E/100): corrected / real = %.5f, uncorrected / real = %.4f\n", corrected / real,
              uncorrected / real);
  EXPECT_NEAR(corrected / real, 1.0, 0.02);
  EXPECT_NEAR(uncorrected / real, std::pow(100.0, 0.4), 0.1);  // a ~ E^-1/5 at one impact speed
}

TEST(Charging, GeometricAreaOfOneCollision) {
  // the intersection circle of two equal undeformed spheres has a^2 = R delta - delta^2 / 4,
  // twice the Hertz a^2 = R* delta = R delta / 2
  const double hertz = one_collision(parse_scenario(pa_pc(""), "t"));
  const double geometric = one_collision(parse_scenario(pa_pc("contact_area = \"geometric\"\n"), "t"));
  EXPECT_NEAR(geometric / hertz, 2.0, 0.01);
}

TEST(Charging, RepeatedCollisionsSaturate) {
  // two spheres bounce against each other and off inert walls; the pair's own field
  // stops the exchange at |q| = 2 pi eps0 r^2 (V_i - V_j) / delta_c
  const std::string box = "size = [0.0066, 0.05, 0.05]\norigin = [-0.0033, -0.025, -0.025]\n";
  const Scenario sc = parse_scenario(pa_pc("speedup = 100.0\n", "", box), "t", {"simulation.dt=5e-7"});
  Simulation sim(sc, pa_and_pc(sc, 1e-5, 1.0));
  const double q_sat = 2 * M_PI * kEps0 * kR * kR * (kVpc - kVpa) / kCut;
  while (sim.time() < 0.08) sim.step();
  const double q = sim.particles().charge[0];
  std::printf("pair saturation: q / (2 pi eps0 r^2 dV / delta_c) = %.5f\n", q / q_sat);
  EXPECT_NEAR(q / q_sat, 1.0, 0.02);
  EXPECT_EQ(q, -sim.particles().charge[1]);
  // and it stays there
  while (sim.time() < 0.1) sim.step();
  EXPECT_NEAR(sim.particles().charge[0] / q, 1.0, 0.005);
}

namespace {

// A sphere bouncing between the floor and the ceiling of a closed box of material `wall`.
Simulation *bounce_between_plates(const Scenario &sc, Particles &p) {
  p.add(0, 0, 0, {0, 0, 0}, {0, 0, 0.5}, kR, sc.materials[0].density, 0);
  return new Simulation(sc, std::move(p));
}

double wall_saturation(const std::string &electrical, const std::string &wall_material, double &wall_account) {
  const std::string box = "size = [0.05, 0.05, 0.0034]\norigin = [-0.025, -0.025, -0.0017]\nopen_top = false\n";
  std::string text = pa_pc("speedup = 100.0\n", "", box);
  text.replace(text.find("electrical = \"inert\""), 20, "electrical = \"" + electrical + "\"");
  text.replace(text.find("material = \"Al\""), 15, "material = \"" + wall_material + "\"");
  const Scenario sc = parse_scenario(text, "t", {"simulation.dt=2e-7"});
  Particles p;
  std::unique_ptr<Simulation> sim(bounce_between_plates(sc, p));
  while (sim->time() < 0.06) sim->step();
  sim->check_charge_conservation();
  wall_account = 0;
  for (double q : sim->observe().wall_charge) wall_account += q;
  EXPECT_EQ(sim->observe().wall_charge.size(), 6u);
  return sim->particles().charge[0];
}

}  // namespace

TEST(Charging, WallsChargeGrainsAndKeepTheAccount) {
  double plate = 0;
  // PA (4.3 eV) on aluminium (4.2 eV): the grain has the higher work function and charges negative
  const double on_al = wall_saturation("grounded", "Al", plate);
  EXPECT_LT(on_al, 0);
  EXPECT_NEAR(plate / -on_al, 1.0, 1e-12);
  // PA on a PC plate (4.8 eV): the grain has the lower work function and charges positive
  const double on_pc = wall_saturation("grounded", "PC", plate);
  EXPECT_GT(on_pc, 0);
  EXPECT_NEAR(plate / -on_pc, 1.0, 1e-12);
  // saturation against a grounded plate: own charge and image, delta_c 2 q / (4 pi eps0 r^2) = V_w - V_i
  std::printf("wall saturation, grounded: %.5f of the closed form\n",
              on_pc / (2 * M_PI * kEps0 * kR * kR * (kVpc - kVpa) / kCut));
  EXPECT_NEAR(on_pc / (2 * M_PI * kEps0 * kR * kR * (kVpc - kVpa) / kCut), 1.0, 0.02);
  // an insulating plate has no image: twice the charge
  const double insulating = wall_saturation("insulating", "PC", plate);
  std::printf("wall saturation, insulating: %.5f of the closed form\n",
              insulating / (4 * M_PI * kEps0 * kR * kR * (kVpc - kVpa) / kCut));
  EXPECT_NEAR(insulating / (4 * M_PI * kEps0 * kR * kR * (kVpc - kVpa) / kCut), 1.0, 0.02);
  // an inert plate exchanges nothing
  EXPECT_EQ(wall_saturation("inert", "PC", plate), 0.0);
  EXPECT_EQ(plate, 0.0);
}

namespace {

const char *kMixedBed = R"([simulation]
dt = "1 us"
seed = 5
[[material]]
name = "PA"
density = 1140
youngs_modulus = 2.7e9
poisson_ratio = 0.39
work_function = "4.3 eV"
work_function_spread = "0.05 eV"
[[material]]
name = "PC"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.37
work_function = "4.8 eV"
charge_relaxation_time = "0.01 s"
[[material]]
name = "steel"
density = 7800
youngs_modulus = 200e9
poisson_ratio = 0.3
work_function = "4.6 eV"
[container]
size = ["24 mm", "24 mm", "60 mm"]
material = "steel"
[[container.vibration]]
amplitude = "0.4 mm"
frequency = "60 Hz"
[[species]]
name = "PA"
material = "PA"
count = 250
radius = "1.4 mm"
[[species]]
name = "PC"
material = "PC"
count = 250
radius = "1.4 mm"
initial_charge = "1 pC"
initial_charge_std = "0.5 pC"
[placement]
initial_speed = "0.2 m/s"
[charging]
enabled = true
speedup = 1000.0
)";

std::vector<double> charges_after(int threads, Simulation **keep = nullptr) {
  omp_set_num_threads(threads);
  auto *sim = new Simulation(parse_scenario(kMixedBed, "bed"));
  for (int s = 0; s < 8000; ++s) sim->step();
  std::vector<double> q = sim->particles().charge;
  for (std::size_t w = 0; w < sim->walls().size(); ++w) q.push_back(sim->contacts().wall_charge(w));
  if (keep) *keep = sim; else delete sim;
  omp_set_num_threads(2);
  return q;
}

}  // namespace

TEST(Charging, ABedConservesChargeWithWallsRelaxationAndSpread) {
  Simulation *raw = nullptr;
  charges_after(2, &raw);
  std::unique_ptr<Simulation> sim(raw);
  const Observables o = sim->observe();
  // the walls took charge, the PC grains leaked some to ground, and the total is what it was
  double walls = 0;
  for (double q : o.wall_charge) walls += q;
  EXPECT_NE(walls, 0.0);
  EXPECT_NE(o.charge_to_ground, 0.0);
  double q0 = 0;  // the initial charges
  {
    Simulation fresh(sim->scenario());
    for (double q : fresh.particles().charge) q0 += q;
  }
  EXPECT_NEAR(o.particle_charge + walls + o.charge_to_ground, q0, 1e-12 * std::fabs(q0));
  EXPECT_NO_THROW(sim->check_charge_conservation());
}

TEST(Charging, SameChargesOnOneAndTwoThreads) {
  const auto one = charges_after(1), two = charges_after(2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}
