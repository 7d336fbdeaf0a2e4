// Grains that come and go (src/flow/): a grain fed into a uniform field lands where the closed
// form says, and through air where the same law integrated here (RK4) says; the books balance
// (fed = in the domain + collected + lost, and the charge); a file feeder keeps each grain's
// species, radius and charge; the run continues bit for bit from a checkpoint and on any
// thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>

#include <omp.h>
#include <unistd.h>

#include "helpers.hpp"
#include "io/binary.hpp"

using namespace tribo;
using tribo::test::num;

namespace {

constexpr double kG = 9.81, kRho = 1140, kR = 1.5e-3;

// A tall box, periodic along y, with one PA species; `extra` adds feeders, outlets, fields.
std::string separator(const std::string &extra, double height = 1.2) {
  return "[simulation]\nseed = 5\n"
         "[[material]]\nname = \"PA\"\ndensity = " + num(kRho) + "\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\n"
         "[container]\nsize = [0.4, 0.05, " + num(height) + "]\norigin = [-0.2, -0.025, 0.0]\nperiodic = [\"y\"]\n"
         "material = \"PA\"\n[[species]]\nname = \"PA\"\nmaterial = \"PA\"\nradius = " + num(kR) + "\n" + extra;
}

// One grain of q/m fed at rest at height z0 (at the first step), an outlet below z1.
std::string one_grain(double q_over_m, double z0, double z1, const std::string &extra = "") {
  return separator("[[feeder]]\nspecies = \"PA\"\nrate = 1e9\ncount = 1\ncharge_to_mass = " + num(q_over_m) +
                   "\ninlet_lo = [0.0, 0.0, " + num(z0) + "]\ninlet_hi = [0.0, 0.0, " + num(z0) + "]\n"
                   "[[outlet]]\nname = \"floor\"\nbelow = " + num(z1) + "\n" + extra);
}

// Steps until `departures` grains have left (at most max_steps).
void run_until_departed(Simulation &sim, std::size_t departures, std::int64_t max_steps) {
  for (std::int64_t s = 0; s < max_steps && sim.flow().departures.size() < departures; ++s) sim.step();
}

double mass_of(double r) { return kRho * 4.0 / 3.0 * M_PI * r * r * r; }

// the scenario's drag law, written here on its own (air at 1.2 kg/m^3, 1.8e-5 Pa s)
Vec3 drag(const Vec3 &v) {
  const double speed = norm(v);
  const double re = 1.2 * speed * 2 * kR / 1.8e-5;
  if (re == 0) return {};
  const double cd = re < 1000 ? 24 / re * (1 + 0.15 * std::pow(re, 0.687)) : 0.44;
  return -0.5 * 1.2 * cd * M_PI * kR * kR * speed * v;
}

}  // namespace

TEST(Flow, AGrainInAUniformFieldLandsAtTheClosedForm) {
  // from rest: x = (q/m) E t^2 / 2, z0 - z = g t^2 / 2, so x = (q/m) E (z0 - z) / g
  const double qm = 5e-6, E = 333e3, z0 = 1.1, z1 = 0.1;
  for (double sign : {1.0, -1.0}) {
    const Scenario sc = parse_scenario(
        one_grain(qm, z0, z1, "[field]\nuniform = [" + num(sign * E) + ", 0.0, 0.0]\n"), "fall");
    Simulation sim(sc);
    run_until_departed(sim, 1, 2'000'000);
    ASSERT_EQ(sim.flow().departures.size(), 1u);
    const Departure &d = sim.flow().departures[0];
    const double t = std::sqrt(2 * (z0 - z1) / kG);
    EXPECT_NEAR(d.x.x, sign * qm * E * (z0 - z1) / kG, 1e-5 * 0.17);
    EXPECT_NEAR(d.x.z, z1, 1e-12);
    EXPECT_NEAR(d.time, t, 2 * sim.dt());  // it entered at the first step
    EXPECT_NEAR(d.v.z, -kG * t, 1e-4 * kG * t);
    EXPECT_NEAR(d.charge / d.mass, qm, 1e-12 * qm);
    EXPECT_EQ(d.bin, Departure::kNoBin);
  }
}

TEST(Flow, AGrainThroughAirMatchesTheSameLawIntegratedByRk4) {
  // From rest the path stays straight with drag too (the drag's factor is the same along x and
  // z), so the grain is thrown down at 1 m/s: then the drag bends it.
  const double qm = 5e-6, E = 200e3, z0 = 1.1, z1 = 0.1, v0 = -1.0;
  std::string text = one_grain(qm, z0, z1, "[field]\nuniform = [" + num(E) + ", 0.0, 0.0]\n[air]\ndrag = true\n");
  text.replace(text.find("count = 1"), 9, "count = 1\nvelocity = [0.0, 0.0, " + num(v0) + "]");
  const Scenario sc = parse_scenario(text, "air");
  Simulation sim(sc);
  run_until_departed(sim, 1, 2'000'000);
  ASSERT_EQ(sim.flow().departures.size(), 1u);
  const Departure &d = sim.flow().departures[0];
  // RK4 on (x, v) with the law above, to the outlet's plane
  const double m = mass_of(kR), h = 1e-5;
  const auto accel = [&](const Vec3 &v) { return Vec3{qm * E, 0, -kG} + (1 / m) * drag(v); };
  Vec3 x{0, 0, z0}, v{0, 0, v0};
  double t = 0;
  while (true) {
    const Vec3 k1v = accel(v), k1x = v;
    const Vec3 k2v = accel(v + 0.5 * h * k1v), k2x = v + 0.5 * h * k1v;
    const Vec3 k3v = accel(v + 0.5 * h * k2v), k3x = v + 0.5 * h * k2v;
    const Vec3 k4v = accel(v + h * k3v), k4x = v + h * k3v;
    const Vec3 xn = x + (h / 6) * (k1x + 2 * k2x + 2 * k3x + k4x);
    const Vec3 vn = v + (h / 6) * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn.z < z1) {  // the crossing, linearly within the step
      const double f = (x.z - z1) / (x.z - xn.z);
      x = x + f * (xn - x);
      v = v + f * (vn - v);
      t += f * h;
      break;
    }
    x = xn;
    v = vn;
    t += h;
  }
  // without drag: z0 - z1 = -v0 t + g t^2 / 2, x = (q/m) E t^2 / 2
  const double t_free = (v0 + std::sqrt(v0 * v0 + 2 * kG * (z0 - z1))) / kG;
  const double no_drag_x = 0.5 * qm * E * t_free * t_free;
  EXPECT_GT(std::abs(d.x.x - no_drag_x), 0.01 * no_drag_x);  // the drag matters here
  EXPECT_GT(d.time - t_free, 0.01 * t_free);
  EXPECT_NEAR(d.x.x, x.x, 1e-4 * x.x);
  EXPECT_NEAR(d.time, t, 2 * sim.dt());
  EXPECT_NEAR(d.v.z, v.z, 1e-4 * std::abs(v.z));
}

TEST(Flow, AGrainFedAtItsTerminalSpeedKeepsIt) {
  // m g = |F_d(v_t)|: bisection on the law above
  double lo = 0, hi = 30;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (norm(drag({0, 0, -mid})) < mass_of(kR) * kG ? lo : hi) = mid;
  }
  const double vt = 0.5 * (lo + hi);
  EXPECT_NEAR(vt, 9.2, 0.3);  // a 3 mm PA grain (docs/model.md)
  std::string text = one_grain(0, 1.1, 0.1, "[air]\ndrag = true\n");
  text.replace(text.find("count = 1"), 9, "count = 1\nvelocity = [0.0, 0.0, " + num(-vt) + "]");
  Simulation sim(parse_scenario(text, "terminal"));
  run_until_departed(sim, 1, 2'000'000);
  ASSERT_EQ(sim.flow().departures.size(), 1u);
  EXPECT_NEAR(sim.flow().departures[0].v.z, -vt, 1e-6 * vt);
  EXPECT_NEAR(sim.flow().departures[0].time, 1.0 / vt, 2 * sim.dt());
}

namespace {

// Two feeders in a small box: one throws grains up and out of the open top (lost), one
// drops grains of a charge spread through an inlet too small for all at once (they wait for
// room) onto an outlet plane with two bins; charging on, so walls and grains trade charge.
std::string busy_flow(int dropped = 60, double mass_rate = 0.05) {
  return "[simulation]\nseed = 11\ndt = 1e-6\n"
         "[[material]]\nname = \"PA\"\ndensity = 1140\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\n"
         "work_function = \"4.3 eV\"\n"
         "[[material]]\nname = \"PC\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.37\n"
         "work_function = \"4.8 eV\"\n"
         "[container]\nsize = [0.03, 0.02, 0.06]\norigin = [-0.015, -0.01, 0.0]\nperiodic = [\"y\"]\nmaterial = \"PA\"\n"
         "[[species]]\nname = \"PA\"\nmaterial = \"PA\"\nradius = 1.5e-3\n"
         "[[species]]\nname = \"PC\"\nmaterial = \"PC\"\nradius = { distribution = \"uniform\", min = 1.2e-3, max = 1.6e-3 }\n"
         "[charging]\nenabled = true\nspeedup = 100\n"
         "[[feeder]]\nname = \"up\"\nspecies = \"PA\"\nrate = 2000\ncount = 10\nvelocity = [0.0, 0.0, 4.0]\n"
         "inlet_lo = [-0.005, -0.01, 0.04]\ninlet_hi = [0.005, 0.01, 0.045]\n"
         "[[feeder]]\nname = \"down\"\nspecies = \"PC\"\nmass_rate = " + num(mass_rate) + "\ncount = " + std::to_string(dropped) +
         "\ncharge_to_mass = -5e-6\n"
         "charge_to_mass_spread = 2e-6\nvelocity = [0.0, 0.0, -0.5]\nvelocity_spread = 0.3\n"
         "inlet_lo = [-0.012, -0.01, 0.02]\ninlet_hi = [0.012, 0.01, 0.03]\n"
         "[[outlet]]\nname = \"floor\"\nbelow = 0.004\n"
         "[[bin]]\nname = \"left\"\nfrom = -0.015\nto = 0.0\n[[bin]]\nname = \"right\"\nfrom = 0.0\nto = 0.015\n";
}

struct FlowState {
  std::vector<double> state;
  std::vector<double> departures;
};

FlowState flow_state(const Simulation &sim) {
  FlowState out;
  const auto &p = sim.particles();
  for (std::size_t i = 0; i < sim.owned(); ++i) {
    out.state.push_back(static_cast<double>(p.id[i]));
    for (const Vec3 *v : {&p.x[i], &p.v[i], &p.w[i]}) out.state.insert(out.state.end(), {v->x, v->y, v->z});
    out.state.push_back(p.charge[i]);
  }
  for (const Departure &d : sim.flow().departures)
    out.departures.insert(out.departures.end(), {d.time, static_cast<double>(d.id), static_cast<double>(d.outlet),
                                                 static_cast<double>(d.bin), d.charge, d.x.x, d.x.y, d.v.z});
  return out;
}

bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

TEST(Flow, TheBooksBalanceAsGrainsComeAndGo) {
  Simulation sim(parse_scenario(busy_flow(), "busy"));
  std::int64_t lost = 0, collected = 0;
  std::size_t most_in_flight = 0;
  for (int s = 0; s < 400'000; ++s) {
    sim.step();
    if (s % 20'000 == 0) {
      const Flow &f = sim.flow();
      lost = f.lost_count();
      collected = static_cast<std::int64_t>(f.departures.size()) - lost;
      // exact: every grain fed is in the domain, collected or lost
      ASSERT_EQ(f.fed_count(), static_cast<std::int64_t>(sim.particles().size()) + collected + lost) << "step " << s;
      ASSERT_EQ(sim.population(), static_cast<std::int64_t>(sim.particles().size()));
      most_in_flight = std::max(most_in_flight, sim.particles().size());
      ASSERT_NO_THROW(sim.check_charge_conservation());
    }
  }
  const Flow &f = sim.flow();
  EXPECT_EQ(f.feeders[0].count(), 10);
  EXPECT_EQ(f.feeders[1].count(), 60);
  EXPECT_EQ(lost, 10);                     // all thrown out of the top
  EXPECT_GT(collected, 30);                // most dropped grains reached the floor
  EXPECT_GT(most_in_flight, 20u);          // many were in the air at once
  double fed_mass = 0;
  for (const Tally &t : f.fed) fed_mass += t.mass;
  EXPECT_NEAR(f.feeders[0].mass() + f.feeders[1].mass(), fed_mass, 1e-15);
  // the charge the grains took from the walls went out with them: the walls' accounts still add up
  const RunState st = sim.gather();
  const std::vector<double> walls = sim.wall_charges(st);
  EXPECT_NE(std::accumulate(walls.begin(), walls.end(), 0.0), 0.0);
}

TEST(Flow, ARunWithFeedersAndOutletsContinuesBitForBitFromACheckpoint) {
  const Scenario sc = parse_scenario(busy_flow(), "busy");
  constexpr int kHalf = 30'000;
  Simulation straight(sc);
  for (int s = 0; s < 2 * kHalf; ++s) straight.step();
  Simulation first(sc);
  for (int s = 0; s < kHalf; ++s) first.step();
  ASSERT_GT(first.flow().departures.size(), 0u);
  ByteWriter w;
  first.save(w);
  const std::vector<unsigned char> bytes = w.bytes();
  ByteReader r(bytes.data(), bytes.size(), "checkpoint");
  Simulation resumed(sc, r);
  for (int s = 0; s < kHalf; ++s) resumed.step();
  const FlowState a = flow_state(straight), b = flow_state(resumed);
  EXPECT_TRUE(same_bits(a.state, b.state));
  EXPECT_TRUE(same_bits(a.departures, b.departures));
  EXPECT_EQ(straight.flow().fed_count(), resumed.flow().fed_count());
}

TEST(Flow, FeedersAndOutletsGiveTheSameBitsOnOneAndTwoThreads) {
  // enough grains for the loops to share them between threads (256 and more), more than the
  // inlet holds at once
  const Scenario sc = parse_scenario(busy_flow(1500, 2.0), "busy");
  FlowState out[2];
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Simulation sim(sc);
    for (int s = 0; s < 20'000; ++s) sim.step(s % 7 != 0);
    while (sim.ahead()) sim.step();
    out[threads - 1] = flow_state(sim);
    EXPECT_GT(sim.particles().size(), 256u);
    EXPECT_GT(sim.flow().departures.size(), 0u);
    EXPECT_LT(sim.flow().feeders[1].count(), 1500);  // the inlet is full: they wait for room
  }
  omp_set_num_threads(1);
  EXPECT_TRUE(same_bits(out[0].state, out[1].state));
  EXPECT_TRUE(same_bits(out[0].departures, out[1].departures));
}

TEST(Flow, AFileFeederKeepsEachGrainsSpeciesRadiusAndCharge) {
  const std::string csv = fmt::format("/tmp/tribodem_feed_{}.csv", getpid());
  {
    std::ofstream f(csv);
    f << "time_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge\n";
    for (int k = 0; k < 8; ++k)  // positions and velocities of another run: the feeder's replace them
      f << "0.5," << 100 + k << ",9,9,9,1,1,1,0,0,0," << num(1.2e-3 + 1e-4 * k) << ",PA," << num(-1e-11 * (k + 1)) << "\n";
  }
  for (const char *order : {"file", "random"}) {
    const std::string text = separator(std::string("[[feeder]]\nfrom = \"") + csv + "\"\norder = \"" + order +
                                       "\"\nrate = 400\ninlet_lo = [-0.01, -0.02, 1.0]\ninlet_hi = [0.01, 0.02, 1.1]\n"
                                       "[[outlet]]\nname = \"floor\"\nbelow = 0.1\n");
    Simulation sim(parse_scenario(text, "file feeder"));
    run_until_departed(sim, 8, 3'000'000);
    ASSERT_EQ(sim.flow().departures.size(), 8u) << order;
    EXPECT_TRUE(sim.flow().feeders[0].exhausted());
    std::vector<int> rows;  // the file's row of each grain, in the order they were fed (= by id)
    std::vector<Departure> by_id = sim.flow().departures;
    std::sort(by_id.begin(), by_id.end(), [](const Departure &a, const Departure &b) { return a.id < b.id; });
    for (const Departure &d : by_id) {
      const int k = static_cast<int>(std::lround((d.radius - 1.2e-3) / 1e-4));
      EXPECT_NEAR(d.radius, 1.2e-3 + 1e-4 * k, 1e-15);
      EXPECT_EQ(d.charge, -1e-11 * (k + 1));  // untouched: no charging
      EXPECT_NEAR(d.mass, mass_of(d.radius), 1e-15);
      rows.push_back(k);
    }
    std::vector<int> sorted = rows;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));  // each once
    EXPECT_EQ(std::is_sorted(rows.begin(), rows.end()), std::string(order) == "file");
  }
  std::remove(csv.c_str());
}

TEST(Flow, AFeederInBatchesInsertsTheGrainsDueAtEachBatchTime) {
  // 10000 grains a second in batches every 1 ms: 10 at t = 1 ms, 20 at 2 ms, none between
  const std::string text = separator("[[feeder]]\nspecies = \"PA\"\nrate = 10000\nevery = 0.001\nstart = 0.0\n"
                                     "inlet_lo = [-0.19, -0.025, 0.5]\ninlet_hi = [0.19, 0.025, 1.1]\n");
  Simulation sim(parse_scenario(text, "batches"));
  std::int64_t builds_before = 0;
  while (sim.time() < 0.0025) {
    sim.step();
    const double t = sim.time();
    const std::int64_t batches = static_cast<std::int64_t>(std::floor(t / 0.001 + 1e-9));
    ASSERT_EQ(sim.flow().feeders[0].count(), std::min<std::int64_t>(10 * batches, 10 * batches)) << "t = " << t;
    if (t < 0.001) builds_before = sim.neighbors().builds();
  }
  EXPECT_EQ(sim.flow().feeders[0].count(), 20);
  EXPECT_LE(builds_before, 2);  // nothing fed, nothing moved far: no build brought forward
}
